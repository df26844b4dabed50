"""The calibration chain end to end on the real cylinder-lift experiment (scale=ci, a small
cylinder, 5 mm spheres), with a reduced factor set, through real Hydra multiruns (joblib).

The angle of a sphere pile rises with sliding and rolling friction, so screening must find the
friction factors, the ascent must move toward the target, and the verification replicates at the
optimum must land near it. Tolerances are set by the simulation noise of this small pile
(run-to-run sd ~1.5 deg): the verification mean within 3 deg of the target."""

import json
import subprocess
import sys

import yaml

TARGET = 27.0          # [deg] inside the reachable range of the factor box (~17-41 deg)
VERIFY_TOL = 3.0       # [deg] verification mean vs target
TINY = ["experiment.particles=[sphere]", "scale.cylinder_lift.diameter=0.05",
        "scale.cylinder_lift.height=0.08", "scale.cylinder_lift.fill_height=0.035"]


def test_chain_on_the_cylinder_lift(tmp_path):
    out = tmp_path / "out"
    app_overrides = "[" + ",".join(f"'{o}'" for o in ["experiment=cylinder_lift", "scale=ci",
                                                      "progress=false", *TINY]) + "]"
    cmd = [sys.executable, "-m", "warpdem.calibrate.cli", "app=cylinder_lift_demo", f"target={TARGET}",
           f"out_dir={out}", f"hydra.run.dir={tmp_path / 'hydra'}", f"app.overrides={app_overrides}",
           "screening.runs=8", "ascent.steps=4", "box_behnken.center=2", "verification.replicates=3",
           "alpha=0.1", "launcher.overrides=['hydra.launcher.n_jobs=2']"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr[-3000:]
    cal = json.loads((out / "calibration.json").read_text())
    assert set(cal["significant"]) & {"x3", "x5", "x8"}, cal["significant"]
    ver = cal["verification"]
    assert abs(ver["mean"] - TARGET) < VERIFY_TOL, ver
    card = yaml.safe_load((out / "material_card.yaml").read_text())
    assert "interaction" in card
    snippet = (out / "liggghts_materials.in").read_text()
    assert "coefficientFriction peratomtypepair" in snippet
    report = (out / "report.md").read_text()
    for section in ("Plackett-Burman", "Steepest ascent", "Box-Behnken", "Verification"):
        assert section.lower() in report.lower(), section
