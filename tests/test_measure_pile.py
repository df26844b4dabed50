import json
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from warpdem.errors import ConfigError
from warpdem.measure.pile import (PROFILE_OBSERVABLES, measure_pile, pile_observables, profile_heights,
                                  synthetic_cone_pile)

H = 0.1          # m, pile height
RAD = 0.0025     # m, mean sphere radius (5 mm particles, 10 % CV, roughness 0.3 radius)
CONE_TOL_DEG = 0.3      # issue 7's bar for a cone of known angle with noise
FRUSTUM_TOL_DEG = 1.0   # fewer surface points between 0.2 and 0.8 of a lower pile
HALF_TOL_DEG = 1.0


@pytest.mark.parametrize("angle", [30.0, 40.0, 45.0])
@pytest.mark.parametrize("seed", [0, 1])
def test_cone_angle_recovered(angle, seed):
    c, r = synthetic_cone_pile(angle, H, RAD, seed=seed)
    m = measure_pile(c, r)
    assert m.n_valid_sectors == 16
    assert m.angle_deg == pytest.approx(angle, abs=CONE_TOL_DEG)
    assert 0 < m.angle_sd_deg < 2.0
    # pile height: the top sphere surface lies within a couple of radii of the apex
    assert m.height == pytest.approx(H, abs=2 * RAD)


def test_wedge_sectors_and_radial_bins_also_work():
    c, r = synthetic_cone_pile(40.0, H, RAD, seed=3)
    # wedges have fewer surface candidates near the apex, which biases the slope by a few tenths
    assert measure_pile(c, r, sector_shape="wedge", n_sectors=8).angle_deg == pytest.approx(40.0, abs=1.0)
    assert measure_pile(c, r, profile="radial_bins").angle_deg == pytest.approx(40.0, abs=1.0)
    assert measure_pile(c, r, fit="ols").angle_deg == pytest.approx(40.0, abs=1.0)


@pytest.mark.parametrize("seed", [0, 1])
def test_truncated_cone(seed):
    c, r = synthetic_cone_pile(40.0, H, RAD, top_height=0.06, seed=seed)
    m = measure_pile(c, r)
    assert m.height == pytest.approx(0.06, abs=2 * RAD)
    assert m.angle_deg == pytest.approx(40.0, abs=FRUSTUM_TOL_DEG)


def test_asymmetric_pile_sector_angles_differ():
    c, r = synthetic_cone_pile(35.0, H, RAD, angle2_deg=45.0, seed=0)
    for axis in ((0.0, 0.0), "apex"):
        m = measure_pile(c, r, axis=axis)
        cos_mid = np.cos(m.sector_phi)
        right, left = cos_mid > 0.5, cos_mid < -0.5      # strips well inside one half
        np.testing.assert_allclose(m.sector_angle_deg[right], 35.0, atol=HALF_TOL_DEG)
        np.testing.assert_allclose(m.sector_angle_deg[left], 45.0, atol=HALF_TOL_DEG)
    # the mass centre shifts toward the flatter, wider half
    m = measure_pile(c, r, axis="mass")
    assert m.axis_xy[0] > 5 * RAD
    assert np.nanmean(m.sector_angle_deg[np.cos(m.sector_phi) < -0.5]) - \
        np.nanmean(m.sector_angle_deg[np.cos(m.sector_phi) > 0.5]) > 5.0


def test_base_radius_and_height_profile_of_a_cone():
    angle = 40.0
    c, r = synthetic_cone_pile(angle, H, RAD, seed=4)
    m = measure_pile(c, r, base_mass_fraction=0.99)
    r_base = H / math.tan(math.radians(angle))
    # solid cone: mass fraction inside radius x R is 3 x^2 - 2 x^3
    x99 = brentq(lambda x: 3 * x * x - 2 * x ** 3 - 0.99, 0.5, 1.0)
    assert m.base_radius == pytest.approx(x99 * r_base, abs=2 * RAD)
    # each sector line meets the floor near the cone's base (offset by about a radius)
    np.testing.assert_allclose(m.toe_radius_fit, r_base, atol=3 * RAD)
    mid = (m.profile_r > 0.2 * r_base) & (m.profile_r < 0.8 * r_base)
    ideal = H * (1 - m.profile_r[mid] / r_base)
    # surface height within a particle diameter, plus a bin's worth of slope
    np.testing.assert_allclose(m.profile_h[mid], ideal, atol=2 * RAD + m.params["profile_bin_width"]
                               * math.tan(math.radians(angle)))


PROFILE_TOL = RAD   # h(r) at a fixed radius: within one particle radius of the cone's surface


@pytest.mark.parametrize("angle", [30.0, 40.0, 45.0])
@pytest.mark.parametrize("seed", [0, 1])
def test_profile_heights_of_a_cone_follow_the_closed_form(angle, seed):
    """A cone of slope angle and height H has h(r) = tan(angle) (R - r), R = H / tan(angle):
    read at r = 0.25, 0.5, 0.75 of the measured base radius, within one particle radius."""
    c, r = synthetic_cone_pile(angle, H, RAD, seed=seed)
    m = measure_pile(c, r)
    heights = profile_heights(m)
    assert tuple(heights) == PROFILE_OBSERVABLES == ("pile_height_r25", "pile_height_r50", "pile_height_r75")
    r_cone = H / math.tan(math.radians(angle))
    for name, frac in zip(PROFILE_OBSERVABLES, (0.25, 0.5, 0.75)):
        ideal = math.tan(math.radians(angle)) * (r_cone - frac * m.base_radius)
        assert heights[name] == pytest.approx(ideal, abs=PROFILE_TOL), (name, heights[name], ideal)
    # they are scalar observables of the pile like its height, falling outward
    obs = pile_observables(m)
    assert {k: obs[k] for k in PROFILE_OBSERVABLES} == heights
    assert obs["pile_height"] > heights["pile_height_r25"] > heights["pile_height_r50"] > heights["pile_height_r75"] > 0


