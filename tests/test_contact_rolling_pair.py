"""A rolling model's both-sides function (make_pair) against two calls of its one-side function
for i and for j's view (normal, relative rotation and history negated): the pair-once kernels
rely on the same bits, so the comparison is exact (np.array_equal), on random inputs that reach
every branch (zero relative rotation, zero mu_r, the stop-the-rotation guard on and off)."""

import numpy as np
import warp as wp

from warpdem.engine.contact.models import RollingTypeA, RollingTypeC
from warpdem.engine.solver.kernels_contact import rolling_pair_func


def _both_ways(rolling, seed=0, n_cases=4000):
    one_f = rolling.make()
    pair_f = rolling_pair_func(rolling)

    @wp.kernel(module="unique", enable_backward=False)
    def both(n: wp.array(dtype=wp.vec3), w: wp.array(dtype=wp.vec3), roll: wp.array(dtype=wp.vec3),
             scal: wp.array2d(dtype=float), out_pair: wp.array2d(dtype=wp.vec3),
             out_two: wp.array2d(dtype=wp.vec3)):
        k = wp.tid()
        f_rep, k_sec, lev_i, lev_j = scal[k, 0], scal[k, 1], scal[k, 2], scal[k, 3]
        r_star, i_roll, mu_r, dt, i_guard = scal[k, 4], scal[k, 5], scal[k, 6], scal[k, 7], scal[k, 8]
        ti, tj, ro = wp.static(pair_f)(n[k], w[k], f_rep, k_sec, lev_i, lev_j, r_star, i_roll, mu_r,
                                       roll[k], dt, i_guard)
        out_pair[k, 0] = ti
        out_pair[k, 1] = tj
        out_pair[k, 2] = ro
        ai, ra = wp.static(one_f)(n[k], w[k], f_rep, k_sec, lev_i, r_star, i_roll, mu_r, roll[k], dt, i_guard)
        aj, rb = wp.static(one_f)(-n[k], -w[k], f_rep, k_sec, lev_j, r_star, i_roll, mu_r, -roll[k], dt, i_guard)
        out_two[k, 0] = ai
        out_two[k, 1] = aj
        out_two[k, 2] = ra

    rng = np.random.default_rng(seed)
    n = rng.normal(size=(n_cases, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    w = rng.normal(size=(n_cases, 3)) * 10.0 ** rng.uniform(-6, 2, size=(n_cases, 1))
    w[::17] = 0.0                                           # no relative rotation
    roll = rng.normal(size=(n_cases, 3)) * 1e-3
    scal = np.column_stack([
        rng.uniform(0.0, 5.0, n_cases),                     # f_rep [N]
        rng.uniform(1e2, 1e5, n_cases),                     # k_secant [N/m]
        rng.uniform(1e-3, 5e-3, n_cases), rng.uniform(1e-3, 5e-3, n_cases),   # levers [m]
        rng.uniform(1e-3, 3e-3, n_cases),                   # r_star [m]
        10.0 ** rng.uniform(-11, -8, n_cases),              # i_roll [kg m^2]
        np.where(np.arange(n_cases) % 13 == 0, 0.0, rng.uniform(0.0, 0.5, n_cases)),   # mu_r
        np.full(n_cases, 1e-5),                             # dt [s]
        10.0 ** rng.uniform(-12, -6, n_cases),              # i_guard: the guard binds for some
    ])
    _both_ways.regimes = (scal[:, 6] * scal[:, 0] * scal[:, 2],                  # mu_r |Fn| lever_i
                          np.linalg.norm(w, axis=1) * scal[:, 8] / scal[:, 7])  # the guard's stop
    arrs = [wp.array(a.astype(np.float32), dtype=wp.vec3, device="cpu") for a in (n, w, roll)]
    scal_wp = wp.array(scal.astype(np.float32), dtype=float, device="cpu")
    out_pair = wp.zeros((n_cases, 3), dtype=wp.vec3, device="cpu")
    out_two = wp.zeros((n_cases, 3), dtype=wp.vec3, device="cpu")
    wp.launch(both, dim=n_cases, inputs=[*arrs, scal_wp, out_pair, out_two], device="cpu")
    return out_pair.numpy(), out_two.numpy()


def test_type_a_pair_gives_the_bits_of_two_one_side_calls():
    pair, two = _both_ways(RollingTypeA())
    assert np.array_equal(pair, two)
    # the inputs reached both the guard-limited and the mu_r-limited torque, and zero
    mag = np.linalg.norm(pair[:, 0], axis=1)
    coulomb, stop = _both_ways.regimes
    live = mag > 0.0
    assert (~live).sum() > 100 and live.sum() > 3000
    assert (coulomb[live] < stop[live]).sum() > 300 and (coulomb[live] > stop[live]).sum() > 300


def test_the_default_pair_of_a_model_without_one_is_its_two_calls():
    pair, two = _both_ways(RollingTypeC())
    assert np.array_equal(pair, two) and np.abs(pair[:, 2]).max() > 0.0
