"""A clump's voxel-integrated mass properties are cached on disk between processes: the second
build reads them back bit for bit, with no integration; other inputs miss; a bad file is
ignored and replaced."""

import numpy as np
import pytest

from warpdem.diskcache import cache_dir
from warpdem.shapes import mass

# three overlapping spheres of a bent rod (not disjoint, so the voxel path)
CENTRES = np.array([[0.0, 0.0, 0.0], [0.003, 0.0, 0.0], [0.0055, 0.0015, 0.0]])
RADII = np.array([0.002, 0.002, 0.0015])


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("WARPDEM_CACHE_DIR", str(tmp_path))
    return tmp_path


def _same(a: mass.MassProperties, b: mass.MassProperties):
    for field in ("mass", "volume", "com", "inertia_tensor", "principal_moments", "principal_axes", "voxel_size"):
        assert np.array_equal(np.asarray(getattr(a, field)), np.asarray(getattr(b, field))), field


def test_the_second_build_reads_the_same_bits_without_integrating(cache, monkeypatch):
    fresh = mass.mass_properties(CENTRES, RADII, 1000.0, voxels_per_min_radius=6)
    assert fresh.method == "voxel" and cache_dir() == cache
    assert len(list(cache.rglob("*.json"))) == 1
    monkeypatch.setattr(mass, "_voxel_moments", lambda *a: pytest.fail("integrated again"))
    _same(mass.mass_properties(CENTRES, RADII, 1000.0, voxels_per_min_radius=6), fresh)
    # density is applied after the cache: another density reuses the same moments
    other = mass.mass_properties(CENTRES, RADII, 500.0, voxels_per_min_radius=6)
    assert other.mass == pytest.approx(0.5 * fresh.mass, rel=1e-15)


def test_other_inputs_miss_the_cache(cache):
    a = mass.mass_properties(CENTRES, RADII, 1000.0, voxels_per_min_radius=6)
    b = mass.mass_properties(CENTRES, RADII * 1.01, 1000.0, voxels_per_min_radius=6)
    c = mass.mass_properties(CENTRES, RADII, 1000.0, voxels_per_min_radius=7)
    assert len(list(cache.rglob("*.json"))) == 3
    assert b.volume > a.volume and c.voxel_size != a.voxel_size


def test_a_bad_cache_file_is_ignored_and_replaced(cache):
    fresh = mass.mass_properties(CENTRES, RADII, 1000.0, voxels_per_min_radius=6)
    (path,) = cache.rglob("*.json")
    for content in ("{truncated", '{"volume": 1.0}', '{"volume": 1, "first": [1, 2], "second": [], "origin": [], "h": 1}'):
        path.write_text(content)
        _same(mass.mass_properties(CENTRES, RADII, 1000.0, voxels_per_min_radius=6), fresh)
        assert '"first"' in path.read_text() and len(path.read_text()) > 100
