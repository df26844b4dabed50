"""SolverDEM(cpu_native=False) runs every plain-Warp twin of the CPU's native routines (no packed
partner records, the scalar law, the Warp integration of lone spheres, the Warp loop for half
neighbour lists: the code CUDA runs) and gives the bits and the lists of the native routines, on
one thread and on the two-thread team."""

from __future__ import annotations

import numpy as np
import pytest
from engine_helpers import Sim, rod_box
from test_engine_fused_steps import NAMES, advance
from test_engine_vector_law import two_material_box

from warpdem.engine.contact.models import ContactLaw, RollingTypeA

DT = 1e-4


MODELS = {"spheres": two_material_box, "rods": rod_box}


def run(native: bool, threads: int, model: str = "spheres"):
    sim = Sim(MODELS[model](), ContactLaw(rolling=RollingTypeA()), threads=threads, cpu_native=native)
    # (the lists come from the dense cell list, where the half-list builders are the twins)
    assert sim.solver._bin(sim.state) is not None
    switches = (sim.solver.pack_partners, sim.solver.vector_law, sim.solver.native_lone_spheres,
                sim.solver.native_lists)
    advance(sim, DT, 300, fused=True)
    out = {name: getattr(sim.state, name).numpy().copy() for name in NAMES}
    out["loads"] = sim.previous.sphere_force.numpy().copy()
    out["counts"] = sim.previous.sphere_contact_count.numpy().copy()
    out["history"] = sim.contacts.shear.numpy().copy()
    out["lists"] = sim.contacts.neighbour_index.numpy().copy()
    out["list_counts"] = sim.contacts.neighbour_count.numpy().copy()
    out["rebuilds"] = np.array([sim.contacts.rebuilds])
    lone = sim.solver._lone_spheres
    sim.solver.close()
    return out, switches, lone


@pytest.mark.parametrize("threads,model", [(1, "spheres"), (2, "spheres"), (1, "rods")])
def test_plain_warp_path_gives_the_native_bits(threads, model):
    native, on, lone_on = run(True, threads, model)
    plain, off, lone_off = run(False, threads, model)
    assert on == (True,) * 4 and off == (False,) * 4
    assert lone_on == int(model == "spheres") and lone_off == 0
    # (not trivial: pairs touched and the lists were rebuilt)
    assert native["counts"].sum() > 20 and native["rebuilds"][0] >= 2
    for name in native:
        assert np.array_equal(native[name], plain[name]), name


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
    assert SolverDEM(model).vector_law
    monkeypatch.setenv("WARPDEM_CPU_NATIVE", "off")
    solver = SolverDEM(model)
    assert not (solver.vector_law or solver.pack_partners or solver.native_lone_spheres or solver.native_lists
                or solver.fast_replay)
    assert SolverDEM(model, cpu_native=True).vector_law   # (an explicit choice wins)
    monkeypatch.setenv("WARPDEM_CPU_NATIVE", "on")
    with pytest.raises(ConfigError, match=r"WARPDEM_CPU_NATIVE = 'on'.*allowed: auto or off"):
        SolverDEM(model)
