"""An interrupted cylinder lift resumes from its checkpoint instead of starting over, and ends
with exactly the result of the run that was never interrupted (the state, the contact history,
the phase and its remaining steps are restored; the step blocks line up with the original's).

Small spheres case at scale=ci (238 spheres, ~4 s a run), a checkpoint at every step block."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from warpdem.app import CONF_DIR, run
from warpdem.engine.simulation import Simulation
from warpdem.io.hdf5 import ResultsReader

OVERRIDES = ["experiment=cylinder_lift", "scale=ci", "progress=false", "seed=7", "experiment.particles=[sphere]",
             "scale.cylinder_lift.diameter=0.04", "scale.cylinder_lift.fill_height=0.025",
             "scale.cylinder_lift.max_rest_time=0.3", "scale.cylinder_lift.rest_velocity=0.003",
             "+scale.cylinder_lift.checkpoint_interval=0"]


class Killed(Exception):
    pass


def lift(out, extra=()):
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose(config_name="config", overrides=OVERRIDES + list(extra))
    obs = run(cfg, out)
    return obs, json.loads((out / "result.json").read_text())


#: the storage sorted by cell every 50 steps (the engine's default sorts only models of 4,096
#: spheres or more): checkpoints then hold a permuted storage
SORTED = ["device.sort_interval=50"]


def reference_run(out, extra=()):
    """The reference run, recording the phase of every checkpoint it saves."""
    phases = []
    original = Simulation.save_checkpoint

    def recording(self, path=None):
        phases.append(self.checkpoint_meta.get("phase"))
        return original(self, path)

    Simulation.save_checkpoint = recording
    try:
        obs, result = lift(out, extra)
    finally:
        Simulation.save_checkpoint = original
    return obs, result, phases, out


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    return reference_run(tmp_path_factory.mktemp("uninterrupted"))


@pytest.fixture(scope="module")
def uninterrupted_sorted(tmp_path_factory):
    return reference_run(tmp_path_factory.mktemp("uninterrupted_sorted"), SORTED)


@pytest.mark.parametrize("phase", ["lift", "rest"])
def test_a_run_killed_in_the_lift_or_the_rest_resumes_to_the_same_result(uninterrupted, tmp_path,
                                                                          monkeypatch, phase):
    assert uninterrupted[1]["info"]["storage_sorts"] == 0
    kill_and_resume(uninterrupted, tmp_path, monkeypatch, phase)


def test_a_run_with_its_storage_sorted_resumes_to_the_same_result(uninterrupted_sorted, tmp_path, monkeypatch):
    assert uninterrupted_sorted[1]["info"]["storage_sorts"] > 10
    kill_and_resume(uninterrupted_sorted, tmp_path, monkeypatch, "lift", SORTED)


def kill_and_resume(reference, tmp_path, monkeypatch, phase, extra=()):
    ref_obs, ref, phases, ref_out = reference
    assert phases[0] == "lift" and phases.count("lift") > 3 and phases.count("rest") > 3, phases
    # the last checkpoint is the third of that phase; the run goes on for three more frames and
    # is killed: those frames are in results.h5 but after the checkpoint, so they are redone
    last = [k for k, p in enumerate(phases) if p == phase][2]
    saves, frames_after = [], []
    original_save, original_frame = Simulation.save_checkpoint, Simulation.write_frame

    def saving_until_last(self, path=None):
        saves.append(1)
        return original_save(self, path) if len(saves) <= last + 1 else path

    def killed_three_frames_after(self, observables=None):
        original_frame(self, observables)
        if len(saves) >= last + 1:
            frames_after.append(1)
            if len(frames_after) == 3:
                raise Killed(f"killed three frames after checkpoint {last} ({phase})")

    monkeypatch.setattr(Simulation, "save_checkpoint", saving_until_last)
    monkeypatch.setattr(Simulation, "write_frame", killed_three_frames_after)
    with pytest.raises(Killed):
        lift(tmp_path, extra)
    assert (tmp_path / "checkpoint.npz").exists() and not (tmp_path / "result.json").exists()
    with np.load(tmp_path / "checkpoint.npz") as z, ResultsReader(tmp_path / "results.h5") as r:
        assert int(r.steps[-1]) > int(z["step"])  # frames beyond the checkpoint were written
    monkeypatch.setattr(Simulation, "save_checkpoint", original_save)
    monkeypatch.setattr(Simulation, "write_frame", original_frame)

    obs, result = lift(tmp_path, extra)
    resumed = result["info"]["resumed_from"]
    assert resumed is not None and resumed["phase"] == phase and resumed["step"] > 0
    # the fill and settle were not redone: same bed, and the whole result bit for bit
    assert obs == ref_obs
    for key in ("steps", "sim_time", "settled_at", "bed_height", "particles", "rested"):
        assert result["info"][key] == ref["info"][key], key
    assert not (tmp_path / "checkpoint.npz").exists()  # a complete run leaves none behind
    # the frames up to the checkpoint carried over, the later ones recomputed: the same file
    with ResultsReader(tmp_path / "results.h5") as r, ResultsReader(ref_out / "results.h5") as a:
        assert r.complete and len(r) == len(a)
        assert np.array_equal(r.steps, a.steps) and np.all(np.diff(r.steps) > 0)
        assert np.array_equal(r.frame(-1)["clump_position"], a.frame(-1)["clump_position"])
        assert np.array_equal(r.frame(len(r) // 3)["clump_position"], a.frame(len(a) // 3)["clump_position"])
    assert not (tmp_path / "results.interrupted.h5").exists()


def test_a_checkpoint_of_another_config_is_set_aside_not_resumed(tmp_path, monkeypatch):
    original = Simulation.save_checkpoint
    calls = []

    def killing(self, path=None):
        original(self, path)
        calls.append(1)
        if len(calls) == 3:
            raise Killed("killed")

    monkeypatch.setattr(Simulation, "save_checkpoint", killing)
    with pytest.raises(Killed):
        lift(tmp_path)
    monkeypatch.setattr(Simulation, "save_checkpoint", original)
    _, result = lift(tmp_path, ["seed=8"])
    assert result["info"]["resumed_from"] is None
    assert (tmp_path / "checkpoint.stale.npz").exists() and not (tmp_path / "checkpoint.npz").exists()
