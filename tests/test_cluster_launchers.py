"""Sweeps through real cluster engines: a Ray head started here (`ray start --head --block`, the
command a user types, on a private port and temp dir) and submitit's local executor (the pickled
jobs of a Slurm array, run as local processes). Each runs the calibration chain on the toy
objective (a small three-factor chain) and a two-point DOE sweep of the inclined-plate test, and
must give exactly the numbers of the in-process basic launcher: same seeds, same configs, so any
difference is the launcher's (a lost override, a job run twice, a result read from the wrong dir)."""

import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
import yaml

from warpdem.doe.table import read_csv_rows

ROOT = Path(__file__).resolve().parents[1]
RESPONSE = {"chain": "angle_of_repose", "plate": "restitution_measured"}
STAGES = ("01_screening", "02_ascent", "03_box_behnken", "04_verification")
# 3 factors, 8+1 screening runs, 3 ascent steps, 12+1 Box-Behnken, 2 verification runs: 27 jobs
CHAIN_ARGS = ["app=toy", "target=40.12", "app.factors_file=doe/demo_3.yaml", "screening.runs=8",
              "ascent.steps=3", "box_behnken.center=1", "verification.replicates=2", "app.overrides=['noise_sd=0.1']"]
PLATE_SPEC = ("factors:\n  - {name: e, path: interaction.stem_steel.restitution, low: 0.3, high: 0.7}\n"
              "design: {type: points, coded: [[-1], [1]]}\nresponse: restitution_measured\n")
PLATE_ARGS = ["experiment=inclined_plate", "scale=ci", "progress=false", "experiment.particle=sphere",
              "experiment.pairing=per_throw", "scale.inclined_plate.throws=2"]
ANGLE_TOL = 1.0    # [deg] noise-free toy angle at the optimum vs target (as in test_calibrate_chain)
SPHERE_RTOL = 0.03  # measured vs input restitution of a sphere (as in test_experiment_inclined_plate)
TIMEOUT_S = 300


#: the private Ray cluster's token file (Ray >= 2.5x starts with token authentication on; the head
#: and every client read the token from RAY_AUTH_TOKEN_PATH, as on a user's cluster)
_RAY_TOKEN: dict = {}


def _env():
    # the jobs (and Ray's workers, started by the head) import warpdem and its Hydra plugins
    env = dict(os.environ)
    env.update(_RAY_TOKEN)
    paths = [str(ROOT), str(ROOT / "warpdem" / "doe" / "hydra_plugin_src")]
    env["PYTHONPATH"] = os.pathsep.join(paths + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    return env


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _run(cmd, cwd):
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT_S, cwd=cwd, env=_env())
    assert r.returncode == 0, (r.stdout + r.stderr)[-4000:]
    return r


def run_chain(out: Path, launcher_args: list[str]) -> dict:
    _run([sys.executable, "-m", "warpdem.calibrate.cli", *CHAIN_ARGS, f"out_dir={out}",
          f"hydra.run.dir={out / 'hydra'}", *launcher_args], cwd=out.parent)
    tables = {s: [(r["run"], r["overrides"], r["status"], r[RESPONSE["chain"]])
                  for r in read_csv_rows(out / s / "doe_table.csv")] for s in STAGES}
    card = yaml.safe_load((out / "material_card.yaml").read_text())
    return {"tables": tables, "calibration": card["calibration"], "card": card}


def run_plate_sweep(out: Path, launcher_args: list[str]) -> list:
    out.mkdir(parents=True, exist_ok=True)
    (out / "spec.yaml").write_text(PLATE_SPEC)
    _run([sys.executable, "-m", "warpdem", "--multirun", *PLATE_ARGS, "hydra/sweeper=doe", *launcher_args,
          f"hydra.sweep.dir={out / 'sweep'}", f"hydra.sweeper.spec={out / 'spec.yaml'}"], cwd=out)
    rows = read_csv_rows(out / "sweep" / "doe_table.csv")
    return [(r["run"], r["overrides"], r["status"], r[RESPONSE["plate"]]) for r in rows]


def _compose(config_name: str, overrides: list[str]):
    from hydra import compose, initialize_config_dir

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return compose(config_name=config_name, overrides=overrides)


