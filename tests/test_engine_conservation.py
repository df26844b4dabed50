"""Conservation and determinism: an elastic (e = 1) sphere bouncing on a wall keeps its energy,
an oblique two-body collision with friction and spin conserves momentum to float32 rounding,
and the CPU results are bit-identical between runs and between 1 and 2 host threads.
"""

import math

import numpy as np
import pytest

from engine_helpers import Sim, effective_modulus, granular_box, hertz_impact, one_material_table, rod_box
from warpdem.engine.builder import ModelBuilder
from warpdem.engine.walls import PlaneWall

BOUNCE_ENERGY_RTOL = 0.005     # energy over ten bounces (issue 2)
MOMENTUM_RTOL = 1e-5           # |dp| / |p| of the two-body collision, float32 (issue 2)
ANGULAR_MOMENTUM_RTOL = 1e-5   # |dL| / |L| of the same collision about the system COM

R = 0.01
SOFT = dict(density=2500.0, youngs_modulus=1e6, poisson_ratio=0.3)
G = 9.81


def test_elastic_bouncing_keeps_energy_over_ten_bounces():
    """Dropped from rest at h = 2 cm. The energy at each apex (vz = 0, so the half-step offset
    between the integrator's positions and velocities does not enter) is m g (z_apex - R) + the
    (zero) horizontal kinetic energy; it must stay within 0.5 % of m g h. Soft material: the
    closed form is material-independent; dt = t_c / 50."""
    h = 0.02
    mt = one_material_table(restitution=1.0, static_friction=0.3, **SOFT)
    b = ModelBuilder(mt, gravity=(0, 0, -G))
    b.add_sphere(R, "m", (0, 0, R + h))
    b.add_wall(PlaneWall("m"))
    model = b.finalize()
    m = float(model.host["clump_mass"][0])
    t_c = hertz_impact(m, R, effective_modulus(SOFT["youngs_modulus"], SOFT["poisson_ratio"]),
                       math.sqrt(2 * G * h))[2]
    dt = t_c / 50
    sim = Sim(model)
    st = {"vz": 0.0, "apex": [], "contacts": 0, "in_contact": False}

    def watch(s):
        z = float(s.state.clump_position.numpy()[0, 2])
        vz = float(s.state.clump_velocity.numpy()[0, 2])
        if z < R and not st["in_contact"]:
            st["contacts"] += 1
        st["in_contact"] = z < R
        if st["vz"] > 0 >= vz:
            st["apex"].append(z)
        st["vz"] = vz
        return len(st["apex"]) >= 10

    sim.run(dt, int(12 * 2 * math.sqrt(2 * h / G) / dt), watch)
    errors = [(z - R) / h - 1 for z in st["apex"]]
    print(f"bounce apex energy errors: {', '.join(f'{e:+.1e}' for e in errors)}")
    assert st["contacts"] == 10 and len(errors) == 10
    assert max(abs(e) for e in errors) < BOUNCE_ENERGY_RTOL


def two_body_collision():
    """Unequal spheres, oblique, friction on (it slides and sticks), both spinning."""
    r2 = 0.007
    mt = one_material_table(restitution=0.6, static_friction=0.5, **SOFT)
    b = ModelBuilder(mt, gravity=(0, 0, 0))
    b.add_sphere(R, "m", (0, 0, 0), velocity=(1.0, 0.3, -0.1), angular_velocity=(0, 5, 40))
    b.add_sphere(r2, "m", (R + r2 + 1e-5, 0.4 * r2, 0.3 * r2), velocity=(-0.5, 0, 0.2),
                 angular_velocity=(10, 0, -30))
    return b.finalize()


def momenta(sim):
    m = sim.model.host["clump_mass"].astype(np.float32).astype(np.float64)
    inertia = sim.model.clump_inertia.numpy().astype(np.float64)
    x = sim.clump("clump_position").astype(np.float64)
    v = sim.clump("clump_velocity").astype(np.float64)
    w = sim.clump("clump_angular_velocity").astype(np.float64)
    p = (m[:, None] * v).sum(axis=0)
    com = (m[:, None] * x).sum(axis=0) / m.sum()
    # spheres: isotropic inertia, so I w needs no rotation
    ang = (np.cross(x - com, m[:, None] * v) + inertia * w).sum(axis=0)
    return p, ang


