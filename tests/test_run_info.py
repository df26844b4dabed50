"""code_fingerprint: what cached simulations and checkpoints are matched by. It leaves out the
pure-analysis modules (run_info.ANALYSIS_ONLY), so this checks that no simulation code loads one:
were one loaded, a change to it could change a result while the fingerprint stays the same."""

import pkgutil
import subprocess
import sys

import warpdem
from warpdem.run_info import ANALYSIS_ONLY, code_fingerprint, fingerprint_files


def _excluded(module: str) -> bool:
    rel = module.split(".", 1)[1].replace(".", "/") if "." in module else ""
    return any(rel + ".py" == a or (a.endswith("/") and (rel + "/").startswith(a)) for a in ANALYSIS_ONLY)


def test_fingerprint_hashes_the_simulation_code_and_configs_not_the_analysis():
    files = {p.relative_to(root).as_posix() for root, p in fingerprint_files()}
    for needed in ("engine/solver/solver_dem.py", "experiments/inclined_plate.py", "gap/simulator.py",
                   "effects/__init__.py", "config.yaml"):
        assert needed in files, needed
    assert not {"gap/diagnose.py", "gap/core.py", "doe/analysis.py"} & files
    assert code_fingerprint() == code_fingerprint() and len(code_fingerprint()) == 16


def test_no_simulation_module_imports_an_analysis_only_one():
    """Every warpdem module outside ANALYSIS_ONLY (command-line entry points aside), imported in a
    fresh interpreter, loads none of ANALYSIS_ONLY."""
    names = [m.name for m in pkgutil.walk_packages(warpdem.__path__, "warpdem.")
             if not _excluded(m.name) and "hydra_plugin" not in m.name and not m.name.endswith("__main__")
             and not m.name.endswith(".cli") and m.name != "warpdem.cli"]
    assert "warpdem.engine.solver.solver_dem" in names and "warpdem.app" in names
    code = ("import importlib, sys\n"
            f"for n in {names!r}:\n    importlib.import_module(n)\n"
            "print('\\n'.join(k for k in sys.modules if k.startswith('warpdem.')))")
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert "warpdem.engine.solver.solver_dem" in loaded
    assert [m for m in loaded if _excluded(m)] == []


def test_simulation_run_loads_no_analysis_module():
    """One real (cheap) simulation through the gap simulator, in a fresh interpreter."""
    code = ("import sys\n"
            "from warpdem.gap.simulator import HydraSimulator\n"
            "sim = HydraSimulator(scale='ci', overrides=['experiment.particle=sphere', "
            "'experiment.pairing=per_throw', 'scale.inclined_plate.throws=2'])\n"
            "out = sim.compute('inclined_plate', {'drop_height': 0.05}, {}, {}, 1)\n"
            "assert out['restitution'] > 0\n"
            "print('\\n'.join(k for k in sys.modules if k.startswith('warpdem.')))")
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert "warpdem.experiments.inclined_plate" in loaded
    assert [m for m in loaded if _excluded(m)] == []


def test_the_exclusion_rule_names_modules_and_packages():
    assert _excluded("warpdem.gap.diagnose") and _excluded("warpdem.doe.analysis")
    assert not _excluded("warpdem.gap.simulator") and not _excluded("warpdem.calibrate.protocol")