def check_chain(chain: dict) -> None:
    """Every point of every stage has exactly the response the toy objective gives in this
    process for that point's overrides (so the whole chain is the local launcher's), and the
    chain lands on the toy's known answer."""
    from warpdem.calibrate.toy_objective import evaluate, true_angle

    for stage, n in zip(STAGES, (9, 3, 13, 2)):
        rows = chain["tables"][stage]
        assert len(rows) == n and all(status == "ok" for _, _, status, _ in rows), stage
        for _, overrides, _, y in rows:
            cfg = _compose("calibrate/toy_objective", overrides.split(" "))
            assert float(y) == evaluate(cfg)["angle_of_repose"], (stage, overrides)
    cal = chain["calibration"]
    assert len(cal["calibrated"]) == 3
    assert abs(true_angle(chain["card"]) - 40.12) < ANGLE_TOL


def check_plate(rows: list) -> None:
    """Both points equal the same experiment run in this process, and measure the input."""
    from warpdem.app import run

    assert [r[0] for r in rows] == ["0", "1"]
    for (_, overrides, status, e_meas), e_in in zip(rows, (0.3, 0.7)):
        assert status == "ok"
        obs = run(_compose("config", overrides.split(" ")), None)
        assert float(e_meas) == obs["restitution_measured"]
        assert float(e_meas) == pytest.approx(e_in, rel=SPHERE_RTOL)


@pytest.fixture(scope="module")
def ray_head():
    """A one-node Ray cluster, as a user starts it, stopped (SIGTERM to `ray start --block`) after."""
    if shutil.which("ray") is None and not (Path(sys.executable).parent / "ray").exists():
        pytest.skip("ray is not installed (pip install 'warpdem[ray]')")
    pytest.importorskip("ray")
    ray_bin = shutil.which("ray") or str(Path(sys.executable).parent / "ray")
    port = _free_port()
    # short private temp dir: Ray's socket paths must stay under the OS limit, and a private one
    # leaves any other Ray on this machine alone
    temp = tempfile.mkdtemp(prefix="wdray", dir="/tmp")
    token = Path(temp) / "auth_token"
    token.write_text(secrets.token_hex(32))
    token.chmod(0o600)
    _RAY_TOKEN["RAY_AUTH_TOKEN_PATH"] = str(token)
    log = open(Path(temp) / "head.log", "w+")
    proc = subprocess.Popen([ray_bin, "start", "--head", "--block", "--port", str(port),
                             "--node-ip-address", "127.0.0.1", "--num-cpus", "2", "--num-gpus", "0",
                             "--include-dashboard=false", "--disable-usage-stats",
                             "--temp-dir", temp],
                            stdout=log, stderr=subprocess.STDOUT, env=_env(), start_new_session=True)
    try:
        t0 = time.perf_counter()
        while "will now block" not in Path(log.name).read_text():
            assert proc.poll() is None, Path(log.name).read_text()[-3000:]
            assert time.perf_counter() - t0 < 120, "ray head did not start in 120 s"
            time.sleep(0.5)
        yield f"127.0.0.1:{port}"
    finally:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(timeout=60)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)  # our own process group only
            proc.wait(timeout=30)
        log.close()
        _RAY_TOKEN.clear()
        shutil.rmtree(temp, ignore_errors=True)


@pytest.mark.slow
def test_ray_cluster_chain_equals_the_local_launcher(ray_head, tmp_path):
    chain = run_chain(tmp_path / "chain", ["launcher=ray", f"launcher.address={ray_head}",
                                           "launcher.num_gpus=0"])
    check_chain(chain)
    log = (tmp_path / "chain" / "01_screening" / "sweep.log").read_text()
    assert "Connected to Ray cluster" in log and "is launching 9 jobs" in log  # through the head


def test_ray_cluster_sweep_equals_the_local_launcher(ray_head, tmp_path):
    plate = run_plate_sweep(tmp_path / "plate", ["hydra/launcher=ray_cluster", f"hydra.launcher.ray.init.address={ray_head}",
                                                 "hydra.launcher.ray.remote.num_gpus=0"])
    check_plate(plate)


def test_ray_refuses_a_job_no_node_can_run(ray_head, tmp_path):
    """A GPU per job on a cluster without GPUs would wait for ever: refused before any job."""
    out = tmp_path / "plate"
    out.mkdir()
    (out / "spec.yaml").write_text(PLATE_SPEC)
    r = subprocess.run([sys.executable, "-m", "warpdem", "--multirun", *PLATE_ARGS, "hydra/sweeper=doe",
                        "hydra/launcher=ray_cluster", f"hydra.launcher.ray.init.address={ray_head}",
                        f"hydra.sweep.dir={out / 'sweep'}", f"hydra.sweeper.spec={out / 'spec.yaml'}"],
                       capture_output=True, text=True, timeout=TIMEOUT_S, cwd=out, env=_env())
    assert r.returncode != 0
    assert "one job asks for GPU = 1 but the largest node has 0" in r.stderr, r.stderr[-3000:]
    assert not list((out / "sweep").glob("point_*/result.json"))


