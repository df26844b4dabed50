"""Results files: round trip, validation, XDMF sidecar, crash safety under SIGKILL."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import numpy as np
import pytest

from warpdem.errors import ConfigError, SimulationDiverged
from warpdem.io.hdf5 import (ResultsReader, ResultsWriter, StaticData, write_pile_lines,
                             write_xdmf)
from warpdem.io.synthetic import synthetic_frame, synthetic_static, write_synthetic_run

F32_RTOL = 2e-7  # float32 storage of float64 input: relative rounding <= 2^-24 ~ 6e-8, margin x3
META = {"warpdem_version": "0.1.0", "git_revision": "abc", "seed": 7, "tags": ["a", "b"]}


def _quat_matrix(q):
    """Rotation matrices (n, 3, 3) from (x, y, z, w) quaternions: the textbook formula, float64."""
    x, y, z, w = (np.asarray(q, np.float64)[:, k] for k in range(4))
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)], -2)


def _write(path, static, n, **kw):
    with ResultsWriter(path, config_yaml="a: 1\nb: [2, 3]\n", metadata=META, static=static,
                       observable_names=("angle_of_repose",), **kw) as w:
        for i in range(n):
            frame, t, step, obs = synthetic_frame(static, i)
            w.write_frame(frame, time=t, step=step, observables=obs)


def test_round_trip_static_frames_config_metadata(tmp_path):
    static = synthetic_static(25, n_types=3, with_mesh=True)
    _write(tmp_path / "results.h5", static, 40)
    with ResultsReader(tmp_path / "results.h5") as r:
        assert r.complete and r.n_frames == 40
        assert r.config_yaml == "a: 1\nb: [2, 3]\n"
        assert r.metadata["seed"] == 7 and r.metadata["git_revision"] == "abc"
        assert r.metadata["tags"] == ["a", "b"]
        np.testing.assert_array_equal(r.static.sphere_clump, static.sphere_clump)
        np.testing.assert_array_equal(r.static.clump_type, static.clump_type)
        np.testing.assert_allclose(r.static.sphere_radius, static.sphere_radius, rtol=F32_RTOL)
        np.testing.assert_allclose(r.static.sphere_offset, static.sphere_offset, rtol=F32_RTOL, atol=1e-9)
        assert r.static.type_names == ["type0", "type1", "type2"]
        assert [w["kind"] for w in r.static.walls] == ["disc", "cylinder", "plane", "mesh"]
        assert r.static.walls[1]["motion"]["t_start"] == 0.15
        np.testing.assert_array_equal(r.static.walls[3]["triangles"], static.walls[3]["triangles"])
        for i in (0, 17, 39):
            frame, t, step, obs = synthetic_frame(static, i)
            got = r.frame(i)
            assert r.times[i] == t and r.steps[i] == step
            for key in ("clump_position", "clump_orientation", "clump_velocity",
                        "clump_angular_velocity", "sphere_position", "wall_pose"):
                np.testing.assert_array_equal(got[key], frame[key].astype(np.float32), err_msg=key)
            np.testing.assert_array_equal(got["active"], frame["active"])
            np.testing.assert_array_equal(got["clump_contacts"], frame["clump_contacts"])
            assert r.observables_at(i) == pytest.approx(obs, rel=1e-15)
        # angle_of_repose only reported once t > t_lift = 0.15 s (frame i has t = 0.01 (i + 1)).
        aor = r.observable("angle_of_repose")
        assert np.isnan(aor[:14]).all() and np.isfinite(aor[15:]).all()
        assert r.array("clump_position").shape == (40, 25, 3)


def test_missing_sphere_position_is_computed_from_clump_pose(tmp_path):
    static = synthetic_static(12)
    frame, t, step, _ = synthetic_frame(static, 3)
    del frame["sphere_position"], frame["active"]
    with ResultsWriter(tmp_path / "r.h5", config_yaml="", metadata={}, static=static) as w:
        w.write_frame(frame, time=t, step=step)
    R = _quat_matrix(frame["clump_orientation"])
    c = static.sphere_clump
    expected = frame["clump_position"][c] + np.einsum("nij,nj->ni", R[c], static.sphere_offset)
    with ResultsReader(tmp_path / "r.h5") as r:
        got = r.frame(0)["sphere_position"]
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-6 * np.abs(expected).max())
        np.testing.assert_array_equal(r.frame(0)["active"], np.ones(static.nc))


def test_nan_frame_is_refused_naming_array_and_index(tmp_path):
    static = synthetic_static(10)
    path = tmp_path / "r.h5"
    with ResultsWriter(path, config_yaml="", metadata={}, static=static) as w:
        f0, t0, s0, _ = synthetic_frame(static, 0)
        w.write_frame(f0, time=t0, step=s0)
        bad, t1, s1, _ = synthetic_frame(static, 1)
        bad["clump_velocity"] = bad["clump_velocity"].copy()
        bad["clump_velocity"][3, 1] = np.nan
        bad["clump_velocity"][5, 0] = np.inf
        with pytest.raises(SimulationDiverged, match=r"step 100 .*clump_velocity\[3, 1\] = .*nan.*2 non-finite"):
            w.write_frame(bad, time=t1, step=s1)
        with pytest.raises(SimulationDiverged, match=r"observables\['aor'\]"):
            w.write_frame(synthetic_frame(static, 1)[0], time=t1, step=s1, observables={"aor": np.inf})
        f1 = synthetic_frame(static, 1)[0]
        w.write_frame(f1, time=t1, step=s1)  # the writer is still usable after a refusal
    with ResultsReader(path) as r:
        assert r.n_frames == 2
        np.testing.assert_array_equal(r.frame(1)["clump_velocity"], f1["clump_velocity"].astype(np.float32))


def test_bad_frames_and_models_get_clear_errors(tmp_path):
    static = synthetic_static(10)
    frame, t, step, _ = synthetic_frame(static, 0)
    with ResultsWriter(tmp_path / "r.h5", config_yaml="", metadata={}, static=static) as w:
        with pytest.raises(ValueError, match=r"clump_position has shape \(9, 3\), expected \(10, 3\)"):
            w.write_frame({**frame, "clump_position": frame["clump_position"][:9]}, time=t, step=step)
        with pytest.raises(ValueError, match=r"missing required arrays \['clump_velocity'\]"):
            w.write_frame({k: v for k, v in frame.items() if k != "clump_velocity"}, time=t, step=step)
        with pytest.raises(ValueError, match=r"unknown frame arrays \['bogus'\]"):
            w.write_frame({**frame, "bogus": 1}, time=t, step=step)
        w.write_frame(frame, time=t, step=step)
        with pytest.raises(ValueError, match=r"must be greater than the previous"):
            w.write_frame(frame, time=t, step=step + 1)
        with pytest.raises(ValueError, match=r"observables \['late'\] were not declared"):
            w.write_frame(frame, time=t + 1, step=step + 1, observables={"late": 1.0})
    good = dict(sphere_radius=[0.01, 0.01], sphere_clump=[0, 0], sphere_offset=np.zeros((2, 3)),
                clump_type=[0], clump_mass=[1.0])
    with pytest.raises(ConfigError, match=r"sphere_radius\[1\] = -0.01 is outside the allowed range \(0, inf\)"):
        StaticData(**{**good, "sphere_radius": [0.01, -0.01]})
    with pytest.raises(ConfigError, match=r"sphere_clump\[1\] = 1 is outside the allowed range \[0, 0\]"):
        StaticData(**{**good, "sphere_clump": [0, 1]})
    with pytest.raises(ConfigError, match=r"clump_type\[0\] = 2 is outside the allowed range \[0, 0\]"):
        StaticData(**{**good, "clump_type": [2]})
    with pytest.raises(ConfigError, match=r"walls\[0\].kind = 'sphere' is not one of"):
        StaticData(**good, walls=[{"kind": "sphere"}])
    with pytest.raises(ConfigError, match=r"metadata key 'config' is reserved"):
        ResultsWriter(tmp_path / "x.h5", config_yaml="", metadata={"config": 1}, static=StaticData(**good))


def _check_xdmf(xmf: Path, n_frames: int, times=None):
    """Parse the sidecar, check every HDF reference exists with the declared dimensions."""
    root = ET.parse(xmf).getroot()
    assert root.tag == "Xdmf"
    collection = root.find("Domain/Grid")
    assert collection.get("CollectionType") == "Temporal"
    grids = collection.findall("Grid")
    assert len(grids) == n_frames
    with h5py.File(xmf.parent / grids[0].find("Geometry/DataItem/DataItem[@Format='HDF']").text.split(":")[0],
                   "r", swmr=True) as f:
        checked = 0
        for i, g in enumerate(grids):
            if times is not None:
                assert float(g.find("Time").get("Value")) == times[i]
            topo = g.find("Topology")
            assert topo.get("TopologyType") == "Polyvertex"
            n_points = int(topo.get("NumberOfElements"))
            for item in g.iter("DataItem"):
                if item.get("Format") != "HDF":
                    continue
                fname, dpath = item.text.strip().split(":")
                assert (xmf.parent / fname).exists()
                assert dpath in f, dpath
                declared = tuple(int(d) for d in item.get("Dimensions").split())
                assert f[dpath].shape == declared, (dpath, f[dpath].shape, declared)
                checked += 1
            slab = g.find("Geometry/DataItem")
            start, stride, count = np.array(slab.find("DataItem[@Format='XML']").text.split(), int).reshape(3, 3)
            assert tuple(start) == (i, 0, 0) and tuple(stride) == (1, 1, 1)
            assert tuple(count) == (1, n_points, 3)
            assert tuple(int(d) for d in slab.get("Dimensions").split()) == (n_points, 3)
            names = {a.get("Name") for a in g.findall("Attribute")}
            assert names == {"radius", "clump_id", "type"}
        assert checked == 4 * n_frames


def test_xdmf_sidecar_is_valid_and_matches_the_file(tmp_path):
    static = synthetic_static(15)
    _write(tmp_path / "results.h5", static, 6)
    with ResultsReader(tmp_path / "results.h5") as r:
        times = r.times.copy()
    _check_xdmf(tmp_path / "results.xmf", 6, times)
    # Regeneration from the file gives the same text.
    before = (tmp_path / "results.xmf").read_text()
    write_xdmf(tmp_path / "results.h5")
    assert (tmp_path / "results.xmf").read_text() == before


def test_pile_lines_round_trip(tmp_path):
    write_synthetic_run(tmp_path / "r.h5", n_clumps=8, n_frames=4, pile_lines=True)
    with ResultsReader(tmp_path / "r.h5") as r:
        lines = r.pile_lines()
        assert lines.shape == (2, 2, 3) and r.pile_lines_frame() == 3
        assert lines[0, 1, 2] == pytest.approx(0.1 * np.tan(np.radians(30)), rel=1e-15)
    with pytest.raises(ValueError, match=r"expected \(L, 2, 3\)"):
        write_pile_lines(tmp_path / "r.h5", np.zeros((2, 3)))


WRITER_SCRIPT = textwrap.dedent("""
    import sys
    from warpdem.io.hdf5 import ResultsWriter
    from warpdem.io.synthetic import synthetic_frame, synthetic_static
    static = synthetic_static(400)
    with ResultsWriter(sys.argv[1], config_yaml="crash: test", metadata={}, static=static,
                       observable_names=("angle_of_repose",), xdmf_interval_s=0.05) as w:
        i = 0
        while True:
            frame, t, step, obs = synthetic_frame(static, i)
            w.write_frame(frame, time=t, step=step, observables=obs)
            print(i, flush=True)
            i += 1
