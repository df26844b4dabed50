import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from warpdem.errors import ConfigError
from warpdem.measure.restitution import (G, band_mask, forward_landing_distances, forward_rebound_velocity,
                                         rebound_velocity, restitution_from_distances,
                                         restitution_mean_of_groups, restitution_pairs)

ROUND_TRIP_RTOL = 1e-10   # float64 closed form both ways
ODE_RTOL = 1e-7           # numerically integrated trajectory vs closed form


def _reference_rebound(e, r, h0):
    """Independent vector construction of the rebound off a 45 deg plate (x right, z up)."""
    v_in = np.array([0.0, -math.sqrt(2 * G * h0)])
    n = np.array([1.0, 1.0]) / math.sqrt(2)          # outward normal, up and toward +x
    vn = v_in @ n
    vt = v_in - vn * n
    return -e * vn * n + r * vt                        # (vx, vz), z up


def _ode_landing(v, depth):
    """Integrate x'' = 0, z'' = -g from the impact point until z = -depth."""
    def rhs(_t, y):
        return [y[2], y[3], 0.0, -G]

    def hit(_t, y):
        return y[1] + depth
    hit.terminal, hit.direction = True, -1
    sol = solve_ivp(rhs, (0, 10), [0, 0, v[0], v[1]], events=hit, rtol=1e-11, atol=1e-13)
    return sol.y_events[0][0][0]


@pytest.mark.parametrize("e,r,h0,h1,h2", [(0.32, 1.0, 0.3, 0.1, 0.3), (0.44, 0.6, 0.5, 0.25, 0.05),
                                          (0.1, 0.3, 0.2, 0.15, 0.4), (0.9, 0.9, 0.8, 0.05, 0.5)])
def test_forward_model_matches_integrated_trajectory(e, r, h0, h1, h2):
    v = _reference_rebound(e, r, h0)
    vx, vy_down = forward_rebound_velocity(e, h0, tangential_ratio=r)
    assert vx == pytest.approx(v[0], rel=1e-14) and vy_down == pytest.approx(-v[1], rel=1e-14, abs=1e-14)
    s1, s2 = forward_landing_distances(e, h0, h1, h2, tangential_ratio=r)
    assert s1 == pytest.approx(_ode_landing(v, h1), rel=ODE_RTOL)
    assert s2 == pytest.approx(_ode_landing(v, h2), rel=ODE_RTOL)


def test_round_trip_recovers_e_for_any_tangential_loss():
    rng = np.random.default_rng(7)
    n = 500
    e = rng.uniform(0.05, 0.95, n)
    r = rng.uniform(0.2, 1.0, n)          # the formula must not depend on the tangential loss
    h0 = rng.uniform(0.1, 1.0, n)
    h1 = rng.uniform(0.02, 0.3, n)
    h2 = h1 + rng.uniform(0.05, 0.4, n)
    s1, s2 = forward_landing_distances(e, h0, h1, h2, tangential_ratio=r)
    got = restitution_from_distances(h0, h1, h2, s1, s2)
    np.testing.assert_allclose(got, e, rtol=ROUND_TRIP_RTOL)
    # the heights may be given in either order
    np.testing.assert_allclose(restitution_from_distances(h0, h2, h1, s2, s1), e, rtol=ROUND_TRIP_RTOL)
    vx, vy = rebound_velocity(h1, h2, s1, s2)
    vx_ref, vy_ref = forward_rebound_velocity(e, h0, tangential_ratio=r)
    np.testing.assert_allclose(vx, vx_ref, rtol=ROUND_TRIP_RTOL)
    np.testing.assert_allclose(vy, vy_ref, rtol=1e-8, atol=1e-10)


def test_upward_rebound_is_handled():
    # e > r: the body leaves the plate rising (vy < 0 downward-positive)
    s1, s2 = forward_landing_distances(0.8, 0.4, 0.1, 0.3, tangential_ratio=0.3)
    vx, vy = rebound_velocity(0.1, 0.3, s1, s2)
    assert vy < 0
    assert restitution_from_distances(0.4, 0.1, 0.3, s1, s2) == pytest.approx(0.8, rel=ROUND_TRIP_RTOL)


def test_literal_formula_equals_normal_velocity_ratio():
    s1, s2 = forward_landing_distances(0.3, 0.3, 0.1, 0.3, tangential_ratio=0.7)
    vx, vy = rebound_velocity(0.1, 0.3, s1, s2)
    assert restitution_from_distances(0.3, 0.1, 0.3, s1, s2) == pytest.approx(
        (vx - vy) / math.sqrt(2 * G * 0.3), rel=1e-12)


