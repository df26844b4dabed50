"""Contact sub-models that the candidate unmodelled effects (warpdem.effects) switch in.

Same signatures as the families in warpdem.engine.contact.models, so the kernel factory composes
them unchanged. An effect at strength zero never switches these in (it leaves the law untouched),
which is what makes "strength 0 == base model" exact, bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass

import warp as wp

from warpdem.engine.contact.models import DAMPING_PREFACTOR as _DAMP
from warpdem.engine.contact.models import RollingTypeA, RollingTypeC


@dataclass(frozen=True)
class ViscoelasticHertzNormal:
    """Hertz with Tsuji damping (HertzNormal) plus a Kuwabara-Kono viscoelastic term
    A Sn vn, Sn = 2 E* sqrt(R* delta), A = `dissipation_time` [s]. The Tsuji term alone gives a
    velocity-independent restitution; the Kuwabara-Kono term dissipates a share that grows with
    impact speed (e falls like 1 - c (A v^{1/5}) for small A), i.e. velocity-dependent
    restitution. A = 0 gives HertzNormal's force (but the effect then keeps HertzNormal itself)."""

    dissipation_time: float = 0.0

    def make(self):
        a_kk = float(self.dissipation_time)

        @wp.func
        def _viscoelastic_hertz_normal(delta: float, vn: float, r_star: float, m_star: float,
                                       e_star: float, beta: float):
            sqrt_rd = wp.sqrt(r_star * delta)
            s_n = 2.0 * e_star * sqrt_rd
            f_elastic = (4.0 / 3.0) * e_star * sqrt_rd * delta
            f_damp = -wp.static(_DAMP) * beta * wp.sqrt(s_n * m_star) * vn
            f_kk = wp.static(a_kk) * s_n * vn
            f = wp.max(f_elastic + f_damp + f_kk, 0.0)
            return f, (4.0 / 3.0) * e_star * sqrt_rd

        return _viscoelastic_hertz_normal


@dataclass(frozen=True)
class BlendedRolling:
    """Rolling torque (1 - w) tau_base + w tau_C: a continuous path from the base rolling model
    (type A by default) to type C (elastic-plastic spring-dashpot, RollingTypeC). The spring
    history is type C's (the base model's type A keeps none). w = `weight` in [0, 1]."""

    weight: float = 0.0
    base: object = RollingTypeA()
    target: object = RollingTypeC()

    def make(self):
        w = float(self.weight)
        base_f = self.base.make()
        target_f = self.target.make()

        @wp.func
        def _blended_rolling(n: wp.vec3, w_rel: wp.vec3, f_rep: float, k_secant: float, lever: float,
                             r_star: float, i_roll: float, mu_r: float, roll: wp.vec3, dt: float,
                             i_guard: float):
            t_a, r_a = wp.static(base_f)(n, w_rel, f_rep, k_secant, lever, r_star, i_roll, mu_r, roll, dt,
                                         i_guard)
            t_c, r_c = wp.static(target_f)(n, w_rel, f_rep, k_secant, lever, r_star, i_roll, mu_r, roll, dt,
                                           i_guard)
            return (1.0 - wp.static(w)) * t_a + wp.static(w) * t_c, r_c

        return _blended_rolling
