"""Live viewer (no browser): throttled pushes, what reaches the scene, pause / step / resume;
replay viewer and export through `warpdem view`."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

pytest.importorskip("viser")

from warpdem.io.synthetic import synthetic_frame, synthetic_static, write_synthetic_run  # noqa: E402
from warpdem.viewer import scene as sc  # noqa: E402


@pytest.fixture
def live():
    from warpdem.viewer.live import LiveViewer

    static = synthetic_static(24, n_types=2)
    v = LiveViewer(static, port=0, update_hz=10, verbose=False)
    yield v
    v.close()


def test_update_is_throttled_to_update_hz_and_pushes_the_frame(live):
    static = live.static
    frame, t, step, obs = synthetic_frame(static, 0)
    calls_start = time.monotonic()
    pushed = [live.update(frame, t, obs, step=step + k) for k in range(300)]
    elapsed = time.monotonic() - calls_start
    # 300 calls in `elapsed` seconds at 10 Hz allow at most 1 + 10 * elapsed pushes.
    assert 1 <= sum(pushed) <= 1 + int(10 * elapsed), (sum(pushed), elapsed)
    assert pushed[0]
    assert live.flush()
    for t_idx, handle in live.scene._spheres.items():
        idx = sc.type_sphere_indices(static)[t_idx]
        np.testing.assert_array_equal(handle.batched_positions, frame["sphere_position"][idx].astype(np.float32))
        active = frame["active"][static.sphere_clump[idx]].astype(bool)
        np.testing.assert_array_equal(handle.batched_scales > 0, active)
        np.testing.assert_array_equal(handle.batched_colors, np.tile(sc.type_colors(2)[t_idx], (idx.size, 1)))
    # After 1/update_hz the next call pushes again and the scene follows the new frame.
    time.sleep(0.11)
    frame9, t9, step9, obs9 = synthetic_frame(static, 9)
    assert live.update(frame9, t9, obs9, step=step9)
    assert live.flush()
    h0 = live.scene._spheres[0]
    idx0 = sc.type_sphere_indices(static)[0]
    np.testing.assert_array_equal(h0.batched_positions, frame9["sphere_position"][idx0].astype(np.float32))
    assert (h0.batched_scales > 0).all()  # all clumps active by frame 9
    assert live.gui_time.value == f"{t9:.5g}" and "kinetic_energy" in live.gui_obs.content
    assert live.steps_per_second > 0
    # Cylinder wall node follows its pose (not lifted yet at t = 0.1 s; lifted by frame 29).
    cyl = next(k for k, w in enumerate(static.walls) if w["kind"] == "cylinder")
    frame29, t29, step29, _ = synthetic_frame(static, 29)
    live.update(frame29, t29, step=step29, force=True)
    assert live.flush()
    np.testing.assert_allclose(live.scene._walls[cyl].position, frame29["wall_pose"][cyl, :3], atol=1e-12)
    assert live.scene._walls[cyl].position[2] > 0
    # Colour-by change re-colours the last frame (speed -> viridis).
    live.gui_color.value = "speed"
    colors, _ = sc.sphere_colors(static, live._last_frame, "speed")
    np.testing.assert_array_equal(h0.batched_colors, colors[idx0])


def test_pause_blocks_the_run_loop_and_step_lets_exactly_one_through(live):
    steps = []
    stop = threading.Event()

    # wait_if_paused returns False only when it timed out while paused: count real steps.
    def run_loop_counting():
        n = 0
        while not stop.is_set():
            if live.wait_if_paused(timeout=0.05):
                n += 1
                steps.append(n)
                time.sleep(0.001)

    def wait_until(pred, timeout=3.0):
        deadline = time.monotonic() + timeout
        while not pred() and time.monotonic() < deadline:
            time.sleep(0.01)
        return pred()

    th = threading.Thread(target=run_loop_counting, daemon=True)
    th.start()
    assert wait_until(lambda: len(steps) > 5)
    live.pause()
    time.sleep(0.1)  # let an in-flight step finish
    n_paused = len(steps)
    time.sleep(0.3)
    assert len(steps) == n_paused, "steps ran while paused"
    live.step_once()
    assert wait_until(lambda: len(steps) >= n_paused + 1)
    time.sleep(0.2)  # and no more than one
    assert len(steps) == n_paused + 1
    live.step_once()
    live.step_once()
    assert wait_until(lambda: len(steps) >= n_paused + 3)
    time.sleep(0.2)
    assert len(steps) == n_paused + 3
    assert live.gui_resume.disabled is False and live.gui_pause.disabled is True
    live.resume()
    assert wait_until(lambda: len(steps) > n_paused + 10)
    stop.set()
    th.join(2)
    live.step_once()  # ignored when not paused
    assert live._step_tokens == 0


def test_update_hz_is_range_checked():
    from warpdem.errors import ConfigError
    from warpdem.viewer.live import LiveViewer

    with pytest.raises(ConfigError, match=r"viewer.update_hz = 0: outside the allowed range; allowed: \(0.0, 1000.0\]"):
        LiveViewer(synthetic_static(3), port=0, update_hz=0, verbose=False)


def test_replay_viewer_slider_colouring_and_pile_lines(tmp_path):
    from warpdem.viewer.replay import ReplayViewer

    static = write_synthetic_run(tmp_path / "results.h5", n_clumps=20, n_frames=12, pile_lines=True)
    v = ReplayViewer(tmp_path / "results.h5", port=0, verbose=False)
    try:
        assert v.current == 0 and v.pile_frame == 11
        assert v.scene._pile.visible is False  # pile lines belong to the last frame
        v.gui_frame.value = 11
        assert v.current == 11 and v.scene._pile.visible is True
        assert v.gui_time.value == f"{0.12:.5g}"
        frame, *_ = synthetic_frame(static, 11)
        idx1 = sc.type_sphere_indices(static)[1]
        np.testing.assert_array_equal(v.scene._spheres[1].batched_positions,
                                      frame["sphere_position"][idx1].astype(np.float32))
        v.gui_color.value = "height"
        colors, _ = sc.sphere_colors(static, frame, "height")
        np.testing.assert_array_equal(v.scene._spheres[1].batched_colors, colors[idx1])
        # Play advances the frames in (scaled) sim time and wraps at the end.
        v.gui_frame.value = 0
        v.gui_speed.value = 0.2  # 0.2 sim-s per wall-s: 0.11 s of recording in ~0.55 s
        v.gui_playing.value = True
        seen = set()
        deadline = time.monotonic() + 3
        while time.monotonic() < deadline and len(seen) < 6:
            seen.add(v.current)
            time.sleep(0.02)
        v.gui_playing.value = False
        assert len(seen) >= 6, seen
    finally:
        v.close()


def test_cli_export_writes_a_viser_recording_and_a_self_contained_page(tmp_path, capsys):
    import msgspec
    import zstandard

    from warpdem.viewer.cli import main

    write_synthetic_run(tmp_path / "run" / "results.h5", n_clumps=10, n_frames=8)
    assert main([str(tmp_path / "run"), "--export", str(tmp_path / "out"), "--fps", "10"]) == 0
    assert "no Python needed" in capsys.readouterr().out
    raw = (tmp_path / "out" / "scene.viser").read_bytes()
    inner = zstandard.ZstdDecompressor().decompress(raw[8:], max_output_size=int.from_bytes(raw[:8], "little"))
    n = int.from_bytes(inner[:8], "little")
    rec = msgspec.msgpack.decode(inner[8:8 + n])
    # 8 frames at 10 fps: 7 sleeps between frames plus one after the last.
    assert rec["durationSeconds"] == pytest.approx(0.8, abs=1e-12)
    kinds = {m[1]["type"] for m in rec["messages"]}
    assert "BatchedMeshesMessage" in kinds and "MeshMessage" in kinds
    times = sorted({m[0] for m in rec["messages"]})
    assert len(times) == 8  # one batch of updates per frame
    html = (tmp_path / "out" / "index.html").read_text()
    assert "window.__VISER_EMBED_DATA__=" in html and "<script" in html
    assert 'src="http' not in html  # nothing fetched from elsewhere
    assert main([str(tmp_path / "missing.h5")]) == 2
    assert "no results file" in capsys.readouterr().err


class _FakeSim:
    """The part of warpdem.engine.simulation.Simulation the viewer uses, on synthetic frames."""

    def __init__(self):
        self.static = synthetic_static(12)
        self.step_count = 0
        self.frames_built = 0
        self.observables = {"angle_of_repose": 31.0}
        self.state = type("S", (), {"time": 0.0})()

    def static_data(self):
        return self.static

    def frame(self):
        self.frames_built += 1
        return synthetic_frame(self.static, self.step_count % 30)[0]

    def step(self, n):
        self.step_count += n
        self.state.time += 1e-5 * n


def test_simulation_viewer_adapter_throttles_frames_and_pauses_the_loop():
    from warpdem.viewer.simulation_viewer import SimulationViewer

    sim = _FakeSim()
    viewer = SimulationViewer(port=0, update_hz=10, verbose=False)
    try:
        assert viewer.steps_allowed(50) == 50  # not started yet
        pushes = 0
        for _ in range(200):  # the run loop of Simulation.run, without waiting
            sim.step(viewer.steps_allowed(50))
            pushes += viewer.update(sim)
        assert sim.step_count == 200 * 50
        assert pushes == sim.frames_built and 1 <= pushes <= 3  # frames built only when pushed
        viewer.live.pause()
        done = []
        th = threading.Thread(target=lambda: done.append(viewer.steps_allowed(50)), daemon=True)
        th.start()
        th.join(0.3)
        assert th.is_alive() and not done  # blocked while paused
        viewer.live.step_once()
        th.join(2)
        assert done == [1]  # a Step click lets exactly one solver step through
        viewer.live.resume()
        assert viewer.steps_allowed(50) == 50
    finally:
        viewer.close()
    with pytest.raises(ValueError, match="viewer.color_by = 'mass'"):
        SimulationViewer(color_by="mass")
