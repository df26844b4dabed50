"""SolverDEM.step_many runs several steps in one CPU launch (kernels_fused.py); it must be that
many calls of step() bit for bit: rods falling onto a tilting plate and a static one, through
neighbour-list rebuilds (where it stops early and the host rebuilds), the moving wall's budget,
a forced rebuild, a new wall array and a change of dt."""

from __future__ import annotations

import numpy as np
from engine_helpers import Sim
from test_engine_fast_step import model

from warpdem.engine.contact.models import ContactLaw, RollingTypeA

NAMES = ("clump_position", "clump_orientation", "clump_velocity", "clump_angular_velocity", "sphere_position")


def advance(sim: Sim, dt: float, n: int, fused: bool, chunk: int = 37) -> list[int]:
    """n steps, as `chunk`-step step_many calls (fused) or single steps; the calls' step counts."""
    calls = []
    done = 0
    while done < n:
        if fused:
            k = sim.solver.step_many(sim.state, sim.previous, None, sim.contacts, dt, min(chunk, n - done))
            if k % 2:
                sim.state, sim.previous = sim.previous, sim.state
        else:
            sim.step(dt)
            k = 1
        calls.append(k)
        done += k
    return calls


def run(fused: bool):
    sim = Sim(model(), ContactLaw(rolling=RollingTypeA()), threads=1)
    calls = advance(sim, 2e-5, 1500, fused)
    sim.solver.request_rebuild()
    calls += advance(sim, 1.5e-5, 1500, fused)
    sim.model.walls = type(sim.model.walls)(sim.model.walls.numpy(), dtype=sim.model.walls.dtype,
                                            device=sim.model.walls.device)
    calls += advance(sim, 1.5e-5, 501, fused)
    out = {name: getattr(sim.state, name).numpy().copy() for name in NAMES}
    out["loads"] = sim.previous.sphere_force.numpy().copy()
    out["history"] = sim.contacts.shear.numpy().copy()
    return sim, out, calls


def test_step_many_is_that_many_steps_bit_for_bit():
    fused_sim, fused, calls = run(True)
    single_sim, single, _ = run(False)
    assert fused_sim.contacts.rebuilds == single_sim.contacts.rebuilds > 3
    # it ran long launches, and stopped early at rebuilds
    assert max(calls) == 37 and any(1 < k < 37 for k in calls) and len(calls) < 3501 / 10
    assert np.abs(fused["loads"]).max() > 0
    for name in fused:
        assert np.array_equal(fused[name], single[name]), name
    assert fused_sim.state.time == single_sim.state.time and fused_sim.previous.time == single_sim.previous.time


def test_step_many_without_the_fused_path_is_one_step():
    sim = Sim(model(), ContactLaw(rolling=RollingTypeA()), threads=1)
    sim.solver.fused = False
    assert sim.solver.step_many(sim.state, sim.previous, None, sim.contacts, 2e-5, 10) == 1
    assert sim.solver.step_many(sim.state, sim.previous, None, sim.contacts, 2e-5, 0) == 0