def test_two_body_oblique_collision_conserves_momentum():
    model = two_body_collision()
    sim = Sim(model)
    p0, l0 = momenta(sim)
    dt = 1e-5  # t_c of this pair is ~3.5e-3 s
    seen = {"touched": False}

    def separated(s):
        n = int(s.previous.sphere_contact_count.numpy().sum())
        seen["touched"] |= n > 0
        return seen["touched"] and n == 0

    sim.run(dt, 20000, separated)
    assert seen["touched"]
    p1, l1 = momenta(sim)
    v = sim.clump("clump_velocity")
    w = sim.clump("clump_angular_velocity")
    dp = float(np.linalg.norm(p1 - p0) / np.linalg.norm(p0))
    dl = float(np.linalg.norm(l1 - l0) / np.linalg.norm(l0))
    print(f"collision: |dp|/|p| {dp:.2e}, |dL|/|L| {dl:.2e}; velocities changed by "
          f"{np.linalg.norm(v - model.host['clump_velocity'], axis=1)}, spins by "
          f"{np.linalg.norm(w - model.host['clump_angular_velocity'], axis=1)}")
    # the collision really exchanged momentum and spin (friction acted)
    assert np.all(np.linalg.norm(v - model.host["clump_velocity"], axis=1) > 0.1)
    assert np.all(np.linalg.norm(w - model.host["clump_angular_velocity"], axis=1) > 1.0)
    assert dp < MOMENTUM_RTOL
    assert dl < ANGULAR_MOMENTUM_RTOL


