"""The host-thread team (engine/native/team.py): two threads whose phases are handed over by
spinning give the same bits whether or not the idle worker went to sleep and was woken; a
worker's error reaches the caller; each thread's load buffer is read only where it was written."""

from __future__ import annotations

import time

import numpy as np
import pytest
import warp as wp
from engine_helpers import Sim, granular_box

from warpdem.engine.solver import kernels_broadphase as kb
from warpdem.engine.native import team as kt


def run(steps=400, pause_at=None):
    sim = Sim(granular_box(), threads=2, cpu_native=True)
    for k in range(steps // 50):
        sim.run(1e-4, 50)
        if pause_at is not None and k == pause_at:
            # long enough for the worker to give up spinning and sleep
            deadline = time.monotonic() + 10.0
            while not any(sim.solver._team._sleeping) and time.monotonic() < deadline:
                time.sleep(0.05)
            assert any(sim.solver._team._sleeping), "the idle worker did not go to sleep"
    out = {**sim.state.numpy(), "force": sim.previous.sphere_force.numpy(),
           "shear": sim.contacts.shear.numpy(), "wall_shear": sim.contacts.wall_shear.numpy()}
    rebuilds = sim.contacts.rebuilds
    used_team = sim.solver._team is not None
    sim.solver.close()
    return {k: np.array(v, copy=True) for k, v in out.items()}, rebuilds, used_team


def test_team_gives_the_same_bits_also_after_sleeping():
    team, rebuilds, used = run()
    assert used and rebuilds > 1
    slept, _, _ = run(pause_at=3)
    for name in team:
        assert np.array_equal(slept[name], team[name]), f"{name}: differs after the worker slept"


def test_a_workers_error_reaches_the_caller_and_the_team_goes_on():
    n, slots = 64, 4
    count = wp.zeros(n, dtype=wp.int32)
    index = wp.zeros(n * slots, dtype=wp.int32)
    lower = wp.zeros(n, dtype=wp.int32)
    team = kt.HostTeam(1, "cpu")

    def launch(lo, hi):
        return wp.launch(kb.count_lower_partners, 1, inputs=[slots, lo, hi, hi - lo, count, index],
                         outputs=[lower, team.sync, 0, kt.ROLE_NONE, 1], record_cmd=True)

    main, worker = launch(0, n // 2), launch(n // 2, n)

    def phase(worker_call):
        epoch = team.next_epoch()
        main.set_param_by_name("sync_epoch", epoch)
        main.set_param_by_name("sync_role", kt.ROLE_MAIN)
        worker.set_param_by_name("sync_epoch", epoch)
        worker.set_param_by_name("sync_role", kt.ROLE_MAIN + 1)
        team.run_phase(epoch, [worker_call], main.launch)

    def failing():
        raise ValueError("worker task failed")

    with pytest.raises(ValueError, match="worker task failed"):
        phase(failing)
    phase(worker.launch)  # the next phase runs normally
    t0 = time.perf_counter()
    for _ in range(200):
        phase(worker.launch)
    per_phase = (time.perf_counter() - t0) / 200
    print(f"team hand-off + two tiny kernels: {per_phase * 1e6:.1f} us per phase")
    team.close()
    for t in team._threads:
        t.join(timeout=10.0)
        assert not t.is_alive()


def test_two_threads_read_only_the_written_part_of_each_load_buffer():
    """Each scattering thread's load buffer is zeroed and summed only over the spheres it
    writes (its range and its largest listed partner beyond it, re-read at every rebuild).
    Garbage (NaN) put into the whole of both buffers between two steps must never reach the
    result: the run stays bit for bit the run without it, through later rebuilds. Fails if
    the integration or the reduction reads a buffer outside its part, or if the zeroing before
    the scatter misses part of what is read."""
    def run(poison_at=None, steps=300):
        sim = Sim(granular_box(), threads=2, cpu_native=True)
        solver, ns = sim.solver, sim.model.sphere_count
        parts = []
        for k in range(steps // 50):
            sim.run(1e-4, 50)
            if k == poison_at:
                parts.append(solver._load_bounds.numpy().copy())
                b = solver._thread_buffers
                for a in (b.force, b.torque, b.count):
                    host = a.numpy()
                    host[:] = -10 ** 6 if host.dtype == np.int32 else np.nan
        out = {**sim.state.numpy(), "force": sim.previous.sphere_force.numpy(),
               "count": sim.previous.sphere_contact_count.numpy()}
        rebuilds = sim.contacts.rebuilds
        solver.close()
        return {k: np.array(v, copy=True) for k, v in out.items()}, parts, rebuilds, ns

    clean, _, rebuilds, ns = run()
    poisoned, parts, rebuilds_p, _ = run(poison_at=1)
    bounds = parts[0]
    print(f"load buffer parts at step 100: {bounds.tolist()} of {ns} spheres; {rebuilds} rebuilds")
    # the first thread's part ends short of the last sphere (its tail is never touched) but
    # past its own range, which ends where the second thread's begins (its partners beyond)
    assert bounds[0] == 0 and 0 < bounds[2] < bounds[1] < ns and bounds[3] == ns
    assert rebuilds == rebuilds_p and rebuilds > 3
    for name in clean:
        assert np.all(np.isfinite(poisoned[name])), f"{name}: garbage from outside a buffer's part"
        assert np.array_equal(poisoned[name], clean[name]), f"{name} differs after the poisoning"
