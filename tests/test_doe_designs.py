"""Designs and factor spaces: shapes, balance/orthogonality, the study's paths, config errors."""

import numpy as np
import pytest

from warpdem.doe import designs as d
from warpdem.doe.factors import Factor, FactorSpace, format_value
from warpdem.errors import ConfigError

EXACT = 1e-12  # coded matrices are small integers or exact binary fractions


def test_plackett_burman_study_design_is_orthogonal_and_balanced():
    m = d.plackett_burman(14, center=1)
    assert m.shape == (21, 14)  # the study: 20 runs + 1 centre run
    f = m[:20]
    assert set(np.unique(f)) == {-1.0, 1.0}
    np.testing.assert_allclose(f.sum(axis=0), 0.0, atol=EXACT)      # each column balanced
    np.testing.assert_allclose(f.T @ f, 20.0 * np.eye(14), atol=EXACT)  # columns orthogonal
    np.testing.assert_array_equal(m[20], np.zeros(14))


def test_plackett_burman_default_runs_and_errors():
    assert d.plackett_burman(14).shape[0] == 20
    assert d.plackett_burman(7).shape[0] == 12
    with pytest.raises(ConfigError, match="runs = 18"):
        d.plackett_burman(5, runs=18)
    with pytest.raises(ConfigError, match="too few"):
        d.plackett_burman(14, runs=12)


def test_box_behnken_four_factors_five_centre_points():
    m = d.box_behnken(4, center=5)
    assert m.shape == (29, 4)
    assert int(np.sum(np.all(m == 0, axis=1))) == 5
    edge = m[np.any(m != 0, axis=1)]
    # every non-centre run sets exactly two factors to +-1
    np.testing.assert_array_equal(np.sum(edge != 0, axis=1), 2)
    assert d.box_behnken(4, center=0).shape == (24, 4)


def test_central_composite_and_factorials():
    ccd = d.central_composite(3, center=(2, 2), alpha="rotatable", face="ccc")
    axial = ccd[np.sum(ccd != 0, axis=1) == 1]
    np.testing.assert_allclose(np.abs(axial[axial != 0]), 8 ** 0.25, rtol=1e-12)  # rotatable alpha
    ff = d.full_factorial([3, 2])
    assert ff.shape == (6, 2) and set(ff[:, 0]) == {-1.0, 0.0, 1.0}
    half = d.fractional_factorial("a b c abc")
    np.testing.assert_allclose(half[:, 3], half[:, 0] * half[:, 1] * half[:, 2], atol=EXACT)
    assert d.two_level_factorial(3).shape == (8, 3)


def test_latin_hypercube_one_point_per_stratum():
    n = 16
    m = d.latin_hypercube(3, n, seed=7)
    assert m.min() >= -1 and m.max() <= 1
    strata = np.floor((m + 1) / 2 * n).astype(int)
    for col in strata.T:
        assert sorted(col) == list(range(n))
    np.testing.assert_array_equal(m, d.latin_hypercube(3, n, seed=7))  # seeded


def test_equal_increment_path_reproduces_study_steps():
    # the study's six steps from (0.30, 0.30, 0.05, 0.00) to (0.60, 0.80, 0.30, 0.30); step 3 is
    # (0.42, 0.50, 0.15, 0.12)
    p = d.equal_increment_path([0.30, 0.30, 0.05, 0.00], [0.60, 0.80, 0.30, 0.30], 6)
    np.testing.assert_allclose(p[2], [0.42, 0.50, 0.15, 0.12], atol=1e-12)
    np.testing.assert_allclose(np.diff(p, axis=0), np.diff(p, axis=0)[:1].repeat(5, 0), atol=1e-12)


def test_steepest_path_moves_largest_factor_by_step():
    p = d.steepest_path([2.0, -1.0, 0.5], n_steps=3, step=0.5)
    np.testing.assert_allclose(p[0], [0.5, -0.25, 0.125], atol=EXACT)
    np.testing.assert_allclose(p[2], 3 * p[0], atol=EXACT)
    np.testing.assert_allclose(d.steepest_path([2.0, -1.0], 1, direction=-1)[0], [-1.0, 0.5], atol=EXACT)
    start, end = d.ascent_endpoints([1.0, -2.0], [0.1, 0.2], [0.5, 0.9])
    np.testing.assert_array_equal(start, [0.1, 0.9])
    np.testing.assert_array_equal(end, [0.5, 0.2])


def test_make_design_dispatch_and_errors():
    assert d.make_design({"type": "box-behnken", "center": 3}, 3).shape == (15, 3)
    assert d.make_design({"type": "points", "coded": [[0, 0], [1, -1]], "replicates": 2}, 2).shape == (4, 2)
    with pytest.raises(ConfigError, match="design.type = 'taguchi'"):
        d.make_design({"type": "taguchi"}, 3)
    with pytest.raises(ConfigError, match=r"\['alpha'\] do not apply to box-behnken"):
        d.make_design({"type": "box-behnken", "alpha": "r"}, 3)


def test_factor_space_coded_real_round_trip_and_overrides():
    fs = FactorSpace.from_config([
        {"name": "x3", "path": "interaction.stem_stem.static_friction", "low": 0.3, "high": 0.6},
        {"name": "x2", "path": "material.leaf.shear_modulus", "low": 6e6, "high": 5e8},
    ])
    real = fs.to_real([[-1, 1], [0, 0]])
    np.testing.assert_allclose(real, [[0.3, 5e8], [0.45, 2.53e8]], rtol=1e-12)
    np.testing.assert_allclose(fs.to_coded(real), [[-1, 1], [0, 0]], atol=1e-12)
    assert fs.overrides(real[1]) == ["interaction.stem_stem.static_friction=0.45",
                                     "material.leaf.shear_modulus=253000000.0"]
    assert format_value(-0.0) == "0.0" and format_value(2) == "2.0"


@pytest.mark.parametrize("item, match", [
    ({"name": "x1", "path": "a.b", "low": 1.0, "high": 1.0}, "high = 1.0 must be greater than low = 1.0"),
    ({"name": "x1", "path": "a..b", "low": 0, "high": 1}, "path = 'a..b'"),
    ({"name": "x1", "path": "a.b", "low": "lo", "high": 1}, "low = 'lo' is not a number"),
    ({"name": "x1", "path": "a.b", "low": 0}, "lacks high"),
])
def test_factor_errors_name_field_and_value(item, match):
    with pytest.raises(ConfigError, match=match):
        FactorSpace.from_config([item])


def test_duplicate_factor_paths_rejected():
    with pytest.raises(ConfigError, match="path 'a.b' appears more than once"):
        FactorSpace([Factor("x1", "a.b", 0, 1), Factor("x2", "a.b", 0, 1)])
