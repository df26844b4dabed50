"""Each sphere evaluates only the walls near it at the last list rebuild (build_wall_list), for
any number of walls: a run must be bit for bit the run that evaluates every wall at every step.
Here 41 plates (the inclined-plate test has one per throw: 50 at scale=bench, beyond the 32 a
bit mask could hold) and one sphere under a stack of more plates than its list has slots."""

from __future__ import annotations

import numpy as np
import warp as wp
from engine_helpers import Sim, one_material_table

from warpdem.engine.builder import ModelBuilder
from warpdem.engine.contact.models import ContactLaw, RollingTypeA
from warpdem.engine.solver import solver_dem
from warpdem.engine.walls import RectangleWall
from warpdem.types import WALL_LIST_STRIDE, WALL_NEAR_SLOTS, WallData

R = 0.004
PLATES = 30
STACK = WALL_NEAR_SLOTS + 3


def model():
    mt = one_material_table(density=1000.0, youngs_modulus=5e6, poisson_ratio=0.3, restitution=0.5,
                            static_friction=0.4, rolling_friction=0.05)
    b = ModelBuilder(mt, gravity=(0, 0, -9.81))
    rod = b.add_template("rod", [[k * 1.5 * R, 0, 0] for k in range(3)], [R] * 3, "m")
    tilt = np.array([0.0, -np.sin(0.3), np.cos(0.3)])
    for k in range(PLATES):  # a rod dropped on each tilted plate, the plates 5 cm apart
        b.add_wall(RectangleWall("m", origin=(0.0, 0.05 * k, 0.0), normal=tuple(tilt), axis_u=(1, 0, 0),
                                 half_extent=(0.03, 0.02)))
        b.add_clump(rod, (-0.004, 0.05 * k, R / np.cos(0.3) + 5e-4 + 2e-4 * (k % 4)), velocity=(0.0, 0.0, -0.2))
    for k in range(STACK):  # a stack of plates 0.1 mm apart, all near the sphere dropped on it
        b.add_wall(RectangleWall("m", origin=(0.3, 0.0, -1e-4 * k), normal=(0, 0, 1), axis_u=(1, 0, 0),
                                 half_extent=(0.02, 0.02)))
    b.add_sphere(R, "m", (0.3, 0.0, R + 5e-4), velocity=(0.0, 0.0, -0.3))
    return b.finalize()


@wp.kernel
def every_wall(walls: wp.array(dtype=WallData), wall_count: int, time: float, skin: float, offset: int,
               end: int, block: int, sphere_position: wp.array(dtype=wp.vec3),
               sphere_radius: wp.array(dtype=float), mask_moving: int, wall_near: wp.array(dtype=wp.int32),
               sync: wp.array(dtype=wp.int32), sync_epoch: int, sync_role: int, sync_workers: int):
    """The reference: no list, every sphere evaluates every wall."""
    for i in range(offset + wp.tid() * block, wp.min(offset + wp.tid() * block + block, end)):
        wall_near[i * WALL_LIST_STRIDE] = -1


def run(monkeypatch, reference: bool, threads: int, steps=1500, dt=2e-5):
    with monkeypatch.context() as mp:
        if reference:
            mp.setattr(solver_dem.kb, "build_wall_list", every_wall)
        sim = Sim(model(), ContactLaw(rolling=RollingTypeA()), threads=threads)
        evaluated, overflowed, touched = 0, False, np.zeros(sim.model.sphere_count, bool)
        for _ in range(steps // 50):
            sim.run(dt, 50)
            counts = sim.contacts.wall_near.numpy()[::WALL_LIST_STRIDE]
            evaluated += int(np.where(counts < 0, sim.model.wall_count, counts).sum())
            overflowed |= bool(counts[-1] == -1)
            touched |= sim.previous.sphere_contact_count.numpy() > 0
    out = {**sim.state.numpy(), "wall_shear": sim.contacts.wall_shear.numpy(),
           "force": sim.previous.sphere_force.numpy(), "contacts": sim.previous.sphere_contact_count.numpy()}
    return {k: np.array(v, copy=True) for k, v in out.items()}, evaluated, overflowed, touched


def test_near_wall_lists_give_the_bits_of_evaluating_every_wall(monkeypatch):
    for threads in (1, 2):
        listed, n_listed, overflowed, touched = run(monkeypatch, False, threads)
        every, n_every, _, _ = run(monkeypatch, True, threads)
        print(f"threads {threads}: wall pairs evaluated {n_listed} with lists vs {n_every}")
        assert model().wall_count == PLATES + STACK > 32
        # every rod landed on its plate, the stacked sphere too, and it overflowed its slots
        assert touched.all() and overflowed
        assert n_listed < 0.1 * n_every
        for name in every:
            assert np.array_equal(listed[name], every[name]), f"{name} differs (threads={threads})"
