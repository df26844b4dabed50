"""Multi-sphere clumps: mass properties built into a Model against an independent float64 Monte
Carlo integration of the sphere union, and torque-free rotation of an asymmetric clump against
conservation laws and a float64 reference solution of Euler's equations.
"""


import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from engine_helpers import Sim, one_material_table
from warpdem.engine.builder import ModelBuilder
from warpdem.engine.rotations import quat_to_matrix

MASS_PROPERTY_RTOL = 0.01      # mass, principal moments vs Monte Carlo (issue 2)
COM_TOL_OF_EXTENT = 0.01       # COM error as a fraction of the clump's largest extent
MC_POINTS = 2_000_000          # Monte Carlo 1-sigma error ~1e-3 on these shapes
ANGULAR_MOMENTUM_RTOL = 1e-4   # free clump, world angular momentum
ENERGY_RTOL = 1e-3             # free clump, rotational kinetic energy
REFERENCE_OMEGA_RTOL = 1e-3    # free clump, world omega vs float64 Euler-equation reference

FLOAT32_POSITION_ULPS = 8       # rigid sphere distances, in float32 ulps of the position

DENSITY = 1000.0
MATERIAL = dict(density=DENSITY, youngs_modulus=1e7, poisson_ratio=0.3)
RADIUS = 0.002


def rod_spheres():
    """Five overlapping spheres on a line (spacing 0.6 diameters)."""
    c = np.zeros((5, 3))
    c[:, 0] = np.arange(5) * 1.2 * RADIUS
    return c, np.full(5, RADIUS)


def plate_spheres():
    """A 3 x 4 flat raft of overlapping spheres (spacing 0.7 diameters), plus a smaller sphere
    off the grid so no principal moments are equal."""
    gx, gy = np.meshgrid(np.arange(3) * 1.4 * RADIUS, np.arange(4) * 1.4 * RADIUS, indexing="ij")
    c = np.column_stack([gx.ravel(), gy.ravel(), np.zeros(12)])
    c = np.vstack([c, [3.5 * RADIUS, 0.5 * RADIUS, 0.4 * RADIUS]])
    r = np.append(np.full(12, RADIUS), 0.7 * RADIUS)
    return c, r


def in_arbitrary_frame(centres, seed):
    """Rotate and shift the shape so that the template frame is neither principal nor centred."""
    rot = Rotation.random(random_state=seed).as_matrix()
    return centres @ rot.T + np.array([0.013, -0.007, 0.021])


def monte_carlo_mass_properties(centres, radii, density, n_points, seed):
    """Float64 Monte Carlo estimate of (mass, COM, inertia tensor about the COM) of the union."""
    rng = np.random.default_rng(seed)
    lo = (centres - radii[:, None]).min(axis=0)
    hi = (centres + radii[:, None]).max(axis=0)
    box = float(np.prod(hi - lo))
    sums = np.zeros(10)  # count, first moments (3), second moments xx yy zz xy xz yz
    for chunk in range(0, n_points, 250_000):
        p = lo + (hi - lo) * rng.random((min(250_000, n_points - chunk), 3))
        inside = np.zeros(len(p), bool)
        for c, r in zip(centres, radii):
            inside |= np.sum((p - c) ** 2, axis=1) <= r * r
        q = p[inside]
        x, y, z = q.T
        sums += [len(q), x.sum(), y.sum(), z.sum(), (x * x).sum(), (y * y).sum(), (z * z).sum(),
                 (x * y).sum(), (x * z).sum(), (y * z).sum()]
    cell = box / n_points
    mass = density * sums[0] * cell
    com = sums[1:4] / sums[0]
    s = np.array([[sums[4], sums[7], sums[8]], [sums[7], sums[5], sums[9]], [sums[8], sums[9], sums[6]]])
    s = density * cell * s - mass * np.outer(com, com)  # second moment about the COM
    inertia = np.trace(s) * np.eye(3) - s
    return mass, com, inertia


@pytest.mark.parametrize("shape", ["rod", "plate"])
def test_clump_mass_properties_match_monte_carlo(shape):
    c, r = rod_spheres() if shape == "rod" else plate_spheres()
    c = in_arbitrary_frame(c, seed=7)
    mc_mass, mc_com, mc_inertia = monte_carlo_mass_properties(c, r, DENSITY, MC_POINTS, seed=11)

    b = ModelBuilder(one_material_table(**MATERIAL), gravity=(0, 0, 0))
    tid = b.add_template(shape, c, r, "m")
    placed_at = np.array([0.5, 0.25, 1.0])
    b.add_clump(tid, placed_at, orientation=(0, 0, 0, 1))
    model = b.finalize()
    sim = Sim(model)

    mass = float(model.clump_mass.numpy()[0])
    moments = model.clump_inertia.numpy()[0].astype(np.float64)
    q = sim.clump("clump_orientation")[0].astype(np.float64)
    # the template frame coincides with the world frame (identity orientation), so the world
    # sphere centres minus the clump position are the template centres minus the COM
    sphere_pos = sim.clump("sphere_position").astype(np.float64)
    com = np.mean(c - (sphere_pos - placed_at), axis=0)
    rot = quat_to_matrix(q)
    inertia_template = rot @ np.diag(moments) @ rot.T
    extent = float(np.ptp(np.vstack([c - r[:, None], c + r[:, None]]), axis=0).max())
    mc_moments = np.linalg.eigvalsh(mc_inertia)
    print(f"{shape}: mass {mass:.6g} vs MC {mc_mass:.6g}; COM error {np.linalg.norm(com - mc_com):.3g} m "
          f"(extent {extent:.3g} m); moments {np.sort(moments)} vs MC {mc_moments}")

    assert mass == pytest.approx(mc_mass, rel=MASS_PROPERTY_RTOL)
    assert np.linalg.norm(com - mc_com) < COM_TOL_OF_EXTENT * extent
    np.testing.assert_allclose(np.sort(moments), mc_moments, rtol=MASS_PROPERTY_RTOL)
    # the orientation carries the principal axes: the full tensor agrees, not only its spectrum
    np.testing.assert_allclose(inertia_template, mc_inertia, atol=MASS_PROPERTY_RTOL * mc_moments.max())
    # sphere offsets are rigid: pairwise distances are those of the template (to the float32
    # rounding of world positions of magnitude |placed_at|)
    d_engine = np.linalg.norm(sphere_pos[:, None] - sphere_pos[None], axis=-1)
    d_template = np.linalg.norm(c[:, None] - c[None], axis=-1)
    np.testing.assert_allclose(d_engine, d_template, atol=FLOAT32_POSITION_ULPS * np.finfo(np.float32).eps
                               * float(np.linalg.norm(placed_at)))


