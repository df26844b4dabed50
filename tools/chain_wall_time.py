"""Wall time of a calibration chain run in pieces (across sessions, paused, stopped, resumed).

    python tools/chain_wall_time.py OUT_DIR [--workers 2] [--json]

The chain's own report counts only its last invocation. This reads instead what the study kept:
`OUT_DIR/pauses.log`, one event a line, `<start|pause|resume|stop> <ISO-8601 UTC time> [note]`,
written by whoever starts, SIGSTOPs, continues or ends the chain; and each finished job's
`result.json` (`info.wall_time_s`, `info.steps`) in `OUT_DIR/<stage>/point_NNN/`.
It prints, per stage, the finished jobs, their summed and longest job wall times and steps;
and the machine time the chain held: the sum of its running segments (start or resume to the
next pause or stop). That sum is the measured wall time of the chain so far. It includes the
work lost when a session ended with jobs half done (they ran again), which an uninterrupted run
would not pay: the summed job times divided by the workers is the figure without that loss
(a lower bound, since workers also wait for the last job of a stage).
A segment with no end in the log (a session cut off without a `stop` line) is reported and not
counted.
"""

from __future__ import annotations

import argparse
import json
import sys
from datetime import datetime
from pathlib import Path

EVENTS = ("start", "pause", "resume", "stop")


def _parse_time(text: str, where: str) -> datetime:
    try:
        return datetime.fromisoformat(text.replace("Z", "+00:00"))
    except ValueError:
        raise SystemExit(f"{where}: time {text!r} is not ISO 8601 (e.g. 2026-12-16T17:45:04Z)") from None


def running_segments(log_text: str, where: str = "pauses.log") -> tuple[list[tuple[datetime, datetime]], list[datetime]]:
    """(closed segments, starts without an end) from a pause log's lines."""
    segments, open_ends, since = [], [], None
    for n, line in enumerate(log_text.splitlines(), 1):
        parts = line.split()
        if not parts:
            continue
        if parts[0] not in EVENTS or len(parts) < 2:
            raise SystemExit(f"{where} line {n}: {line!r}; expected '<{'|'.join(EVENTS)}> <time> [note]'")
        event, t = parts[0], _parse_time(parts[1], f"{where} line {n}")
        if event in ("start", "resume"):
            if since is not None:  # a new start after a segment that never ended
                open_ends.append(since)
            since = t
        elif since is not None:  # pause or stop closes the running segment
            if t < since:
                raise SystemExit(f"{where} line {n}: {event} at {parts[1]} is before the segment began")
            segments.append((since, t))
            since = None
    if since is not None:
        open_ends.append(since)
    return segments, open_ends


def job_times(out_dir: Path) -> dict[str, list[dict]]:
    """Finished jobs per stage folder: {stage: [{run, wall_time_s, steps}]}, stages in name order."""
    stages: dict[str, list[dict]] = {}
    for rf in sorted(out_dir.glob("*/point_*/result.json")):
        stage, point = rf.parent.parent.name, rf.parent.name
        try:
            info = json.loads(rf.read_text()).get("info", {})
        except (OSError, json.JSONDecodeError) as e:
            raise SystemExit(f"{rf}: unreadable result file ({e})") from None
        stages.setdefault(stage, []).append({"run": int(point.split("_")[1]),
                                             "wall_time_s": float(info.get("wall_time_s", float("nan"))),
                                             "steps": info.get("steps")})
    return stages


def summarise(out_dir: Path, workers: int) -> dict:
    if workers < 1:
        raise SystemExit(f"--workers must be >= 1, got {workers}")
    log_path = out_dir / "pauses.log"
    if not log_path.is_file():
        raise SystemExit(f"{log_path}: no pause log (one '<event> <time>' line per start, pause, resume, stop)")
    segments, open_ends = running_segments(log_path.read_text(), str(log_path))
    stages = {}
    for name, jobs in job_times(out_dir).items():
        t = [j["wall_time_s"] for j in jobs]
        stages[name] = {"jobs": len(jobs), "job_wall_time_sum_s": sum(t), "longest_job_s": max(t),
                        "steps_sum": sum(int(j["steps"] or 0) for j in jobs)}
    held = sum((b - a).total_seconds() for a, b in segments)
    job_sum = sum(s["job_wall_time_sum_s"] for s in stages.values())
    return {"out_dir": str(out_dir), "workers": workers, "stages": stages,
            "jobs": sum(s["jobs"] for s in stages.values()),
            "segments": [{"from": a.isoformat(), "to": b.isoformat(), "s": (b - a).total_seconds()}
                         for a, b in segments],
            "open_segments": [a.isoformat() for a in open_ends],
            "held_wall_time_s": held, "job_wall_time_sum_s": job_sum,
            "job_time_per_worker_s": job_sum / workers}


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out_dir")
    ap.add_argument("--workers", type=int, default=2, help="jobs the launcher ran side by side (default 2)")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    s = summarise(Path(a.out_dir), a.workers)
    if a.json:
        print(json.dumps(s, indent=1))
        return 0
    print(f"{'stage':<18} {'jobs':>5} {'job time sum [min]':>19} {'longest [min]':>14} {'steps':>12}")
    for name, st in s["stages"].items():
        print(f"{name:<18} {st['jobs']:>5} {st['job_wall_time_sum_s'] / 60:>19.1f} "
              f"{st['longest_job_s'] / 60:>14.1f} {st['steps_sum']:>12,}")
    print(f"{len(s['segments'])} running segments, {s['held_wall_time_s'] / 3600:.2f} h held; "
          f"job time {s['job_wall_time_sum_s'] / 3600:.2f} h = {s['job_time_per_worker_s'] / 3600:.2f} h "
          f"per worker ({a.workers} workers)")
    for t in s["open_segments"]:
        print(f"segment from {t} has no pause or stop in the log: not counted")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
