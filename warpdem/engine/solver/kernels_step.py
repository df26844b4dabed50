"""The steps between two neighbour-list rebuilds, run without the host: the stop rule both
schedules share (`rebuild_due`), the GPU schedule's clock kernels (`start_steps`, `begin_step`,
`end_step`: its steps run as a graph, see SolverDEM._plain_steps), and the CPU's fused steps: up
to n steps of SolverDEM.step's sequence in one launch per host thread.

`member_step` is one step of one member of the host-thread team (native/team.py; a team of one
on one thread): pose the walls, pack the partners' records, zero its part of its load buffer,
scatter its spheres' contacts (kernels_contact.scatter_range), wait for all, integrate its
clumps from every buffer's loads (kernels_integrate.integrate_range), wait for all. The phases
are those of the GPU's sequence (contact loads, then integration), the waits the team's
barriers instead of kernel boundaries.

`fused_steps` runs up to n_steps of it, the two states ping-ponging (a -> b on even steps,
b -> a on odd), and stops before a step that needs a neighbour-list rebuild, which only the host
does: a sphere moved half the skin (the flag the integration sets) or a moving wall's budget is
used up; every member reads the same flag after the same barrier, so all stop at the same step.
The time is accumulated in float64 as the host does (t + dt per step) and handed to the law as
float32, so n launches of one step and one launch of n steps give the same bits
(tests/test_engine_fused_steps.py).
"""

from __future__ import annotations

import functools

import warp as wp

from warpdem.engine.contact.models import ContactLaw
from warpdem.engine.native.team import LINE, SLOT_FAILED, team_barrier, team_begin, team_end
from warpdem.engine.native.vector_law import PairScratch
from warpdem.engine.solver.kernels_contact import contact_funcs, pack_partner_records
from warpdem.engine.solver.kernels_integrate import integrate_range
from warpdem.engine.solver.kernels_walls import posed_wall
from warpdem.types import Bodies, BodyState, ContactArrays, Loads, PairTable, PartnerRecords, StepClock, WallSet


@wp.func
def rebuild_due(contacts: ContactArrays, time: wp.float64, built_at: wp.float64, budget: wp.float64) -> int:
    """Whether the host would rebuild the neighbour lists before a step at `time`: a sphere moved
    half the skin (the flag the integration sets) or a moving wall used up its budget [s] since
    the build at `built_at` (inf: none)."""
    if contacts.rebuild_flag[0] != 0 or time - built_at >= budget:
        return 1
    return 0


@wp.kernel(enable_backward=False)
def start_steps(clock: StepClock, t0: wp.float64, wanted: int, built_at: wp.float64, budget: wp.float64):
    """Set the clock for up to `wanted` steps from t0 [s] (the host's only write per call)."""
    clock.time[0] = t0
    clock.built_at[0] = built_at
    clock.budget[0] = budget
    clock.steps[0] = 0
    clock.wanted[0] = wanted
    clock.go[0] = 1


@wp.kernel(enable_backward=False)
def begin_step(clock: StepClock, contacts: ContactArrays, walls: WallSet):
    """Stop before a step the host would not take now (the steps asked for are taken or a
    rebuild is due; the first step's rebuild the host has decided), else pose the moving walls
    at the step's time."""
    if clock.go[0] == 0:
        return
    if clock.steps[0] >= clock.wanted[0] or (
            clock.steps[0] > 0 and rebuild_due(contacts, clock.time[0], clock.built_at[0], clock.budget[0]) != 0):
        clock.go[0] = 0
        return
    if walls.moving != 0:
        for k in range(walls.count):
            walls.posed[k] = posed_wall(walls.reference[k], float(clock.time[0]))


@wp.kernel(enable_backward=False)
def end_step(clock: StepClock, dt64: wp.float64):
    """Count a step taken and advance the clock by dt [s] in float64, as the host does."""
    if clock.go[0] != 0:
        clock.time[0] = clock.time[0] + dt64
        clock.steps[0] = clock.steps[0] + 1


@wp.struct
class Member:
    """One team member's share: its index (0 the main thread) among workers + 1, the part
    [zero_first, zero_end) of its load buffer it writes, its spheres and its clumps."""

    member: int
    workers: int
    zero_first: int
    zero_end: int
    first_sphere: int
    end_sphere: int
    first_clump: int
    end_clump: int


