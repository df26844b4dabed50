"""SolverDEM's fast step (one CPU thread, scatter kernel: the launches replayed from a plan kept
per set of arrays) must be the general step bit for bit: rods falling onto a tilting plate and
a static one, through neighbour-list rebuilds, the moving wall's budget, a new wall array
(set_wall_motion's path) and a change of dt."""

from __future__ import annotations

import numpy as np
from engine_helpers import Sim, one_material_table

from warpdem.engine.builder import ModelBuilder
from warpdem.engine.contact.models import ContactLaw, RollingTypeA
from warpdem.engine.motion import TiltRamp
from warpdem.engine.walls import PlaneWall, RectangleWall

R = 0.003


def model():
    mt = one_material_table(density=1000.0, youngs_modulus=5e6, poisson_ratio=0.3, restitution=0.5,
                            static_friction=0.4, rolling_friction=0.05)
    b = ModelBuilder(mt, gravity=(0, 0, -9.81))
    rod = b.add_template("rod", [[k * 1.5 * R, 0, 0] for k in range(3)], [R] * 3, "m")
    b.add_wall(RectangleWall("m", origin=(0.0, 0.0, 0.0), normal=(0, 0, 1), axis_u=(1, 0, 0), half_extent=(0.05, 0.05),
                             motion=TiltRamp(axis=(1, 0, 0), pivot=(0, 0, 0), rate=2.0, max_angle=0.4, t_start=0.01)))
    b.add_wall(PlaneWall("m", origin=(0.0, 0.0, -0.03), normal=(0, 0, 1)))
    rng = np.random.default_rng(3)
    for k in range(24):
        b.add_clump(rod, (rng.uniform(-0.03, 0.03), rng.uniform(-0.03, 0.03), 0.004 + 0.007 * k),
                    velocity=(0.0, 0.0, -0.3))
    b.add_sphere(R, "m", (0.0, 0.0, 0.25))
    return b.finalize()


def run(fast: bool):
    sim = Sim(model(), ContactLaw(rolling=RollingTypeA()), threads=1, cpu_native=True)
    sim.solver._fast_ok = fast and sim.solver._fast_ok
    sim.run(2e-5, 1500)
    sim.solver.request_rebuild()
    sim.run(1.5e-5, 1500)
    # a replaced wall array (what set_wall_motion does): new keys, new plans
    sim.model.walls = type(sim.model.walls)(sim.model.walls.numpy(), dtype=sim.model.walls.dtype,
                                            device=sim.model.walls.device)
    sim.run(1.5e-5, 500)
    out = {name: getattr(sim.state, name).numpy().copy() for name in
           ("clump_position", "clump_orientation", "clump_velocity", "clump_angular_velocity", "sphere_position")}
    out["loads"] = sim.previous.sphere_force.numpy().copy()
    return sim, out


def test_the_fast_step_is_the_general_step_bit_for_bit():
    fast_sim, fast = run(True)
    general_sim, general = run(False)
    assert fast_sim.solver._plans and not general_sim.solver._plans   # each took its own path
    assert fast_sim.contacts.rebuilds == general_sim.contacts.rebuilds > 3
    assert np.abs(fast["loads"]).max() > 0   # contacts acted
    for name in fast:
        assert np.array_equal(fast[name], general[name]), name
    assert fast_sim.state.time == general_sim.state.time
