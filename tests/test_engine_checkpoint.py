"""A run resumed from a checkpoint continues exactly as if it had never stopped.

The checkpoint holds the state, the neighbour list with its contact history and the rolling
guard's contact counts; what the solver derives from the list (the pair-once maps, the near-wall
lists) is rebuilt on load. One CPU thread and two (each scattering into its own buffers over a range
cut by work at each rebuild).
"""

import numpy as np
import pytest

from engine_helpers import granular_box
from warpdem.engine.contact.models import ContactLaw, RollingTypeA
from warpdem.engine.simulation import Simulation
from warpdem.types import WALL_LIST_STRIDE

DT = 1e-4  # 0.04 x the Rayleigh time of granular_box's soft spheres


def make_sim(threads):
    return Simulation(granular_box(rolling_friction=0.2), ContactLaw(rolling=RollingTypeA()), dt=DT,
                      solver_options={"threads": threads})


@pytest.mark.parametrize("threads", [1, 2])
def test_resumed_run_is_bit_identical_to_an_uninterrupted_one(tmp_path, threads):
    whole = make_sim(threads)
    whole.step(300)

    first = make_sim(threads)
    first.step(150)
    path = first.save_checkpoint(tmp_path / "checkpoint.npz")
    contacts_at_save = int(first.state.sphere_contact_count.numpy().sum())
    resumed = make_sim(threads)  # a new process would start here
    resumed.load_checkpoint(path)
    # the near-wall lists are made again from where the spheres were at the list's build: the
    # lists the uninterrupted run holds (not "every wall", which costs more per step)
    assert np.array_equal(resumed.contacts.wall_near.numpy(), first.contacts.wall_near.numpy())
    assert (first.contacts.wall_near.numpy()[::WALL_LIST_STRIDE] >= 0).all()
    if threads > 1:
        # the threads' ranges (they set how the loads are summed, so the bits) are cut from
        # what the checkpoint restores (on load), as the uninterrupted run cut them at its
        # last rebuild
        assert resumed.solver._cuts == first.solver._cuts
        assert np.array_equal(resumed.solver._load_bounds.numpy(), first.solver._load_bounds.numpy())
    resumed.step(150)

    assert contacts_at_save > 20  # the checkpoint was taken with contacts carrying history
    assert resumed.step_count == whole.step_count == 300
    a, b = whole.state.numpy(), resumed.state.numpy()
    for name in ("clump_position", "clump_orientation", "clump_velocity", "clump_angular_velocity"):
        assert np.array_equal(a[name], b[name]), f"{name} differs after resuming"
    assert np.array_equal(whole.contacts.shear.numpy(), resumed.contacts.shear.numpy())


def test_checkpoint_with_a_rotation_as_rolling_history_is_refused(tmp_path):
    """Type C keeps its spring torque as history; a checkpoint that holds a rolling history
    without saying it is one (an accumulated rotation, as earlier warpdem kept) is refused
    before any of it is restored."""
    from warpdem.engine.contact.models import RollingTypeC
    from warpdem.errors import ConfigError

    sim = Simulation(granular_box(rolling_friction=0.2), ContactLaw(rolling=RollingTypeC()), dt=DT)
    sim.step(150)
    path = sim.save_checkpoint(tmp_path / "checkpoint.npz")
    z = dict(np.load(path))
    assert np.any(z["roll"]) or np.any(z["wall_roll"])   # type C wrote a history
    fresh = Simulation(granular_box(rolling_friction=0.2), ContactLaw(rolling=RollingTypeC()), dt=DT)
    fresh.load_checkpoint(path)   # its own format loads
    assert np.array_equal(fresh.contacts.roll.numpy(), z["roll"])
    del z["roll_history"]
    old = tmp_path / "old.npz"
    np.savez(old, **z)
    before = fresh.state.clump_position.numpy().copy()
    with pytest.raises(ConfigError, match="accumulated rotation"):
        fresh.load_checkpoint(old)
    assert np.array_equal(fresh.state.clump_position.numpy(), before)