def test_submitit_local_sweep_equals_the_local_launcher(tmp_path):
    """The DOE sweep as submitit local jobs: separate processes fed the pickles a Slurm array
    task would get."""
    pytest.importorskip("submitit")
    plate = run_plate_sweep(tmp_path / "plate", ["hydra/launcher=submitit_local"])
    check_plate(plate)
    assert len(list((tmp_path / "plate" / "sweep" / ".submitit").glob("*/*_result.pkl"))) == 2


@pytest.mark.slow
def test_submitit_chain_equals_the_local_launcher(tmp_path):
    """The chain through the submitit launcher's job API (debug executor: in each stage's
    process, as the 27 toy jobs cost little there and a process each on two shared cores)."""
    pytest.importorskip("submitit")
    chain = run_chain(tmp_path / "chain", ["launcher=submitit_debug"])
    check_chain(chain)
    log = (tmp_path / "chain" / "03_box_behnken" / "sweep.log").read_text()
    assert "submitit (debug) is launching 13 jobs" in log
    assert len(list((tmp_path / "chain" / "03_box_behnken" / ".submitit").glob("DEBUG_*/*_log.out"))) == 13


def test_slurm_without_sbatch_is_a_clear_error(tmp_path):
    """`launcher=slurm` on a machine without Slurm names the missing sbatch, runs no job."""
    pytest.importorskip("submitit")
    if shutil.which("sbatch"):
        pytest.skip("this machine has Slurm")
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "warpdem.calibrate.cli", *CHAIN_ARGS, "launcher=slurm",
                        "launcher.partition=gpu", f"out_dir={out}", f"hydra.run.dir={tmp_path / 'hydra'}"],
                       capture_output=True, text=True, timeout=TIMEOUT_S, cwd=tmp_path, env=_env())
    assert r.returncode != 0
    # the chain's error names what is missing (the stage's last line), not just the log's path
    assert "sbatch and srun not on PATH (no Slurm on this machine)" in r.stdout + r.stderr, (r.stdout + r.stderr)[-3000:]
    assert "hydra.launcher.partition='gpu'" in (out / "01_screening" / "sweep.log").read_text()  # settings reached the stage
    assert not list((out / "01_screening").glob("point_*/result.json"))


def test_launcher_settings_become_hydra_overrides():
    """conf/calibrate/launcher/*.yaml settings as the stage's overrides: nested keys joined,
    null/bool/numbers as Hydra literals, strings quoted (a partition named "123" stays a string)."""
    from warpdem.calibrate.chain import launcher_settings

    assert launcher_settings({"ray": {"init": {"address": "10.0.0.1:6379"}, "remote": {"num_gpus": 0.5}},
                              "partition": "123", "account": None, "x": True, "setup": ["module load cuda"],
                              "comment": "it's"}) == [
        "hydra.launcher.ray.init.address='10.0.0.1:6379'", "hydra.launcher.ray.remote.num_gpus=0.5",
        "hydra.launcher.partition='123'", "hydra.launcher.account=null", "hydra.launcher.x=true",
        "hydra.launcher.setup=['module load cuda']", "hydra.launcher.comment='it\\'s'"]
    assert launcher_settings(None) == [] and launcher_settings({}) == []


def test_ray_resource_check_names_what_no_node_has():
    from hydra_plugins.warpdem_ray_launcher.ray_launcher import requested_resources, unfit_resources

    req = requested_resources({"num_cpus": 4, "num_gpus": 1, "resources": {"a100": 1}})
    assert req == {"CPU": 4.0, "GPU": 1.0, "a100": 1.0}
    gpu_node, cpu_node = {"CPU": 8.0, "GPU": 1.0, "a100": 1.0}, {"CPU": 64.0}
    assert unfit_resources(req, [cpu_node, gpu_node]) is None
    # each resource exists somewhere, but not on one node together
    assert unfit_resources(req, [cpu_node, {"CPU": 2.0, "GPU": 4.0, "a100": 1.0}]) == \
        "no one node has all of CPU = 4, GPU = 1, a100 = 1 that one job asks for"
    assert unfit_resources(req, [cpu_node]) == "one job asks for GPU = 1 but the largest node has 0"
    assert unfit_resources(req, []) == "the cluster has no live node"
