import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from warpdem.errors import ConfigError
from warpdem.measure.friction import (along_plate_coordinate, cumulative_rotation, detect_slide_onset,
                                      friction_from_angles)

G = 9.81
TILT_RATE = math.radians(1.0)   # rad/s, a slow tilt as in the lab
DT = 0.01                       # s, sampling: 0.01 deg of tilt per sample
ONSET_TOL_DEG = 0.05            # detection lag + backtracking, a few samples of tilt


def _block_log(mu_s, mu_k, t_end, noise=2e-5, seed=0):
    """Block on a plate tilting at TILT_RATE: at rest until tan(alpha) = mu_s, then
    d'' = g (sin alpha - mu_k cos alpha). Returns t, alpha, d (with Gaussian position noise)."""
    t = np.arange(0.0, t_end, DT)
    alpha = TILT_RATE * t
    t_s = math.atan(mu_s) / TILT_RATE
    sol = solve_ivp(lambda tt, y: [y[1], G * (math.sin(TILT_RATE * tt) - mu_k * math.cos(TILT_RATE * tt))],
                    (t_s, t_end), [0.0, 0.0], dense_output=True, rtol=1e-10, atol=1e-12)
    d = np.where(t > t_s, sol.sol(np.maximum(t, t_s))[0], 0.0)
    d = d + np.random.default_rng(seed).normal(0.0, noise, t.size)
    return t, alpha, d


def test_friction_from_angles():
    res = friction_from_angles([20.0, 25.0, 30.0])
    mu = np.tan(np.radians([20.0, 25.0, 30.0]))
    assert res.mu_summary.mean == pytest.approx(mu.mean(), rel=1e-12)
    assert res.mu_summary.sd == pytest.approx(mu.std(ddof=1), rel=1e-12)
    assert res.to_dict()["range"] == pytest.approx([mu.min(), mu.max()])
    with pytest.raises(ConfigError, match=r"tilt angle\[1\] \(deg\) = 95.0: outside"):
        friction_from_angles([20.0, 95.0])


@pytest.mark.parametrize("mu_s", [0.3, 0.5, 0.8])
def test_block_slide_onset_gives_tan_alpha(mu_s):
    t, alpha, d = _block_log(mu_s, 0.9 * mu_s, t_end=math.degrees(math.atan(mu_s)) + 3.0)
    res = detect_slide_onset(t, alpha, d)
    assert res.mode == "sliding"
    assert res.angle_deg == pytest.approx(math.degrees(math.atan(mu_s)), abs=ONSET_TOL_DEG)
    assert res.mu == pytest.approx(math.tan(math.radians(res.angle_deg)), rel=1e-12)
    # same log in degrees
    assert detect_slide_onset(t, np.degrees(alpha), d, angle_unit="deg").index == res.index


def test_rolling_is_not_sliding():
    radius = 0.0035
    t = np.arange(0.0, 15.0, DT)
    alpha = TILT_RATE * t
    t_r = 10.0   # starts rolling at 10 deg, solid cylinder: d'' = 2/3 g sin(alpha)
    d = np.where(t > t_r, (2 / 3) * G * math.sin(math.radians(10)) * 0.5 * (t - t_r) ** 2, 0.0)
    res = detect_slide_onset(t, alpha, d, rotation=d / radius, radius=radius)
    assert res.mode == "rolling" and res.mu is None
    assert res.rolling_angle_deg == pytest.approx(10.0, abs=ONSET_TOL_DEG)
    # without the rotation the same motion reads as sliding: the rotation is what tells them apart
    assert detect_slide_onset(t, alpha, d).mode == "sliding"


def test_roll_then_slide_reports_the_sliding_onset():
    radius = 0.0035
    t = np.arange(0.0, 25.0, DT)
    alpha = TILT_RATE * t
    rolled = np.clip((t - 10.0) * 0.003, 0.0, 0.003)        # rolls 3 mm from 10 deg, then wedges
    slid = np.where(t > 20.0, 0.5 * 0.5 * (t - 20.0) ** 2, 0.0)  # slides from 20 deg
    rng = np.random.default_rng(5)
    d = rolled + slid + rng.normal(0, 1e-5, t.size)
    res = detect_slide_onset(t, alpha, d, rotation=rolled / radius, radius=radius)
    assert res.mode == "sliding"
    assert res.rolling_angle_deg == pytest.approx(10.0, abs=ONSET_TOL_DEG)
    assert res.angle_deg == pytest.approx(20.0, abs=ONSET_TOL_DEG)


def test_no_motion_and_bad_input():
    t = np.arange(0.0, 10.0, DT)
    d = np.random.default_rng(1).normal(0, 1e-5, t.size)
    res = detect_slide_onset(t, TILT_RATE * t, d)
    assert res.mode == "none" and res.index is None
    with pytest.raises(ConfigError, match="position_along_plate has 3 samples"):
        detect_slide_onset(t, TILT_RATE * t, d[:3])
    with pytest.raises(ConfigError, match="radius is required"):
        detect_slide_onset(t, TILT_RATE * t, d, rotation=np.zeros_like(t))
    with pytest.raises(ConfigError, match="slip_fraction = 2"):
        detect_slide_onset(t, TILT_RATE * t, d, slip_fraction=2)


def test_plate_frame_helpers():
    t = np.linspace(0, 10, 101)
    alpha = 0.05 * t
    # a point fixed on the plate, 0.1 m downslope of the hinge, rotates with it
    p = np.stack([-0.1 * np.cos(alpha), np.zeros_like(t), -0.1 * np.sin(alpha)], axis=1)
    np.testing.assert_allclose(along_plate_coordinate(p, alpha), 0.1, rtol=1e-12)
    w = np.tile([0.0, 2.0, 0.5], (t.size, 1))
    np.testing.assert_allclose(cumulative_rotation(t, w), 2.0 * t, rtol=1e-12, atol=1e-12)
