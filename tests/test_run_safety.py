"""One run, one folder; result files that cannot lie.

Two runs into one folder (the second refuses, the first's results are whole), a stale lock of a
killed holder taken over, a finished run's folder refused unless overwrite or resume is asked
for, a DOE sweep refused in a folder another sweep holds, truncated / corrupt / foreign HDF5
files refused within seconds, a second writer refused without touching the first's file, and a
run SIGKILLed while stepping, while its resume copies the earlier frames and inside the final
write, whose re-run ends complete with every frame of an uninterrupted run.
"""

from __future__ import annotations

import json
import logging
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from warpdem.errors import ConfigError
from warpdem.io.hdf5 import ResultsReader, ResultsWriter
from warpdem.io.synthetic import synthetic_frame, write_synthetic_run
from warpdem.runlock import LOCK_NAME, FolderFinished, FolderLocked, acquire, release, run_folder

REPO = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO), str(REPO / "warpdem/doe/hydra_plugin_src"),
                                                   os.environ.get("PYTHONPATH", "")])}
ENV.pop("WARPDEM_KILL_AT", None)
ENV.pop("WARPDEM_RUN_SUFFIX", None)

# a tiny cylinder lift (238 spheres at scale=ci, as tests/test_experiment_cylinder_lift_resume.py)
LIFT = ["experiment=cylinder_lift", "scale=ci", "progress=false", "seed=7", "experiment.particles=[sphere]",
        "scale.cylinder_lift.diameter=0.04", "scale.cylinder_lift.fill_height=0.025",
        "scale.cylinder_lift.max_rest_time=0.3", "scale.cylinder_lift.rest_velocity=0.003"]

HOLDER = textwrap.dedent("""
    import sys, time
    from warpdem.runlock import acquire
    acquire(sys.argv[1], what="test holder")
    print("held", flush=True)
    time.sleep(120)
""")


