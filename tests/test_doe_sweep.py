"""The DOE sweep engine and the Hydra sweeper plugin: planning, resume by override key, failed
points kept with their error, and a real multirun of an app that has no warpdem config."""

import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from warpdem.doe.sweep import Outcome, StageSpec, plan_points, run_stage
from warpdem.doe.table import read_csv_rows
from warpdem.errors import ConfigError

FACTORS = [{"name": "a", "path": "p.a", "low": 0.0, "high": 2.0},
           {"name": "b", "path": "p.b", "low": 10.0, "high": 20.0}]


def _spec(**kw):
    base = {"factors": FACTORS, "design": {"type": "two-level-factorial"}, "response": "y",
            "seed_path": "seed", "stage": "t"}
    base.update(kw)
    return StageSpec.from_mapping(base)


def _fake_launcher(sweep_dir, calls, fail_runs=()):
    """Runs 'jobs' in-process: y = a + b read back from the overrides; writes result.json."""
    def launch(jobs, first):
        calls.append([j[-1] for j in jobs])
        out = []
        for job in jobs:
            vals = dict(o.split("=", 1) for o in job)
            sub = vals["hydra.sweep.subdir"]
            run = int(sub.split("_")[1])
            if run in fail_runs:
                out.append(Outcome("failed", {}, "RuntimeError: boom", ""))
                continue
            jd = sweep_dir / sub
            (jd / ".hydra").mkdir(parents=True, exist_ok=True)
            task = [o for o in job if not o.startswith("hydra.")]
            (jd / ".hydra" / "overrides.yaml").write_text("\n".join(f"- {t}" for t in task) + "\n")
            y = float(vals["p.a"]) + float(vals["p.b"])
            (jd / "result.json").write_text(json.dumps({"observables": {"y": y}}))
            out.append(Outcome("ok", {"y": y}, "", str(jd)))
        return out
    return launch


def test_plan_points_overrides_and_keys():
    pts = plan_points(_spec(design={"type": "points", "coded": [[0, 0]], "replicates": 3}), ["x=1"])
    assert pts[0].overrides == ["x=1", "p.a=1.0", "p.b=15.0", "seed=0"]
    assert len({p.key for p in pts}) == 3  # replicates differ by seed
    no_seed = plan_points(_spec(seed_path=None, design={"type": "points", "coded": [[0, 0]], "replicates": 2}))
    assert no_seed[0].key.endswith("#0") and no_seed[1].key.endswith("#1")


def test_run_stage_resumes_only_missing_points_and_keeps_failures(tmp_path):
    calls = []
    res = run_stage(_spec(), tmp_path, _fake_launcher(tmp_path, calls, fail_runs={2}))
    assert res.n_run_now == 4 and len(res.failed) == 1
    rows = read_csv_rows(tmp_path / "doe_table.csv")
    assert len(rows) == 4  # the failed point is in the table, with its error
    bad = [r for r in rows if r["status"] == "failed"]
    assert len(bad) == 1 and bad[0]["run"] == "2" and "boom" in bad[0]["error"]
    ok = {int(r["run"]): float(r["y"]) for r in rows if r["status"] == "ok"}
    expect = [p.real.sum() for p in plan_points(_spec())]  # y = a + b at the 2^2 corners
    assert ok == {i: expect[i] for i in (0, 1, 3)}
    assert sorted(expect) == [10.0, 12.0, 20.0, 22.0]
    summary = json.loads((tmp_path / "stage_summary.json").read_text())
    assert summary["n_failed"] == 1 and summary["failed"][0]["run"] == 2

    calls.clear()  # rerun: only the failed point runs again
    res2 = run_stage(_spec(), tmp_path, _fake_launcher(tmp_path, calls))
    assert calls == [["hydra.sweep.subdir=point_002"]] and not res2.failed
    assert res2.response_values().tolist() == expect


def test_results_in_job_dirs_are_harvested_when_the_table_is_missing(tmp_path):
    calls = []
    run_stage(_spec(), tmp_path, _fake_launcher(tmp_path, calls))
    (tmp_path / "doe_table.csv").unlink()      # as if killed before the table was written
    (tmp_path / "point_001" / "result.json").unlink()  # ... and with job 1 unfinished
    calls.clear()
    res = run_stage(_spec(), tmp_path, _fake_launcher(tmp_path, calls))
    assert calls == [["hydra.sweep.subdir=point_001"]]
    assert [o.source for o in res.outcomes] == ["job_dir", "run", "job_dir", "job_dir"]
    # changed levels: only points whose override values are new run (b = 30 instead of 20)
    calls.clear()
    other = FACTORS[:1] + [{"name": "b", "path": "p.b", "low": 10.0, "high": 30.0}]
    res = run_stage(_spec(factors=other), tmp_path, _fake_launcher(tmp_path, calls))
    assert len(calls[0]) == 2
    assert sorted(res.response_values().tolist()) == [10.0, 12.0, 30.0, 32.0]