def test_profile_heights_interpolate_between_bin_centres():
    from dataclasses import replace

    c, r = synthetic_cone_pile(40.0, H, RAD, seed=6)
    m = measure_pile(c, r)
    # a made-up linear profile: the interpolation reads it exactly
    fake = replace(m, profile_r=np.array([0.01, 0.03, 0.05, 0.07]), profile_h=np.array([0.08, 0.06, 0.04, 0.02]),
                   base_radius=0.08)
    assert profile_heights(fake) == pytest.approx({"pile_height_r25": 0.07, "pile_height_r50": 0.05,
                                                   "pile_height_r75": 0.03}, abs=1e-15)
    assert profile_heights(fake, fractions=(0.1,)) == {"pile_height_r10": 0.08}   # inside the first centre
    nan = profile_heights(replace(m, base_radius=float("nan")))
    assert set(nan) == set(PROFILE_OBSERVABLES) and all(math.isnan(v) for v in nan.values())
    with pytest.raises(ConfigError, match=r"profile fraction = 1\.5"):
        profile_heights(m, fractions=(1.5,))


def test_sector_lines_lie_on_the_fits_and_dict_is_json():
    c, r = synthetic_cone_pile(40.0, H, RAD, seed=5)
    m = measure_pile(c, r, axis=(0.001, -0.002))
    for s in range(16):
        for end in m.sector_lines[s]:
            rr = math.hypot(end[0] - 0.001, end[1] + 0.002)
            assert end[2] == pytest.approx(m.sector_intercept[s] + m.sector_slope[s] * rr, abs=1e-12)
        assert m.sector_lines[s, 0, 2] == pytest.approx(0.2 * m.height)
        assert m.sector_lines[s, 1, 2] == pytest.approx(0.8 * m.height)
    d = json.loads(json.dumps(m.to_dict()))
    assert d["angle_of_repose_deg"] == pytest.approx(m.angle_deg)
    assert len(d["sector_lines_m"]) == 16 and len(d["profile_h_m"]) == m.profile_h.size


def test_toe_and_core_type_fractions():
    c, r = synthetic_cone_pile(40.0, H, RAD, seed=6)
    rng = np.random.default_rng(0)
    rr = np.hypot(c[:, 0], c[:, 1])
    r_base = H / math.tan(math.radians(40.0))
    p_leaf = np.where(rr > 0.6 * r_base, 0.7, 0.2)
    types = np.where(rng.uniform(size=rr.size) < p_leaf, "leaf", "stem")
    masses = np.full(rr.size, 1e-4)
    m = measure_pile(c, r, masses, types, axis=(0.0, 0.0), toe_fraction=0.75, core_fraction=0.5)
    toe = rr >= 0.75 * m.base_radius
    core = rr <= 0.5 * m.base_radius
    # independent count, and the probabilities that generated them (binomial 4 sd)
    assert m.toe_type_fraction["leaf"] == pytest.approx(np.mean(types[toe] == "leaf"), abs=1e-12)
    assert m.core_type_fraction["leaf"] == pytest.approx(np.mean(types[core] == "leaf"), abs=1e-12)
    assert m.toe_type_fraction["leaf"] == pytest.approx(0.7, abs=4 * math.sqrt(0.21 / toe.sum()))
    assert m.core_type_fraction["leaf"] == pytest.approx(0.2, abs=4 * math.sqrt(0.16 / core.sum()))
    assert m.toe_type_fraction["leaf"] + m.toe_type_fraction["stem"] == pytest.approx(1.0)


def test_bad_input():
    c, r = synthetic_cone_pile(40.0, H, RAD, seed=0)
    with pytest.raises(ConfigError, match=r"centres has shape \(3,\)"):
        measure_pile(np.zeros(3), 1.0)
    with pytest.raises(ConfigError, match=r"radii\[0\] must be > 0"):
        measure_pile(c, np.zeros(len(c)))
    with pytest.raises(ConfigError, match="fit_range"):
        measure_pile(c, r, fit_range=(0.8, 0.2))
    with pytest.raises(ConfigError, match="profile = 'x'"):
        measure_pile(c, r, profile="x")
    with pytest.raises(ConfigError, match="no sector has >= min_points"):
        measure_pile(c[:5], r[:5])
    with pytest.raises(ConfigError, match="no particle mass above the base plane"):
        measure_pile(c, r, z0=1.0)


def test_particles_strewn_on_the_floor_do_not_move_the_angle():
    c, r = synthetic_cone_pile(40.0, H, RAD, seed=1)
    rng = np.random.default_rng(0)
    k = 400
    rr, pp = rng.uniform(0.12, 0.25, k), rng.uniform(0, 2 * np.pi, k)
    strays = np.column_stack([rr * np.cos(pp), rr * np.sin(pp), np.full(k, RAD)])
    m = measure_pile(np.vstack([c, strays]), np.r_[r, np.full(k, RAD)])
    assert m.angle_deg == pytest.approx(40.0, abs=CONE_TOL_DEG)
    assert m.base_radius > 0.15          # but the mass-based base radius does see them
