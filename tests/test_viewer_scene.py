"""Scene building without a browser: instances, radii, colours, wall geometry and poses."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from warpdem.io.synthetic import synthetic_frame, synthetic_static
from warpdem.viewer import scene as sc

SPEED_RTOL = 1e-5  # speeds are computed in float32 for colouring (eps 6e-8, a few operations)
GEOM_ATOL = 1e-6  # [m] float32 vertex rounding at ~0.3 m scale is ~3e-8; margin for trig


def _reference_sphere_speed(static, frame):
    """|v + w x r| per sphere, by explicit loops (independent of the vectorised code)."""
    out = np.zeros(static.ns)
    for s in range(static.ns):
        c = static.sphere_clump[s]
        r = np.asarray(frame["sphere_position"][s], float) - frame["clump_position"][c]
        w = frame["clump_angular_velocity"][c]
        v = frame["clump_velocity"][c] + np.array([w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2],
                                                   w[0] * r[1] - w[1] * r[0]])
        out[s] = np.sqrt(v @ v)
    return out


def test_unit_icosphere_is_a_closed_outward_unit_sphere():
    v, f = sc.unit_icosphere(2)
    assert v.shape == (162, 3) and f.shape == (320, 3)
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), 1.0, atol=1e-6)
    tri = v[f].astype(np.float64)
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    assert (np.einsum("ij,ij->i", normals, tri.mean(1)) > 0).all()  # outward winding
    edges = {tuple(sorted(e)) for t in f for e in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))}
    assert len(v) - len(edges) + len(f) == 2  # Euler characteristic of a closed sphere


def test_batches_per_type_have_the_right_instances_radii_and_colours():
    static = synthetic_static(30, n_types=3)
    frame, *_ = synthetic_frame(static, 0)  # frame 0: only the first 6 of 30 clumps are active
    batches = sc.sphere_batches(static, frame, "type")
    assert [b.type_index for b in batches] == [0, 1, 2]
    palette = sc.type_colors(3)
    for b in batches:
        expected = [s for s in range(static.ns) if static.clump_type[static.sphere_clump[s]] == b.type_index]
        np.testing.assert_array_equal(b.sphere_index, expected)
        assert b.n_instances == len(expected)
        active = frame["active"][static.sphere_clump[expected]].astype(bool)
        assert b.n_visible == active.sum()
        np.testing.assert_allclose(b.scales[active], static.sphere_radius[expected][active], rtol=1e-7)
        assert (b.scales[~active] == 0).all()
        np.testing.assert_array_equal(b.colors, np.tile(palette[b.type_index], (len(expected), 1)))
        np.testing.assert_allclose(b.positions, frame["sphere_position"][expected], rtol=1e-7, atol=1e-9)
    assert sum(b.n_instances for b in batches) == static.ns
    assert len({tuple(c) for c in palette}) == 3  # distinct colours


def test_speed_height_and_contacts_colouring():
    static = synthetic_static(20)
    frame, *_ = synthetic_frame(static, 9)  # all active
    speed = sc.sphere_values(static, frame, "speed")
    np.testing.assert_allclose(speed, _reference_sphere_speed(static, frame), rtol=SPEED_RTOL)
    colors, (lo, hi) = sc.sphere_colors(static, frame, "speed")
    assert lo == 0.0 and hi == pytest.approx(float(speed.max()), rel=1e-7)
    np.testing.assert_array_equal(colors[np.argmax(speed)], [253, 231, 37])  # top of viridis
    colors, (lo, hi) = sc.sphere_colors(static, frame, "height")
    z = frame["sphere_position"][:, 2]
    assert (lo, hi) == (float(z.min()), float(z.max()))
    np.testing.assert_array_equal(colors[np.argmin(z)], [68, 1, 84])
    np.testing.assert_array_equal(colors[np.argmax(z)], [253, 231, 37])
    colors, (lo, hi) = sc.sphere_colors(static, frame, "contacts", value_range=(0, 4))
    k = frame["clump_contacts"][static.sphere_clump]
    np.testing.assert_array_equal(colors[k == 0], np.tile([68, 1, 84], ((k == 0).sum(), 1)))
    np.testing.assert_array_equal(colors[k == 4], np.tile([253, 231, 37], ((k == 4).sum(), 1)))
    # Middle of the range: viridis' middle stop exactly.
    np.testing.assert_array_equal(sc.colormap(np.array([2.0]), 0, 4)[0], [33, 144, 141])
    no_contacts = {k: v for k, v in frame.items() if k != "clump_contacts"}
    with pytest.raises(ValueError, match="needs per-clump contact counts"):
        sc.sphere_colors(static, no_contacts, "contacts")
    with pytest.raises(ValueError, match=r"color_by = 'mass' is not one of"):
        sc.sphere_colors(static, frame, "mass")


def test_wall_meshes_match_their_geometry():
    disc = sc.wall_mesh(0, dict(kind="disc", origin=[0.1, 0, 0.2], normal=[0, 0, 1], radius=0.15))
    d = disc.vertices.astype(float) - [0.1, 0, 0.2]
    np.testing.assert_allclose(d[:, 2], 0, atol=GEOM_ATOL)
    assert np.linalg.norm(d, axis=1).max() == pytest.approx(0.15, abs=GEOM_ATOL)
    cyl = sc.wall_mesh(1, dict(kind="cylinder", origin=[0, 0, 0], normal=[0, 0, 1], radius=0.08, height=0.3))
    np.testing.assert_allclose(np.hypot(cyl.vertices[:, 0], cyl.vertices[:, 1]), 0.08, atol=GEOM_ATOL)
    z = cyl.vertices[:, 2].astype(float)
    assert np.all((np.abs(z) < GEOM_ATOL) | (np.abs(z - 0.3) < GEOM_ATOL)) and np.ptp(z) == pytest.approx(0.3, abs=GEOM_ATOL)
    assert cyl.faces.max() == len(cyl.vertices) - 1
    # A tilted cylinder: every vertex at radius 0.05 from the axis (0, 1, 1)/sqrt 2 through the origin.
    axis = np.array([0, 1, 1]) / np.sqrt(2)
    tilt = sc.wall_mesh(2, dict(kind="cylinder", origin=[0, 0, 0], normal=list(axis), radius=0.05, height=0.1))
    p = tilt.vertices.astype(float)
    radial = p - np.outer(p @ axis, axis)
    np.testing.assert_allclose(np.linalg.norm(radial, axis=1), 0.05, atol=GEOM_ATOL)
    rect = sc.wall_mesh(3, dict(kind="rectangle", origin=[0, 0, 0], normal=[0, 0, 1], axis_u=[1, 0, 0],
                                half_extent=[0.2, 0.1]))
    np.testing.assert_allclose(sorted(map(tuple, np.abs(rect.vertices[:, :2]))), [(0.2, 0.1)] * 4, atol=GEOM_ATOL)
    plane = sc.wall_mesh(4, dict(kind="plane", origin=[0, 0, -0.01], normal=[0, 0, 1], draw_half_size=0.3))
    np.testing.assert_allclose(np.abs(plane.vertices[:, :2]).max(0), [0.3, 0.3], atol=GEOM_ATOL)
    static = synthetic_static(5, with_mesh=True)
    meshes = sc.wall_meshes(static)
    assert [m.kind for m in meshes] == ["disc", "cylinder", "plane", "mesh"]
    np.testing.assert_array_equal(meshes[3].faces, static.walls[3]["triangles"])


def test_wall_pose_transforms():
    verts = np.array([[0.0, 1.0, 0.0], [0.08, 0.0, 0.0]])
    lifted = sc.apply_pose(verts, [0, 0, 0.05, 0, 0, 0, 1])
    np.testing.assert_allclose(lifted, verts + [0, 0, 0.05], atol=1e-15)
    s = np.sin(np.pi / 4)
    turned = sc.apply_pose(verts, [1, 0, 0, s, 0, 0, s])  # +90 deg about x, then +1 in x
    np.testing.assert_allclose(turned, [[1, 0, 1], [1.08, 0, 0]], atol=1e-15)
    position, wxyz = sc.pose_to_viser([1, 2, 3, 0.1, 0.2, 0.3, 0.9])
    np.testing.assert_array_equal(position, [1, 2, 3])
    np.testing.assert_array_equal(wxyz, [0.9, 0.1, 0.2, 0.3])


def test_viewer_is_optional_nothing_of_viser_is_imported_without_it():
    import importlib.util

    modules = ["warpdem.io.hdf5", "warpdem.io.synthetic", "warpdem.viewer", "warpdem.viewer.scene",
               "warpdem.viewer.cli", "warpdem.viewer.simulation_viewer", "warpdem.cli"]
    # The engine and the app exist once their issues land; they must not pull viser in either.
    modules += [m for m in ("warpdem.engine", "warpdem.app") if importlib.util.find_spec(m) is not None]
    code = (f"import importlib, sys\nfor m in {modules!r}: importlib.import_module(m)\n"
            "bad = sorted(m for m in sys.modules if m == 'viser' or m.startswith('viser.'))\n"
            "print(bad)\nsys.exit(1 if bad else 0)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, f"viser imported by {modules}: {out.stdout}{out.stderr}"


def test_colormap_table_matches_exact_viridis_interpolation():
    values = np.random.default_rng(3).uniform(-0.5, 2.5, 5000)
    s = np.clip(values / 2.0, 0, 1) * (len(sc._VIRIDIS) - 1)
    exact = np.stack([np.interp(s, np.arange(len(sc._VIRIDIS)), sc._VIRIDIS[:, k]) for k in range(3)], 1)
    # Half a table step is 1/2048 of the range; the largest stop-to-stop jump is ~80 per 1/8 of the
    # range, so the table is within 80 * 8 / 2048 + 0.5 (rounding) < 1 colour unit of exact.
    assert np.abs(sc.colormap(values, 0.0, 2.0).astype(float) - exact).max() <= 1.0