def test_missing_response_observable_is_a_failure(tmp_path):
    def launch(jobs, first):
        return [Outcome("ok", {"z": 1.0}, "", "") for _ in jobs]
    res = run_stage(_spec(), tmp_path, launch)
    assert len(res.failed) == 4 and "observable 'y' missing" in res.failed[0][1].error


def test_spec_errors():
    with pytest.raises(ConfigError, match="unknown keys"):
        StageSpec.from_mapping({"factors": FACTORS, "design": {"type": "box-behnken"}, "nope": 1})
    with pytest.raises(ConfigError, match="factors is empty"):
        StageSpec.from_mapping({"factors": [], "design": {"type": "box-behnken"}})


APP = '''
import json, os, hydra
from hydra.core.hydra_config import HydraConfig

@hydra.main(version_base="1.3", config_path=".", config_name="cfg")
def main(cfg):
    if cfg.a > 1.5 and os.path.exists(cfg.marker):
        raise ValueError("a too large")
    out = HydraConfig.get().runtime.output_dir
    obs = {"y": 3.0 * cfg.a - cfg.b}
    with open(os.path.join(out, "result.json"), "w") as fh:
        json.dump({"observables": obs}, fh)
    return obs

if __name__ == "__main__":
    main()
'''


def foreign_app_sweep(tmp_path, extra_cfg: str, spec_text: str) -> list:
    """Write APP, its config (plus extra_cfg) and a stage spec; the multirun command (joblib, 2 jobs)."""
    (tmp_path / "app.py").write_text(textwrap.dedent(APP))
    (tmp_path / "cfg.yaml").write_text(f"a: 0.0\nb: 0.0\nmarker: {tmp_path / 'fail'}\n{extra_cfg}")
    spec = tmp_path / "spec.yaml"
    spec.write_text(spec_text)
    return [sys.executable, str(tmp_path / "app.py"), "--multirun", "hydra/sweeper=doe", "hydra/launcher=joblib",
            "hydra.launcher.n_jobs=2", f"hydra.sweep.dir={tmp_path / 'sweep'}", f"hydra.sweeper.spec={spec}"]


def test_plugin_sweeps_a_foreign_app_with_joblib(tmp_path):
    """Any Hydra app: its own config dir, no warpdem conf; hydra/sweeper=doe comes from the plugin."""
    (tmp_path / "fail").write_text("")
    cmd = foreign_app_sweep(tmp_path, "", "factors:\n  - {name: A, path: a, low: 0.0, high: 2.0}\n"
                            "  - {name: B, path: b, low: -1.0, high: 1.0}\n"
                            "design: {type: full-factorial, levels: [3, 2]}\nresponse: y\n")
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    rows = read_csv_rows(tmp_path / "sweep" / "doe_table.csv")
    assert len(rows) == 6
    failed = [r for r in rows if r["status"] == "failed"]
    assert len(failed) == 2 and all("a too large" in f["error"] for f in failed)  # a = 2.0 points
    for row in rows:
        if row["status"] == "ok":
            assert float(row["y"]) == pytest.approx(3 * float(row["a"]) - float(row["b"]), abs=1e-12)
    (tmp_path / "fail").unlink()
    # the rerun with the basic launcher (in-process, cheaper to start) runs only the 2 failed points
    cmd = [c if c != "hydra/launcher=joblib" else "hydra/launcher=basic" for c in cmd if c != "hydra.launcher.n_jobs=2"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "4 with earlier results, 2 to run" in r.stdout + r.stderr
    rows = read_csv_rows(tmp_path / "sweep" / "doe_table.csv")
    assert all(r["status"] == "ok" for r in rows)
    np.testing.assert_allclose(sorted(float(r["y"]) for r in rows),
                               sorted(3 * a - b for a in (0, 1, 2) for b in (-1, 1)), atol=1e-12)


def test_plugin_refuses_more_spinning_threads_than_cores(tmp_path):
    """Local parallel jobs x solver threads per job above the CPU count is refused before any
    point runs (the solver's threads spin, and on shared cores they starve each other)."""
    import os

    cpus = os.cpu_count() or 1
    cmd = foreign_app_sweep(tmp_path, f"device: {{threads: {cpus}}}\n",
                            "factors:\n  - {name: A, path: a, low: 0.0, high: 2.0}\n"
                            "design: {type: full-factorial, levels: [2]}\nresponse: y\n")
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert r.returncode != 0
    assert f"hydra.launcher.n_jobs = 2 parallel jobs x device.threads = {cpus}" in r.stderr, r.stderr[-2000:]
    assert not (tmp_path / "sweep" / "doe_table.csv").exists()
    ok = [c if c != "hydra.launcher.n_jobs=2" else "hydra.launcher.n_jobs=1" for c in cmd]
    r = subprocess.run(ok, capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
