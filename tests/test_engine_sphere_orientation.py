"""`sphere_orientation=False` (SolverDEM): a lone sphere keeps the orientation it was created with,
which nothing in the dynamics reads, and everything else comes out bit for bit the same; clumps of
several spheres still turn. One thread (the fused steps) and two (the team), granular spheres and
rods, and the GPU's schedule (cpu_native off: the integrate_clumps kernel)."""

import numpy as np
import pytest

from engine_helpers import granular_box, rod_box
from warpdem.engine.contact.models import ContactLaw, RollingTypeA
from warpdem.engine.simulation import Simulation

DT = 1e-4  # 0.04 x the Rayleigh time of the helpers' soft spheres


def run(model_fn, threads, sphere_orientation, steps=400):
    model = model_fn()
    gpu_schedule = threads == "1, GPU schedule"
    sim = Simulation(model, ContactLaw(rolling=RollingTypeA()), dt=DT,
                     solver_options={"threads": 1 if gpu_schedule else threads, "cpu_native": not gpu_schedule,
                                     "sphere_orientation": sphere_orientation})
    q0 = sim.state.numpy()["clump_orientation"].copy()
    sim.step(steps)
    out = {k: np.array(v, copy=True) for k, v in sim.state.numpy().items()}
    out["force"] = sim._next.sphere_force.numpy().copy()
    sim.solver.close()
    return out, q0


@pytest.mark.parametrize("threads", [1, 2, "1, GPU schedule"])
def test_lone_spheres_keep_their_orientation_and_nothing_else_changes(threads):
    on, q0 = run(granular_box, threads, True)
    off, q0_off = run(granular_box, threads, False)
    assert np.array_equal(q0, q0_off)
    # the spheres did turn with it on (contacts with friction spun them), not with it off
    assert np.abs(on["clump_orientation"] - q0).max() > 1e-3
    assert np.array_equal(off["clump_orientation"], q0)
    for name in on:
        if name != "clump_orientation":
            assert np.array_equal(on[name], off[name]), f"{name} differs"


def test_clumps_of_several_spheres_still_turn():
    on, _ = run(rod_box, 1, True, steps=300)
    off, q0 = run(rod_box, 1, False, steps=300)
    assert np.abs(off["clump_orientation"] - q0).max() > 1e-3
    for name in on:
        assert np.array_equal(on[name], off[name]), f"{name} differs for rods"
