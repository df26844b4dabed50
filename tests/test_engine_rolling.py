"""Rolling resistance on a sphere rolling on a plane, against rigid-body closed forms.

A sphere of radius R rolling without slip under a resisting torque mu_r |Fn| R:
  m a = -F,  I alpha = F R - mu_r m g cos(a) R  (I = 2/5 m R^2), a = alpha R
  =>  deceleration on level ground  (5/7) mu_r g            (type A, constant torque)
  on a slope a: type C holds while tan(a) < mu_r (its torque cap mu_r R* |Fn| balances the
  gravity torque m g sin(a) R, with R* = R for a wall) and beyond rolls down with
  acceleration (5/7) g (sin a - mu_r cos a).
The closed forms do not depend on the elastic constants, so a soft material (E = 1e7 Pa) keeps
the contact period long and the runs cheap. The slope is made by tilting gravity.
"""

import math

import numpy as np
import pytest

from engine_helpers import Sim, one_material_table
from warpdem.engine.builder import ModelBuilder
from warpdem.engine.contact.models import ContactLaw, RollingTypeA, RollingTypeC
from warpdem.engine.walls import PlaneWall

DECELERATION_RTOL = 0.03      # type A deceleration vs (5/7) mu_r g (issue 2)
ROLL_AWAY_RTOL = 0.03         # type C acceleration above its limit vs the closed form
HOLD_SPEED = 1e-5             # [m/s] type C: at rest ...
HOLD_DRIFT = 1e-6             # [m] ... and not creeping over the last HOLD_WINDOW
HOLD_WINDOW = 0.2             # [s]

R = 0.01
SOFT = dict(density=2500.0, youngs_modulus=1e7, poisson_ratio=0.3)
G = 9.81
DT = 1e-4  # ~1/80 of the normal contact period of the resting sphere, 0.1 x Rayleigh time
MU_S = 0.5


def rolling_sphere(law, mu_r, slope_tan, v0):
    """A sphere touching the plane z = 0, rolling without slip along +x at v0 [m/s], gravity
    tilted so the plane is a slope of tan(a) = slope_tan falling towards +x."""
    a = math.atan(slope_tan)
    mt = one_material_table(restitution=0.3, static_friction=MU_S, rolling_friction=mu_r, **SOFT)
    b = ModelBuilder(mt, gravity=(G * math.sin(a), 0, -G * math.cos(a)))
    b.add_sphere(R, "m", (0, 0, R + 1e-6), velocity=(v0, 0, 0), angular_velocity=(0, v0 / R, 0))
    b.add_wall(PlaneWall("m"))
    return Sim(b.finalize(), ContactLaw(rolling=law))


def record(sim, duration):
    """(t, x, vx) arrays sampled every step over `duration` [s]."""
    rows = []
    sim.run(DT, int(round(duration / DT)), lambda s: rows.append(
        (s.time, float(s.state.clump_position.numpy()[0, 0]), float(s.state.clump_velocity.numpy()[0, 0]))))
    return np.array(rows).T


def test_type_a_decelerates_at_five_sevenths_mu_r_g():
    mu_r = 0.05
    t, _x, v = record(rolling_sphere(RollingTypeA(), mu_r, 0.0, 0.5), 0.6)
    # fit after the 1 um drop onto the plane has settled; the sphere is still rolling at the end
    fit = t > 0.1
    assert v[-1] > 0.25
    decel = -np.polyfit(t[fit], v[fit], 1)[0]
    ref = 5 / 7 * mu_r * G
    print(f"type A: deceleration {decel:.5f} m/s^2 vs (5/7) mu_r g = {ref:.5f} ({decel / ref - 1:+.2%})")
    assert decel == pytest.approx(ref, rel=DECELERATION_RTOL)


@pytest.mark.parametrize("fraction_of_limit", [0.5, 0.9])
def test_type_c_comes_to_rest_and_holds_below_its_limit(fraction_of_limit):
    mu_r = 0.2
    sim = rolling_sphere(RollingTypeC(), mu_r, fraction_of_limit * mu_r, 0.02)
    t, x, v = record(sim, 0.6)
    late = t > t[-1] - HOLD_WINDOW
    drift = float(np.ptp(x[late]))
    print(f"type C at tan(a) = {fraction_of_limit} mu_r: rolled {x[-1]:.4g} m, final speed {v[-1]:.3g} m/s, "
          f"drift over the last {HOLD_WINDOW} s {drift:.3g} m")
    assert x[-1] > 1e-4  # it did roll before stopping
    assert np.all(np.abs(v[late]) < HOLD_SPEED)
    assert drift < HOLD_DRIFT


def test_type_c_rolls_away_well_above_its_limit():
    mu_r = 0.2
    slope = 2 * mu_r
    t, _x, v = record(rolling_sphere(RollingTypeC(), mu_r, slope, 0.0), 0.4)
    a = math.atan(slope)
    fit = t > 0.1
    acc = np.polyfit(t[fit], v[fit], 1)[0]
    ref = 5 / 7 * G * (math.sin(a) - mu_r * math.cos(a))
    print(f"type C at tan(a) = 2 mu_r: acceleration {acc:.4f} vs {ref:.4f} m/s^2 ({acc / ref - 1:+.2%})")
    assert v[-1] > 0.3
    assert acc == pytest.approx(ref, rel=ROLL_AWAY_RTOL)
