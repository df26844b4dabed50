"""Storage order (engine/storage_order.py, SolverDEM.reorder, Simulation.sort_storage): clumps and
their spheres permuted in memory give the same dynamics (to rounding: only the force sums' order
changes), every output stays in the order the model was built in, a checkpoint resumes bit for
bit across sorts, and a particle factory keeps filling the right slots.

Tolerances: after a permutation that reverses every pair's roles (so each half-list history
moves to the partner, negated), 20 steps agree to TOL_VELOCITY; the same 20 steps with the
history dropped instead differ by more than 100 x that (the test can see a wrong history)."""

import os

import numpy as np
import pytest

from engine_helpers import one_material_table
from warpdem.engine import storage_order as so
from warpdem.engine.builder import ModelBuilder
from warpdem.engine.contact.models import ContactLaw, RollingTypeC
from warpdem.engine.factory import BoxRegion, ParticleFactory
from warpdem.engine.rotations import quat_to_matrix, random_quaternions
from warpdem.engine.simulation import SORT_INTERVAL, SORT_MIN_SPHERES, Simulation
from warpdem.engine.walls import CylinderWall, PlaneWall
from warpdem.errors import ConfigError

DT = 1e-4
TOL_VELOCITY = 1e-6   # [m/s] (the clumps move at ~0.1-1 m/s; float32 rounding after 20 steps)
R = 0.01