def run_box(threads, steps=400, law=None, box=None, **solver_kwargs):
    sim = Sim(granular_box(**(box or {})), law, threads=threads, **solver_kwargs)
    contacts = 0
    for _ in range(steps // 50):
        sim.run(1e-4, 50)  # dt = 0.04 x the Rayleigh time of the soft material
        contacts = max(contacts, int(sim.previous.sphere_contact_count.numpy().sum()))
    arrays = {**sim.state.numpy(), "sphere_force": sim.previous.sphere_force.numpy().copy(),
              "sphere_torque": sim.previous.sphere_torque.numpy().copy(),
              "pair_shear": pair_shear(sim.contacts), "wall_shear": sim.contacts.wall_shear.numpy().copy()}
    return {k: np.array(a, copy=True) for k, a in arrays.items()}, contacts, sim.contacts.rebuilds


def pair_shear(contacts):
    """(n, 5) rows (i, j, shear) of every listed pair j > i, the history its owner i keeps
    (the fused steps list only j > i, the GPU's schedule both sides: compare pairs, not slots)."""
    k = contacts.slots
    count, index = contacts.neighbour_count.numpy(), contacts.neighbour_index.numpy()
    shear = contacts.shear.numpy()
    rows = [(i, index[i * k + s], *shear[i * k + s]) for i in range(len(count))
            for s in range(count[i]) if index[i * k + s] > i]
    return np.array(rows, dtype=np.float64).reshape(-1, 5)


def test_runs_are_deterministic_for_one_and_two_threads():
    """Repeat runs are bit-identical for a given thread count. Two threads on the GPU's schedule
    (pair + gather kernels, cpu_native off) reproduce one thread bit for bit; the native team
    groups each sphere's sums by thread, so it agrees with one thread to float32 rounding
    (amplified by 400 steps of contacts)."""
    a, contacts, rebuilds = run_box(threads=1)
    b, _, _ = run_box(threads=1)
    c, _, _ = run_box(threads=2)
    d, _, _ = run_box(threads=2)
    g, _, _ = run_box(threads=2, cpu_native=False)
    print(f"determinism: {len(a['clump_position'])} spheres, up to {contacts} sphere contacts, "
          f"{rebuilds} list rebuilds")
    assert contacts > 50 and rebuilds > 1  # the run exercised contacts, history and rebuilds
    for name in a:
        assert np.array_equal(a[name], b[name]), f"{name} differs between identical runs"
        assert np.array_equal(c[name], d[name]), f"{name} differs between identical 2-thread runs"
    for name in ("clump_position", "clump_velocity", "sphere_force", "wall_shear"):
        assert np.array_equal(a[name], g[name]), f"{name} differs between 1 thread and 2 gathering"
    dx = np.abs(a["clump_position"] - c["clump_position"]).max()
    dv = np.abs(a["clump_velocity"] - c["clump_velocity"]).max() / np.abs(a["clump_velocity"]).max()
    print(f"1 vs 2 scattering threads after 400 steps: |dx| {dx:.2e} m, |dv|/max|v| {dv:.2e}")
    assert dx < 1e-5 * 0.12 and dv < 1e-3


@pytest.mark.parametrize("rolling", ["type_a", "type_c_sjkr"])
def test_scatter_kernel_is_bit_identical_to_pair_and_gather(rolling):
    """The CPU's fused steps add each pair's reaction to the partner at once (scatter); the GPU's
    schedule stores it per slot and gathers. Warp's CPU backend runs a launch's threads in
    ascending order, so the sums are taken in the same order: the two must agree to the last
    bit, with and without rolling history (type C) and with cohesion."""
    from warpdem.engine.contact.models import ContactLaw, RollingTypeA, RollingTypeC, SJKRCohesion

    law = (ContactLaw(rolling=RollingTypeA()) if rolling == "type_a"
           else ContactLaw(rolling=RollingTypeC(), cohesion=SJKRCohesion()))
    box = dict(rolling_friction=0.3, cohesion=2e4)
    a, contacts, _ = run_box(threads=1, law=law, box=box, cpu_native=True)
    c, _, _ = run_box(threads=1, law=law, box=box, cpu_native=False)
    assert contacts > 50
    for name in a:
        assert np.array_equal(a[name], c[name]), f"{name} differs between scatter and pair+gather"


@pytest.mark.parametrize("threads,shape", [(1, "spheres"), (2, "spheres"), (1, "rods"), (2, "rods")])
def test_dense_cell_list_equals_the_hash_grid(threads, shape):
    """The CPU builds its Verlet lists from a dense cell list (SolverDEM._bin; for the scatter
    path's half list each cell read from the top down, left below the first sphere past the
    clump's own); the hash grid (the GPU path, and the CPU's for very sparse domains) must give
    the same sorted lists, hence the same run bit for bit, rebuilds included. One clump
    deactivated: never listed. Rods: clump-mates share cells and are never listed."""
    def run(dense):
        model = granular_box(n_side=5) if shape == "spheres" else rod_box()
        sim = Sim(model, threads=threads)
        if not dense:
            sim.solver.MAX_DENSE_CELLS = 0
        active = sim.state.clump_active.numpy()
        active[7] = 0
        sim.state.clump_active.assign(active)
        lists = []
        for _ in range(6):
            sim.run(1e-4, 50)
            k = sim.contacts.slots
            count, index = sim.contacts.neighbour_count.numpy(), sim.contacts.neighbour_index.numpy()
            lists.append([tuple(index[i * k:i * k + count[i]]) for i in range(len(count))])
        return sim, lists

    a, lists_a = run(True)
    b, lists_b = run(False)
    assert a.contacts.rebuilds == b.contacts.rebuilds >= 3
    assert a.solver._cell_start is not None and b.solver._cell_start is None   # each path ran
    assert lists_a == lists_b
    start = int(a.model.clump_sphere_start.numpy()[7])
    off = range(start, start + int(a.model.clump_sphere_count.numpy()[7]))   # clump 7's spheres
    assert all(j not in row for step in lists_a for row in step for j in off)
    assert not any(lists_a[-1][j] for j in off)
    assert sum(len(r) for r in lists_a[-1]) > (100 if shape == "spheres" else 30)   # not empty lists
    if shape == "rods":   # no sphere lists its own clump-mates
        clump_of = a.model.sphere_clump.numpy()
        assert all(clump_of[j] != clump_of[i] for step in lists_a for i, row in enumerate(step) for j in row)
    for key, value in a.state.numpy().items():
        np.testing.assert_array_equal(value, b.state.numpy()[key], err_msg=key)