def test_scalar_in_scalar_out_and_shapes():
    assert isinstance(restitution_from_distances(0.3, 0.1, 0.3, 0.2, 0.3), float)
    assert restitution_from_distances(0.3, 0.1, 0.3, np.full((2, 3), 0.2), 0.3).shape == (2, 3)
    with pytest.raises(ConfigError, match="do not broadcast"):
        restitution_from_distances(0.3, 0.1, 0.3, [0.2, 0.2], [0.3, 0.3, 0.3])


def test_invalid_throw_is_named():
    s1 = np.array([0.2, 0.2, 0.35])
    s2 = np.array([0.3, 0.3, 0.30])       # throw 2: deeper plate gives the shorter distance
    with pytest.raises(ConfigError, match=r"throw 2: .*sqrt.*s1=0\.35.*s2=0\.3"):
        restitution_from_distances(0.3, 0.1, 0.3, s1, s2)
    e = restitution_from_distances(0.3, 0.1, 0.3, s1, s2, on_invalid="nan")
    assert np.isfinite(e[:2]).all() and np.isnan(e[2])
    with pytest.raises(ConfigError, match=r"throw 1: .*h1 == h2"):
        restitution_from_distances(0.3, [0.1, 0.3], 0.3, [0.2, 0.2], [0.3, 0.3])
    with pytest.raises(ConfigError, match="s1, s2 must be > 0"):
        restitution_from_distances(0.3, 0.1, 0.3, -0.2, 0.3)
    with pytest.raises(ConfigError, match="h0 must be"):
        restitution_from_distances(0.0, 0.1, 0.3, 0.2, 0.3)
    # vx real but the rebound points into the plate: vx < vy
    vx, vy = 1.0, 1.5
    s1, s2 = (vx * ((-vy + math.sqrt(vy ** 2 + 2 * G * h)) / G) for h in (0.1, 0.3))
    with pytest.raises(ConfigError, match="into the plate"):
        restitution_from_distances(0.3, 0.1, 0.3, s1, s2)


def test_pairs_with_band_filter():
    rng = np.random.default_rng(3)
    e_true = np.clip(rng.normal(0.44, 0.04, 25), 0.05, 0.9)
    s1, s2 = forward_landing_distances(e_true, 0.3, 0.1, 0.3, tangential_ratio=0.8)
    lateral = rng.uniform(-0.05, 0.05, 25)
    s1 = np.where(np.abs(lateral) > 0.03, s1 * 0.5, s1)    # off-band throws carry garbage
    keep = band_mask(lateral, 0.03)
    res = restitution_pairs(0.3, 0.1, 0.3, s1, s2, keep=keep, on_invalid="nan")
    assert res.summary.n == keep.sum()
    assert res.summary.mean == pytest.approx(e_true[keep].mean(), rel=ROUND_TRIP_RTOL)
    assert res.summary.sd == pytest.approx(e_true[keep].std(ddof=1), rel=1e-8)
    assert not band_mask([np.nan], 1.0)[0]


def test_mean_of_groups_uncertainty_matches_monte_carlo():
    rng = np.random.default_rng(11)
    h0, h1, h2, e = 0.3, 0.1, 0.3, 0.32
    s1_true, s2_true = forward_landing_distances(e, h0, h1, h2)
    sd_reading = 0.01   # m, reading scatter
    res = restitution_mean_of_groups(h0, h1, s1_true + rng.normal(0, sd_reading, 25),
                                     h2, s2_true + rng.normal(0, sd_reading, 25))
    assert res.n == 50
    draws = [restitution_mean_of_groups(h0, h1, s1_true + rng.normal(0, sd_reading, 25),
                                        h2, s2_true + rng.normal(0, sd_reading, 25)).e for _ in range(400)]
    mc_sd = np.std(draws, ddof=1)
    # propagated sem vs Monte Carlo sd: 400 draws give the sd to ~3.5 %; linearisation adds a little
    assert res.sem == pytest.approx(mc_sd, rel=0.15)
    assert np.mean(draws) == pytest.approx(e, abs=3 * mc_sd / math.sqrt(400) + 0.002)


@pytest.mark.parametrize("e", [-0.08, -0.02, 0.02, 0.3])
def test_signed_mode_inverts_the_forward_model_through_zero(e):
    """on_invalid="signed" continues the formula below e = 0 (a rebound into the plate, which
    "raise" rejects and "nan" drops): the forward point-mass model's distances give e back."""
    s1, s2 = forward_landing_distances(e, 0.2, 0.1, 0.2)
    assert restitution_from_distances(0.2, 0.1, 0.2, s1, s2, on_invalid="signed") == pytest.approx(e, abs=1e-12)
    if e < 0:
        assert np.isnan(restitution_from_distances(0.2, 0.1, 0.2, s1, s2, on_invalid="nan"))
        with pytest.raises(ConfigError, match="points into the plate"):
            restitution_from_distances(0.2, 0.1, 0.2, s1, s2)


