"""Contact sub-models, split as in LIGGGHTS: normal / tangential / rolling / cohesion.

Each sub-model is a small frozen dataclass (hashable, so it keys the kernel cache) whose
`make()` returns a `@wp.func` with its parameters baked in. All choices of one family share a
signature, so the kernel factory composes any combination with `wp.static`:

    normal(delta, vn, r_star, m_star, e_star, beta) -> (f_repulsive >= 0, k_secant)
    tangential(vt, n, delta, r_star, m_star, g_star, beta, mu_s, f_rep, shear, dt) -> (ft, shear)
    rolling(n, w_rel, f_rep, k_secant, lever, r_star, i_roll, mu_r, roll, dt, i_guard)
        -> (torque, roll); i_roll is Ai et al.'s equivalent rolling inertia, i_guard the
        inertia one contact may use to stop the relative rotation in a step
    cohesion(k, area) -> attractive force magnitude

Conventions: n is the unit normal from body i to body j, vn = (v_i - v_j) . n > 0 approaching,
vt the tangential relative velocity of i's contact point, w_rel = w_i - w_j. Returned force
and torque act on body i. Units SI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import warp as wp

# 2 sqrt(5/6), the EDEM / LIGGGHTS Hertz-Mindlin damping prefactor.
_DAMP = wp.constant(2.0 * math.sqrt(5.0 / 6.0))


# ---------------------------------------------------------------------------------------- normal
@wp.func
def _hertz_normal(delta: float, vn: float, r_star: float, m_star: float, e_star: float, beta: float):
    sqrt_rd = wp.sqrt(r_star * delta)
    s_n = 2.0 * e_star * sqrt_rd
    f_elastic = (4.0 / 3.0) * e_star * sqrt_rd * delta
    # beta <= 0, so -beta >= 0: damping opposes the normal relative velocity.
    f_damp = -_DAMP * beta * wp.sqrt(s_n * m_star) * vn
    # No tensile force from damping alone (physics spec); cohesion adds attraction separately.
    f = wp.max(f_elastic + f_damp, 0.0)
    return f, (4.0 / 3.0) * e_star * sqrt_rd


@dataclass(frozen=True)
class HertzNormal:
    """Hertz normal force 4/3 E* sqrt(R*) delta^1.5 with Tsuji-type damping
    -2 sqrt(5/6) beta sqrt(Sn m*) vn (EDEM Hertz-Mindlin no slip; LIGGGHTS model hertz)."""

    def make(self):
        return _hertz_normal


# ------------------------------------------------------------------------------------ tangential
@wp.func
def rotate_into_tangent_plane(history: wp.vec3, n: wp.vec3):
    """Project a stored history vector onto the current tangent plane keeping its magnitude
    (as LIGGGHTS' tangential_history does): contacts rotate while they last."""
    mag_old = wp.length(history)
    h = history - wp.dot(history, n) * n
    mag_new = wp.length(h)
    if mag_new > 0.0:
        h = h * (mag_old / mag_new)
    return h


@wp.func
def _mindlin_tangential(vt: wp.vec3, n: wp.vec3, delta: float, r_star: float, m_star: float,
                        g_star: float, beta: float, mu_s: float, f_rep: float, shear: wp.vec3,
                        dt: float):
    s = rotate_into_tangent_plane(shear, n) + vt * dt
    s_t = 8.0 * g_star * wp.sqrt(r_star * delta)
    c_t = -_DAMP * beta * wp.sqrt(s_t * m_star)
    ft = -s_t * s - c_t * vt
    ft_mag = wp.length(ft)
    cap = mu_s * f_rep
    if ft_mag > cap:
        if ft_mag > 0.0:
            ft = ft * (cap / ft_mag)
        # keep the spring consistent with the capped force (Coulomb slip)
        if s_t > 0.0:
            s = -(ft + c_t * vt) / s_t
        else:
            s = wp.vec3(0.0)
    return ft, s


@wp.func
def _null_tangential(vt: wp.vec3, n: wp.vec3, delta: float, r_star: float, m_star: float,
                     g_star: float, beta: float, mu_s: float, f_rep: float, shear: wp.vec3,
                     dt: float):
    return wp.vec3(0.0), wp.vec3(0.0)


@dataclass(frozen=True)
class MindlinTangential:
    """Mindlin no-slip tangential spring St = 8 G* sqrt(R* delta) on the accumulated tangential
    displacement (history), damping like the normal, Coulomb cap mu_s |Fn|."""

    def make(self):
        return _mindlin_tangential


@dataclass(frozen=True)
class NullTangential:
    """Frictionless contacts."""

    def make(self):
        return _null_tangential


# --------------------------------------------------------------------------------------- rolling
@wp.func
def _null_rolling(n: wp.vec3, w_rel: wp.vec3, f_rep: float, k_secant: float, lever: float,
                  r_star: float, i_roll: float, mu_r: float, roll: wp.vec3, dt: float,
                  i_guard: float):
    return wp.vec3(0.0), wp.vec3(0.0)


@wp.func
def _rolling_type_a(n: wp.vec3, w_rel: wp.vec3, f_rep: float, k_secant: float, lever: float,
                    r_star: float, i_roll: float, mu_r: float, roll: wp.vec3, dt: float,
                  i_guard: float):
    w_mag = wp.length(w_rel)
    if w_mag <= 0.0 or mu_r <= 0.0:
        return wp.vec3(0.0), wp.vec3(0.0)
    torque_mag = mu_r * f_rep * lever
    # Guard against chatter: never more torque than stops the relative rotation in this step.
    # i_guard is the smallest principal inertia of the pair shared among the contacts of the
    # more-contacted body: each contact alone stopping the rotation would together overshoot
    # n-fold (the rotation then flips sign every step and a resting clump creeps).
    torque_mag = wp.min(torque_mag, w_mag * i_guard / dt)
    return -torque_mag * (w_rel / w_mag), wp.vec3(0.0)


@dataclass(frozen=True)
class RollingTypeA:
    """Type A, constant directional torque (EDEM standard, LIGGGHTS `cdt`):
    tau = -mu_r |Fn| R_i w_rel/|w_rel|, R_i = contact point to centre of mass. The torque is
    limited to what stops the relative rotation within one step (the tiny-w guard)."""

    # which of the pair quantities the kernels compute for this model (the others are skipped)
    uses_roll_inertia = False
    uses_guard = True

    def make(self):
        return _rolling_type_a


@dataclass(frozen=True)
class RollingTypeC:
    """Type C, elastic-plastic spring-dashpot (Ai et al. 2011, LIGGGHTS `epsd2`):
    kr = 2.25 kn mu_r^2 R*^2 (kn the secant Hertz stiffness, as LIGGGHTS uses), spring torque on
    the accumulated tangential relative rotation capped at mu_r R* |Fn|, viscous damping
    eta_r 2 sqrt(I_r kr) applied while the spring is below its limit (Ai et al., f = 0)."""

    damping_ratio: float = 0.3
    uses_roll_inertia = True
    uses_guard = False

    def make(self):
        eta = float(self.damping_ratio)

        @wp.func
        def _rolling_type_c(n: wp.vec3, w_rel: wp.vec3, f_rep: float, k_secant: float, lever: float,
                            r_star: float, i_roll: float, mu_r: float, roll: wp.vec3, dt: float,
                  i_guard: float):
            w_r = w_rel - wp.dot(w_rel, n) * n
            th = rotate_into_tangent_plane(roll, n) + w_r * dt
            k_r = 2.25 * k_secant * mu_r * mu_r * r_star * r_star
            t_spring = -k_r * th
            t_max = mu_r * r_star * f_rep
            t_mag = wp.length(t_spring)
            torque = t_spring
            if t_mag > t_max:
                if t_mag > 0.0:
                    torque = t_spring * (t_max / t_mag)
                if k_r > 0.0:
                    th = -torque / k_r
                else:
                    th = wp.vec3(0.0)
            else:
                torque = torque - wp.static(eta) * 2.0 * wp.sqrt(i_roll * k_r) * w_r
            return torque, th

        return _rolling_type_c


@dataclass(frozen=True)
class NullRolling:
    """No rolling resistance."""

    uses_roll_inertia = False
    uses_guard = False

    def make(self):
        return _null_rolling


# -------------------------------------------------------------------------------------- cohesion
@wp.func
def _null_cohesion(k: float, area: float):
    return 0.0


@wp.func
def _sjkr_cohesion(k: float, area: float):
    return k * area


@dataclass(frozen=True)
class NullCohesion:
    """No cohesion."""

    def make(self):
        return _null_cohesion


@dataclass(frozen=True)
class SJKRCohesion:
    """Simplified JKR (LIGGGHTS `cohesion sjkr`): attraction k A in contact, A the area of the
    contact disc of the overlapping spheres, k the pair's cohesion energy density [J/m^3]."""

    def make(self):
        return _sjkr_cohesion


@dataclass(frozen=True)
class ContactLaw:
    """A composed contact law; null sub-models are the defaults except the Hertz normal."""

    normal: object = HertzNormal()
    tangential: object = MindlinTangential()
    rolling: object = NullRolling()
    cohesion: object = NullCohesion()

    def describe(self) -> dict:
        return {k: type(getattr(self, k)).__name__ for k in ("normal", "tangential", "rolling", "cohesion")}
