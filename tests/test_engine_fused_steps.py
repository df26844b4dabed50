"""SolverDEM.step_many runs several steps in one CPU launch (kernels_step.py); it must be that
many calls of step() bit for bit: rods falling onto a tilting plate and a static one, through
neighbour-list rebuilds (where it stops early and the host rebuilds), the moving wall's budget,
a forced rebuild, a new wall array and a change of dt."""

from __future__ import annotations

import numpy as np
import pytest
import warp as wp
from engine_helpers import Sim, granular_box, rod_box, tilting_rods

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


def run(fused: bool, threads: int = 1, native: bool = True):
    sim = Sim(tilting_rods(), ContactLaw(rolling=RollingTypeA()), threads=threads, cpu_native=native)
    calls = advance(sim, 2e-5, 1500, fused)
    sim.solver.request_rebuild()
    calls += advance(sim, 1.5e-5, 1500, fused)
    walls = sim.solver.walls
    sim.solver.set_walls(type(walls)(walls.numpy(), dtype=walls.dtype, device=walls.device), sim.solver.wall_specs)
    calls += advance(sim, 1.5e-5, 501, fused)
    out = {name: getattr(sim.state, name).numpy().copy() for name in NAMES}
    out["loads"] = sim.previous.sphere_force.numpy().copy()
    out["history"] = sim.contacts.shear.numpy().copy()
    sim.solver.close()
    return sim, out, calls


@pytest.mark.parametrize("threads", [1, 2])
def test_step_many_is_that_many_steps_bit_for_bit(threads):
    """One thread: one launch for the steps between rebuilds. Two scattering threads: one launch
    per thread, the phases handed over by barriers in native code; step()'s bits on the team,
    through rebuilds (new cuts of the threads' ranges), the wall budget, a new wall array."""
    fused_sim, fused, calls = run(True, threads)
    single_sim, single, _ = run(False, threads)
    if threads > 1:
        assert fused_sim.solver._cuts is not None   # (the threads did scatter into buffers)
    assert fused_sim.contacts.rebuilds == single_sim.contacts.rebuilds > 3
    # it ran long launches, and stopped early at rebuilds
    assert max(calls) == 37 and any(1 < k < 37 for k in calls) and len(calls) < 3501 / 10
    assert np.abs(fused["loads"]).max() > 0
    for name in fused:
        assert np.array_equal(fused[name], single[name]), name
    assert fused_sim.state.time == single_sim.state.time and fused_sim.previous.time == single_sim.previous.time


@pytest.mark.parametrize("threads", [1, 2])
def test_the_gpus_schedule_runs_the_steps_between_rebuilds_without_the_host(threads, monkeypatch):
    """cpu_native off: the clock and the stop rule on the device (kernels_step.begin_step), the
    loop of steps a graph on one thread (Warp's CPU graph, as a CUDA graph on the GPU) and
    launched from the host on two. The same calls and bits as the native steps and as single
    steps, through rebuilds, the moving walls' budget and a new wall array."""
    replays = []
    capture_launch = wp.capture_launch
    monkeypatch.setattr(wp, "capture_launch", lambda graph, *a, **k: (replays.append(graph),
                                                                      capture_launch(graph, *a, **k)))
    plain_sim, plain, plain_calls = run(True, threads, native=False)
    graphs = len(replays)
    _, single, _ = run(False, threads, native=False)
    native_sim, native, native_calls = run(True, 1)
    assert not plain_sim.solver._fused and native_sim.solver._fused
    assert plain_calls == native_calls and max(plain_calls) == 37 and any(1 < k < 37 for k in plain_calls)
    if threads == 1:   # replayed at nearly every call (the first for a set of states and lists is eager)
        assert graphs > 0.8 * len(plain_calls)
    else:
        assert graphs == 0
    for name in native:
        assert np.array_equal(plain[name], native[name]), name
        assert np.array_equal(single[name], native[name]), name
    assert plain_sim.state.time == native_sim.state.time


