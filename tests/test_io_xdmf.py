"""The scene out of a results file, read back by independent readers: the XDMF sidecar by VTK's
XDMF reader (the one ParaView ships; meshio's XDMF reader takes neither HyperSlab data items nor
more than one temporal collection), the VTU/PVD export by meshio. Each is skipped, with the
reason, when its reader is not installed. Expected values come from the HDF5 file and from the
walls' closed-form geometry, not from warpdem's tessellation code."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from warpdem.cli import main
from warpdem.io.hdf5 import ResultsReader, ResultsWriter, StaticData
from warpdem.io.synthetic import write_synthetic_run


def _quat_matrix(q):
    x, y, z, w = np.asarray(q, np.float64)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _check_walls(walls: dict, static, pose):
    """walls: name -> (points (V,3), n_cells). The synthetic walls in closed form: base disc r 0.15
    at z 0; tube: cylinder r 0.08, height 0.3 about z, lifted by pose; floor: plane z = -0.001
    drawn as a square of half-size 0.2; ramp: the mesh's own vertices."""
    assert set(walls) == {"wall_0_base", "wall_1_tube", "wall_2_floor", "wall_3_ramp"}
    base, tube, floor, ramp = (walls[k] for k in ("wall_0_base", "wall_1_tube", "wall_2_floor", "wall_3_ramp"))
    r = np.hypot(base[0][:, 0], base[0][:, 1])
    np.testing.assert_allclose(base[0][:, 2], 0.0, atol=1e-12)
    assert r.max() == pytest.approx(0.15, rel=1e-12) and r.min() == pytest.approx(0.0, abs=1e-12)
    # the tube in its pose: a rigid motion of the reference cylinder
    p, q = pose[1, :3].astype(np.float64), pose[1, 3:].astype(np.float64)
    local = (tube[0] - p) @ _quat_matrix(q)          # R^T (x - p)
    np.testing.assert_allclose(np.hypot(local[:, 0], local[:, 1]), 0.08, rtol=1e-9)
    assert local[:, 2].min() == pytest.approx(0.0, abs=1e-9) and local[:, 2].max() == pytest.approx(0.3, rel=1e-9)
    assert tube[1] >= 2 * 16                          # a strip of triangles round the wall
    np.testing.assert_allclose(floor[0][:, 2], -0.001, atol=1e-12)
    assert floor[1] == 1 and np.ptp(floor[0][:, 0]) == pytest.approx(0.4, rel=1e-12)
    np.testing.assert_array_equal(ramp[0], static.walls[3]["vertices"])
    assert ramp[1] == 2


# ------------------------------------------------------------------------------ XDMF, VTK

def _vtk_read(xmf, t):
    xdmf2 = pytest.importorskip("vtkmodules.vtkIOXdmf2", reason="vtk (pip install vtk) is not installed: "
                                                                  "no independent XDMF reader")
    from vtkmodules.util.numpy_support import vtk_to_numpy

    r = xdmf2.vtkXdmfReader()
    r.SetFileName(str(xmf))
    r.UpdateInformation()
    r.UpdateTimeStep(t)
    out = r.GetOutputDataObject(0)

    def grid(o):
        pts = vtk_to_numpy(o.GetPoints().GetData()).astype(np.float64)
        pd = o.GetPointData()
        return pts, {pd.GetArrayName(j): vtk_to_numpy(pd.GetArray(j)) for j in range(pd.GetNumberOfArrays())}, \
            o.GetNumberOfCells()

    blocks = {out.GetMetaData(b).Get(out.NAME()): out.GetBlock(b) for b in range(out.GetNumberOfBlocks())}
    res = {k: grid(v) for k, v in blocks.items() if k != "walls"}
    if "walls" in blocks:
        w = blocks["walls"]
        res["walls"] = {}
        for b in range(w.GetNumberOfBlocks()):
            pts, _, n_cells = grid(w.GetBlock(b))
            res["walls"][w.GetMetaData(b).Get(w.NAME()).split("[")[0]] = (pts, n_cells)
    return res


def test_xdmf_scene_read_back_by_vtk(tmp_path):
    path = tmp_path / "results.h5"
    write_synthetic_run(path, n_clumps=20, n_frames=25, with_mesh=True)
    with ResultsReader(path) as r:
        static = r.static
        for i in (0, 20, 24):     # the tube is at rest at frame 0 and lifted later
            frame, t = r.frame(i), float(r.times[i])
            got = _vtk_read(path.with_suffix(".xmf"), t)
            pts, data, _ = got["spheres"]
            assert len(pts) == static.ns
            np.testing.assert_array_equal(pts, frame["sphere_position"])
            np.testing.assert_array_equal(data["radius"], static.sphere_radius.astype(np.float32))
            np.testing.assert_array_equal(data["clump_id"], static.sphere_clump)
            cpts, cdata, _ = got["clumps"]
            np.testing.assert_array_equal(cpts, frame["clump_position"])
            np.testing.assert_array_equal(cdata["velocity"], frame["clump_velocity"])
            np.testing.assert_array_equal(cdata["angular_velocity"], frame["clump_angular_velocity"])
            np.testing.assert_array_equal(cdata["active"], frame["active"])
            np.testing.assert_array_equal(cdata["type"], static.clump_type)
            _check_walls(got["walls"], static, frame["wall_pose"])
        assert frame["wall_pose"][1, 2] > 0.0         # the last frame checked had the tube lifted