def _hold(folder: Path) -> subprocess.Popen:
    """A process holding folder's lock (until killed)."""
    p = subprocess.Popen([sys.executable, "-c", HOLDER, str(folder)], env=ENV, stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "held"
    return p


# ------------------------------------------------------------------------------ the folder lock

def test_a_held_folder_is_refused_naming_the_holder_and_a_stale_lock_is_taken_over(tmp_path, caplog):
    folder = tmp_path / "run"
    folder.mkdir()
    (folder / "results.h5").write_bytes(b"the first run's bytes")
    holder = _hold(folder)
    try:
        with pytest.raises(FolderLocked, match=rf"in use by test holder pid {holder.pid} on host "):
            acquire(folder)
        assert FolderLocked.exit_code == 1
        assert (folder / "results.h5").read_bytes() == b"the first run's bytes"
    finally:
        holder.send_signal(signal.SIGKILL)
        holder.wait()
    # the killed holder's lock file is still there, naming a pid that no longer runs
    assert json.loads((folder / LOCK_NAME).read_text())["pid"] == holder.pid
    with caplog.at_level(logging.WARNING, logger="warpdem.runlock"):
        with run_folder(folder):
            assert json.loads((folder / LOCK_NAME).read_text())["pid"] == os.getpid()
    assert f"taking over the stale lock of test holder pid {holder.pid}" in caplog.text
    assert f"pid {holder.pid} is no longer running" in caplog.text
    assert not (folder / LOCK_NAME).exists()   # released with the block
    assert (folder / "results.h5").read_bytes() == b"the first run's bytes"


def test_a_finished_folder_is_refused_unless_overwrite_or_resume(tmp_path):
    folder = tmp_path / "run"
    folder.mkdir()
    for name in ("result.json", "metrics.json", "checkpoint.npz"):
        (folder / name).write_text("{}")
    with pytest.raises(FolderFinished, match="type overwrite=true to run it again from the start, "
                                             "resume=true to keep it"):
        acquire(folder)
    assert sorted(p.name for p in folder.iterdir()) == ["checkpoint.npz", "metrics.json", "result.json"]
    with pytest.raises(FolderFinished, match="ask for opposite things"):
        acquire(folder, overwrite=True, resume=True)
    acquire(folder, resume=True)   # kept as it is
    release(folder)
    assert (folder / "result.json").exists()
    acquire(folder, overwrite=True)   # the old record and checkpoint go before anything runs
    release(folder)
    assert [p.name for p in folder.iterdir()] == []


def test_a_doe_sweep_into_a_held_folder_refuses_before_writing(tmp_path):
    from warpdem.doe.sweep import StageSpec, run_stage

    sweep = tmp_path / "sweep"
    sweep.mkdir()
    spec = StageSpec.from_mapping({"factors": [{"name": "A", "path": "a", "low": 0.0, "high": 1.0}],
                                "design": {"type": "full-factorial", "levels": [2]}, "response": "y"})
    holder = _hold(sweep)
    try:
        def launch(jobs, first):
            raise AssertionError("a refused sweep launched points")

        with pytest.raises(FolderLocked, match=f"DOE sweep|test holder pid {holder.pid}"):
            run_stage(spec, sweep, launch)
        assert sorted(p.name for p in sweep.iterdir()) == [LOCK_NAME]
    finally:
        holder.send_signal(signal.SIGKILL)
        holder.wait()


def test_a_calibration_and_a_gap_study_into_a_held_folder_refuse_with_exit_1(tmp_path, capsys):
    """The chain's folder is Hydra's run folder: the lock is taken before Hydra writes its
    .hydra/ there; a gap study takes its --out folder before it writes or simulates."""
    import yaml

    from warpdem.gap import cli as gap_cli

    held = tmp_path / "held"
    (held / ".hydra").mkdir(parents=True)
    (held / ".hydra" / "config.yaml").write_text("the first chain's config\n")
    holder = _hold(held)
    try:
        r = subprocess.run([sys.executable, "-m", "warpdem.calibrate.cli", "app=toy", "target=40.12",
                            f"hydra.run.dir={held}"], env=ENV, capture_output=True, text=True, timeout=120)
        assert r.returncode == 1, r.stderr[-2000:]
        assert f"error: output folder {held} is in use by test holder pid {holder.pid}" in r.stderr
        assert "Traceback" not in r.stderr
        cases = {"format": "warpdem-gap-cases", "version": 1, "simulator": {"kind": "toy", "noise": 0.0},
                 "parameters": [{"name": "e", "step": 0.02, "low": 0.05, "high": 0.95}],
                 "effects": [{"name": "cohesion", "typical": 0.02, "low": 0.0, "high": 1.0}],
                 "seeds": [1], "gn_steps": 1,
                 "design": [{"experiment": "inclined_plate", "condition": {"drop_height": h},
                             "observables": ["restitution"], "cv_percent": 3.0, "n_repeats": 5,
                             "heldout": False} for h in (0.05, 0.2)],
                 "cases": [{"name": "null_a", "effect": "none", "seed": 3}]}
        (tmp_path / "cases.yaml").write_text(yaml.safe_dump(cases))
        capsys.readouterr()
        assert gap_cli.main(["validate", "--cases", str(tmp_path / "cases.yaml"), "--out", str(held)]) == 1
        assert f"in use by test holder pid {holder.pid}" in capsys.readouterr().err
        assert sorted(p.name for p in held.iterdir()) == [".hydra", LOCK_NAME]
        assert (held / ".hydra" / "config.yaml").read_text() == "the first chain's config\n"
        assert [p.name for p in (held / ".hydra").iterdir()] == ["config.yaml"]
    finally:
        holder.send_signal(signal.SIGKILL)
        holder.wait()


def _app(args, **kw):
    return subprocess.Popen([sys.executable, "-m", "warpdem", *args], env=ENV, cwd=kw.pop("cwd"),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def test_two_runs_into_one_folder_then_a_rerun_of_the_finished_one(tmp_path):
    """The app end to end: the second run exits 1 naming the first, the first finishes whole; a
    rerun into the finished folder exits 2 naming overwrite=true / resume=true and touches
    nothing; resume=true reports the finished result."""
    out = tmp_path / "run"
    first = _app(LIFT + [f"hydra.run.dir={out}"], cwd=tmp_path)
    deadline = time.monotonic() + 60
    # the lock is taken, then its holder's details written: wait for both before pausing it
    lock = out / LOCK_NAME
    while f'"pid": {first.pid},' not in (lock.read_text() if lock.exists() else ""):
        assert first.poll() is None and time.monotonic() < deadline, first.communicate()
        time.sleep(0.05)
    # the first run paused while the second starts (a run of a few seconds would otherwise
    # end before the second's start-up did); it holds the lock all along
    first.send_signal(signal.SIGSTOP)
    try:
        second = _app(LIFT + [f"hydra.run.dir={out}", "seed=8"], cwd=tmp_path)
        _, err2 = second.communicate(timeout=60)
    finally:
        first.send_signal(signal.SIGCONT)
    out1, err1 = first.communicate(timeout=120)
    assert second.returncode == 1, err2
    assert f"error: output folder {out} is in use by run pid {first.pid}" in err2
    assert "Traceback" not in err2
    assert first.returncode == 0, err1[-3000:]
    record = json.loads((out / "result.json").read_text())
    assert record["config"]["seed"] == 7
    assert [ln for ln in (out / ".hydra" / "overrides.yaml").read_text().splitlines() if "seed" in ln] == ["- seed=7"]
    with ResultsReader(out / "results.h5") as r:
        assert r.complete and r.n_frames > 5 and r.pile_lines() is not None
    before = {p.name: p.stat().st_mtime_ns for p in out.rglob("*")}

    again = subprocess.run([sys.executable, "-m", "warpdem", *LIFT, f"hydra.run.dir={out}"], env=ENV,
                           cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert again.returncode == 2, again.stderr
    assert "holds a finished run" in again.stderr and "overwrite=true" in again.stderr
    assert "resume=true" in again.stderr and "Traceback" not in again.stderr
    resumed = subprocess.run([sys.executable, "-m", "warpdem", *LIFT, f"hydra.run.dir={out}", "resume=true"],
                             env=ENV, cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert resumed.returncode == 0, resumed.stderr
    assert "finished: nothing to resume" in resumed.stdout
    angle = record["observables"]["angle_of_repose"]
    assert f"angle_of_repose                  {angle:.6g}" in resumed.stdout
    assert {p.name: p.stat().st_mtime_ns for p in out.rglob("*")} == before


def test_default_run_folders_are_unique(tmp_path):
    """Two runs started in the same second (here: composed in one process, which keeps one
    suffix) get folders that differ in their sub-second part; two processes in their suffix."""
    probe = textwrap.dedent("""
        from hydra import compose, initialize_config_dir
        from omegaconf import OmegaConf
        from warpdem.app import CONF_DIR
        with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
            a = compose("config", overrides=["experiment=cylinder_lift"], return_hydra_config=True)
            b = compose("config", overrides=["experiment=cylinder_lift"], return_hydra_config=True)
            print(a.hydra.sweep.dir)
            print(b.hydra.sweep.dir)
            print(OmegaConf.to_container(a.hydra.run, resolve=False)["dir"])
    """)
    got = [subprocess.run([sys.executable, "-c", probe], env=ENV, capture_output=True, text=True,
                          timeout=60, check=True).stdout.split() for _ in range(2)]
    dirs = [d for g in got for d in g[:2]]
    assert len(set(dirs)) == 4, dirs
    assert got[0][0].rsplit("_", 1)[1] != got[1][0].rsplit("_", 1)[1]   # the per-process suffix
    # the run folder is named as the sweep folder is (the experiment's name first)
    assert got[0][2].endswith("${now:%Y-%m-%d_%H-%M-%S-%f}_${warpdem_run_suffix:}")


# ------------------------------------------------------------------------------ HDF5 files

def test_truncated_corrupt_and_foreign_files_are_refused_within_seconds(tmp_path):
    good = tmp_path / "good.h5"
    write_synthetic_run(good, n_frames=12)
    data = good.read_bytes()
    truncated = tmp_path / "truncated.h5"
    truncated.write_bytes(data[: len(data) // 2])
    corrupt = tmp_path / "corrupt.h5"
    garbage = np.random.default_rng(1).integers(0, 256, len(data) - 512, dtype=np.uint8).tobytes()
    corrupt.write_bytes(data[:512] + garbage)   # the superblock whole, the metadata after it not
    text = tmp_path / "text.h5"
    text.write_text("x,y,z\n1,2,3\n")
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["data"] = np.arange(3)
    cases = {truncated: "is not a readable HDF5 file: truncated file", corrupt: "is not a readable HDF5 file: damaged",
             text: "is not a readable HDF5 file: no HDF5 signature", foreign: "is not a warpdem results file"}
    for path, why in cases.items():
        t0 = time.monotonic()
        with pytest.raises(ConfigError, match=why):
            ResultsReader(path)
        assert time.monotonic() - t0 < 2.0, path
    # the commands: a clear error, no traceback, no hang (the timeout)
    for path in (truncated, corrupt):
        r = subprocess.run([sys.executable, "-m", "warpdem", "view", str(path), "--export", str(tmp_path / "x")],
                           env=ENV, capture_output=True, text=True, timeout=60)
        assert r.returncode == 2 and f"{path} is not a readable HDF5 file" in r.stderr, r.stderr
        assert "Traceback" not in r.stderr
    with ResultsReader(good) as r:
        assert r.complete and r.n_frames == 12
    # a SWMR writer killed inside a flush leaves the superblock flagged "open for write": plain
    # HDF5 refuses such a file; the reader reads it whole, without SWMR and without changing it
    from warpdem.io.hdf5 import _lookup3

    body = data[:11] + b"\x01" + data[12:44]
    flagged = tmp_path / "flagged.h5"
    flagged.write_bytes(body + _lookup3(body).to_bytes(4, "little") + data[48:])
    with pytest.raises(OSError, match="already open for write"):
        h5py.File(flagged, "r")
    with ResultsReader(flagged) as r:
        assert r.complete and r.n_frames == 12
    assert flagged.read_bytes()[11] == 1


def test_a_second_writer_is_refused_and_the_first_ones_file_is_untouched(tmp_path):
    path = tmp_path / "results.h5"
    static = write_synthetic_run(path, n_frames=3)
    before = path.read_bytes()
    w = ResultsWriter(path, config_yaml="", metadata={}, static=static)
    frame, t, step, obs = synthetic_frame(static, 0)
    w.write_frame(frame, time=t, step=step)
    code = textwrap.dedent(f"""
        from warpdem.io.hdf5 import ResultsWriter
        from warpdem.io.synthetic import synthetic_static
        ResultsWriter({str(path)!r}, config_yaml="", metadata={{}}, static=synthetic_static(60, n_types=2))
    """)
    r = subprocess.run([sys.executable, "-c", code], env=ENV, capture_output=True, text=True, timeout=60)
    assert r.returncode != 0 and "is being written by another process" in r.stderr
    # the live writer's file, as plain h5py in another process (or ParaView) reads it
    plain = subprocess.run([sys.executable, "-c", f"import h5py; print(h5py.File({str(path)!r}, 'r')['frames/time'].shape)"],
                           capture_output=True, text=True, timeout=60)
    assert plain.stdout.strip() == "(1,)", plain.stderr
    w.close()
    with ResultsReader(path) as rd:
        assert rd.complete and rd.n_frames == 1
    assert before != path.read_bytes()   # (the first writer replaced the earlier file whole)


KILL_RUN = textwrap.dedent("""
    import sys
    from pathlib import Path
    sys.path.insert(0, sys.argv[2])
    from engine_helpers import granular_box
    from warpdem.engine.contact.models import ContactLaw
    from warpdem.engine.simulation import Simulation
    out = Path(sys.argv[1])
    sim = Simulation(granular_box(n_side=3), ContactLaw(), dt=1e-4, output_dir=out, checkpoint_interval_s=0.0)
    ck = out / "checkpoint.npz"
    if ck.exists():
        sim.load_checkpoint(ck)
    sim.run(0.0, steps=400 - sim.step_count, frame_interval=20e-4)
    sim.close()
    ck.unlink()
""")


def _kill_run(out: Path, kill_at: str | None) -> int:
    env = {**ENV, **({"WARPDEM_KILL_AT": kill_at} if kill_at else {})}
    r = subprocess.run([sys.executable, "-c", KILL_RUN, str(out), str(Path(__file__).parent)], env=env,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == (-signal.SIGKILL if kill_at else 0), r.stderr[-3000:]
    return r.returncode


def test_kills_while_stepping_copying_and_closing_then_the_rerun_has_every_frame(tmp_path):
    """21 frames, a checkpoint after each: SIGKILL after frame 12 is written (before its
    checkpoint), then while the resume copies frame 5, then inside the final write; the next
    run ends complete with the frames of an uninterrupted run, bit for bit."""
    whole = tmp_path / "whole"
    _kill_run(whole, None)
    out = tmp_path / "killed"
    _kill_run(out, "frame:12")
    with h5py.File(out / "results.h5", "r") as f:   # a killed run's file, in plain h5py
        assert f["frames/time"].shape[0] == 13 and not f.attrs["complete"]
    with ResultsReader(out / "results.h5") as r:
        assert r.n_frames == 13 and not r.complete
    _kill_run(out, "resume_copy:5")
    _kill_run(out, "final")
    with ResultsReader(out / "results.h5") as r:
        assert not r.complete   # killed before "complete" was written, whatever frames it holds
    _kill_run(out, None)
    assert sorted(p.name for p in out.iterdir()) == ["results.h5", "results.xmf"]
    with h5py.File(whole / "results.h5", "r") as a, h5py.File(out / "results.h5", "r") as b:
        assert a.attrs["complete"] and b.attrs["complete"]
        assert a["frames/time"].shape == b["frames/time"].shape == (21,)
        for name in a["frames"]:
            assert np.array_equal(a["frames"][name][()], b["frames"][name][()]), name