def euler_reference(moments, q0, omega0_world, t_end, t_eval):
    """Float64 torque-free rigid body: body-frame Euler equations plus quaternion kinematics.
    Returns world angular velocities (len(t_eval), 3)."""
    r0 = quat_to_matrix(q0)
    w0_body = r0.T @ omega0_world

    def rhs(_t, y):
        w = y[:3]
        qx, qy, qz, qw = y[3:]
        dw = np.array([(moments[1] - moments[2]) * w[1] * w[2] / moments[0],
                       (moments[2] - moments[0]) * w[2] * w[0] / moments[1],
                       (moments[0] - moments[1]) * w[0] * w[1] / moments[2]])
        # dq/dt = 1/2 q * (w_body, 0) for a body -> world quaternion
        wx, wy, wz = w
        dq = 0.5 * np.array([qw * wx + qy * wz - qz * wy,
                             qw * wy + qz * wx - qx * wz,
                             qw * wz + qx * wy - qy * wx,
                             -qx * wx - qy * wy - qz * wz])
        return np.concatenate([dw, dq])

    sol = solve_ivp(rhs, (0, t_end), np.concatenate([w0_body, q0]), t_eval=t_eval, rtol=1e-11,
                    atol=1e-12, method="DOP853")
    out = []
    for y in sol.y.T:
        q = y[3:] / np.linalg.norm(y[3:])
        out.append(quat_to_matrix(q) @ y[:3])
    return np.array(out)


def test_free_clump_conserves_angular_momentum_and_energy():
    c, r = plate_spheres()
    b = ModelBuilder(one_material_table(**MATERIAL), gravity=(0, 0, 0))
    tid = b.add_template("plate", in_arbitrary_frame(c, seed=3), r, "m")
    omega0 = np.array([4.0, -7.0, 11.0])  # [rad/s], not along a principal axis
    b.add_clump(tid, (0, 0, 0), orientation=(0.1, 0.2, 0.3, 0.9), angular_velocity=omega0)
    model = b.finalize()
    moments = model.clump_inertia.numpy()[0].astype(np.float64)
    assert np.ptp(moments) > 0.2 * moments.max() and np.min(np.diff(np.sort(moments))) > 0.05 * moments.max()
    sim = Sim(model)

    def invariants():
        rot = quat_to_matrix(sim.clump("clump_orientation")[0].astype(np.float64))
        w = sim.clump("clump_angular_velocity")[0].astype(np.float64)
        w_body = rot.T @ w
        return rot @ (moments * w_body), 0.5 * float(w_body @ (moments * w_body)), w

    l0, e0, w_start = invariants()
    np.testing.assert_allclose(w_start, omega0, rtol=1e-6)
    q0 = sim.clump("clump_orientation")[0].astype(np.float64)
    dt = 2e-4  # |omega| dt = 2.8e-3 rad per step
    n_blocks, block = 20, 500  # 10,000 steps, 2 s, ~25 rad/s x 2 s: several tumbling periods
    l_err = e_err = 0.0
    omegas = []
    for _ in range(n_blocks):
        sim.run(dt, block)
        l, e, w = invariants()
        l_err = max(l_err, float(np.linalg.norm(l - l0) / np.linalg.norm(l0)))
        e_err = max(e_err, abs(e - e0) / e0)
        omegas.append(w)
    times = dt * block * np.arange(1, n_blocks + 1)
    ref = euler_reference(moments, q0, omega0, times[-1], times)
    w_err = float(np.max(np.linalg.norm(np.array(omegas) - ref, axis=1)) / np.linalg.norm(omega0))
    swing = float(np.max(np.linalg.norm(ref - omega0, axis=1)) / np.linalg.norm(omega0))
    print(f"free clump: max |dL|/|L| {l_err:.2e}, max |dE|/E {e_err:.2e}, "
          f"max |w - w_ref|/|w0| {w_err:.2e} (w itself swings by {swing:.2f} |w0|)")
    assert swing > 0.3  # the world omega really precesses, so the reference check has teeth
    assert l_err < ANGULAR_MOMENTUM_RTOL
    assert e_err < ENERGY_RTOL
    assert w_err < REFERENCE_OMEGA_RTOL
