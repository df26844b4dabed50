"""The calibration chain end to end on the real cylinder-lift experiment (scale=ci, a small
cylinder, 5 mm spheres), with a reduced factor set, through real Hydra multiruns (joblib).

The angle of a sphere pile rises with sliding and rolling friction, so screening must find the
friction factors, the ascent must move toward the target, and the verification replicates at the
optimum must land near it. Tolerances are set by the simulation noise of this small pile: the
run-to-run sd of one angle is 2.8-3.3 deg here (measured: the pile is ~500 spheres and its angle
is measured in 4 sectors; an earlier version assumed 1.5 deg and a fixed 3 deg tolerance). The
verification mean must be within 3 deg of the target or, when the replicates scatter more, within
3 standard errors of (verification mean - model prediction), the prediction near the design
centre resting on the Box-Behnken centre points: 3 sd sqrt(1/n_centre + 1/n_verification). The
replicates' sd must stay below 5 deg, so a noise-dominated run cannot pass by its own scatter."""

import json
import subprocess
import sys

import yaml

TARGET = 27.0          # [deg] inside the reachable range of the factor box (~17-41 deg)
VERIFY_TOL = 3.0       # [deg] verification mean vs target ...
VERIFY_SIGMAS = 3.0    # ... or this many standard errors of (verification - prediction)
N_CENTRE = 3           # Box-Behnken centre points
N_VERIFY = 4           # verification replicates
VERIFY_SD_MAX = 5.0    # [deg] sd of the verification replicates
TINY = ["experiment.particles=[sphere]", "scale.cylinder_lift.diameter=0.05",
        "scale.cylinder_lift.height=0.08", "scale.cylinder_lift.fill_height=0.035"]


def test_chain_on_the_cylinder_lift(tmp_path):
    out = tmp_path / "out"
    app_overrides = "[" + ",".join(f"'{o}'" for o in ["experiment=cylinder_lift", "scale=ci",
                                                      "progress=false", *TINY]) + "]"
    cmd = [sys.executable, "-m", "warpdem.calibrate.cli", "app=cylinder_lift_demo", f"target={TARGET}",
           f"out_dir={out}", f"hydra.run.dir={tmp_path / 'hydra'}", f"app.overrides={app_overrides}",
           "screening.runs=8", "ascent.steps=4", f"box_behnken.center={N_CENTRE}", f"verification.replicates={N_VERIFY}",
           "alpha=0.1", "launcher.overrides=['hydra.launcher.n_jobs=2']"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr[-3000:]
    cal = json.loads((out / "calibration.json").read_text())
    assert set(cal["significant"]) & {"x3", "x5", "x8"}, cal["significant"]
    ver = cal["verification"]
    assert ver["n"] == N_VERIFY and ver["sd"] < VERIFY_SD_MAX, ver
    se = ver["sd"] * (1 / N_CENTRE + 1 / N_VERIFY) ** 0.5
    print(f"verification {ver['mean']:.2f} (sd {ver['sd']:.2f}) for target {TARGET}: "
          f"tolerance {max(VERIFY_TOL, VERIFY_SIGMAS * se):.2f} deg")
    assert abs(ver["mean"] - TARGET) < max(VERIFY_TOL, VERIFY_SIGMAS * se), ver
    card = yaml.safe_load((out / "material_card.yaml").read_text())
    assert "interaction" in card
    snippet = (out / "liggghts_materials.in").read_text()
    assert "coefficientFriction peratomtypepair" in snippet
    report = (out / "report.md").read_text()
    for section in ("Plackett-Burman", "Steepest ascent", "Box-Behnken", "Verification"):
        assert section.lower() in report.lower(), section
