"""Clump builders: rods, leaf rafts, spheres, the study's four types."""

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from warpdem.errors import ConfigError
from warpdem.shapes.builders import (
    DEFAULT_LEAF_THICKNESS,
    STUDY_TYPES,
    ClumpShape,
    covered_planform_area,
    leaf,
    rod,
    sphere,
    study_shape,
)

GEOM_ATOL = 1e-12             # [m] exact construction, round-off only
PLANFORM_AREA_RTOL = 0.03     # covered planform area vs the requested leaf area
RASTER_RTOL = 1e-3            # covered_planform_area vs a closed form
MC_AREA_RTOL = 5e-3           # covered_planform_area vs a Monte-Carlo estimate (1-sigma ~1e-3)


def monte_carlo_disc_union_area(xy, r, n, seed):
    rng = np.random.default_rng(seed)
    lo = xy.min(axis=0) - r
    hi = xy.max(axis=0) + r
    p = lo + (hi - lo) * rng.random((n, 2))
    dist, _ = cKDTree(xy).query(p)
    return float(np.prod(hi - lo)) * np.mean(dist <= r)


def test_sphere():
    s = sphere(4e-3)
    assert s.n_spheres == 1 and s.radii[0] == 2e-3
    np.testing.assert_array_equal(s.centers, np.zeros((1, 3)))


@pytest.mark.parametrize("length, diameter, expected_n", [
    (30e-3, 7e-3, 8),   # (30 - 7) / 3.5 = 6.57 steps -> 7 steps
    (15e-3, 5e-3, 5),   # (15 - 5) / 2.5 = 4 steps exactly
    (5e-3, 5e-3, 1),    # a sphere
])
def test_rod_envelope_and_default_count(length, diameter, expected_n):
    s = rod(length, diameter)
    assert s.kind == "rod"
    assert s.n_spheres == expected_n
    np.testing.assert_allclose(s.radii, diameter / 2)
    x = s.centers[:, 0]
    assert (x + s.radii).max() == pytest.approx(length / 2, abs=GEOM_ATOL)
    assert (x - s.radii).min() == pytest.approx(-length / 2, abs=GEOM_ATOL)
    np.testing.assert_allclose(s.centers[:, 1:], 0.0)
    if expected_n > 1:
        steps = np.diff(x)
        np.testing.assert_allclose(steps, steps[0], atol=GEOM_ATOL)
        assert steps[0] <= diameter * (1 - 0.5) + GEOM_ATOL
    np.testing.assert_allclose(s.half_extents, [length / 2, diameter / 2, diameter / 2], atol=GEOM_ATOL)


def test_rod_resolution_by_count_and_spacing():
    a = rod(30e-3, 7e-3, spheres=12)
    assert a.n_spheres == 12
    assert a.geometry["spacing"] == pytest.approx(23e-3 / 11)
    b = rod(30e-3, 7e-3, spacing=1e-3)
    assert b.n_spheres == 24  # 23 steps of exactly 1 mm
    c = rod(30e-3, 7e-3, spacing=1.1e-3)
    assert c.geometry["spacing"] <= 1.1e-3 and c.n_spheres == 22
    assert rod(30e-3, 7e-3, overlap=0.8).n_spheres > rod(30e-3, 7e-3).n_spheres


@pytest.mark.parametrize("kwargs, field", [
    (dict(length=3e-3, diameter=7e-3), "length"),
    (dict(length=30e-3, diameter=0.0), "diameter"),
    (dict(length=30e-3, diameter=7e-3, spheres=3), "spheres"),     # 11.5 mm gaps > d
    (dict(length=30e-3, diameter=7e-3, spheres=1), "spheres"),
    (dict(length=30e-3, diameter=7e-3, spheres=2.5), "spheres"),
    (dict(length=30e-3, diameter=7e-3, spacing=8e-3), "spacing"),
    (dict(length=30e-3, diameter=7e-3, overlap=1.0), "overlap"),
    (dict(length=30e-3, diameter=7e-3, spheres=4, spacing=1e-3), "spacing"),
])
def test_rod_bad_input(kwargs, field):
    with pytest.raises(ConfigError, match=field):
        rod(**kwargs)


def test_covered_planform_area_closed_forms():
    r = 1e-3
    assert covered_planform_area([[0.0, 0.0]], r) == pytest.approx(math.pi * r * r, rel=RASTER_RTOL)
    d = 1.2e-3  # two discs: union = 2 pi r^2 - lens
    lens = 2 * r * r * math.acos(d / (2 * r)) - 0.5 * d * math.sqrt(4 * r * r - d * d)
    got = covered_planform_area([[0.0, 0.0], [d, 0.0]], r)
    assert got == pytest.approx(2 * math.pi * r * r - lens, rel=RASTER_RTOL)


@pytest.mark.parametrize("area, planform", [(2.40e-4, "ellipse"), (1.5e-4, "ellipse"),
                                            (1.5e-4, "rectangle")])
