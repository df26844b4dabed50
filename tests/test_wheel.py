"""The wheel runs on its own: built from a copy of the source, installed into a fresh venv outside
the repository, it runs the Hydra app (config and a short inclined-plate run), the calibration
chain on the toy objective and `warpdem doe analyze`, from a folder outside the repository.

The new venv sees the already-installed dependencies through a .pth file that lists the test
interpreter's site-packages as a plain path. Plain path lines do not process the .pth files in
that folder, so an editable install of warpdem there stays inactive: every `warpdem` import in the
new venv must come from the wheel, and the test checks that it does.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parent.parent
SOURCE = ["pyproject.toml", "setup.py", "MANIFEST.in", "README.md", "LICENSE", "conf", "warpdem"]
TOY_FACTORS = {"interaction.stem_stem.static_friction", "interaction.stem_steel.static_friction",
               "interaction.stem_stem.rolling_friction", "interaction.stem_leaf.rolling_friction"}
SETUPTOOLS_MIN = 77   # pyproject.toml's build-system.requires
SPHERE_RTOL = 0.03   # a sphere's measured restitution vs its input (tests/test_experiment_inclined_plate.py)


def _run(argv, cwd, env, timeout=300):
    r = subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, f"{argv} exited {r.returncode}\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
    return r


@pytest.fixture(scope="module")
def wheel_venv(tmp_path_factory):
    """(venv python, venv bin folder, a working folder outside the repository, env, its purelib)."""
    import setuptools

    # the build runs without isolation (offline), so it uses this interpreter's setuptools
    if int(setuptools.__version__.split(".")[0]) < SETUPTOOLS_MIN:
        pytest.skip(f"setuptools {setuptools.__version__} cannot build warpdem (its SPDX licence "
                    f"needs >= {SETUPTOOLS_MIN}): pip install 'setuptools>={SETUPTOOLS_MIN}', "
                    f"part of the `test` extra")
    tmp = tmp_path_factory.mktemp("wheel")
    src = tmp / "src"   # a copy, so the build leaves no build/ or *.egg-info in the checkout
    src.mkdir()
    for name in SOURCE:
        if (ROOT / name).is_dir():
            shutil.copytree(ROOT / name, src / name,
                            ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info"))
        else:
            shutil.copy2(ROOT / name, src / name)
    shutil.rmtree(src / "warpdem" / "conf", ignore_errors=True)   # a stale copy; setup.py makes it
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "--no-index",
          "-w", str(tmp / "dist"), str(src)], cwd=tmp, env=env)
    wheels = list((tmp / "dist").glob("warpdem-*.whl"))
    assert len(wheels) == 1, wheels

    venv = tmp / "venv"
    _run([sys.executable, "-m", "venv", "--without-pip", str(venv)], cwd=tmp, env=env)
    py = venv / "bin" / "python"
    # installed before the dependencies are made visible, so pip sees no other warpdem
    _run([sys.executable, "-m", "pip", "--python", str(py), "install", "--no-deps", "--no-index",
          str(wheels[0])], cwd=tmp, env=env)
    purelib = _run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                   cwd=tmp, env=env).stdout.strip()
    # every site-packages folder the test interpreter imports from (a venv's and any it layers on)
    deps = [p for p in sys.path if Path(p).name in ("site-packages", "dist-packages") and Path(p).is_dir()]
    (Path(purelib) / "_warpdem_test_dependencies.pth").write_text("".join(p + "\n" for p in deps))
    work = tmp / "work"
    work.mkdir()
    return py, venv / "bin", work, env, Path(purelib)


def test_wheel_carries_configs_and_imports_from_the_venv(wheel_venv):
    py, _, work, env, purelib = wheel_venv
    probe = ("import json, importlib.metadata as md, warpdem, warpdem.paths, "
             "hydra_plugins.warpdem_doe_sweeper as s; d = md.distribution('warpdem'); "
             "from warpdem.safeconfig import shipped_targets; "
             "print(json.dumps([warpdem.__file__, str(warpdem.paths.conf_dir()), s.__file__, "
             "warpdem.__version__, d.version, d.metadata['License-Expression'], "
             "[str(f) for f in d.files if f.name == 'LICENSE'], sorted(shipped_targets())]))")
    pkg, conf, plugin, version, dist_version, licence, licence_files, targets = json.loads(
        _run([str(py), "-c", probe], cwd=work, env=env).stdout)
    assert Path(pkg).parent == purelib / "warpdem"
    assert Path(conf) == purelib / "warpdem" / "conf"
    assert Path(plugin).is_relative_to(purelib)
    import warpdem
    assert version == warpdem.__version__
    assert dist_version == version   # the wheel's metadata reads warpdem.__version__
    assert licence == "Apache-2.0"
    assert len(licence_files) == 1
    assert (purelib / licence_files[0]).read_text() == (ROOT / "LICENSE").read_text()
    shipped = sorted(p.relative_to(conf).as_posix() for p in Path(conf).rglob("*.yaml"))
    assert shipped == sorted(p.relative_to(ROOT / "conf").as_posix() for p in (ROOT / "conf").rglob("*.yaml"))
    # the gap study's check of composed configs reads the `_target_`s the shipped configs name
    from warpdem.safeconfig import shipped_targets
    assert targets == sorted(shipped_targets()) and len(targets) > 3
    assert (Path(pkg).parent / "data" / "gap_cases_ci.yaml").is_file()
    assert (Path(plugin).parent / "conf" / "hydra" / "sweeper" / "doe.yaml").is_file()


def test_version_and_help(wheel_venv):
    _, bin_dir, work, env, _ = wheel_venv
    import warpdem
    out = _run([str(bin_dir / "warpdem"), "--version"], cwd=work, env=env).stdout
    assert out.strip() == f"warpdem {warpdem.__version__}"
    listed = _run([str(bin_dir / "warpdem"), "--help"], cwd=work, env=env).stdout
    commands = {line.split()[0] for line in listed.split("commands:")[1].split("\n\n")[0].splitlines()
                if line.strip()}
    # a command is listed only when its module imports: all of them ship in the wheel
    assert commands == {"run", "calibrate", "doe", "lab", "measure", "gap", "view", "import"}, listed


def test_app_prints_its_config(wheel_venv):
    py, _, work, env, _ = wheel_venv
    cfg = yaml.safe_load(_run([str(py), "-m", "warpdem", "--cfg", "job"], cwd=work, env=env).stdout)
    assert cfg["experiment"]["_target_"] == "warpdem.experiments.cylinder_lift.CylinderLift"
    assert cfg["material"]["name"] == "measured"


def test_inclined_plate_run(wheel_venv):
    _, bin_dir, work, env, _ = wheel_venv
    e_input = 0.5
    _run([str(bin_dir / "warpdem"), "run", "experiment=inclined_plate", "scale=ci", "device=cpu", "progress=false",
          "experiment.particle=sphere", "experiment.pairing=per_throw", "scale.inclined_plate.throws=2",
          f"interaction.stem_steel.restitution={e_input}"], cwd=work, env=env)
    results = list((work / "outputs").rglob("result.json"))
    assert len(results) == 1, results
    obs = json.loads(results[0].read_text())["observables"]
    assert obs["throws_valid"] == 2 and obs["restitution_input"] == e_input
    assert obs["restitution_per_throw_mean"] == pytest.approx(e_input, rel=SPHERE_RTOL)
    assert (results[0].parent / "results.h5").is_file()


def test_calibrate_toy_chain(wheel_venv):
    _, bin_dir, work, env, _ = wheel_venv
    # the basic launcher runs a stage's jobs in one process: the same chain, without worker
    # start-up, cut to three factors and fewer runs (tests/test_calibrate_chain.py runs it whole)
    _run([str(bin_dir / "warpdem-calibrate"), "app=toy", "launcher=basic", "screening.runs=16",
          "max_factors=3", "ascent.steps=2", "box_behnken.center=1", "verification.replicates=2"],
         cwd=work, env=env)
    cards = list((work / "outputs" / "calibrate").glob("toy_*/material_card.yaml"))
    assert len(cards) == 1, cards
    card = yaml.safe_load(cards[0].read_text())
    calibrated = set(card["calibration"]["calibrated"])
    assert len(calibrated) == 3 and calibrated <= TOY_FACTORS, calibrated
    assert card["calibration"]["relative_error_percent"] < 3.0
    assert (cards[0].parent / "report.md").is_file()


def test_doe_analyze(wheel_venv):
    _, bin_dir, work, env, _ = wheel_venv
    from warpdem.doe.designs import plackett_burman

    x = plackett_burman(3, center=1)
    noise = np.random.default_rng(3).normal(0.0, 0.05, len(x))
    y = 30.0 + 2.0 * x[:, 0] - 1.0 * x[:, 2] + noise
    table = work / "pb.csv"
    with open(table, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["x1", "x2", "x3", "angle"])
        w.writerows([[f"{a:g}" for a in row] + [repr(float(v))] for row, v in zip(x, y)])
    out = _run([str(bin_dir / "warpdem"), "doe", "analyze", str(table), "--design", "plackett-burman",
                "--response", "angle", "--json"], cwd=work, env=env).stdout
    d = json.loads(out)
    n_factorial = len(x) - 1
    se_effect = 2 * 0.05 / np.sqrt(n_factorial)   # effect = difference of two means of n/2 runs
    assert d["effects"]["x1"] == pytest.approx(4.0, abs=4 * se_effect)
    assert d["effects"]["x3"] == pytest.approx(-2.0, abs=4 * se_effect)
    assert d["significant"][:2] == ["x1", "x3"]
