"""The CPU's neighbour lists from the dense cell list (kernels_broadphase.build_half_lists_in_cells,
native code) against the same lists from the hash grid (Warp's list_candidate, the GPU's path):
the same partners in the same order with the same carried history, so the same run, on spheres
and on rods (a clump's own spheres are never partners), on one thread and on two; and a list
too short for a sphere's partners is a clear error."""

from __future__ import annotations

import numpy as np
import pytest
from engine_helpers import Sim, rod_box
from test_engine_fused_steps import NAMES, advance
from test_engine_vector_law import two_material_box

from warpdem.engine.contact.models import ContactLaw, RollingTypeA
from warpdem.engine.solver.solver_dem import SolverDEM
from warpdem.errors import ConfigError


def run(make, cells: bool, threads: int, monkeypatch):
    if not cells:   # no dense cell box: every rebuild queries the hash grid
        monkeypatch.setattr(SolverDEM, "_bin", lambda self, state: None)
    sim = Sim(make(), ContactLaw(rolling=RollingTypeA()), threads=threads)
    advance(sim, 1e-4, 300, True)
    monkeypatch.undo()
    out = {name: getattr(sim.state, name).numpy().copy() for name in NAMES}
    c = sim.contacts
    out["neighbour_count"] = c.neighbour_count.numpy().copy()
    slots = sim.solver.slots
    index = c.neighbour_index.numpy().reshape(-1, slots)
    shear = c.shear.numpy().reshape(-1, slots, 3)
    listed = np.arange(slots)[None, :] < out["neighbour_count"][:, None]
    out["neighbour_index"] = np.where(listed, index, -1)
    out["shear"] = np.where(listed[..., None], shear, 0.0)
    out["rebuilds"] = np.array([c.rebuilds])
    sim.solver.close()
    return out


@pytest.mark.parametrize("threads", [1, 2])
@pytest.mark.parametrize("make", [two_material_box, rod_box], ids=["spheres", "rods"])
def test_cell_lists_are_the_hash_grids(make, threads, monkeypatch):
    native = run(make, True, threads, monkeypatch)
    grid = run(make, False, threads, monkeypatch)
    assert native["rebuilds"][0] >= 2 and native["neighbour_count"].sum() > 20
    assert np.abs(native["shear"]).max() > 0   # history carried across rebuilds
    for name in native:
        assert np.array_equal(native[name], grid[name]), name


def test_too_few_slots_is_a_clear_error():
    sim = Sim(two_material_box(), ContactLaw(), slots=2)   # a packed sphere has up to 6 partners past it
    with pytest.raises(ConfigError, match=r"solver.slots = 2 is too small: \d+ neighbours did not fit"):
        advance(sim, 1e-4, 5, True)