def test_leaf_planform_area_and_symmetry(area, planform):
    s = leaf(area, planform=planform)
    r = DEFAULT_LEAF_THICKNESS / 2
    assert s.kind == "leaf"
    np.testing.assert_allclose(s.radii, r)
    np.testing.assert_allclose(s.centers[:, 2], 0.0)
    xy = s.centers[:, :2]
    mc = monte_carlo_disc_union_area(xy, r, 400_000, seed=3)
    assert s.geometry["covered_area"] == pytest.approx(mc, rel=MC_AREA_RTOL)
    assert mc == pytest.approx(area, rel=PLANFORM_AREA_RTOL)
    # mirror symmetry in x and y: each reflected centre is a centre
    tree = cKDTree(xy)
    for flip in ([-1, 1], [1, -1]):
        dist, _ = tree.query(xy * flip)
        assert dist.max() < GEOM_ATOL
    # oblong along x with roughly the requested aspect
    ext = s.half_extents
    assert ext[0] / ext[1] == pytest.approx(1.5, rel=0.15)
    assert ext[2] == pytest.approx(r)


def test_leaf_default_grid_has_no_holes():
    s = leaf(2.40e-4)
    r = DEFAULT_LEAF_THICKNESS / 2
    xy = s.centers[:, :2]
    a, b = s.geometry["semi_axes"]
    # probe the planform shrunk by one radius: every point must be under some disc
    g = np.stack(np.meshgrid(np.linspace(-a, a, 301), np.linspace(-b, b, 201), indexing="ij"), -1).reshape(-1, 2)
    inner = g[(g[:, 0] / (a - 2 * r)) ** 2 + (g[:, 1] / (b - 2 * r)) ** 2 <= 1]
    dist, _ = cKDTree(xy).query(inner)
    assert dist.max() <= r
    # at touching spacing (ratio 1) the hexagonal grid does leave holes: the probe sees them
    coarse = leaf(2.40e-4, spacing_ratio=1.0)
    dist, _ = cKDTree(coarse.centers[:, :2]).query(inner)
    assert dist.max() > r


def test_leaf_resolution_scales_sphere_count():
    counts = [leaf(1.5e-4, spacing_ratio=q).n_spheres for q in (0.8, 0.4)]
    # count ~ 1 / spacing^2: halving the spacing gives about 4x the spheres
    assert counts[1] / counts[0] == pytest.approx(4.0, rel=0.2)


@pytest.mark.parametrize("kwargs, field", [
    (dict(area=0.0), "area"),
    (dict(area=1.5e-4, thickness=-1e-3), "thickness"),
    (dict(area=1.5e-4, thickness=12e-3), "thickness"),
    (dict(area=1.5e-4, aspect=0.5), "aspect"),
    (dict(area=1.5e-4, spacing_ratio=1.2), "spacing_ratio"),
    (dict(area=1.5e-4, planform="heart"), "planform"),
])
def test_leaf_bad_input(kwargs, field):
    with pytest.raises(ConfigError, match=field):
        leaf(**kwargs)


def test_study_shapes():
    assert set(STUDY_TYPES) == {"long_stem", "short_stem", "broken_leaf", "fine_leaf"}
    assert sum(t.mass_share for t in STUDY_TYPES.values()) == pytest.approx(1.0, abs=1e-9)
    ls = study_shape("long_stem")
    assert ls.geometry["length"] == 30e-3 and ls.geometry["diameter"] == 7e-3 and ls.n_spheres == 8
    ss = study_shape("short_stem")
    assert ss.geometry["length"] == 15e-3 and ss.geometry["diameter"] == 5e-3 and ss.n_spheres == 5
    bl = study_shape("broken_leaf")
    assert bl.geometry["covered_area"] == pytest.approx(2.40e-4, rel=PLANFORM_AREA_RTOL)
    fl = study_shape("fine_leaf")
    assert fl.geometry["covered_area"] == pytest.approx(1.5e-4, rel=PLANFORM_AREA_RTOL)
    assert study_shape("long_stem", resolution=2.0).n_spheres == 15  # spacing halved: 14 steps
    assert study_shape("fine_leaf", resolution=1.5).n_spheres > fl.n_spheres
    with pytest.raises(ConfigError, match="study type"):
        study_shape("root")
    with pytest.raises(ConfigError, match="resolution"):
        study_shape("long_stem", resolution=0.4)
    with pytest.raises(ConfigError, match="resolution"):
        study_shape("broken_leaf", resolution=0.7)


def test_clump_shape_is_read_only_and_validated():
    s = rod(15e-3, 5e-3)
    with pytest.raises(ValueError):
        s.centers[0, 0] = 1.0
    with pytest.raises(ConfigError, match="centers"):
        ClumpShape(name="bad", kind="rod", centers=np.zeros((2, 3)), radii=np.ones(3))