def _reference_rebound_at(e, r, h0, angle_deg):
    """The rebound off a plate at angle_deg from the horizontal, by vectors (x right, z up)."""
    a = math.radians(angle_deg)
    v_in = np.array([0.0, -math.sqrt(2 * G * h0)])
    n = np.array([math.sin(a), math.cos(a)])          # outward normal, tilted a from the vertical
    vn = v_in @ n
    vt = v_in - vn * n
    return -e * vn * n + r * vt


@pytest.mark.parametrize("angle", [20.0, 30.0, 60.0, 80.0])
def test_another_plate_angle_round_trips_for_any_tangential_loss(angle):
    rng = np.random.default_rng(11)
    n = 300
    e, r = rng.uniform(0.05, 0.95, n), rng.uniform(0.2, 1.0, n)
    h0, h1 = rng.uniform(0.1, 1.0, n), rng.uniform(0.02, 0.3, n)
    h2 = h1 + rng.uniform(0.05, 0.4, n)
    vx, vy_down = forward_rebound_velocity(e[0], h0[0], tangential_ratio=r[0], plate_angle=angle)
    v = _reference_rebound_at(e[0], r[0], h0[0], angle)
    assert vx == pytest.approx(v[0], rel=1e-13) and vy_down == pytest.approx(-v[1], rel=1e-12, abs=1e-13)
    s1, s2 = forward_landing_distances(e, h0, h1, h2, tangential_ratio=r, plate_angle=angle)
    assert s1[0] == pytest.approx(_ode_landing(v, h1[0]), rel=ODE_RTOL)
    np.testing.assert_allclose(restitution_from_distances(h0, h1, h2, s1, s2, plate_angle=angle), e,
                               rtol=ROUND_TRIP_RTOL)
    res = restitution_pairs(h0, h1, h2, s1, s2, plate_angle=angle)
    np.testing.assert_allclose(res.e, e, rtol=ROUND_TRIP_RTOL)
    grp = restitution_mean_of_groups(h0[0], h1[0], [s1[0]] * 3, h2[0], [s2[0]] * 3, plate_angle=angle)
    assert grp.e == pytest.approx(e[0], rel=ROUND_TRIP_RTOL)
    # read as if the plate were at 45 deg, the same distances give another e
    assert not np.allclose(restitution_from_distances(h0, h1, h2, s1, s2, on_invalid="signed"), e, rtol=0.05)


def test_the_45_deg_plate_is_the_default_to_the_last_bit():
    rng = np.random.default_rng(3)
    e, r, h0 = rng.uniform(0.05, 0.95, 50), rng.uniform(0.2, 1.0, 50), rng.uniform(0.1, 1.0, 50)
    s1, s2 = forward_landing_distances(e, h0, 0.1, 0.3, tangential_ratio=r)
    assert np.array_equal(s1, forward_landing_distances(e, h0, 0.1, 0.3, tangential_ratio=r, plate_angle=45.0)[0])
    # the 45 deg construction: vx = v0 (e + r) / 2, vy = v0 (r - e) / 2 exactly
    v0 = np.sqrt(2.0 * G * h0)
    vx, vy = forward_rebound_velocity(e, h0, tangential_ratio=r)
    assert np.array_equal(vx, 0.5 * v0 * (e + r)) and np.array_equal(vy, 0.5 * v0 * (r - e))
    got = restitution_from_distances(h0, 0.1, 0.3, s1, s2)
    assert np.array_equal(got, restitution_from_distances(h0, 0.1, 0.3, s1, s2, plate_angle=45.0))


@pytest.mark.parametrize("angle", [0.0, 90.0, -10.0, float("nan"), "flat"])
def test_a_plate_angle_outside_0_to_90_is_refused_naming_it(angle):
    with pytest.raises(ConfigError, match=r"plate_angle = .*; allowed: (a number in )?\(0\.0, 90\.0\)"):
        restitution_from_distances(0.2, 0.1, 0.2, 0.05, 0.1, plate_angle=angle)
    with pytest.raises(ConfigError, match=r"plate_angle = "):
        forward_landing_distances(0.5, 0.2, 0.1, 0.2, plate_angle=angle)
