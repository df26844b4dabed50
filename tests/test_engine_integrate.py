"""The isotropic rotation update of the integration pass against float64.

rotate_by_f32 turns a quaternion by omega dt with the exact rotation quaternion, using Taylor
polynomials for sin and cos below a half angle of 0.01; the result must match the float64 exact
rotation to float32 rounding over rotation angles from 1e-9 to 3 rad per step.
"""

import numpy as np
import warp as wp

from warpdem.engine.solver.kernels_integrate import rotate_by_f32

wp.config.quiet = True
QUAT_ATOL = 4e-7  # a few float32 ulp of a unit quaternion's components


@wp.kernel
def turn(q0: wp.array(dtype=wp.quat), omega: wp.array(dtype=wp.vec3), dt: float,
         out: wp.array(dtype=wp.quat)):
    i = wp.tid()
    out[i] = rotate_by_f32(q0[i], omega[i], dt)


def quat_mul(a, b):
    """Hamilton product of (x, y, z, w) quaternions, float64, rows."""
    av, aw = a[:, :3], a[:, 3:]
    bv, bw = b[:, :3], b[:, 3:]
    return np.c_[aw * bv + bw * av + np.cross(av, bv), aw * bw - (av * bv).sum(1, keepdims=True)]


def test_rotation_step_matches_float64_exact_rotation():
    rng = np.random.default_rng(3)
    n, dt = 20_000, 1e-3
    axis = rng.normal(size=(n, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    angle = np.exp(rng.uniform(np.log(1e-9), np.log(3.0), n))  # |omega| dt per step
    omega = axis * (angle / dt)[:, None]
    q0 = rng.normal(size=(n, 4))
    q0 /= np.linalg.norm(q0, axis=1, keepdims=True)
    out = wp.zeros(n, dtype=wp.quat)
    wp.launch(turn, n, [wp.array(q0, dtype=wp.quat), wp.array(omega, dtype=wp.vec3), dt, out])
    h = 0.5 * angle
    dq = np.c_[axis * np.sin(h)[:, None], np.cos(h)]
    exact = quat_mul(dq, q0)
    got = out.numpy().astype(np.float64)
    got *= np.sign((got * exact).sum(1))[:, None]  # q and -q are the same rotation
    err = np.abs(got - exact).max(axis=1)
    small = h < 0.01
    print(f"rotation step: worst |dq| {err.max():.2e} (polynomial branch {err[small].max():.2e}, "
          f"{small.sum()} of {n}; sin/cos branch {err[~small].max():.2e})")
    assert small.sum() > 1000 and (~small).sum() > 1000  # both branches exercised
    assert err.max() < QUAT_ATOL