def test_two_threads_step_many_in_a_packed_box_is_step_bit_for_bit():
    """The same in a box of 64 spheres colliding, where the first thread's spheres have
    partners in the second's range (so its buffer's part reaches past its range)."""
    def box_run(fused: bool):
        sim = Sim(granular_box(), threads=2, cpu_native=True)
        calls = advance(sim, 1e-4, 400, fused)
        bounds = sim.solver._load_bounds.numpy().copy()
        out = {name: getattr(sim.state, name).numpy().copy() for name in NAMES}
        out["loads"] = sim.previous.sphere_force.numpy().copy()
        out["history"] = sim.contacts.shear.numpy().copy()
        rebuilds = sim.contacts.rebuilds
        sim.solver.close()
        return out, calls, bounds, rebuilds

    fused, calls, bounds, rebuilds = box_run(True)
    single, _, _, rebuilds_single = box_run(False)
    assert bounds[1] > bounds[2] and rebuilds == rebuilds_single > 3 and max(calls) > 1
    for name in fused:
        assert np.array_equal(fused[name], single[name]), name


def test_step_many_takes_no_step_for_none_and_one_where_the_states_do_not_share_their_flags():
    sim = Sim(tilting_rods(), ContactLaw(rolling=RollingTypeA()), threads=1, cpu_native=True)
    assert sim.solver.step_many(sim.state, sim.previous, None, sim.contacts, 2e-5, 0) == 0
    sim.previous.clump_active = type(sim.state.clump_active)(sim.state.clump_active.numpy().copy())
    assert sim.solver.step_many(sim.state, sim.previous, None, sim.contacts, 2e-5, 10) == 1
    assert sim.solver.step_many(sim.previous, sim.state, None, sim.contacts, 2e-5, 10) == 1


def test_packed_partner_records_give_the_array_bits_and_see_the_hosts_changes():
    """The fused steps read each contact partner from packed records (packed at a launch's first
    step, kept current by the integration); the GPU's schedule reads the arrays: the same bits,
    on rods (levers off the centre), with type A and its guard (which reads the partner's
    contact count) and type C (history), across a host edit between launches (every velocity
    changed), which the next launch's full pack must see."""
    from warpdem.engine.contact.models import RollingTypeC

    rolling_box = lambda: granular_box(rolling_friction=0.1)   # noqa: E731
    for rolling, make in ((RollingTypeA(), rod_box), (RollingTypeA(), rolling_box), (RollingTypeC(), rolling_box)):
        runs = {}
        for native in (True, False):
            sim = Sim(make(), ContactLaw(rolling=rolling), threads=1, cpu_native=native)
            advance(sim, 1e-4, 300, True)
            v = sim.state.clump_velocity.numpy()
            v[:, 0] += 0.05
            sim.state.clump_velocity.assign(v)
            advance(sim, 1e-4, 300, True)
            out = {name: getattr(sim.state, name).numpy().copy() for name in NAMES}
            out["loads"] = sim.previous.sphere_force.numpy().copy()
            out["torques"] = sim.previous.sphere_torque.numpy().copy()
            runs[native] = out, pair_histories(sim)
            sim.solver.close()
        (a, ha), (b, hb) = runs[True], runs[False]
        assert np.abs(ha[:, 2:5]).max() > 0        # particle pairs touched (slots hold history)
        if isinstance(rolling, RollingTypeC):
            assert np.abs(ha[:, 5:]).max() > 0
        assert np.array_equal(ha, hb), type(rolling).__name__
        for name in a:
            assert np.array_equal(a[name], b[name]), f"{type(rolling).__name__}: {name}"


def pair_histories(sim: Sim) -> np.ndarray:
    """(i, j, shear, roll) of every listed pair j > i, sorted: the histories whatever the list's
    kind (half lists for the fused steps, full ones for the GPU's schedule)."""
    c, k = sim.contacts, sim.contacts.slots
    count, index = c.neighbour_count.numpy(), c.neighbour_index.numpy()
    shear, roll = c.shear.numpy(), c.roll.numpy()
    rows = [(i, index[i * k + s], *shear[i * k + s], *roll[i * k + s]) for i in range(len(count))
            for s in range(count[i]) if index[i * k + s] > i]
    return np.array(sorted(rows), dtype=np.float64).reshape(-1, 8)
