"""The fused steps (one thread, and the two-thread team) evaluate the Hertz-Mindlin law eight touching pairs at a time
(engine/native/vector_law.py): the same bits as the scalar law, on spheres of two
materials and rods (levers off the centre), with type A rolling and without, with clumps
switched off mid-run, and with chunks so small that most hold one sphere and a padded vector."""

from __future__ import annotations

import numpy as np
import pytest
from engine_helpers import Sim, rod_box
from test_engine_fused_steps import NAMES, advance

from warpdem.engine.contact.models import (ContactLaw, HertzNormal, MindlinTangential, NullRolling, RollingTypeA,
                                           RollingTypeC, SJKRCohesion)
from warpdem.engine.contact.models_effects import ViscoelasticHertzNormal
from warpdem.engine.native import vector_law as kv


def two_material_box(seed=11, n_side=5):
    """n_side^3 spheres of two materials (alternating; different friction, restitution and
    rolling friction per pair) thrown together in a cylinder on a floor."""
    from warpdem.engine.builder import ModelBuilder
    from warpdem.engine.materials import Material, MaterialTable, PairProperties
    from warpdem.engine.walls import CylinderWall, PlaneWall

    R = 0.01
    rng = np.random.default_rng(seed)
    mt = MaterialTable()
    mt.add_material(Material("a", density=2500.0, youngs_modulus=1e6, poisson_ratio=0.3))
    mt.add_material(Material("b", density=1200.0, youngs_modulus=3e6, poisson_ratio=0.25))
    mt.set_pair("a", "a", PairProperties(restitution=0.5, static_friction=0.5, rolling_friction=0.1))
    mt.set_pair("a", "b", PairProperties(restitution=0.3, static_friction=0.8, rolling_friction=0.05))
    mt.set_pair("b", "b", PairProperties(restitution=0.7, static_friction=0.2, rolling_friction=0.0))
    b = ModelBuilder(mt, gravity=(0, 0, -9.81))
    spacing = 2.05 * R
    k_sphere = 0
    for i in range(n_side):
        for j in range(n_side):
            for k in range(n_side):
                pos = np.array([i, j, k], float) * spacing - (n_side - 1) / 2 * spacing * np.array([1, 1, 0])
                pos += np.array([0, 0, 1.05 * R]) + rng.uniform(-0.02 * R, 0.02 * R, 3)
                b.add_sphere(R * rng.uniform(0.85, 1.0), "ab"[k_sphere % 2], pos, velocity=rng.normal(0, 0.4, 3),
                             angular_velocity=rng.normal(0, 20, 3))
                k_sphere += 1
    b.add_wall(PlaneWall("a"))
    b.add_wall(CylinderWall("b", radius=0.08, height=0.3))
    return b.finalize()


def run(make, law, vector: bool, switch_off=(), threads=1):
    sim = Sim(make(), law, threads=threads, cpu_native=True)
    if not vector:   # the same fused kernel, without the vector law's buffers: the scalar law
        sim.solver._scratch = [kv.make_scratch(0, "cpu") for _ in sim.solver._scratch]
    advance(sim, 1e-4, 250, True)
    if switch_off:   # clumps leave mid-run (their partners then skip them)
        active = sim.state.clump_active.numpy()
        active[list(switch_off)] = 0
        sim.state.clump_active.assign(active)
    advance(sim, 1e-4, 250, True)
    out = {name: getattr(sim.state, name).numpy().copy() for name in NAMES}
    out["loads"] = sim.previous.sphere_force.numpy().copy()
    out["torques"] = sim.previous.sphere_torque.numpy().copy()
    out["counts"] = sim.previous.sphere_contact_count.numpy().copy()
    out["history"] = sim.contacts.shear.numpy().copy()
    used = sim.solver._scratch[0].capacity > 0
    if threads > 1:
        assert sim.solver._cuts is not None   # (the team scattered)
    sim.solver.close()
    return out, used


CASES = {
    "spheres, two materials, type A": (two_material_box, ContactLaw(rolling=RollingTypeA()), (3, 40, 77)),
    "spheres, two materials, no rolling": (two_material_box, ContactLaw(), ()),
    "rods, type A": (rod_box, ContactLaw(rolling=RollingTypeA()), (5,)),
}


@pytest.mark.parametrize("threads", [1, 2])
@pytest.mark.parametrize("chunk_pairs", [kv.CHUNK_PAIRS, 8])
@pytest.mark.parametrize("case", list(CASES))
def test_vector_law_gives_the_scalar_laws_bits(case, chunk_pairs, threads, monkeypatch):
    """One thread, and the two-thread team (each member with its own buffers, over its range)."""
    make, law, switch_off = CASES[case]
    # chunk_pairs 8: a chunk's capacity is then the list length (24 slots), so most chunks hold a
    # sphere or two and end in a padded vector
    monkeypatch.setattr(kv, "CHUNK_PAIRS", chunk_pairs)
    vector, used = run(make, law, True, switch_off, threads)
    scalar, unused = run(make, law, False, switch_off, threads)
    assert used and not unused
    assert vector["counts"].sum() > 20 and np.abs(vector["history"]).max() > 0   # pairs touched
    for name in vector:
        assert np.array_equal(vector[name], scalar[name]), f"{case}: {name}"


def test_vector_law_supports_only_its_own_law():
    assert kv.supports(ContactLaw())
    assert kv.supports(ContactLaw(rolling=RollingTypeA()))
    assert kv.supports(ContactLaw(normal=HertzNormal(), tangential=MindlinTangential(), rolling=NullRolling()))
    assert not kv.supports(ContactLaw(rolling=RollingTypeC()))          # rolling history
    assert not kv.supports(ContactLaw(cohesion=SJKRCohesion()))
    assert not kv.supports(ContactLaw(normal=ViscoelasticHertzNormal(1e-3)))  # an effect's normal law
    with pytest.raises(ValueError, match="multiple of 8"):
        kv.make_scratch(12, "cpu")
    assert kv.scratch_capacity(24) == max(kv.CHUNK_PAIRS, 24) and kv.scratch_capacity(1000) == 1000


def test_native_snippets_read_the_records_layout():
    assert kv.with_record_offsets("SPHERE_RADIUS + CLUMP_ACTIVE * CLUMP_SIZE") == "12 + 56 * 60"
    with pytest.raises(KeyError, match="SPHERE_VELOCITY: sphere records have no field 'velocity'"):
        kv.with_record_offsets("SPHERE_VELOCITY")
