"""Bad input on the command line: one `error: <field> = <value>: ...; allowed: ...` line on
stderr, exit status 2, no traceback, and no work started.

The table runs in process through `warpdem.cli.main` (the same path as the `warpdem` command)
with the simulation and the calibration chain replaced by tripwires: a case that got past
validation would start a simulation or a stage, raise, and exit 1 instead of 2. A handful of
cases run the real console entry points as subprocesses.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
CL = ("experiment=cylinder_lift",)
IP = ("experiment=inclined_plate",)
IS = ("experiment=incline_sliding",)

# (overrides, text the message must hold: the field the user wrote, then its value)
RUN_CASES = [
    # zero, negative and non-finite intervals and speeds of the cylinder lift
    (CL + ("scale.cylinder_lift.frame_interval=0",), ["scale.cylinder_lift.frame_interval", "= 0:"]),
    (CL + ("scale.cylinder_lift.frame_interval=-0.1",), ["scale.cylinder_lift.frame_interval", "-0.1"]),
    (CL + ("scale.cylinder_lift.batch_interval=0",), ["scale.cylinder_lift.batch_interval", "= 0:"]),
    (CL + ("scale.cylinder_lift.rest_velocity=nan",), ["scale.cylinder_lift.rest_velocity", "nan"]),
    (CL + ("scale.cylinder_lift.rest_velocity=0",), ["scale.cylinder_lift.rest_velocity", "= 0:"]),
    (CL + ("scale.cylinder_lift.max_fill_time=inf",), ["scale.cylinder_lift.max_fill_time", "inf"]),
    (CL + ("scale.cylinder_lift.max_rest_time=-1",), ["scale.cylinder_lift.max_rest_time", "-1"]),
    (CL + ("+scale.cylinder_lift.fill_settle_velocity=0",), ["scale.cylinder_lift.fill_settle_velocity", "= 0:"]),
    (CL + ("+scale.cylinder_lift.insert_speed=-1",), ["scale.cylinder_lift.insert_speed", "-1"]),
    (CL + ("+scale.cylinder_lift.batch_settle_time=nan",), ["scale.cylinder_lift.batch_settle_time", "nan"]),
    (CL + ("+scale.cylinder_lift.mass_rate=0",), ["scale.cylinder_lift.mass_rate", "= 0:"]),
    (CL + ("+scale.cylinder_lift.max_solid_fraction=1.5",), ["scale.cylinder_lift.max_solid_fraction", "1.5"]),
    (CL + ("+scale.cylinder_lift.max_particles=0",), ["scale.cylinder_lift.max_particles", "= 0:"]),
    (CL + ("+scale.cylinder_lift.max_particles=2.5",), ["scale.cylinder_lift.max_particles", "2.5"]),
    (CL + ("+scale.cylinder_lift.checkpoint_interval=-5",), ["scale.cylinder_lift.checkpoint_interval", "-5"]),
    (CL + ("+scale.cylinder_lift.bogus=1",), ["scale.cylinder_lift", "bogus"]),
    # impossible geometry: the real cause, not a later symptom
    (CL + ("scale.cylinder_lift.diameter=0.005",), ["scale.cylinder_lift.diameter", "0.005", "narrower than the particle"]),
    (CL + ("scale.cylinder_lift.diameter=nan",), ["scale.cylinder_lift.diameter", "nan"]),
    (CL + ("scale.cylinder_lift.diameter=0",), ["scale.cylinder_lift.diameter", "= 0:"]),
    (CL + ("scale.cylinder_lift.fill_height=0.5",), ["scale.cylinder_lift.fill_height", "0.5"]),
    (CL + ("scale.cylinder_lift.height=0.02", "scale.cylinder_lift.fill_height=0.01"),
     ["scale.cylinder_lift.height", "0.02", "lower than the particle"]),
    (CL + ("scale.cylinder_lift.height=-1",), ["scale.cylinder_lift.height", "-1"]),
    # a run that cannot finish: the estimate against scale.max_steps, and the value that causes it
    (CL + ("material.stem.density=1e-9",), ["estimated steps", "material.stem.density", "scale.max_steps"]),
    (IS + ("material.stem.density=1e-12",), ["estimated steps", "material.stem.density", "scale.max_steps"]),
    (IP + ("+scale.max_steps=10",), ["estimated steps", "scale.max_steps = 10"]),
    (CL + ("+scale.max_steps=0",), ["scale.max_steps", "= 0:"]),
    # the scale's own values, under their own names
    (CL + ("scale.stiffness_cap=-1",), ["scale.stiffness_cap", "-1"]),
    (CL + ("scale.stiffness_cap=nan",), ["scale.stiffness_cap", "nan"]),
    (CL + ("scale.dt_fraction=0",), ["scale.dt_fraction", "= 0:"]),
    (CL + ("scale.dt_fraction=1.5",), ["scale.dt_fraction", "1.5"]),
    (CL + ("scale.dt_fraction=nan",), ["scale.dt_fraction", "nan"]),
    (CL + ("scale.resolution=0",), ["scale.resolution", "= 0:"]),
    (CL + ("scale.leaf_thickness=-0.001",), ["scale.leaf_thickness", "-0.001"]),
    # materials and pairs
    (CL + ("material.stem.density=-1",), ["material.stem.density", "-1"]),
    (CL + ("material.stem.density=inf",), ["material.stem.density", "inf"]),
    (CL + ("material.stem.shear_modulus=inf",), ["material.stem.shear_modulus", "inf"]),
    (CL + ("material.stem.shear_modulus=0",), ["material.stem.shear_modulus", "= 0:"]),
    (CL + ("material.stem.poisson_ratio=0.5",), ["material.stem.poisson_ratio", "0.5"]),
    (CL + ("material.leaf.poisson_ratio=nan",), ["material.leaf.poisson_ratio", "nan"]),
    (CL + ("interaction.stem_stem.restitution=1.5",), ["stem_stem.restitution", "1.5"]),
    (CL + ("interaction.stem_steel.static_friction=-1",), ["stem_steel.static_friction", "-1"]),
    (CL + ("interaction.stem_stem.rolling_friction=nan",), ["stem_stem.rolling_friction", "nan"]),
    (CL + ("contact.damping=bogus",), ["contact.damping", "bogus"]),
    # shapes
    (CL + ("shapes.long_stem.mass_share=2",), ["shape.long_stem.mass_share", "2"]),
    (CL + ("shapes.long_stem.resolution=0",), ["shape.long_stem.resolution", "= 0:"]),
    (CL + ("shapes.long_stem.kind=cube",), ["shape.long_stem.kind", "cube"]),
    (CL + ("shapes.long_stem.length=-0.01",), ["shape.long_stem.length", "-0.01"]),
    (CL + ("shapes.long_stem.diameter=nan",), ["shape.long_stem.diameter", "nan"]),
    (CL + ("shapes.long_stem.size_classes=0",), ["shape.long_stem.size_classes", "= 0:"]),
    (CL + ("shapes.long_stem.cv_length=-1",), ["shape.long_stem.cv_length", "-1"]),
    (CL + ("shapes.broken_leaf.area=0",), ["shape.broken_leaf.area", "= 0:"]),
    (CL + ("shapes.long_stem.material=wood",), ["shape.long_stem.material", "wood"]),
    (IP + ("shapes.long_stem.material=wood",), ["shape.long_stem.material", "wood"]),
    (CL + ("experiment.particles=5",), ["experiment", "TypeError"]),
    # seeds and switches
    (CL + ("seed=nan",), ["seed", "nan"]),
    (CL + ("seed=-1",), ["seed", "-1"]),
    (CL + ("seed=1.5",), ["seed", "1.5"]),
    (CL + ("seed=abc",), ["seed", "abc"]),
    (CL + ("seed=99999999999",), ["seed", "99999999999"]),
    (CL + ("progress=maybe",), ["progress", "maybe"]),
    # the cylinder lift's own arguments
    (CL + ("experiment.lift_speed=inf",), ["experiment.lift_speed", "inf"]),
    (CL + ("experiment.lift_speed=0",), ["experiment.lift_speed", "= 0:"]),
    (CL + ("experiment.lift_speed=nan",), ["experiment.lift_speed", "nan"]),
    (CL + ("experiment.particles=[twig]",), ["experiment.particles", "twig"]),
    (CL + ("experiment.particles=[]",), ["experiment.particles", "[]"]),
    (CL + ("experiment.wall_material=wood",), ["experiment.wall_material", "wood"]),
    (CL + ("experiment.measure.n_sectors=0",), ["experiment.measure.n_sectors", "= 0:"]),
    (CL + ("experiment.measure.fit_range=[0.8,0.2]",), ["experiment.measure.fit_range", "0.8"]),
    (CL + ("+experiment.measure.fit=cubic",), ["experiment.measure.fit", "cubic"]),
    (CL + ("+experiment.measure.bins=3",), ["experiment.measure.bins", "3", "n_sectors"]),
    # inclined plate
    (IP + ("experiment.partner=wood",), ["experiment.partner", "wood"]),
    (IP + ("experiment.particle=twig",), ["experiment.particle", "twig"]),
    (IP + ("experiment.pairing=pairs",), ["experiment.pairing", "pairs"]),
    (IP + ("experiment.depths=[0.1,0.1]",), ["experiment.depths", "0.1"]),
    (IP + ("experiment.drop_height=inf",), ["experiment.drop_height", "inf"]),
    (IP + ("experiment.band_half_width=0",), ["experiment.band_half_width", "= 0:"]),
    (IP + ("experiment.steps_per_contact=0",), ["experiment.steps_per_contact", "= 0:"]),
    (IP + ("experiment.plate_angle=90",), ["experiment.plate_angle", "= 90:", "[20.0, 80.0]"]),
    (IP + ("experiment.plate_angle=nan",), ["experiment.plate_angle", "nan", "[20.0, 80.0]"]),
    (IP + ("scale.inclined_plate.throws=1",), ["scale.inclined_plate.throws", "= 1:"]),
    (IP + ("scale.inclined_plate.frame_interval=0",), ["scale.inclined_plate.frame_interval", "= 0:"]),
    (IP + ("scale.inclined_plate.sample_interval=0",), ["scale.inclined_plate.sample_interval", "= 0:"]),
    (IP + ("scale.inclined_plate.spacing=nan",), ["scale.inclined_plate.spacing", "nan"]),
    (IP + ("+scale.inclined_plate.max_flight_time=0",), ["scale.inclined_plate.max_flight_time", "= 0:"]),
    # incline sliding
    (IS + ("scale.incline_sliding.tilt_rate=0",), ["scale.incline_sliding.tilt_rate", "= 0:"]),
    (IS + ("scale.incline_sliding.frame_interval=0",), ["scale.incline_sliding.frame_interval", "= 0:"]),
    (IS + ("scale.incline_sliding.sample_interval=inf",), ["scale.incline_sliding.sample_interval", "inf"]),
    (IS + ("scale.incline_sliding.orientations=0",), ["scale.incline_sliding.orientations", "= 0:"]),
    (IS + ("experiment.max_angle=95",), ["experiment.max_angle", "95"]),
    (IS + ("experiment.settle_time=-1",), ["experiment.settle_time", "-1"]),
    (IS + ("experiment.stop_distance=0",), ["experiment.stop_distance", "= 0:"]),
    (IS + ("experiment.partner=wood",), ["experiment.partner", "wood"]),
    # devices
    (CL + ("device=tpu",), ["device", "tpu"]),
    (CL + ("device.threads=0",), ["device.threads", "0"]),
    (CL + ("device.sort_interval=-1",), ["device.sort_interval", "-1"]),
    # what Hydra itself refuses, as one line naming the key and the choices
    (("experiment=bogus",), ["experiment", "bogus", "cylinder_lift"]),
    (("scale=huge",), ["scale", "huge", "bench"]),
    (("bogus_key=1",), ["bogus_key"]),
    (("+seed=1",), ["seed"]),
    (("experiment=[",), ["experiment=["]),
]

CALIBRATE_CASES = [
    (("target=nan",), ["target", "nan"]),
    (("target=inf",), ["target", "inf"]),
    (("target=0",), ["target", "0"]),
    (("target=abc",), ["target", "abc"]),
    (("alpha=0",), ["alpha", "0"]),
    (("alpha=1",), ["alpha", "1"]),
    (("alpha=nan",), ["alpha", "nan"]),
    (("seed=nan",), ["seed", "nan"]),
    (("seed=-1",), ["seed", "-1"]),
    (("screening.runs=2",), ["screening.runs", "2"]),
    (("ascent.steps=0",), ["ascent.steps", "0"]),
    (("ascent.path=bogus",), ["ascent.path", "bogus"]),
    (("ascent.step=0",), ["ascent.step", "0"]),
    (("box_behnken.center=-1",), ["box_behnken.center", "-1"]),
    (("verification.replicates=0",), ["verification.replicates", "0"]),
    (("max_batch_size=0",), ["max_batch_size", "0"]),
    (("max_factors=2",), ["max_factors", "2"]),
    (("launcher=bogus",), ["launcher", "bogus", "slurm"]),
    (("launcher.name=bogus",), ["launcher.name", "bogus"]),
    (("app=bogus",), ["app", "bogus", "toy"]),
    (("app.factors_file=nope.yaml",), ["app.factors_file", "nope.yaml"]),
    (("app.overrides=5",), ["app.overrides", "5"]),
    (("--jobs", "0"), ["--jobs", "0"]),
]

TOOL_CASES = [
    (("bogus",), ["bogus", "run, calibrate"]),
    (("doe", "analyze", "no_such_table.csv", "--design", "box-behnken", "--response", "y"), ["no_such_table.csv"]),
    (("doe", "analyze", "no_such_table.csv"), ["warpdem doe analyze", "--design"]),
    (("lab", "restitution", "no_such_readings.csv"), ["no_such_readings.csv"]),
    (("view", "no_such_run/results.h5"), ["no_such_run"]),
    (("run", "--jobs", "2"), ["--jobs", "2"]),
    (("run", "--out"), ["--out"]),
]


@pytest.fixture
def tripwires(monkeypatch):
    """Starting a simulation or a calibration stage raises (exit 1, not 2); records the tries."""
    from warpdem.calibrate.chain import Chain
    from warpdem.engine.simulation import Simulation

    started = []

    def no_simulation(self, *a, **k):
        started.append("simulation")
        raise RuntimeError("a simulation was started")

    def no_stage(self, *a, **k):
        started.append("stage")
        raise RuntimeError("a calibration stage was started")

    monkeypatch.setattr(Simulation, "__init__", no_simulation)
    monkeypatch.setattr(Chain, "run", no_stage)
    monkeypatch.delenv("HYDRA_FULL_ERROR", raising=False)
    return started


def _cli(argv, capsys):
    from warpdem.cli import main

    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def _assert_one_clear_error(code, err, expected, started):
    assert code == 2, err
    assert err.startswith("error: "), err
    assert "Traceback" not in err and "Set the environment variable HYDRA_FULL_ERROR" not in err, err
    for text in expected:
        assert text in err, f"{text!r} not in {err!r}"
    assert started == []


@pytest.mark.parametrize("overrides,expected", RUN_CASES, ids=[" ".join(c[0]) for c in RUN_CASES])
def test_run_refuses_bad_input_before_any_step(overrides, expected, tripwires, capsys, tmp_path):
    out = tmp_path / "run"
    code, _, err = _cli(["run", "--out", str(out), "progress=false", *overrides], capsys)
    _assert_one_clear_error(code, err, expected, tripwires)
    assert not out.exists()  # no run folder either


@pytest.mark.parametrize("overrides,expected", CALIBRATE_CASES, ids=[" ".join(c[0]) for c in CALIBRATE_CASES])
def test_calibrate_refuses_bad_input_before_any_stage(overrides, expected, tripwires, capsys, tmp_path):
    out = tmp_path / "chain"
    code, _, err = _cli(["calibrate", "--out", str(out), *overrides], capsys)
    _assert_one_clear_error(code, err, expected, tripwires)
    assert not out.exists()


@pytest.mark.parametrize("argv,expected", TOOL_CASES, ids=[" ".join(c[0]) for c in TOOL_CASES])
def test_commands_refuse_bad_input(argv, expected, tripwires, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = _cli(argv, capsys)
    _assert_one_clear_error(code, err, expected, tripwires)


def test_the_table_is_large_enough():
    assert len(RUN_CASES) + len(CALIBRATE_CASES) + len(TOOL_CASES) >= 80


def test_check_accepts_the_defaults(tripwires, capsys):
    """--check composes and validates the default config and runs nothing (exit 0)."""
    code, out, err = _cli(["run", "--check"], capsys)
    assert code == 0, err
    assert "valid" in out and tripwires == []
    code, out, err = _cli(["calibrate", "--check", "launcher=basic"], capsys)
    assert code == 0, err
    assert "valid" in out and tripwires == []


def test_calibrate_slurm_launcher_composes(tripwires, capsys):
    """launcher=slurm is a group choice: valid where its plugin is installed, else one line
    saying what to install (never a crash at config time)."""
    import importlib.util

    code, out, err = _cli(["calibrate", "--check", "launcher=slurm"], capsys)
    if importlib.util.find_spec("submitit") is not None:
        assert code == 0 and "valid" in out, err
    else:
        _assert_one_clear_error(code, err, ["launcher = 'slurm'", "warpdem[slurm]"], tripwires)


def test_debug_shows_the_traceback(tripwires, monkeypatch):
    """--debug: the error is raised (Hydra prints its traceback), not reduced to one line."""
    from warpdem.errors import ConfigError

    monkeypatch.setattr(sys, "argv", ["warpdem"])
    from warpdem.cli import main

    try:
        with pytest.raises(ConfigError, match="scale.dt_fraction"):
            main(["run", "--debug", "scale.dt_fraction=0"])
    finally:
        os.environ.pop("HYDRA_FULL_ERROR", None)


# ------------------------------------------------------------------ the real commands
def _env():
    env = dict(os.environ)
    env.pop("HYDRA_FULL_ERROR", None)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO), str(REPO / "warpdem" / "doe" / "hydra_plugin_src"),
                                         env.get("PYTHONPATH", "")])
    return env


@pytest.mark.parametrize("argv,expected,code", [
    (["-m", "warpdem", "bogus"], ["command = 'bogus'", "run, calibrate, doe, lab, measure, gap, view"], 2),
    (["-m", "warpdem", "run", "scale.cylinder_lift.frame_interval=0"], ["scale.cylinder_lift.frame_interval = 0:"], 2),
    (["-m", "warpdem", "seed=nan"], ["seed = nan"], 2),
    (["-m", "warpdem.calibrate.cli", "target=nan"], ["target = nan"], 2),
    (["-m", "warpdem", "calibrate", "launcher=ray_cluster_typo"], ["launcher", "ray_cluster_typo"], 2),
    (["-m", "warpdem", "gap", "next", "--measurements", "m.yaml", "--out", "outputs/n", "--conditions", "nope"],
     ["--conditions = 'nope': not a shipped condition set nor a file", "inclined_plate_sphere_ci"], 2),
], ids=["unknown-command", "run-frame-interval", "bare-overrides-seed", "warpdem-calibrate-target", "launcher",
        "gap-next-conditions"])
def test_real_command_line(argv, expected, code, tmp_path):
    proc = subprocess.run([sys.executable, *argv], cwd=tmp_path, env=_env(), capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == code, proc.stderr
    assert "Traceback" not in proc.stderr
    for text in expected:
        assert text in proc.stderr, proc.stderr
    assert not (tmp_path / "outputs").exists()  # refused before Hydra made a run folder


def test_help_and_version(tmp_path):
    import warpdem

    env = _env()
    top = subprocess.run([sys.executable, "-m", "warpdem", "--help"], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=60)
    assert top.returncode == 0, top.stderr
    commands = [line.split()[0] for line in top.stdout.split("commands:")[1].split("\n\n")[0].splitlines()
                if line.strip()]
    assert commands == ["run", "calibrate", "doe", "lab", "measure", "gap", "view", "import"]
    ver = subprocess.run([sys.executable, "-m", "warpdem", "--version"], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=60)
    assert ver.returncode == 0 and ver.stdout.strip() == f"warpdem {warpdem.__version__}"
    run_help = subprocess.run([sys.executable, "-m", "warpdem", "run", "--help"], cwd=tmp_path, env=env,
                              capture_output=True, text=True, timeout=60)
    assert run_help.returncode == 0, run_help.stderr
    for text in ("experiment ", "cylinder_lift*", "scale ", "ci*", "examples:", "warpdem run experiment="):
        assert text in run_help.stdout
    assert "calibrate/app" not in run_help.stdout  # only groups a run can use


def test_calibrate_jobs_reaches_the_launcher(monkeypatch, capsys, tmp_path):
    """--jobs N becomes the joblib launcher's n_jobs in the chain's config; with a cluster
    launcher it is one error line (Ray and Slurm have no process count)."""
    from warpdem.calibrate.chain import Chain

    seen = []

    def capture(self, *a, **k):
        seen.append(self.cfg["launcher"])
        raise RuntimeError("stop before the first stage")

    monkeypatch.setattr(Chain, "run", capture)
    monkeypatch.delenv("HYDRA_FULL_ERROR", raising=False)
    code, out, err = _cli(["calibrate", "app=toy", "target=40", "--jobs", "3", "--out", str(tmp_path / "c")], capsys)
    assert seen, err
    assert list(seen[0]["overrides"]) == ["hydra.launcher.n_jobs=3"]
    assert seen[0]["name"] == "local"
    code, out, err = _cli(["calibrate", "app=toy", "target=40", "launcher=ray", "--jobs", "2"], capsys)
    assert code == 2 and "--jobs = 2" in err and "launcher=local" in err and "Traceback" not in err
    assert len(seen) == 1
