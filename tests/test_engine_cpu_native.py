"""The CPU's native layer (engine/native/) is optional: SolverDEM(cpu_native=False) runs the
GPU's schedule (a launch per phase, pairs once into slots, then gathered) without any native
code, and gives the native one-thread bits on one thread and on two (its sums do not depend on
the thread count). The native two-thread team groups each sphere's sums by thread: the same
result to float32 rounding. Also: the option's validation and its environment variable."""

from __future__ import annotations

import numpy as np
import pytest
from engine_helpers import Sim, rod_box
from test_engine_fused_steps import NAMES, advance, pair_histories
from test_engine_vector_law import two_material_box

from warpdem.engine.contact.models import ContactLaw, RollingTypeA

DT = 1e-4
MODELS = {"spheres": two_material_box, "rods": rod_box}


def run(native: bool, threads: int, model: str = "spheres", steps: int = 300):
    sim = Sim(MODELS[model](), ContactLaw(rolling=RollingTypeA()), threads=threads, cpu_native=native)
    # (the lists come from the dense cell list, where the native half lists have their twin)
    assert sim.solver._bin(sim.state) is not None
    advance(sim, DT, steps, fused=True)
    out = {name: getattr(sim.state, name).numpy().copy() for name in NAMES}
    out["loads"] = sim.previous.sphere_force.numpy().copy()
    out["counts"] = sim.previous.sphere_contact_count.numpy().copy()
    out["history"] = pair_histories(sim)
    out["rebuilds"] = np.array([sim.contacts.rebuilds])
    fused = sim.solver._fused
    sim.solver.close()
    return out, fused


@pytest.mark.parametrize("threads,model", [(1, "spheres"), (2, "spheres"), (1, "rods"), (2, "rods")])
def test_the_gpus_schedule_gives_the_native_one_thread_bits(threads, model):
    native, fused = run(True, 1, model)
    plain, plain_fused = run(False, threads, model)
    assert fused and not plain_fused
    # (not trivial: pairs touched and the lists were rebuilt)
    assert native["counts"].sum() > 20 and native["rebuilds"][0] >= 2
    for name in native:
        assert np.array_equal(native[name], plain[name]), name


def test_the_native_team_agrees_with_one_thread_to_rounding():
    """The team's sums are grouped by thread: float32 rounding, amplified over 300 steps of
    contacts, yet the trajectories agree closely (within 1e-5 of the 0.1 m box)."""
    one, _ = run(True, 1)
    two, fused = run(True, 2)
    assert fused and one["counts"].sum() > 20
    dx = np.abs(one["clump_position"] - two["clump_position"]).max()
    print(f"native one vs two threads after 300 steps: |dx| {dx:.2e} m")
    assert 0 < dx < 1e-5 * 0.1 or np.array_equal(one["clump_position"], two["clump_position"])


def test_the_device_option_switches_it():
    from warpdem.config import DeviceSpec
    from warpdem.errors import ConfigError

    assert DeviceSpec().solver_options() == {"threads": 1, "cpu_native": None}
    assert DeviceSpec(cpu_native="off").solver_options() == {"threads": 1, "cpu_native": False}
    with pytest.raises(ConfigError, match=r"device.cpu_native = 'fast'.*allowed: auto or off"):
        DeviceSpec(cpu_native="fast")


def test_the_environment_sets_the_default(monkeypatch):
    from warpdem.engine.solver.solver_dem import SolverDEM
    from warpdem.errors import ConfigError

    model = two_material_box(n_side=2)
    monkeypatch.delenv("WARPDEM_CPU_NATIVE", raising=False)
    assert SolverDEM(model).native
    monkeypatch.setenv("WARPDEM_CPU_NATIVE", "off")
    assert not SolverDEM(model).native
    assert SolverDEM(model, cpu_native=True).native   # (an explicit choice wins)
    monkeypatch.setenv("WARPDEM_CPU_NATIVE", "on")
    with pytest.raises(ConfigError, match=r"WARPDEM_CPU_NATIVE = 'on'.*allowed: auto or off"):
        SolverDEM(model)