def mixed_model(seed=2, n=48, active=None, side=3):
    """Spheres and 3-sphere rods interleaved at random (so sphere blocks of different lengths
    move past each other), soft, thrown at each other in a cylinder on a floor; `side` x `side`
    clumps a layer."""
    rng = np.random.default_rng(seed)
    mt = one_material_table(restitution=0.5, static_friction=0.5, rolling_friction=0.2, density=2500.0,
                            youngs_modulus=1e6, poisson_ratio=0.3)
    b = ModelBuilder(mt, gravity=(0, 0, -9.81))
    sphere = b.sphere_template(R, "m")
    rod = b.add_template("rod", [[-1.2 * R, 0, 0], [0, 0, 0], [1.2 * R, 0, 0]], [R] * 3, "m")
    spacing = 4.6 * R
    for k in rng.permutation(side * side * (n // (side * side) + 1))[:n]:
        i, j, layer = k % side, (k // side) % side, k // (side * side)
        pos = np.array([i - 1.0, j - 1.0, 0.0]) * spacing + [0, 0, 2.5 * R + layer * 5.0 * R]
        pos += rng.uniform(-0.05 * R, 0.05 * R, 3)
        tmpl = rod if rng.random() < 0.5 else sphere
        b.add_clump(tmpl, pos, orientation=random_quaternions(rng, 1)[0], velocity=rng.normal(0, 0.5, 3),
                    angular_velocity=rng.normal(0, 5, 3), active=True if active is None else bool(active[k % len(active)]))
    b.add_wall(PlaneWall("m"))
    b.add_wall(CylinderWall("m", radius=0.08 * side / 3, height=0.4))
    return b.finalize()


def make(threads=1, sort_interval=0, cpu_native=True, **kw):
    return Simulation(mixed_model(**kw), ContactLaw(rolling=RollingTypeC()), dt=DT,
                      solver_options={"threads": threads, "cpu_native": cpu_native}, sort_interval=sort_interval)


# ------------------------------------------------------------------------------ pure NumPy
def test_cell_order_sorts_active_clumps_by_cell_and_keeps_inactive_slots():
    rng = np.random.default_rng(0)
    p = rng.uniform(0, 1, (200, 3))
    active = rng.random(200) < 0.7
    order = so.cell_order(p, active, 0.1)
    assert sorted(order) == list(range(200))
    assert np.array_equal(order[~active], np.nonzero(~active)[0])       # inactive stay put
    assert set(order[active]) == set(np.nonzero(active)[0])            # active to active slots
    ijk = np.floor((p[order[active]] - p[active].min(0)) / 0.1).astype(int)
    key = (ijk[:, 2] * 10 + ijk[:, 1]) * 10 + ijk[:, 0]
    assert np.all(np.diff(key) >= 0)
    with pytest.raises(ConfigError, match="cell"):
        so.cell_order(p, active, 0.0)


def test_slabs_run_the_slowest_axis_along_the_longest_extent():
    """For a team's ranges: a bed 1.0 long in y, 0.5 in x, 0.2 deep is ordered y slowest, then
    z, x fastest, so a range cut at any index is a slab of whole y cells (the cut's
    cross-section 5 x 2 cells, not 5 x 10); without slabs z stays slowest."""
    rng = np.random.default_rng(1)
    p = rng.uniform(0, 1, (2000, 3)) * np.array([0.5, 1.0, 0.2])
    active = np.ones(2000, bool)
    order = so.cell_order(p, active, 0.1, slabs=True)
    ijk = np.floor((p[order] - p.min(0)) / 0.1).astype(int)
    assert ijk.max(0).tolist() == [4, 9, 1]
    assert np.all(np.diff((ijk[:, 1] * 2 + ijk[:, 2]) * 5 + ijk[:, 0]) >= 0)
    cut = 1000   # a range cut at any index ends within one y slab of cells
    assert ijk[cut:, 1].min() >= ijk[:cut, 1].max() and np.all(np.diff(ijk[:, 1]) >= 0)
    plain = np.floor((p[so.cell_order(p, active, 0.1)] - p.min(0)) / 0.1).astype(int)
    assert np.all(np.diff(plain[:, 2]) >= 0) and not np.all(np.diff(plain[:, 1]) >= 0)


def test_the_team_sorts_in_slabs_and_one_thread_as_before():
    assert make(threads=2).solver.storage_slabs == ((os.cpu_count() or 1) >= 2)
    assert not make(threads=1).solver.storage_slabs
    assert not make(threads=2, cpu_native=False).solver.storage_slabs


def test_sphere_order_moves_whole_blocks():
    start, count = np.array([0, 1, 4, 6]), np.array([1, 3, 2, 1])
    perm, new_start, clump = so.sphere_order(np.array([2, 0, 3, 1]), start, count)
    assert perm.tolist() == [4, 5, 0, 6, 1, 2, 3]
    assert new_start.tolist() == [0, 2, 3, 4]
    assert clump.tolist() == [0, 0, 1, 2, 3, 3, 3]


@pytest.mark.parametrize("half", [True, False])
def test_remapped_lists_come_back_under_the_inverse_permutation(half):
    rng = np.random.default_rng(1)
    ns, slots = 60, 16   # (room for every partner: a list is never cut short)
    count = np.zeros(ns, np.int32)
    index = np.zeros(ns * slots, np.int32)
    pairs = set()
    while len(pairs) < 120:
        i, j = sorted(rng.choice(ns, 2, replace=False))
        pairs.add((i, j))
    rows = {i: [] for i in range(ns)}
    for i, j in pairs:
        rows[i].append(j)
        if not half:
            rows[j].append(i)
    for i in range(ns):
        part = sorted(rows[i])[:slots]
        count[i] = len(part)
        index[i * slots:i * slots + len(part)] = part
    shear = rng.normal(size=(ns * slots, 3)).astype(np.float32)
    roll = rng.normal(size=(ns * slots, 3)).astype(np.float32)
    if not half:   # a full list's history is its lower sphere's: the higher one's slot holds none
        higher = index < np.repeat(np.arange(ns), slots)
        shear[higher] = roll[higher] = 0.0
    perm = rng.permutation(ns)
    c2, i2, s2, r2 = so.remap_pair_lists(count, index, shear, roll, perm, slots, half)
    for a in range(ns):   # sorted rows, a half list only above its sphere
        row = i2[a * slots:a * slots + c2[a]]
        assert np.all(np.diff(row) > 0)
        if half:
            assert np.all(row > a)
    c3, i3, s3, r3 = so.remap_pair_lists(c2, i2, s2, r2, so.inverse(perm), slots, half)
    used = (np.arange(slots)[None, :] < count[:, None]).ravel()
    assert np.array_equal(c3, count)
    assert np.array_equal(i3[used], index[used])
    assert np.array_equal(s3[used], shear[used]) and np.array_equal(r3[used], roll[used])


# ------------------------------------------------------------------------------ the engine
@pytest.mark.parametrize("threads,native", [(1, True), (2, True), (1, False)])
def test_a_reversed_storage_gives_the_same_dynamics(threads, native):
    """The native schedule's half lists and the GPU schedule's full ones (cpu_native off)."""
    a, b, nohist = (make(threads, cpu_native=native) for _ in range(3))
    for s in (a, b, nohist):
        s.step(3000)   # a heap: contacts with history (shear and type C rolling) everywhere
    assert a.frame()["clump_contacts"].sum() > 60
    b.reorder_storage(np.arange(b.model.clump_capacity)[::-1].copy())
    assert not np.array_equal(b.clump_order, np.arange(len(b.clump_order)))
    nohist.contacts.shear.zero_()
    nohist.contacts.roll.zero_()
    for s in (a, b, nohist):
        s.step(20)
    fa, fb, fn = a.frame(), b.frame(), nohist.frame()
    moving = np.abs(fa["clump_velocity"]).max()
    assert moving > 0.05
    for key in ("clump_velocity", "clump_angular_velocity"):
        assert np.abs(fa[key] - fb[key]).max() < TOL_VELOCITY * (1 if key == "clump_velocity" else 100 / R)
    assert np.abs(fa["clump_velocity"] - fn["clump_velocity"]).max() > 100 * TOL_VELOCITY
    assert np.abs(fa["sphere_position"] - fb["sphere_position"]).max() < 1e-8
    assert np.array_equal(fa["active"], fb["active"])
    for s in (a, b, nohist):
        s.close()


def test_outputs_stay_in_the_order_the_model_was_built_in():
    a, b = make(), make()
    static = a.static_data()
    b.reorder_storage(np.random.default_rng(4).permutation(b.model.clump_capacity))
    sb = b.static_data()
    for field in ("sphere_radius", "sphere_clump", "sphere_offset", "clump_type", "clump_mass"):
        assert np.array_equal(getattr(static, field), getattr(sb, field)), field
    fa, fb = a.frame(), b.frame()
    for key in fa:
        assert np.array_equal(fa[key], fb[key]), key
    # the storage itself did move, consistently: each sphere on its clump's pose
    h = b.host
    s = b.state.numpy()
    rot = quat_to_matrix(s["clump_orientation"].astype(np.float64))[h["sphere_clump"]]
    placed = s["clump_position"][h["sphere_clump"]] + np.einsum("nij,nj->ni", rot, h["sphere_offset"])
    assert np.abs(placed - s["sphere_position"]).max() < 1e-6
    assert np.array_equal(b.solver._bodies.clump_sphere_start.numpy(), h["clump_sphere_start"])
    assert np.array_equal(b.solver._bodies.sphere_clump.numpy(), h["sphere_clump"])
    assert not np.array_equal(h["clump_mass"], a.host["clump_mass"])
    # and the model did not: it stays as built, its arrays and their host copies
    for key, v in b.model.host.items():
        assert np.array_equal(v, a.model.host[key]), key
    for name in ("clump_mass", "clump_sphere_start", "sphere_clump", "sphere_offset", "sphere_radius"):
        assert np.array_equal(getattr(b.model, name).numpy(), getattr(a.model, name).numpy()), name
    assert np.array_equal(b.clump_array("clump_position"), a.clump_array("clump_position"))
    assert np.array_equal(b.clump_contacts(), a.clump_contacts())


def test_sorting_every_interval_resumes_bit_for_bit(tmp_path):
    ref = make(sort_interval=100)
    ref.step(250)
    assert ref._sorted_at == 200 and not np.array_equal(ref.clump_order, np.arange(len(ref.clump_order)))
    path = ref.save_checkpoint(tmp_path / "c.npz")
    ref.step(200)
    again = make(sort_interval=100)
    again.load_checkpoint(path)
    assert np.array_equal(again.clump_order, np.load(path)["clump_order"])
    again.step(200)
    fa, fb = ref.frame(), again.frame()
    for key in fa:
        assert np.array_equal(fa[key], fb[key]), key
    assert np.array_equal(ref.clump_order, again.clump_order)


def test_a_factory_fills_the_right_slots_between_sorts():
    sim = Simulation(mixed_model(n=64, active=[False]), ContactLaw(), dt=DT, sort_interval=50)
    factory = ParticleFactory(sim, BoxRegion((-0.09, -0.09, 0.0), (0.09, 0.09, 0.25)), np.random.default_rng(3))
    inserted = 0
    for _ in range(4):
        inserted += factory.insert(max_count=16)
        sim.step(120)
    assert inserted == 64 and sim.state.clump_active.numpy().sum() == 64
    h = sim.host
    s = sim.state.numpy()
    rot = quat_to_matrix(s["clump_orientation"].astype(np.float64))[h["sphere_clump"]]
    placed = s["clump_position"][h["sphere_clump"]] + np.einsum("nij,nj->ni", rot, h["sphere_offset"])
    assert np.abs(placed - s["sphere_position"]).max() < 1e-6
    assert sim._sorted_at == 450 and not np.array_equal(sim.clump_order, np.arange(64))
    # the inserted mass (by template) is what was built
    assert np.isclose(factory.inserted_mass, sim.host["clump_mass"].sum())


def test_default_sorts_only_large_models_and_bad_intervals_are_named():
    assert make(sort_interval=None).sort_interval == 0
    mt = one_material_table(density=1000.0, youngs_modulus=1e6, poisson_ratio=0.3)
    b = ModelBuilder(mt)
    t = b.sphere_template(R, "m")
    n = int(np.ceil(SORT_MIN_SPHERES ** (1 / 3)))
    for i in range(n ** 3):
        b.add_clump(t, [3 * R * (i % n), 3 * R * ((i // n) % n), 3 * R * (i // n // n) + 2 * R])
    big = Simulation(b.finalize(), dt=DT)
    assert big.sort_interval == SORT_INTERVAL
    with pytest.raises(ConfigError, match="sort_interval"):
        make(sort_interval=-5)


def test_two_threads_sort_in_slabs_and_keep_one_threads_bits(monkeypatch):
    """The team sorts its storage in slabs (SolverDEM.storage_slabs); one thread sorted in the
    same slabs gives the same bits (and the slabs are another order than one thread's own)."""
    two = make(2, sort_interval=100, side=6)   # (a bed wider than deep: slabs across x or y)
    if not two.solver.storage_slabs:
        pytest.skip("one CPU: no team")
    cell_order = so.cell_order
    monkeypatch.setattr(so, "cell_order", lambda *args, slabs=False: cell_order(*args, slabs=True))
    one = make(1, sort_interval=100, side=6)
    assert not one.solver.storage_slabs
    one.step(700)
    two.step(700)
    assert one.storage_sorts == two.storage_sorts >= 5
    assert np.array_equal(one.clump_order, two.clump_order)
    f1, f2 = one.frame(), two.frame()
    for key in f1:
        assert np.array_equal(f1[key], f2[key]), key
    s = two.state
    args = (s.clump_position.numpy(), s.clump_active.numpy(), two.solver.cell)
    assert not np.array_equal(cell_order(*args, slabs=True), cell_order(*args))
    one.close()
    two.close()
