"""warpdem.progress: the one progress line of a study (counts, failed, ETA, stage), quiet in logs."""

from __future__ import annotations

import io

import pytest

from warpdem.progress import Progress, format_duration


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


class Tty(io.StringIO):
    def isatty(self):
        return True


def test_eta_is_the_remaining_count_at_this_invocations_rate():
    clock, out = Clock(), io.StringIO()
    p = Progress(40, label="calibrate", stream=out, clock=clock)
    assert p.eta() is None                      # nothing completed: no ETA, not a guess
    p.started()
    clock.t = 20.0
    p.update(done=10, failed=1)
    assert p.eta() == pytest.approx(30 * 20.0 / 10)
    line = p.text(bar=False)
    assert "10/40 simulations, 1 failed" in line and "ETA 1 min 00 s" in line and line.startswith("[calibrate]")


def test_reused_simulations_do_not_make_the_eta_optimistic():
    clock = Clock()
    p = Progress(40, stream=io.StringIO(), clock=clock)
    p.update(done=10, reused=10)                # read back from an earlier run: no time spent
    p.started()
    clock.t = 10.0
    p.update(done=15)
    assert p.eta() == pytest.approx(25 * 10.0 / 5)
    assert "10 reused" in p.text()


def test_an_estimated_total_is_marked_and_the_finished_line_has_no_eta():
    clock = Clock()
    p = Progress(10, stream=io.StringIO(), clock=clock)
    p.set_total(61, estimated=True)
    p.started()
    clock.t = 5.0
    p.update(done=5)
    assert "5/~61" in p.text() and "ETA ~" in p.text()
    p.set_total(20)
    p.update(done=20)
    assert "20/20" in p.text() and "ETA" not in p.text()


def test_not_a_terminal_prints_a_plain_line_per_tenth_stage_or_interval():
    clock, out = Clock(), io.StringIO()
    p = Progress(200, label="gap", stream=out, clock=clock, tty=False, every_percent=10, every_s=30)
    p.set_stage("screening")
    p.started()
    for i in range(1, 201):
        clock.t = i * 0.1                        # 20 s in all: the interval never fires
        p.update(done=i)
    p.close()
    lines = out.getvalue().splitlines()
    assert "\r" not in out.getvalue() and "|" not in out.getvalue()   # no redraws, no bar in a log
    # the stage line, one per 10 % (10 .. 100 %), nothing repeated by close()
    assert len(lines) == 1 + 10, lines
    assert lines[-1].startswith("[gap] screening 200/200 simulations, 0 failed")
    clock.t = 100.0
    p.tick()                                     # the interval: one more line while waiting
    assert len(out.getvalue().splitlines()) == 12


def test_a_terminal_redraws_one_line_and_ends_it_on_close():
    clock, out = Clock(), Tty()
    p = Progress(4, stream=out, clock=clock, redraw_s=0.5)
    assert p.tty
    p.started()
    for i in range(1, 5):
        clock.t = float(i)
        p.advance(failed=int(i == 2))
    p.close()
    text = out.getvalue()
    assert text.count("\n") == 1 and text.endswith("\n")
    assert text.count("\r\x1b[2K") >= 4
    assert "|####################| 4/4 simulations, 1 failed" in text.rsplit("\r\x1b[2K", 1)[-1]


def test_a_log_line_on_a_terminal_clears_the_bar_and_redraws_it():
    clock, bar, log = Clock(), Tty(), io.StringIO()
    p = Progress(None, label="gap", stream=bar, clock=clock)
    p.set_stage("diagnose")
    p.advance(reused=1)
    p.print("gap: re-fitting", file=log)
    assert log.getvalue() == "gap: re-fitting\n"
    after = bar.getvalue().rsplit("\r\x1b[2K", 2)
    assert after[-2] == "" and after[-1] == "[gap] diagnose 1 simulations, 0 failed, 1 reused, 0 s"
    assert p.eta() is None                      # an unknown total has no ETA and no bar


def test_a_study_stopped_before_its_first_stage_prints_nothing():
    out = io.StringIO()
    p = Progress(0, label="calibrate", stream=out, tty=False)
    p.set_total(61, estimated=True)
    p.close()
    assert out.getvalue() == ""


@pytest.mark.parametrize("s,text", [(3.4, "3 s"), (125, "2 min 05 s"), (3840, "1 h 04 min"),
                                    (float("nan"), "?"), (-1, "?")])
def test_format_duration(s, text):
    assert format_duration(s) == text


def test_a_gap_study_shows_one_progress_line_instead_of_a_line_per_simulation(tmp_path, capsys):
    """`warpdem gap validate` on the closed-form toy simulator: a log (not a terminal) gets the
    case lines and a few progress lines with the case as stage; rerun into the same folder, every
    simulation is read back (reused) and none runs."""
    import json

    import yaml

    from warpdem.gap import cli
    from test_gap_pipeline import CASES

    data = dict(CASES, cases=[CASES["cases"][2]])    # null_a: the cheapest case
    path = tmp_path / "cases.yaml"
    path.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    assert cli.main(["validate", "--cases", str(path), "--out", str(out)]) == 0
    cap = capsys.readouterr()
    assert "    sim " not in cap.out                              # no line per simulation
    lines = [ln for ln in cap.err.splitlines() if ln.startswith("[gap] ")]
    n = json.loads((out / "validation.json").read_text())["inputs"]["simulations"]
    assert n > 20 and 2 <= len(lines) < 30, lines
    assert lines[0].startswith("[gap] case 1/1 null_a 0 simulations, 0 failed")     # size not yet known
    assert lines[-1].startswith(f"[gap] case 1/1 null_a {n}/{n} simulations, 0 failed, ")
    assert cli.main(["validate", "--cases", str(path), "--out", str(out)]) == 0
    last = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("[gap] ")][-1]
    assert f"{n}/{n} simulations, 0 failed, {n} reused" in last


def test_a_run_writing_to_a_log_shows_no_per_run_bar(tmp_path):
    """stderr not a terminal (a sweep's or CI's log): progress=true (the default) draws no tqdm bar."""
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-m", "warpdem", "experiment=inclined_plate", "experiment.particle=sphere",
                        "scale.inclined_plate.throws=2", "experiment.drop_height=0.05",
                        "experiment.depths=[0.02,0.04]", "experiment.pairing=per_throw",
                        f"hydra.run.dir={tmp_path / 'run'}"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "results in" in r.stdout
    assert "simulated [" not in r.stderr and "%|" not in r.stderr, r.stderr[-1000:]