@functools.cache
def member_step_func(law: ContactLaw):
    scatter_range = contact_funcs(law).scatter_range

    @wp.func
    def member_step(bodies: Bodies, pairs: PairTable, walls: WallSet, st_in: BodyState, st_out: BodyState,
                    contacts: ContactArrays, own: Loads, loads: Loads, part: Member, sync: wp.array(dtype=wp.int32),
                    barrier_count: int, time: float, dt: float, turn_lone_spheres: int, records: PartnerRecords,
                    packed: int, lone_spheres: int, scratch: PairScratch) -> int:
        """One step of this member (see the module); 0 where a member was lost at a barrier.
        packed: 1 pack the records first, 2 they are current, 0 none."""
        if walls.moving != 0:   # each member poses its own copy: no barrier needed for it
            for k in range(walls.count):
                walls.posed[k] = posed_wall(walls.reference[k], time)
        ok = int(1)
        if packed == 1:   # each member packs its part of the records, then all wait
            threads = part.workers + 1
            pack_partner_records(bodies, st_in, contacts, part.member * bodies.sphere_count // threads,
                                 (part.member + 1) * bodies.sphere_count // threads, part.first_clump,
                                 part.end_clump, records)
            ok = team_barrier(sync, part.workers, part.member, barrier_count - 1)
        for s in range(part.zero_first, part.zero_end):
            own.force[s] = wp.vec3(0.0)
            own.torque[s] = wp.vec3(0.0)
            own.count[s] = 0
        scatter_range(bodies, pairs, walls, st_in, contacts, time, dt, part.first_sphere, part.end_sphere, records,
                      packed, scratch, own)
        ok = ok * team_barrier(sync, part.workers, part.member, barrier_count)
        integrate_range(bodies, st_in, loads, dt, part.first_clump, part.end_clump, contacts, st_out,
                        turn_lone_spheres, records, packed, lone_spheres)
        return ok * team_barrier(sync, part.workers, part.member, barrier_count + 1)

    return member_step


@functools.cache
def fused_steps_kernel(law: ContactLaw):
    member_step = member_step_func(law)

    @wp.kernel(module="unique", enable_backward=False)
    def fused_steps(
        bodies: Bodies, pairs: PairTable, walls: WallSet, a: BodyState, b: BodyState, contacts: ContactArrays,
        # the member's own buffer and every member's buffers, on steps from a and from b (one
        # thread: each state's own loads)
        own_a: Loads, own_b: Loads, loads_a: Loads, loads_b: Loads, part: Member,
        # the partner records (packed != 0: packed at the launch's first step, then kept current
        # by the integration), the lone-sphere integration, the vector law's buffers
        records: PartnerRecords, packed: int, lone_spheres: int, turn_lone_spheres: int, scratch: PairScratch,
        # up to n_steps from t0 [s] (float64, as the host keeps it); dt [s] as float32 for the
        # physics and float64 for the clock; stop once time - built_at >= budget (rebuild_due)
        n_steps: int, t0: wp.float64, dt: float, dt64: wp.float64, built_at: wp.float64, budget: wp.float64,
        steps_done: wp.array(dtype=wp.int32),
        sync: wp.array(dtype=wp.int32), sync_epoch: int, sync_role: int,
    ):
        team_begin(sync, sync_epoch, sync_role)
        t = t0
        done = int(0)
        # barrier counts: the pack's 1 where packed, then two per step
        first_count = 1
        if packed != 0:
            first_count = 2
        for k in range(n_steps):
            packed_k = packed
            if k > 0 and packed != 0:
                packed_k = 2
            if k > 0 and rebuild_due(contacts, t, built_at, budget) != 0:
                break   # the host would rebuild before this step: stop and let it
            ok = int(0)
            if k % 2 == 0:
                ok = member_step(bodies, pairs, walls, a, b, contacts, own_a, loads_a, part, sync, 2 * k + first_count,
                                 float(t), dt, turn_lone_spheres, records, packed_k, lone_spheres, scratch)
            else:
                ok = member_step(bodies, pairs, walls, b, a, contacts, own_b, loads_b, part, sync, 2 * k + first_count,
                                 float(t), dt, turn_lone_spheres, records, packed_k, lone_spheres, scratch)
            if ok == 0:
                sync[SLOT_FAILED * LINE] = 1
                break
            t = t + dt64
            done += 1
        steps_done[part.member] = done
        team_end(sync, sync_epoch, sync_role, part.workers)

    return fused_steps
