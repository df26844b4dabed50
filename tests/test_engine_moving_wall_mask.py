"""Moving walls are left out of a sphere's contact loop like static ones when they are beyond
the skin at the list build, and the list is rebuilt before any moving wall's surface near the
spheres can have moved half the skin (SolverDEM._moving_wall_budget). A wall left out is apart,
so the run must be bit for bit the one that evaluates every moving wall at every step, while
evaluating far fewer wall contacts."""

from __future__ import annotations

import math

import numpy as np
import warp as wp
from engine_helpers import Sim, one_material_table

from warpdem.engine.builder import ModelBuilder, wall_data
from warpdem.engine.contact.models import ContactLaw, RollingTypeA
from warpdem.engine.motion import TiltRamp, Translation
from warpdem.engine.simulation import Simulation
from warpdem.engine.walls import CylinderWall, PlaneWall, RectangleWall
from warpdem.types import WALL_LIST_STRIDE, WallData

R = 0.004


def model():
    """Rafts sliding on a tilting plate, spheres falling in a cylinder that is lifted, and a
    wall translating towards a row of resting spheres: three moving walls, one static floor."""
    mt = one_material_table(density=900.0, youngs_modulus=5e6, poisson_ratio=0.3, restitution=0.4,
                            static_friction=0.3, rolling_friction=0.05)
    b = ModelBuilder(mt, gravity=(0, 0, -9.81))
    raft = b.add_template("raft", [[i * 1.6 * R, j * 1.6 * R, 0] for i in range(3) for j in range(3)],
                          [R] * 9, "m")
    for k in range(3):
        b.add_clump(raft, (0.3 + 0.05 * k, 0.0, 0.2 + 1.02 * R))
    tilt = TiltRamp(axis=(0, 1, 0), pivot=(0.25, 0, 0.2), rate=math.radians(40.0), max_angle=1.0)
    b.add_wall(RectangleWall("m", origin=(0.35, 0.0, 0.2), normal=(0, 0, 1), axis_u=(1, 0, 0),
                             half_extent=(0.1, 0.05), motion=tilt))
    for k in range(12):
        b.add_sphere(R, "m", (0.004 * (k % 3) - 0.004, 0.004 * (k // 3 % 2), 0.01 + 0.009 * k))
    b.add_wall(PlaneWall("m"))
    b.add_wall(CylinderWall("m", radius=0.02, height=0.2, motion=Translation(velocity=(0, 0, 0.3), t_start=0.05)))
    for k in range(6):
        b.add_sphere(R, "m", (-0.2 + 0.0081 * k, 0.1, R))
    b.add_wall(PlaneWall("m", origin=(-0.25, 0.1, 0), normal=(1, 0, 0), motion=Translation(velocity=(0.4, 0, 0))))
    return b.finalize()


def walls_evaluated(sim) -> int:
    """Sphere-wall pairs the contact kernel evaluates per step (the near-wall lists' counts)."""
    counts = sim.contacts.wall_near.numpy()[::WALL_LIST_STRIDE]
    return int(np.where(counts < 0, sim.model.wall_count, counts).sum())


def run(mask_moving: bool, steps=3000, dt=5e-5):
    sim = Sim(model(), ContactLaw(rolling=RollingTypeA()), threads=1)
    sim.solver.mask_moving_walls = mask_moving
    evaluated = 0
    for _ in range(steps // 50):
        sim.run(dt, 50)
        evaluated += walls_evaluated(sim)
    out = {**sim.state.numpy(), "wall_shear": sim.contacts.wall_shear.numpy(),
           "force": sim.previous.sphere_force.numpy()}
    return {k: np.array(v, copy=True) for k, v in out.items()}, evaluated, sim.contacts.rebuilds


def test_masked_moving_walls_give_the_same_bits_with_fewer_wall_contacts():
    masked, n_masked, rebuilds_masked = run(True)
    plain, n_plain, rebuilds_plain = run(False)
    print(f"wall bits set (sum over checks): {n_masked} masked vs {n_plain}; rebuilds {rebuilds_masked} "
          f"vs {rebuilds_plain}")
    # the walls moved and the particles with them: the rafts slid, the row was pushed
    assert np.abs(plain["clump_velocity"]).max() > 0.1
    assert n_masked < 0.6 * n_plain and rebuilds_masked > rebuilds_plain
    for name in plain:
        assert np.array_equal(masked[name], plain[name]), f"{name} differs with moving walls masked"


def reference_budget(model, state, skin, wall_specs=None):
    """The budget wall by wall, in float64, from the walls' motions as they stand now."""
    h = model.host
    p = state.sphere_position.numpy()[state.clump_active.numpy()[h["sphere_clump"]] != 0].astype(float)
    reach = float(h["sphere_radius"].max()) + 0.5 * skin
    t, speed = float(state.time), 0.0
    for w in wall_specs or model.wall_specs:
        f = w.motion.fields()
        if f["motion"] == 0 or (f["motion"] in (1, 2) and t >= f["t_end"]) or \
                (f["motion"] == 3 and f["rate"] > 0 and t >= f["t_start"] + f["max_angle"] / f["rate"]):
            continue
        if f["motion"] == 1:
            speed = max(speed, float(np.linalg.norm(f["velocity"])))
        else:
            a = np.asarray(f["axis"], float)
            r = p - np.asarray(f["pivot"], float)
            r -= np.outer(r @ a, a)
            speed = max(speed, abs(f["rate"]) * (float(np.sqrt((r * r).sum(1)).max()) + reach))
    return math.inf if speed == 0.0 else 0.5 * skin / speed


def test_wall_budget_is_the_per_wall_bound_and_follows_a_new_motion():
    """Walls tilting about one shared axis are measured once (an incline's plate and sides):
    the budget must still be the per-wall formula's, exactly, and a motion given later
    (set_wall_motion replaces the wall array) must be seen at the next rebuild."""
    m = model()
    slow = TiltRamp(axis=(0, 1, 0), pivot=(0.25, 0, 0.2), rate=math.radians(10.0), max_angle=1.0)
    m.wall_specs[1].motion = slow  # the floor tilts with the plate, about the same axis, slower
    m.walls = wp.array([wall_data(w, m.materials, 0) for w in m.wall_specs], dtype=WallData, device=m.device)
    sim = Sim(m, ContactLaw(rolling=RollingTypeA()), threads=1)
    for n in (1, 400, 1200):  # the cylinder starts at 0.05 s; the fast tilt ends at 1.43 s
        sim.run(5e-5, n)
        got = sim.solver._moving_wall_budget(sim.state)
        assert got == reference_budget(m, sim.state, sim.solver.skin)
    wrapper = Simulation.__new__(Simulation)  # set_wall_motion needs only .model and .solver
    wrapper.model, wrapper.solver = m, sim.solver
    motion_before = m.wall_specs[0].motion
    wrapper.set_wall_motion(0, TiltRamp(axis=(1, 0, 0), pivot=(0.3, 0, 0.2), rate=4.0, max_angle=1.0,
                                        t_start=float(sim.time)))
    assert m.wall_specs[0].motion is motion_before   # (the model keeps its walls as built)
    got = sim.solver._moving_wall_budget(sim.state)
    assert got == reference_budget(m, sim.state, sim.solver.skin, sim.solver.wall_specs)
    assert got < 0.5 * sim.solver.skin / (4.0 * 0.05)  # the new, faster tilt sets it
