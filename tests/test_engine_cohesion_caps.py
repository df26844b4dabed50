"""The force SJKR cohesion's friction and rolling caps take, at kernel level (the composed law
alone), against closed form in float64: `cap_force=repulsive` (warpdem's default) caps the
tangential force at mu_s F_rep, `net` (LIGGGHTS 3.8) at mu_s abs(F_rep - k A); the normal force
is F_rep - k A either way, and without cohesion the two are the same law, bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from warpdem.engine.contact.models import ContactLaw, RollingTypeA, SJKRCohesion
from warpdem.errors import ConfigError

E_STAR, G_STAR, R_STAR, M_STAR, MU_S, MU_R = 5.0e6, 2.0e6, 2.5e-3, 1.0e-4, 0.5, 0.2
RTOL = 2e-6   # float32 kernel against float64 closed form, relative to the forces that enter


def _close(actual, expected, scale):
    """|actual - expected| <= RTOL x scale, element by element (F_rep - k A cancels: its error
    is the inputs' rounding, relative to F_rep + k A, not to the difference)."""
    assert np.all(np.abs(actual - expected) <= RTOL * scale), (actual, expected)


def _evaluate(law, deltas, k_coh, area):
    import warp as wp

    f = law.make()

    @wp.kernel(enable_backward=False)
    def evaluate(delta: wp.array(dtype=float), k_coh: float, area: wp.array(dtype=float),
                 force: wp.array(dtype=wp.vec3), torque: wp.array(dtype=wp.vec3)):
        k = wp.tid()
        # sliding along x with a stored shear far beyond the cap, spinning about y (a large inertia
        # guard: the type A torque is its cap mu_r F lever): both capped
        fo, t, tj, sh, ro = f(delta[k], wp.vec3(0.0, 0.0, 1.0), wp.vec3(0.01, 0.0, 0.0), wp.vec3(0.0, 1.0, 0.0),
                              R_STAR, M_STAR, R_STAR, R_STAR, 1.0e-9, E_STAR, G_STAR, 0.0, MU_S, MU_R, k_coh,
                              area[k], wp.vec3(-1.0, 0.0, 0.0), wp.vec3(0.0), 1.0e-5, 1.0e3)
        force[k] = fo
        torque[k] = t

    n = len(deltas)
    force = wp.zeros(n, dtype=wp.vec3, device="cpu")
    torque = wp.zeros(n, dtype=wp.vec3, device="cpu")
    wp.launch(evaluate, dim=n, device="cpu", inputs=[wp.array(np.float32(deltas), dtype=float, device="cpu"),
                                                      float(k_coh), wp.array(np.float32(area), dtype=float,
                                                                             device="cpu"), force, torque])
    return force.numpy().astype(np.float64), torque.numpy().astype(np.float64)


def test_the_caps_take_the_repulsive_or_the_net_normal_force():
    deltas = np.array([2e-5, 5e-5, 1e-4])
    d32 = deltas.astype(np.float32).astype(np.float64)
    area = math.pi * R_STAR * d32   # a contact disc; the law takes the area as given
    a32 = area.astype(np.float32).astype(np.float64)
    k = 3.0e5
    f_rep = 4.0 / 3.0 * E_STAR * math.sqrt(R_STAR) * d32 ** 1.5   # beta = 0: no dashpot
    f_coh = k * a32
    assert np.any(f_coh > f_rep) and np.any(f_coh < f_rep)   # both sides of F_rep = k A
    for cap_force, cap in (("repulsive", f_rep), ("net", np.abs(f_rep - f_coh))):
        law = ContactLaw(rolling=RollingTypeA(), cohesion=SJKRCohesion(cap_force=cap_force))
        force, torque = _evaluate(law, deltas, k, area)
        scale = f_rep + f_coh
        _close(-force[:, 2], f_rep - f_coh, scale)
        _close(np.abs(force[:, 0]), MU_S * cap, MU_S * scale)
        # type A: mu_r F R* against the relative rotation (about y)
        _close(np.abs(torque[:, 1]), MU_R * cap * R_STAR, MU_R * R_STAR * scale)


def test_without_cohesion_the_cap_choice_changes_no_bit():
    deltas = np.array([2e-5, 5e-5, 1e-4])
    area = math.pi * R_STAR * deltas
    outs = [_evaluate(ContactLaw(rolling=RollingTypeA(), cohesion=SJKRCohesion(cap_force=c)), deltas, 0.0, area)
            for c in ("repulsive", "net")]
    for a, b in zip(*outs):
        assert np.array_equal(a, b)


def test_an_unknown_cap_force_is_refused():
    with pytest.raises(ConfigError, match=r"contact\.cohesion\.cap_force = 'total'; allowed: \['repulsive', 'net'\]"):
        SJKRCohesion(cap_force="total")
