"""Contact sub-models, split as in LIGGGHTS: normal / tangential / rolling / cohesion.

Each sub-model is a small frozen dataclass (hashable, so it keys the kernel cache) whose
`make()` returns a `@wp.func` with its parameters baked in. All choices of one family share a
signature, so the kernel factory composes any combination with `wp.static`:

    normal(delta, vn, r_star, m_star, e_star, beta) -> (f_repulsive >= 0, k_secant)
    tangential(vt, n, delta, r_star, m_star, g_star, beta, mu_s, f_rep, shear, dt) -> (ft, shear)
    rolling(n, w_rel, f_rep, k_secant, lever, r_star, i_roll, mu_r, roll, dt, i_guard)
        -> (torque, roll); roll is the model's history (type C: its spring torque [N m]),
        i_roll Ai et al.'s equivalent rolling inertia, i_guard the inertia one contact may use
        to stop the relative rotation in a step
    cohesion(k, area) -> attractive force magnitude

`ContactLaw.make()` composes the four into the one definition of the contact law that every
contact path evaluates (particle pairs from one side or once per pair, particle-wall).

Conventions: n is the unit normal from body i to body j, vn = (v_i - v_j) . n > 0 approaching,
vt the tangential relative velocity of i's contact point, w_rel = w_i - w_j. Returned force
and torque act on body i. Units SI.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import warp as wp

#: 2 sqrt(5/6), the EDEM / LIGGGHTS Hertz-Mindlin damping prefactor (every law and the
#: vectorised CPU law take it from here)
DAMPING_PREFACTOR = 2.0 * math.sqrt(5.0 / 6.0)
_DAMP = wp.constant(DAMPING_PREFACTOR)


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
    """Type C, elastic-plastic spring-dashpot (Ai et al. 2011, Powder Technol. 206:269; EDEM
    "Type C"; LIGGGHTS `rolling_friction epsd`).

    The stored history is the spring torque on body i, built up by increments as Ai et al. and
    LIGGGHTS do: each step M <- M - k_r w_r dt (w_r the tangential relative angular velocity),
    with k_r = 2.25 k_n mu_r^2 R*^2 and k_n the secant Hertz stiffness F_elastic / delta (as
    LIGGGHTS' cdata.kn). The elastic torque is capped at |M| <= mu_r R* F_n, F_n the repulsive
    normal force (Hertz + normal damping, clamped at zero; cohesion not subtracted); at the cap
    the stored torque is the capped one and no damping acts. Below the cap a viscous torque
    -C_r w_r is added to what acts (not to the history), C_r = eta_r 2 sqrt(I_r k_r), I_r the
    pair's inertias about the contact point in series (LIGGGHTS' 1.4 m R^2 for spheres).
    Because the history is a torque, a change of overlap alone does not change it (only the
    increments and the cap see the new k_r and F_n). The history is turned with the contact
    like the tangential one (rotate_into_tangent_plane). eta_r = `damping_ratio`."""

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
            k_r = 2.25 * k_secant * mu_r * mu_r * r_star * r_star
            spring = rotate_into_tangent_plane(roll, n) - (k_r * dt) * w_r
            t_max = mu_r * r_star * f_rep
            t_mag = wp.length(spring)
            torque = spring
            if t_mag > t_max:
                # fully mobilised: the spring slips to its limit, no dashpot (Ai et al.'s f = 0)
                spring = spring * (t_max / t_mag)
                torque = spring
            else:
                torque = spring - wp.static(eta) * 2.0 * wp.sqrt(i_roll * k_r) * w_r
            return torque, spring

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


#: what a cohesive contact's friction and rolling caps take as its normal force
COHESION_CAP_FORCES = ("repulsive", "net")


@dataclass(frozen=True)
class SJKRCohesion:
    """Simplified JKR (LIGGGHTS `cohesion sjkr`): attraction k A in contact, A the area of the
    contact disc of the overlapping spheres, k the pair's cohesion energy density [J/m^3].

    cap_force: the normal force the tangential cap mu_s F and the rolling models take:
    "repulsive" (warpdem's default: F_rep, cohesion does not lower friction) or "net"
    (LIGGGHTS 3.8: abs(F_rep - k A), a cohesive contact carries less friction, none at
    F_rep = k A)."""

    cap_force: str = "repulsive"

    def __post_init__(self):
        if self.cap_force not in COHESION_CAP_FORCES:
            from warpdem.errors import ConfigError

            raise ConfigError(f"contact.cohesion.cap_force = {self.cap_force!r}; allowed: {list(COHESION_CAP_FORCES)}")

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

    def make(self, reaction: bool = False):
        """The composed law as one wp.func (made once per law and `reaction`):

            law(delta, n, v_rel, w_rel, r_star, m_star, lever_i, lever_j, i_roll, e_star, g_star,
                beta, mu_s, mu_r, k_coh, area, shear, roll, dt, i_guard)
                -> (force on i, rolling torque on i, rolling torque on j, shear, roll)

        shear and roll are body i's histories (as stored in its slot), returned updated.
        reaction=True also evaluates the rolling model from j's side (normal, relative rotation
        and history negated, j's lever): the pair-once kernels' reaction; False (one side: the
        gather-only kernel, walls) returns a zero torque on j and ignores lever_j."""
        return _compose(self, bool(reaction))


@functools.cache
def _compose(law: ContactLaw, reaction: bool):
    normal_f = law.normal.make()
    tangential_f = law.tangential.make()
    rolling_f = law.rolling.make()
    cohesion_f = law.cohesion.make()
    net_caps = getattr(law.cohesion, "cap_force", "repulsive") == "net"

    @wp.func
    def contact_law(delta: float, n: wp.vec3, v_rel: wp.vec3, w_rel: wp.vec3, r_star: float,
                    m_star: float, lever_i: float, lever_j: float, i_roll: float, e_star: float,
                    g_star: float, beta: float, mu_s: float, mu_r: float, k_coh: float, area: float,
                    shear: wp.vec3, roll: wp.vec3, dt: float, i_guard: float):
        vn = wp.dot(v_rel, n)
        vt = v_rel - vn * n
        f_rep, k_secant = wp.static(normal_f)(delta, vn, r_star, m_star, e_star, beta)
        f_coh = wp.static(cohesion_f)(k_coh, area)
        f_cap = f_rep   # the normal force the friction and rolling caps take
        if wp.static(net_caps):
            f_cap = wp.abs(f_rep - f_coh)
        ft, shear_new = wp.static(tangential_f)(vt, n, delta, r_star, m_star, g_star, beta, mu_s,
                                                f_cap, shear, dt)
        torque_i, roll_new = wp.static(rolling_f)(n, w_rel, f_cap, k_secant, lever_i, r_star,
                                                  i_roll, mu_r, roll, dt, i_guard)
        torque_j = wp.vec3(0.0)
        if wp.static(reaction):
            torque_j, roll_j = wp.static(rolling_f)(-n, -w_rel, f_cap, k_secant, lever_j, r_star,
                                                    i_roll, mu_r, -roll, dt, i_guard)
        force = -(f_rep - f_coh) * n + ft
        return force, torque_i, torque_j, shear_new, roll_new

    return contact_law
