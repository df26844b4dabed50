"""A model of lone spheres is integrated by native code (engine/native/lone_spheres.py): the
same bits as the Warp integration (kernels_integrate.integrate_range), on one thread and on the
two-thread team, in fused steps and in single steps, with the spheres' orientation turned or
not, with spheres spun fast enough for the exact rotation (not its Taylor polynomial), and with
clumps switched off mid-run."""

from __future__ import annotations

import numpy as np
import pytest
from engine_helpers import Sim, rod_box
from test_engine_fused_steps import NAMES, advance
from test_engine_vector_law import two_material_box

from warpdem.engine.contact.models import ContactLaw, RollingTypeA

DT = 1e-4
#: rad/s: |omega| dt / 2 = 0.04 > 0.01, rotate_by_f32's exact branch
FAST_SPIN = 800.0


def run(native: bool, threads: int, fused: bool, orientation: bool):
    sim = Sim(two_material_box(), ContactLaw(rolling=RollingTypeA()), threads=threads, cpu_native=True,
              sphere_orientation=orientation)
    sim.solver._all_lone = sim.solver._all_lone and native   # (False: the Warp integration)
    spin = sim.state.clump_angular_velocity.numpy()
    spin[::9] = FAST_SPIN * np.array([0.6, -0.48, 0.64], np.float32)
    sim.state.clump_angular_velocity.assign(spin)
    advance(sim, DT, 200, fused)
    active = sim.state.clump_active.numpy()
    active[[3, 40, 77]] = 0   # clumps leave mid-run
    sim.state.clump_active.assign(active)
    advance(sim, DT, 200, fused)
    out = {name: getattr(sim.state, name).numpy().copy() for name in NAMES}
    out["loads"] = sim.previous.sphere_force.numpy().copy()
    out["counts"] = sim.previous.sphere_contact_count.numpy().copy()
    out["clump_contact_count"] = sim.contacts.clump_contact_count.numpy().copy()
    out["history"] = sim.contacts.shear.numpy().copy()
    out["rebuilds"] = np.array([sim.contacts.rebuilds])
    used = int(sim.solver._all_lone)
    sim.solver.close()
    return out, used


@pytest.mark.parametrize("orientation", [True, False])
@pytest.mark.parametrize("fused", [True, False])
@pytest.mark.parametrize("threads", [1, 2])
def test_native_lone_spheres_give_the_warp_integrations_bits(threads, fused, orientation):
    native, used = run(True, threads, fused, orientation)
    warp, unused = run(False, threads, fused, orientation)
    assert used == 1 and unused == 0
    # (the run is not trivial: pairs touched, the spheres turned, rebuilds happened)
    assert native["counts"].sum() > 20 and native["rebuilds"][0] >= 2
    assert orientation == bool(np.abs(native["clump_orientation"][:, :3]).max() > 0.1)
    for name in native:
        assert np.array_equal(native[name], warp[name]), name


def test_native_lone_spheres_only_for_lone_spheres():
    assert Sim(two_material_box(n_side=2), ContactLaw(), cpu_native=True).solver._all_lone
    assert not Sim(rod_box(), ContactLaw(), cpu_native=True).solver._all_lone   # rods: spheres off the centre
