"""Rolling resistance on a sphere rolling on a plane, against rigid-body closed forms.

A sphere of radius R rolling without slip under a resisting torque mu_r |Fn| R:
  m a = -F,  I alpha = F R - mu_r m g cos(a) R  (I = 2/5 m R^2), a = alpha R
  =>  deceleration on level ground  (5/7) mu_r g            (type A, constant torque)
  on a slope a: type C holds while tan(a) < mu_r (its torque cap mu_r R* |Fn| balances the
  gravity torque m g sin(a) R, with R* = R for a wall) and beyond rolls down with
  acceleration (5/7) g (sin a - mu_r cos a).
The closed forms do not depend on the elastic constants, so a soft material (E = 1e7 Pa) keeps
the contact period long and the runs cheap. The slope is made by tilting gravity.
Type C's spring itself (rocking period, stopping distance, torque kept when the overlap alone
changes) is checked further down against a float64 NumPy reference of the planar sphere.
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


# ------------------------------------------------------------------------------------------------
# Type C (LIGGGHTS epsd) as Ai et al. (2011): the rolling spring torque is accumulated by
# increments M <- M - k_r w_r dt, capped at mu_r R* F_n, with a dashpot below the cap only.
#
# Reference (independent, float64, NumPy): the sphere on the plane reduced to its planar motion,
# centre x (velocity v) and rotation phi about y (angular velocity w), resting at its static
# overlap d0 = (3 m g / (4 E* sqrt(R)))^(2/3) (F_n = m g), contact point L = R - d0 below the
# centre. The contact point slips at u = v - L w; Mindlin spring k_t = 8 G* sqrt(R d0) on the
# accumulated slip with dashpot c_t = -2 sqrt(5/6) beta sqrt(k_t m), capped at mu_s F_n; type C
# with k_r = 2.25 k_n mu_r^2 R^2, k_n = 4/3 E* sqrt(R d0) (the secant stiffness), I_r = I + m L^2:
#   m v' = F_t,   I w' = -L F_t + M_r.
# With a rigid (no-slip) contact the rocking would be a pendulum of period 2 pi sqrt(I_c / k_r)
# about the contact point, I_c = I + m L^2; with the tangential spring the two springs act in
# series: small-amplitude motion is the linear 2-DOF system M q'' + C q' + K q = 0 in q = (x, phi),
#   M = diag(m, I),  K = k_t [[1, -L], [-L, L^2]] + diag(0, k_r),  C = c_t [[1, -L], [-L, L^2]],
# whose slow (rocking) mode has the period the engine must show.

ROCK_PERIOD_RTOL = 0.01       # engine's rocking period vs the 2-DOF closed form and the reference
REFERENCE_PERIOD_RTOL = 1e-3  # the NumPy reference's own period vs the closed form (checks it)
STOP_DISTANCE_RTOL = 0.01     # engine's stopping distance vs the NumPy reference / closed form
CLOSED_FORM_STOP_RTOL = 0.003 # the reference's own stop vs the rigid-contact closed form
REST_SPEED = 1e-5             # [m/s] the rolled sphere is at rest at the end


def _planar_constants(mu_r, restitution, damping_ratio):
    """Float64 constants of the planar reference for the SOFT sphere on a SOFT plane."""
    e, nu, rho = SOFT["youngs_modulus"], SOFT["poisson_ratio"], SOFT["density"]
    m = rho * 4.0 / 3.0 * math.pi * R ** 3
    inertia = 0.4 * m * R * R
    e_star = 1.0 / (2.0 * (1.0 - nu * nu) / e)
    g_mod = e / (2.0 * (1.0 + nu))
    g_star = 1.0 / (2.0 * (2.0 - nu) / g_mod)
    d0 = (3.0 * m * G / (4.0 * e_star * math.sqrt(R))) ** (2.0 / 3.0)
    lever = R - d0
    k_n = 4.0 / 3.0 * e_star * math.sqrt(R * d0)
    k_t = 8.0 * g_star * math.sqrt(R * d0)
    ln_e = math.log(restitution)
    beta = ln_e / math.sqrt(ln_e ** 2 + math.pi ** 2)
    c_t = -2.0 * math.sqrt(5.0 / 6.0) * beta * math.sqrt(k_t * m)
    k_r = 2.25 * k_n * mu_r ** 2 * R ** 2
    i_contact = inertia + m * lever ** 2
    c_r = damping_ratio * 2.0 * math.sqrt(i_contact * k_r)
    f_n = m * G
    return dict(m=m, inertia=inertia, d0=d0, lever=lever, k_t=k_t, c_t=c_t, k_r=k_r, c_r=c_r,
                i_contact=i_contact, t_max=mu_r * R * f_n, ft_max=MU_S * f_n)


def _planar_reference(c, v0, w0, duration, dt):
    """Integrate the planar sphere (semi-implicit Euler, float64): arrays t, x, v, w."""
    x, v, w, slip, torque_spring = 0.0, v0, w0, 0.0, 0.0
    n = int(round(duration / dt))
    out = np.empty((n, 4))
    for k in range(n):
        u = v - c["lever"] * w
        slip += u * dt
        ft = -c["k_t"] * slip - c["c_t"] * u
        if abs(ft) > c["ft_max"]:
            ft = math.copysign(c["ft_max"], ft)
            slip = -(ft + c["c_t"] * u) / c["k_t"]
        torque_spring -= c["k_r"] * w * dt
        if abs(torque_spring) > c["t_max"]:
            torque_spring = math.copysign(c["t_max"], torque_spring)
            torque = torque_spring
        else:
            torque = torque_spring - c["c_r"] * w
        v += ft / c["m"] * dt
        w += (-c["lever"] * ft + torque) / c["inertia"] * dt
        x += v * dt
        out[k] = ((k + 1) * dt, x, v, w)
    return out.T


def _rocking_period_closed_form(c):
    """Period [s] of the slow (rocking) mode of the damped linear 2-DOF system above."""
    lv = c["lever"]
    shape = np.array([[1.0, -lv], [-lv, lv * lv]])
    mass = np.diag([c["m"], c["inertia"]])
    stiff = c["k_t"] * shape + np.diag([0.0, c["k_r"]])
    damp = c["c_t"] * shape + np.diag([0.0, c["c_r"]])
    minv = np.linalg.inv(mass)
    a = np.block([[np.zeros((2, 2)), np.eye(2)], [-minv @ stiff, -minv @ damp]])
    omega = np.abs(np.linalg.eigvals(a).imag)
    return 2.0 * math.pi / omega[omega > 0].min()


def _period_from_zero_crossings(t, w):
    """Mean period [s] from the downward zero crossings of w(t) (linearly interpolated)."""
    k = np.nonzero((w[:-1] > 0.0) & (w[1:] <= 0.0))[0]
    tc = t[k] + (t[k + 1] - t[k]) * w[k] / (w[k] - w[k + 1])
    assert len(tc) >= 4, f"only {len(tc)} downward zero crossings of the spin"
    return float(np.mean(np.diff(tc)))


def resting_sphere(law, mu_r, restitution, v0, w0):
    """The SOFT sphere at its static overlap on the plane z = 0, moving at v0 along x and
    spinning at w0 about y."""
    c = _planar_constants(mu_r, restitution, 0.0)
    mt = one_material_table(restitution=restitution, static_friction=MU_S, rolling_friction=mu_r, **SOFT)
    b = ModelBuilder(mt, gravity=(0, 0, -G))
    b.add_sphere(R, "m", (0, 0, R + 1e-6), velocity=(v0, 0, 0), angular_velocity=(0, w0, 0))
    b.add_wall(PlaneWall("m"))
    sim = Sim(b.finalize(), ContactLaw(rolling=law))
    # the builder refuses a particle that starts inside a wall: lower it onto the plane here
    for name in ("clump_position", "sphere_position"):
        p = getattr(sim.state, name).numpy()
        p[:, 2] = R - c["d0"]
        getattr(sim.state, name).assign(p)
    return sim


def test_type_c_rocks_with_the_period_of_its_rolling_spring():
    mu_r, e = 0.2, 0.9
    w0 = 0.1   # [rad/s]: rocks to ~11 % of the torque cap, so the spring stays elastic
    c = _planar_constants(mu_r, e, 0.0)
    sim = resting_sphere(RollingTypeC(damping_ratio=0.0), mu_r, e, c["lever"] * w0, w0)
    rows = []
    sim.run(DT, 2500, lambda s: rows.append((s.time, float(s.state.clump_angular_velocity.numpy()[0, 1]))))
    t, w = np.array(rows).T
    period = _period_from_zero_crossings(t, w)
    ref_t, _x, _v, ref_w = _planar_reference(c, c["lever"] * w0, w0, 0.25, DT / 20)
    ref_period = _period_from_zero_crossings(ref_t, ref_w)
    closed = _rocking_period_closed_form(c)
    rigid = 2.0 * math.pi * math.sqrt(c["i_contact"] / c["k_r"])
    print(f"type C rocking period {period * 1e3:.4f} ms; 2-DOF closed form {closed * 1e3:.4f} ms "
          f"({period / closed - 1:+.3%}); NumPy reference {ref_period * 1e3:.4f} ms "
          f"({period / ref_period - 1:+.3%}); rigid rolling 2 pi sqrt(I_c/k_r) {rigid * 1e3:.4f} ms")
    assert ref_period == pytest.approx(closed, rel=REFERENCE_PERIOD_RTOL)
    assert period == pytest.approx(closed, rel=ROCK_PERIOD_RTOL)
    assert period == pytest.approx(ref_period, rel=ROCK_PERIOD_RTOL)
    # the rocking amplitude stayed elastic (no slip at the cap): a rolling spring is needed for it
    assert np.max(np.abs(w)) < 1.05 * w0


@pytest.mark.parametrize("eta", [0.0, 0.3])
def test_type_c_rolling_sphere_stops_at_the_reference_distance(eta):
    """Rolling at v0 with its rolling spring unloaded: the spring loads to its cap M_cap =
    mu_r R F_n over theta_e = M_cap / k_r, then slips at the cap until the rolling stops. Without
    a dashpot (eta = 0) the energy balance gives the stop in closed form:
        1/2 I_c w0^2 = M_cap theta_e / 2 + M_cap (theta_stop - theta_e)
        =>  x_stop = L theta_stop = L (I_c w0^2 / (2 M_cap) + theta_e / 2)
    and the sphere then rocks about theta_stop - theta_e. With the dashpot (eta = 0.3, the
    default) it also takes energy while the spring loads (below the cap the dashpot torque
    is not capped, as in Ai et al. and LIGGGHTS epsd), so only the reference gives the distance;
    the sphere then comes to rest."""
    mu_r, e = 0.2, 0.5
    v0 = 0.1
    c = _planar_constants(mu_r, e, eta)
    w0 = v0 / c["lever"]
    sim = resting_sphere(RollingTypeC(damping_ratio=eta), mu_r, e, v0, w0)
    duration = 0.3 if eta > 0 else 0.12
    _t, x, v = record(sim, duration)
    _t, ref_x, ref_v, _w = _planar_reference(c, v0, w0, duration, DT / 20)
    theta_e = c["t_max"] / c["k_r"]
    closed = c["lever"] * (c["i_contact"] * w0 ** 2 / (2.0 * c["t_max"]) + theta_e / 2.0)
    print(f"type C eta = {eta}: first stop at x = {x.max() * 1e3:.4f} mm, NumPy reference "
          f"{ref_x.max() * 1e3:.4f} mm ({x.max() / ref_x.max() - 1:+.3%}); without dashpot the "
          f"closed form gives {closed * 1e3:.4f} mm; end x = {x[-1] * 1e3:.4f} mm vs "
          f"{ref_x[-1] * 1e3:.4f} mm ({x[-1] / ref_x[-1] - 1:+.3%}), end speed {v[-1]:.2g} m/s")
    assert x.max() == pytest.approx(ref_x.max(), rel=STOP_DISTANCE_RTOL)
    if eta == 0.0:
        assert ref_x.max() == pytest.approx(closed, rel=CLOSED_FORM_STOP_RTOL)
        assert x.max() == pytest.approx(closed, rel=STOP_DISTANCE_RTOL)
    else:
        assert abs(ref_v[-1]) < REST_SPEED and abs(v[-1]) < REST_SPEED
        assert x[-1] == pytest.approx(ref_x[-1], rel=STOP_DISTANCE_RTOL)
        # the dashpot took energy: it stops short of the undamped distance
        assert x.max() < 0.97 * closed


def test_type_c_torque_is_the_stored_torque_whatever_the_overlap():
    """Kernel level, the composed law alone: a contact that only changes its overlap (no
    relative rotation) keeps its spring torque; k_r(delta) enters the increments and F_n(delta)
    the cap only. Then one step of relative rotation adds -k_r w dt (and the dashpot)."""
    import warp as wp

    eta = 0.3
    law = ContactLaw(rolling=RollingTypeC(damping_ratio=eta)).make()

    @wp.kernel(enable_backward=False)
    def evaluate(delta: wp.array(dtype=float), w_rel: wp.array(dtype=wp.vec3), roll: wp.vec3,
                 e_star: float, r_star: float, m_star: float, mu_r: float, i_roll: float, dt: float,
                 torque: wp.array(dtype=wp.vec3), roll_new: wp.array(dtype=wp.vec3)):
        k = wp.tid()
        f, t, tj, sh, ro = law(delta[k], wp.vec3(0.0, 0.0, 1.0), wp.vec3(0.0), w_rel[k], r_star, m_star, r_star,
                               0.0, i_roll, e_star, 0.0, -0.2, 0.5, mu_r, 0.0, 0.0, wp.vec3(0.0), roll, dt, 0.0)
        torque[k] = t
        roll_new[k] = ro

    e_star, r_star, m_star, mu_r, i_roll, dt = 5e6, 0.01, 0.01, 0.2, 1.5e-6, 1e-4
    stored = np.array([3e-5, -2e-5, 0.0])   # [N m], in the tangent plane of n = z
    deltas = np.array([2e-5, 3e-5, 1e-5, 2e-5, 2e-6], np.float32)
    spins = np.zeros((5, 3), np.float32)
    spins[3] = (0.5, 0.25, 0.0)
    dev = "cpu"
    torque = wp.zeros(5, dtype=wp.vec3, device=dev)
    roll_new = wp.zeros(5, dtype=wp.vec3, device=dev)
    wp.launch(evaluate, dim=5, device=dev,
              inputs=[wp.array(deltas, dtype=float, device=dev), wp.array(spins, dtype=wp.vec3, device=dev),
                      wp.vec3(*stored), e_star, r_star, m_star, mu_r, i_roll, dt, torque, roll_new])
    t = torque.numpy().astype(np.float64)
    ro = roll_new.numpy().astype(np.float64)
    f_n = 4.0 / 3.0 * e_star * math.sqrt(r_star) * deltas.astype(np.float64) ** 1.5
    cap = mu_r * r_star * f_n
    stored32 = stored.astype(np.float32).astype(np.float64)
    print(f"type C torque at overlaps {deltas[:3].tolist()}: {t[:3].tolist()}; caps {cap.tolist()}")
    assert np.all(cap[:3] > np.linalg.norm(stored)), "the first three overlaps must be below the cap"
    for k in range(3):   # only the overlap differs: the same torque, bit for bit, = the stored one
        assert np.array_equal(t[k], stored32) and np.array_equal(ro[k], stored32)
    # one step of relative rotation w: increment -k_r(delta) w dt on the history, dashpot on top
    k_r = 2.25 * (4.0 / 3.0 * e_star * math.sqrt(r_star * deltas[3])) * mu_r ** 2 * r_star ** 2
    w = spins[3].astype(np.float64)
    spring = stored - k_r * w * dt
    assert ro[3] == pytest.approx(spring, rel=1e-5, abs=1e-12)
    assert t[3] == pytest.approx(spring - eta * 2.0 * math.sqrt(i_roll * k_r) * w, rel=1e-5, abs=1e-12)
    # an overlap so small that the cap falls below the stored torque: slip to the cap, no dashpot
    assert cap[4] < np.linalg.norm(stored)
    capped = stored * cap[4] / np.linalg.norm(stored)
    assert t[4] == pytest.approx(capped, rel=1e-5, abs=1e-14)
    assert ro[4] == pytest.approx(capped, rel=1e-5, abs=1e-14)