def test_xdmf_spheres_carry_velocity_when_clumps_are_single_spheres(tmp_path):
    n = 12
    rng = np.random.default_rng(1)
    static = StaticData(sphere_radius=np.full(n, 0.01), sphere_clump=np.arange(n), sphere_offset=np.zeros((n, 3)),
                        clump_type=np.zeros(n, int), clump_mass=np.ones(n))
    frames = [dict(clump_position=rng.normal(size=(n, 3)), clump_orientation=np.tile([0, 0, 0, 1.0], (n, 1)),
                   clump_velocity=rng.normal(size=(n, 3)), clump_angular_velocity=rng.normal(size=(n, 3)),
                   active=(np.arange(n) < 5 + k).astype(np.uint8)) for k in range(3)]
    with ResultsWriter(tmp_path / "r.h5", config_yaml="", metadata={}, static=static) as w:
        for k, fr in enumerate(frames):
            w.write_frame(fr, time=0.5 * (k + 1), step=k)
    got = _vtk_read(tmp_path / "r.xmf", 1.0)
    pts, data, _ = got["spheres"]
    assert "walls" not in got
    np.testing.assert_array_equal(pts, frames[1]["clump_position"].astype(np.float32))
    np.testing.assert_array_equal(data["velocity"], frames[1]["clump_velocity"].astype(np.float32))
    np.testing.assert_array_equal(data["angular_velocity"], frames[1]["clump_angular_velocity"].astype(np.float32))
    np.testing.assert_array_equal(data["active"], frames[1]["active"])


# ------------------------------------------------------------------------------ VTU, meshio

def test_vtu_export_read_back_with_meshio(tmp_path, capsys):
    meshio = pytest.importorskip("meshio", reason="meshio (the test extra) is not installed: no VTU reader")
    path = tmp_path / "results.h5"
    write_synthetic_run(path, n_clumps=15, n_frames=20, with_mesh=True)
    out = tmp_path / "vtu"
    assert main(["view", str(path), "--export-vtu", str(out), "--every", "8"]) == 0
    assert "open" in capsys.readouterr().out
    entries = ET.parse(out / "results.pvd").getroot().findall("Collection/DataSet")
    with ResultsReader(path) as r:
        kept = [0, 8, 16, 19]                         # every 8th and the last
        assert [e.get("file") for e in entries] == [f"{p}_{i:06d}.vtu" for i in kept for p in ("spheres", "walls")]
        for i in kept:
            fr, st = r.frame(i), r.static
            assert float(entries[2 * kept.index(i)].get("timestep")) == r.times[i]
            m = meshio.read(out / f"spheres_{i:06d}.vtu")
            assert len(m.points) == st.ns
            np.testing.assert_array_equal(m.points, fr["sphere_position"])
            # each sphere's velocity, the rigid-body velocity of its clump at its centre
            c = st.sphere_clump
            v = fr["clump_velocity"][c].astype(np.float64)
            w = fr["clump_angular_velocity"][c].astype(np.float64)
            arm = fr["sphere_position"].astype(np.float64) - fr["clump_position"][c].astype(np.float64)
            expect = v + np.stack([w[:, 1] * arm[:, 2] - w[:, 2] * arm[:, 1], w[:, 2] * arm[:, 0] - w[:, 0] * arm[:, 2],
                                   w[:, 0] * arm[:, 1] - w[:, 1] * arm[:, 0]], axis=1)
            np.testing.assert_allclose(m.point_data["velocity"], expect, rtol=0, atol=1e-12)
            np.testing.assert_array_equal(m.point_data["active"], fr["active"][c])
            np.testing.assert_array_equal(m.point_data["radius"], st.sphere_radius)
            walls_mesh = meshio.read(out / f"walls_{i:06d}.vtu")
            wall_index = np.concatenate(walls_mesh.cell_data["wall_index"])
            pts = walls_mesh.points
            walls = {}
            for block, idx in zip(walls_mesh.cells, walls_mesh.cell_data["wall_index"]):
                for k in np.unique(idx):
                    used = np.unique(block.data[idx == k])
                    walls.setdefault(k, [np.zeros((0, 3)), 0])
                    walls[k][0] = np.concatenate([walls[k][0], pts[used]])
                    walls[k][1] += int((idx == k).sum())
            assert sorted(np.unique(wall_index)) == [0, 1, 2, 3]
            named = {f"wall_{k}_{st.walls[k]['name']}": (walls[k][0], walls[k][1]) for k in walls}
            _check_walls(named, st, fr["wall_pose"])


def test_export_vtu_bad_input_exits_2(tmp_path, capsys):
    path = tmp_path / "results.h5"
    write_synthetic_run(path, n_clumps=5, n_frames=2)
    assert main(["view", str(path), "--export-vtu", str(tmp_path / "o"), "--every", "0"]) == 2
    assert "--every = 0 is outside the allowed range [1, inf)" in capsys.readouterr().err
    (tmp_path / "afile").write_text("")
    assert main(["view", str(path), "--export-vtu", str(tmp_path / "afile")]) == 2
    assert "--export-vtu" in capsys.readouterr().err
    data = path.read_bytes()
    (tmp_path / "cut.h5").write_bytes(data[: len(data) // 2])     # a copy cut short
    assert main(["view", str(tmp_path / "cut.h5"), "--export-vtu", str(tmp_path / "o")]) == 2
    assert "cut.h5 is not a readable HDF5 file" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
