"""tools/chain_wall_time.py: the machine time a chain held, from its pause log, and its job
times per stage, checked against sums done by hand."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
import chain_wall_time  # noqa: E402

LOG = """start 2026-12-16T17:45:04Z on a595dbf
pause 2026-12-16T18:02:32Z (SIGSTOP: a benchmark)
resume 2026-12-16T18:06:40Z
stop 2026-12-16T20:00:00Z (end of the day)
start 2026-12-17T09:00:00Z on a595dbf
start 2026-12-17T10:00:00Z (the previous one was cut off)
pause 2026-12-17T10:30:00Z
"""


def _job(out, stage, run, wall, steps):
    d = out / stage / f"point_{run:03d}"
    d.mkdir(parents=True)
    (d / "result.json").write_text(json.dumps({"observables": {"angle_of_repose": 30.0},
                                               "info": {"wall_time_s": wall, "steps": steps}}))


def test_segments_and_job_times_add_up(tmp_path):
    (tmp_path / "pauses.log").write_text(LOG)
    _job(tmp_path, "01_screening", 0, 500.0, 466_034)
    _job(tmp_path, "01_screening", 1, 730.0, 745_482)
    _job(tmp_path, "02_ascent", 0, 600.0, 500_000)
    (tmp_path / "01_screening" / "point_002").mkdir()  # a job cut off: no result, not counted
    s = chain_wall_time.summarise(tmp_path, workers=2)
    held = (17 * 60 + 28) + (113 * 60 + 20) + 30 * 60  # 17:45:04-18:02:32, 18:06:40-20:00, 10:00-10:30
    assert s["held_wall_time_s"] == pytest.approx(held)
    assert s["open_segments"] == ["2026-12-17T09:00:00+00:00"]
    assert s["stages"]["01_screening"] == {"jobs": 2, "job_wall_time_sum_s": 1230.0, "longest_job_s": 730.0,
                                           "steps_sum": 1_211_516}
    assert s["jobs"] == 3 and s["job_time_per_worker_s"] == pytest.approx(1830.0 / 2)


def test_a_bad_log_line_names_the_line(tmp_path):
    (tmp_path / "pauses.log").write_text("start 2026-12-16T17:45:04Z\nhalt 2026-12-16T18:00:00Z\n")
    with pytest.raises(SystemExit, match="line 2: 'halt"):
        chain_wall_time.summarise(tmp_path, workers=2)
    (tmp_path / "pauses.log").write_text("start yesterday\n")
    with pytest.raises(SystemExit, match="line 1: time 'yesterday' is not ISO 8601"):
        chain_wall_time.summarise(tmp_path, workers=2)
    (tmp_path / "pauses.log").write_text("start 2026-12-16T18:00:00Z\nstop 2026-12-16T17:00:00Z\n")
    with pytest.raises(SystemExit, match="before the segment began"):
        chain_wall_time.summarise(tmp_path, workers=2)
    with pytest.raises(SystemExit, match="--workers must be >= 1, got 0"):
        chain_wall_time.summarise(tmp_path, workers=0)
    with pytest.raises(SystemExit, match="no pause log"):
        chain_wall_time.summarise(tmp_path / "nowhere", workers=2)


def test_command_line_table(tmp_path):
    (tmp_path / "pauses.log").write_text(LOG)
    _job(tmp_path, "01_screening", 0, 600.0, 1000)
    r = subprocess.run([sys.executable, str(ROOT / "tools" / "chain_wall_time.py"), str(tmp_path)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "01_screening" in r.stdout and "10.0" in r.stdout
    assert "3 running segments, 2.68 h held" in r.stdout
    assert "has no pause or stop in the log: not counted" in r.stdout
