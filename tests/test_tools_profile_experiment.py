"""tools/profile_experiment.py on the cheapest experiment: it runs the composed config with the
solver's profile on and reports phases that add up to no more than the run, and the skin knob
reaches the solver without changing the result (a listed pair that is apart adds nothing)."""

import importlib.util
import re
from pathlib import Path

TOOL = Path(__file__).resolve().parents[1] / "tools" / "profile_experiment.py"


def _tool():
    spec = importlib.util.spec_from_file_location("profile_experiment", TOOL)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _run(capsys, *args):
    assert _tool().main([*args, "experiment=inclined_plate", "scale=ci", "scale.inclined_plate.throws=2"]) == 0
    return capsys.readouterr().out


def test_profile_of_a_run_and_the_skin_knob(capsys):
    out = _run(capsys)
    head = next(line for line in out.splitlines() if " s wall" in line)
    wall = float(re.search(r"([\d.]+) s wall", head).group(1))
    row = next(line for line in out.splitlines() if re.match(r"\s+0\s+\d+", line)).split()
    steps, rebuilds = int(row[2]), int(row[3])
    phases = sum(float(v) for v in row[5:7])
    assert steps > 1000 and rebuilds >= 1 and 0 < phases <= wall
    assert "outside the step" in out
    thick = _run(capsys, "--skin", "1.0")
    first = lambda text: next(line for line in text.splitlines() if " s wall" in line)   # noqa: E731
    assert "= 1 x the smallest radius" in first(thick) and "= 0.4 x the smallest radius" in first(out)
    observables = lambda text: first(text).split("observables ")[1]   # noqa: E731
    assert observables(thick) == observables(out)
