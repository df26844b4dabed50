"""The Verlet skin is a cost knob only: a listed pair (or wall) that does not touch adds nothing
and keeps no history, and the lists are sorted by partner, so the touching pairs are summed in
the same order whatever the skin. A run must therefore be bit for bit the same with a thin or a
thick skin, while rebuilding the list more or less often."""

from __future__ import annotations

import numpy as np
import pytest
from engine_helpers import Sim, granular_box
from test_engine_moving_wall_mask import R, model as moving_walls_model

from warpdem.engine.contact.models import ContactLaw, RollingTypeA, RollingTypeC, SJKRCohesion


def run(model, law, skin, steps, dt):
    sim = Sim(model, law, threads=1, skin=skin)
    sim.run(dt, steps)
    out = {**sim.state.numpy(), "force": sim.previous.sphere_force.numpy(),
           "torque": sim.previous.sphere_torque.numpy()}
    return {k: np.array(v, copy=True) for k, v in out.items()}, sim.contacts.rebuilds


CASES = {
    # rafts on a tilting plate, spheres in a lifted cylinder, a pushing wall: moving walls masked
    "moving walls, type A": (moving_walls_model, ContactLaw(rolling=RollingTypeA()), R, 3000, 5e-5),
    # a cohesive granular box with rolling history (type C): every history array in play
    "granular box, type C + SJKR": (lambda: granular_box(rolling_friction=0.1, cohesion=2e4),
                                     ContactLaw(rolling=RollingTypeC(), cohesion=SJKRCohesion()), 0.01, 800, 1e-4),
}


@pytest.mark.parametrize("case", list(CASES))
def test_the_skin_changes_the_rebuilds_not_the_bits(case):
    make_model, law, radius, steps, dt = CASES[case]
    reference, rebuilds = run(make_model(), law, 0.4 * radius, steps, dt)
    assert np.abs(reference["clump_velocity"]).max() > 0.05   # things moved and collided
    for factor in (0.15, 1.0):
        other, other_rebuilds = run(make_model(), law, factor * radius, steps, dt)
        assert (other_rebuilds > rebuilds) == (factor < 0.4), (factor, other_rebuilds, rebuilds)
        for name in reference:
            assert np.array_equal(other[name], reference[name]), f"{name} differs with skin {factor} R"
