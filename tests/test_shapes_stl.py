"""Filling a closed STL with spheres."""

import math

import numpy as np
import pytest
from stl import mesh

from warpdem.errors import ConfigError
from warpdem.shapes.builders import _winding_numbers, from_stl

CUBE_V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float)
CUBE_F = np.array([[0, 3, 1], [1, 3, 2], [0, 4, 7], [0, 7, 3], [4, 5, 6], [4, 6, 7],
                   [5, 1, 2], [5, 2, 6], [2, 3, 6], [3, 7, 6], [0, 1, 5], [0, 5, 4]])
OCTA_V = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
OCTA_F = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])


def write_stl(path, vertices, faces):
    m = mesh.Mesh(np.zeros(len(faces), dtype=mesh.Mesh.dtype))
    m.vectors[:] = vertices[faces]
    m.save(str(path))
    return path


def test_cube_fill(tmp_path):
    p = write_stl(tmp_path / "cube.stl", CUBE_V * 10.0, CUBE_F)  # 10 mm cube, file in mm
    s = from_stl(p, 2e-3, scale=1e-3)
    # grid centred at 5 mm with 2 mm steps: centres at 3, 5, 7 mm on each axis fit (>= 2 mm in)
    assert s.n_spheres == 27
    np.testing.assert_allclose(np.unique(np.round(s.centers, 12)), [3e-3, 5e-3, 7e-3])
    assert s.geometry["mesh_volume"] == pytest.approx(1e-6, rel=1e-12)


def test_octahedron_fill_matches_analytic_inside_test(tmp_path):
    a = 10e-3
    p = write_stl(tmp_path / "octa.stl", OCTA_V * a, OCTA_F)
    r, step = 1e-3, 1e-3
    s = from_stl(p, r, spacing=step)
    # independent: a centre fits iff its distance to every face plane, (a - |x|-|y|-|z|)/sqrt(3), is >= r
    half = int(math.floor((a - r) / step + 1e-9))
    g = np.arange(-half, half + 1) * step
    grid = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    fits = (a - np.abs(grid).sum(axis=1)) / math.sqrt(3) >= r * (1 - 1e-9)
    assert s.n_spheres == int(fits.sum())
    got = {tuple(np.round(c / step).astype(int)) for c in s.centers}
    want = {tuple(np.round(c / step).astype(int)) for c in grid[fits]}
    assert got == want


def test_winding_number_inside_outside():
    tri = CUBE_V[CUBE_F]
    w = _winding_numbers(np.array([[0.5, 0.5, 0.5], [0.1, 0.9, 0.2], [1.5, 0.5, 0.5], [-0.2, -0.2, 2.0]]), tri)
    np.testing.assert_allclose(np.abs(w), [1, 1, 0, 0], atol=1e-9)


def test_open_mesh_and_misfits_are_refused(tmp_path):
    p = write_stl(tmp_path / "open.stl", CUBE_V * 10e-3, CUBE_F[:-1])
    with pytest.raises(ConfigError, match="not a closed surface"):
        from_stl(p, 1e-3)
    q = write_stl(tmp_path / "cube.stl", CUBE_V * 10e-3, CUBE_F)
    with pytest.raises(ConfigError, match="sphere_radius"):
        from_stl(q, 6e-3)
    with pytest.raises(ConfigError, match="spacing"):
        from_stl(q, 1e-3, spacing=3e-3)
    with pytest.raises(ConfigError, match="missing.stl'?: no such file"):
        from_stl(tmp_path / "missing.stl", 1e-3)
    (tmp_path / "junk.stl").write_text("solid x\n  facet normal a b c\n")
    with pytest.raises(ConfigError, match="not a readable STL"):
        from_stl(tmp_path / "junk.stl", 1e-3)
