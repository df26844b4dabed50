"""The whole chain on the toy objective inside real Hydra multiruns (joblib, 2 workers), killed
with SIGTERM half way through the Box-Behnken stage and resumed: the rerun runs exactly the
points that had no result, and the calibration lands on the toy's known answer."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import yaml

from warpdem.calibrate.toy_objective import true_angle
from warpdem.doe.table import read_csv_rows

N_POINTS = {"01_screening": 21, "02_ascent": 6, "03_box_behnken": 29, "04_verification": 5}
TARGET = 40.12
ANGLE_TOL = 1.0   # [deg] noise-free toy angle at the optimum vs target (~3 SE of the BB model)


def _done(stage_dir: Path) -> set[str]:
    return {p.parent.name for p in stage_dir.glob("point_*/result.json")}


def test_chain_killed_and_resumed(tmp_path):
    out, log = tmp_path / "out", tmp_path / "runs.log"
    cmd = [sys.executable, "-m", "warpdem.calibrate.cli", "app=toy", f"target={TARGET}", f"out_dir={out}",
           f"hydra.run.dir={tmp_path / 'hydra'}", f"app.overrides=['sleep_s=0.02','run_log={log}']",
           "launcher.overrides=['hydra.launcher.n_jobs=2']"]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    bb = out / "03_box_behnken"
    try:
        while len(_done(bb)) < 8:
            assert proc.poll() is None, "chain ended before it could be killed"
            assert time.perf_counter() - t0 < 120, "chain too slow to reach the Box-Behnken stage"
            time.sleep(0.02)
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=30)
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)  # stragglers of our own process group only
        except ProcessLookupError:
            pass
    time.sleep(0.2)
    done_at_kill = {s: _done(out / s) for s in N_POINTS}
    assert len(done_at_kill["03_box_behnken"]) < N_POINTS["03_box_behnken"], "kill came too late"
    assert len(done_at_kill["01_screening"]) == 21 and not done_at_kill["04_verification"]
    runs_before = log.read_text().splitlines()

    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    wall = time.perf_counter() - t0
    new_runs = log.read_text().splitlines()[len(runs_before):]

    expected = []
    for stage, n in N_POINTS.items():
        rows = read_csv_rows(out / stage / "doe_table.csv")
        assert len(rows) == n and all(row["status"] == "ok" for row in rows), stage
        for row in rows:
            if Path(row["job_dir"]).name not in done_at_kill[stage]:
                expected.append(" ".join(sorted(row["overrides"].split(" "))))
    assert sorted(new_runs) == sorted(expected)  # exactly the missing points, each once
    assert len(new_runs) == 61 - sum(len(v) for v in done_at_kill.values())

    # the chain's last lines: where the report and the card are, how to see its runs; the
    # progress line counts the resumed chain's simulations, the reused ones included
    last = r.stdout.strip().splitlines()[-4:]
    assert last[0] == f"[calibrate] report: {out / 'report.md'} (Markdown, figures in {out / 'figures'}; " \
                      "open it in a Markdown viewer, e.g. an editor's preview)", last
    assert last[1].startswith(f"[calibrate] material card: {out / 'material_card.yaml'}; LIGGGHTS input fragment: ")
    assert "warpdem view" in last[3]
    progress = [line for line in r.stderr.splitlines() if line.startswith("[calibrate] ")]
    assert progress and progress[-1].startswith("[calibrate] done 61/61 simulations, 0 failed, ")
    assert f"{61 - len(new_runs)} reused" in progress[-1]
    assert len(progress) < 40, progress            # a log, not a line per simulation

    card = yaml.safe_load((out / "material_card.yaml").read_text())
    assert card["model"]["simulated_moduli"]["stem"]["shear_modulus"] == 6.0e6   # the toy: no cap
    cal = card["calibration"]
    assert set(cal["calibrated"]) == {"interaction.stem_stem.static_friction", "interaction.stem_steel.static_friction",
                                      "interaction.stem_stem.rolling_friction", "interaction.stem_leaf.rolling_friction"}
    assert abs(true_angle(card) - TARGET) < ANGLE_TOL
    assert cal["relative_error_percent"] < 3.0
    assert "coefficientFriction peratomtypepair 3" in (out / "liggghts_materials.in").read_text()
    report = (out / "report.md").read_text()
    assert "Box-Behnken" in report and (out / "figures" / "pareto_screening.png").is_file()
    print(f"toy chain wall time incl. kill + resume: {wall:.1f} s")