""")


@pytest.mark.parametrize("kill_after", [3, 40, 150])
def test_sigkill_mid_run_keeps_every_completed_frame(tmp_path, kill_after):
    path = tmp_path / "results.h5"
    proc = subprocess.Popen([sys.executable, "-c", WRITER_SCRIPT, str(path)], stdout=subprocess.PIPE,
                            text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"})
    try:
        deadline = time.monotonic() + 30
        completed = -1
        while completed < kill_after and time.monotonic() < deadline:
            line = proc.stdout.readline()
            if not line:
                break
            completed = int(line)
        if kill_after == 40:
            # A concurrent SWMR reader sees the frames written so far while the writer runs.
            with ResultsReader(path) as live:
                assert not live.complete and live.n_frames >= completed + 1
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(10)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert completed >= kill_after, f"writer printed only {completed + 1} frames"
    static = synthetic_static(400)
    with ResultsReader(path) as r:
        assert not r.complete
        # Every frame whose write_frame returned is there (the writer may have gone on for a few
        # more before the kill landed), and every frame read back is whole: no partial last frame.
        assert r.n_frames >= completed + 1
        for i in range(r.n_frames):
            frame, t, step, obs = synthetic_frame(static, i)
            got = r.frame(i)
            assert r.times[i] == t and r.steps[i] == step
            np.testing.assert_array_equal(got["sphere_position"], frame["sphere_position"].astype(np.float32))
            np.testing.assert_array_equal(got["clump_orientation"], frame["clump_orientation"].astype(np.float32))
            np.testing.assert_array_equal(got["active"], frame["active"])
    # The sidecar written during the run only refers to frames that exist.
    xmf = path.with_suffix(".xmf")
    n_in_sidecar = len(ET.parse(xmf).getroot().find("Domain/Grid").findall("Grid"))
    assert 1 <= n_in_sidecar <= r.n_frames
    write_xdmf(path)
    _check_xdmf(xmf, r.n_frames)


def test_io_imports_neither_viser_nor_warp():
    code = ("import sys, warpdem.io.hdf5, warpdem.io.synthetic; "
            "bad = [m for m in ('viser', 'warp') if m in sys.modules]; print(bad); sys.exit(bool(bad))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
