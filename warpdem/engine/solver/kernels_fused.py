"""Several steps in one CPU launch, for models small enough that a step's Python (launch
replays, the rebuild check, the time bookkeeping) costs as much as its kernels.

`member_step_func(law)` is the fused step, once for one thread and for a member of the host-thread
team: zero the loads, scatter the contacts (kernels_contact's scatter_range), integrate and place
the spheres (kernels_integrate's integrate_range), what SolverDEM.step does on the scatter path.
`fused_steps_kernel(law)` runs up to n_steps of it on one launch thread, with the two states
ping-ponging (state a -> b on even steps, b -> a on odd).
It stops before a step that needs a neighbour-list rebuild, which only the host does: a sphere
moved half the skin (the flag the integration sets) or a moving wall's budget is used up. The
time is accumulated in float64 as the host does (t + dt per step) and handed to the contact law
as float32, so the steps are the host's bit for bit (tests/test_engine_fused_steps.py).
"""

from __future__ import annotations

import functools

import warp as wp

from warpdem.engine.contact.models import ContactLaw
from warpdem.engine.solver.kernels_contact import pack_partner_records, pair_once_kernels
from warpdem.engine.solver.kernels_vector_law import PairScratch
from warpdem.engine.solver.kernels_integrate import integrate_range
from warpdem.engine.solver.kernels_walls import posed_wall
from warpdem.engine.solver.team import LINE, SLOT_FAILED, team_barrier, team_begin, team_end
from warpdem.types import ClumpRecord, SphereRecord, WallData


@functools.cache
def member_step_func(law: ContactLaw):
    """The fused step of one team member (the only one on one thread): pose the walls, pack the
    partners' records (packed == 1), zero its load buffer's part, scatter its spheres' contacts,
    wait for all, integrate its clumps from every buffer's loads, wait for all; the order of
    SolverDEM.step. Returns 0 where a member was lost at a barrier."""
    scatter_range = pair_once_kernels(law)[2].scatter_range

    @wp.func
    def member_step(
        sphere_clump: wp.array(dtype=wp.int32), sphere_radius: wp.array(dtype=float),
        sphere_material: wp.array(dtype=wp.int32), clump_mass: wp.array(dtype=float),
        clump_inertia: wp.array(dtype=wp.vec3), material_count: int, pair_e_star: wp.array(dtype=float),
        pair_g_star: wp.array(dtype=float), pair_beta: wp.array(dtype=float), pair_mu_s: wp.array(dtype=float),
        pair_mu_r: wp.array(dtype=float), pair_cohesion: wp.array(dtype=float),
        walls_ref: wp.array(dtype=WallData), walls: wp.array(dtype=WallData), has_moving: int,
        wall_count: int, slots: int, clump_sphere_start: wp.array(dtype=wp.int32),
        clump_sphere_count: wp.array(dtype=wp.int32), gravity: wp.vec3, sphere_offset: wp.array(dtype=wp.vec3),
        sphere_count: int,
        # state in (its loads receive the summed loads)
        x_in: wp.array(dtype=wp.vec3), q_in: wp.array(dtype=wp.quat), v_in: wp.array(dtype=wp.vec3),
        w_in: wp.array(dtype=wp.vec3), p_in: wp.array(dtype=wp.vec3),
        f_in: wp.array(dtype=wp.vec3), t_in: wp.array(dtype=wp.vec3), n_in: wp.array(dtype=wp.int32),
        # state out
        x_out: wp.array(dtype=wp.vec3), q_out: wp.array(dtype=wp.quat), v_out: wp.array(dtype=wp.vec3),
        w_out: wp.array(dtype=wp.vec3), p_out: wp.array(dtype=wp.vec3),
        # shared
        clump_active: wp.array(dtype=wp.int32), clump_contact_count: wp.array(dtype=wp.int32),
        neighbour_count: wp.array(dtype=wp.int32), neighbour_index: wp.array(dtype=wp.int32),
        lower_count: wp.array(dtype=wp.int32), shear: wp.array(dtype=wp.vec3), roll: wp.array(dtype=wp.vec3),
        wall_shear: wp.array(dtype=wp.vec3), wall_roll: wp.array(dtype=wp.vec3),
        wall_near: wp.array(dtype=wp.int32), reference_position: wp.array(dtype=wp.vec3), half_skin: float,
        rebuild_flag: wp.array(dtype=wp.int32),
        # this member: its buffer (a view), the part of it it writes, its spheres and clumps
        own_f: wp.array(dtype=wp.vec3), own_t: wp.array(dtype=wp.vec3), own_n: wp.array(dtype=wp.int32),
        zero_first: int, zero_end: int, first_i: int, end_i: int, first_c: int, end_c: int,
        # every member's buffers, for the sums
        load_f: wp.array(dtype=wp.vec3), load_t: wp.array(dtype=wp.vec3), load_n: wp.array(dtype=wp.int32),
        copies: int, load_bounds: wp.array(dtype=wp.int32),
        sync: wp.array(dtype=wp.int32), workers: int, member: int, barrier_count: int,
        time: float, dt: float, turn_lone_spheres: int,
        sphere_rec: wp.array(dtype=SphereRecord), clump_rec: wp.array(dtype=ClumpRecord), packed: int,
        lone_spheres: int,
        scratch: PairScratch,
    ) -> int:
        if has_moving != 0:   # each member poses its own copy: no barrier needed for it
            for k in range(wall_count):
                walls[k] = posed_wall(walls_ref[k], time)
        ok = int(1)
        if packed == 1:   # each member packs its part of the records, then all wait (count 1)
            threads = workers + 1
            pack_partner_records(sphere_clump, sphere_radius, sphere_material, clump_mass, clump_inertia, x_in,
                                 v_in, w_in, clump_active, clump_contact_count, p_in,
                                 member * sphere_count // threads, (member + 1) * sphere_count // threads,
                                 first_c, end_c, sphere_rec, clump_rec)
            ok = team_barrier(sync, workers, member, barrier_count - 1)
        for s in range(zero_first, zero_end):   # what _scatter_forces' memsets do
            own_f[s] = wp.vec3(0.0)
            own_t[s] = wp.vec3(0.0)
            own_n[s] = 0
        scatter_range(sphere_clump, sphere_radius, sphere_material, clump_mass, clump_inertia, material_count,
                      pair_e_star, pair_g_star, pair_beta, pair_mu_s, pair_mu_r, pair_cohesion, walls, wall_count,
                      slots, x_in, v_in, w_in, clump_active, clump_contact_count, p_in, time, dt, first_i, end_i,
                      neighbour_count, neighbour_index, lower_count, shear, roll, wall_shear, wall_roll, wall_near,
                      sphere_rec, clump_rec, packed, scratch, own_f, own_t, own_n)
        ok = ok * team_barrier(sync, workers, member, barrier_count)
        integrate_range(clump_mass, clump_inertia, clump_sphere_start, clump_sphere_count, gravity, x_in, q_in,
                        v_in, w_in, clump_active, load_f, load_t, load_n, copies, sphere_count, load_bounds, dt,
                        first_c, end_c, sphere_offset, reference_position, half_skin, x_out, q_out, v_out, w_out,
                        p_out, rebuild_flag, clump_contact_count, f_in, t_in, n_in, turn_lone_spheres,
                        sphere_rec, clump_rec, packed, lone_spheres)
        return ok * team_barrier(sync, workers, member, barrier_count + 1)

    return member_step


@functools.cache
def fused_steps_kernel(law: ContactLaw):
    """Several steps in one launch on one thread: member_step_func's step as the team's only
    member (no workers: its barriers pass at once), its loads the state's own."""
    member_step = member_step_func(law)

    @wp.kernel(module="unique", enable_backward=False)
    def fused_steps(
        # model
        sphere_clump: wp.array(dtype=wp.int32), sphere_radius: wp.array(dtype=float),
        sphere_material: wp.array(dtype=wp.int32), clump_mass: wp.array(dtype=float),
        clump_inertia: wp.array(dtype=wp.vec3), material_count: int, pair_e_star: wp.array(dtype=float),
        pair_g_star: wp.array(dtype=float), pair_beta: wp.array(dtype=float), pair_mu_s: wp.array(dtype=float),
        pair_mu_r: wp.array(dtype=float), pair_cohesion: wp.array(dtype=float),
        walls_ref: wp.array(dtype=WallData), walls: wp.array(dtype=WallData), has_moving: int,
        wall_count: int, slots: int, clump_sphere_start: wp.array(dtype=wp.int32),
        clump_sphere_count: wp.array(dtype=wp.int32), gravity: wp.vec3, sphere_offset: wp.array(dtype=wp.vec3),
        sphere_count: int, clump_count: int,
        # state a
        a_x: wp.array(dtype=wp.vec3), a_q: wp.array(dtype=wp.quat), a_v: wp.array(dtype=wp.vec3),
        a_w: wp.array(dtype=wp.vec3), a_p: wp.array(dtype=wp.vec3),
        a_f: wp.array(dtype=wp.vec3), a_t: wp.array(dtype=wp.vec3), a_n: wp.array(dtype=wp.int32),
        # state b
        b_x: wp.array(dtype=wp.vec3), b_q: wp.array(dtype=wp.quat), b_v: wp.array(dtype=wp.vec3),
        b_w: wp.array(dtype=wp.vec3), b_p: wp.array(dtype=wp.vec3),
        b_f: wp.array(dtype=wp.vec3), b_t: wp.array(dtype=wp.vec3), b_n: wp.array(dtype=wp.int32),
        # shared state and contacts
        clump_active: wp.array(dtype=wp.int32), clump_contact_count: wp.array(dtype=wp.int32),
        neighbour_count: wp.array(dtype=wp.int32), neighbour_index: wp.array(dtype=wp.int32),
        lower_count: wp.array(dtype=wp.int32), shear: wp.array(dtype=wp.vec3), roll: wp.array(dtype=wp.vec3),
        wall_shear: wp.array(dtype=wp.vec3), wall_roll: wp.array(dtype=wp.vec3),
        wall_near: wp.array(dtype=wp.int32), reference_position: wp.array(dtype=wp.vec3), half_skin: float,
        rebuild_flag: wp.array(dtype=wp.int32),
        # the steps: up to n_steps from time t0 [s] (float64, as the host keeps it), dt [s] as
        # float32 for the law and the integration and as float64 for the clock; the wall budget
        # (has_budget: rebuild once time - built_at >= budget, SolverDEM._maybe_rebuild's test)
        n_steps: int, t0: wp.float64, dt: float, dt64: wp.float64,
        has_budget: int, built_at: wp.float64, budget: wp.float64,
        turn_lone_spheres: int,
        # the partners' records where packed != 0: packed at the first step, kept current by the integration
        sphere_rec: wp.array(dtype=SphereRecord), clump_rec: wp.array(dtype=ClumpRecord), packed: int,
        lone_spheres: int,
        # the vector law's buffers (kernels_vector_law; capacity 0: the scalar law)
        scratch: PairScratch,
        # out: the steps taken
        steps_done: wp.array(dtype=wp.int32),
        # the barrier slots of member_step (a team of one: they pass at once)
        sync: wp.array(dtype=wp.int32),
    ):
        t = t0
        done = int(0)
        for k in range(n_steps):
            # records: packed in full at the launch's first step (the host may have changed anything
            # between launches), kept current by the integration after that
            packed_k = packed
            if k > 0 and packed != 0:
                packed_k = 2
            if k > 0:
                # the host would rebuild before this step: stop and let it
                if rebuild_flag[0] != 0:
                    break
                if has_budget != 0 and t - built_at >= budget:
                    break
            # (the state's own loads are the member's buffer: one copy, read as it is)
            if k % 2 == 0:
                member_step(sphere_clump, sphere_radius, sphere_material, clump_mass, clump_inertia, material_count,
                            pair_e_star, pair_g_star, pair_beta, pair_mu_s, pair_mu_r, pair_cohesion, walls_ref,
                            walls, has_moving, wall_count, slots, clump_sphere_start, clump_sphere_count, gravity,
                            sphere_offset, sphere_count,
                            a_x, a_q, a_v, a_w, a_p, a_f, a_t, a_n, b_x, b_q, b_v, b_w, b_p,
                            clump_active, clump_contact_count, neighbour_count, neighbour_index, lower_count, shear,
                            roll, wall_shear, wall_roll, wall_near, reference_position, half_skin, rebuild_flag,
                            a_f, a_t, a_n, 0, sphere_count, 0, sphere_count, 0, clump_count,
                            a_f, a_t, a_n, 1, lower_count, sync, 0, 0, 2 * k + 1,
                            float(t), dt, turn_lone_spheres, sphere_rec, clump_rec, packed_k, lone_spheres, scratch)
            else:
                member_step(sphere_clump, sphere_radius, sphere_material, clump_mass, clump_inertia, material_count,
                            pair_e_star, pair_g_star, pair_beta, pair_mu_s, pair_mu_r, pair_cohesion, walls_ref,
                            walls, has_moving, wall_count, slots, clump_sphere_start, clump_sphere_count, gravity,
                            sphere_offset, sphere_count,
                            b_x, b_q, b_v, b_w, b_p, b_f, b_t, b_n, a_x, a_q, a_v, a_w, a_p,
                            clump_active, clump_contact_count, neighbour_count, neighbour_index, lower_count, shear,
                            roll, wall_shear, wall_roll, wall_near, reference_position, half_skin, rebuild_flag,
                            b_f, b_t, b_n, 0, sphere_count, 0, sphere_count, 0, clump_count,
                            b_f, b_t, b_n, 1, lower_count, sync, 0, 0, 2 * k + 1,
                            float(t), dt, turn_lone_spheres, sphere_rec, clump_rec, packed_k, lone_spheres, scratch)
            t = t + dt64
            done += 1
        steps_done[0] = done

    return fused_steps


@functools.cache
def team_fused_steps_kernel(law: ContactLaw):
    """Several steps in one launch per host thread of the team (solver/team.py), for threads
    that scatter: what SolverDEM.step does with the team, phase by phase, with the hand-offs
    between the phases made by team_barrier in native code instead of through Python. Each
    member zeroes the part of its load buffer it writes, scatters its range of spheres into
    it, waits for all, integrates its range of clumps (summing every buffer over its part, in
    thread order), waits for all, and stops where the host must rebuild (every member reads
    the same flag after the second barrier, so all stop at the same step). The same operations
    on the same data as SolverDEM.step with the team, so its bits (tests/test_engine_team.py)."""
    member_step = member_step_func(law)

    @wp.kernel(module="unique", enable_backward=False)
    def team_fused_steps(
        # model
        sphere_clump: wp.array(dtype=wp.int32), sphere_radius: wp.array(dtype=float),
        sphere_material: wp.array(dtype=wp.int32), clump_mass: wp.array(dtype=float),
        clump_inertia: wp.array(dtype=wp.vec3), material_count: int, pair_e_star: wp.array(dtype=float),
        pair_g_star: wp.array(dtype=float), pair_beta: wp.array(dtype=float), pair_mu_s: wp.array(dtype=float),
        pair_mu_r: wp.array(dtype=float), pair_cohesion: wp.array(dtype=float),
        walls_ref: wp.array(dtype=WallData), walls: wp.array(dtype=WallData), has_moving: int,
        wall_count: int, slots: int, clump_sphere_start: wp.array(dtype=wp.int32),
        clump_sphere_count: wp.array(dtype=wp.int32), gravity: wp.vec3, sphere_offset: wp.array(dtype=wp.vec3),
        sphere_count: int,
        # state a
        a_x: wp.array(dtype=wp.vec3), a_q: wp.array(dtype=wp.quat), a_v: wp.array(dtype=wp.vec3),
        a_w: wp.array(dtype=wp.vec3), a_p: wp.array(dtype=wp.vec3),
        a_f: wp.array(dtype=wp.vec3), a_t: wp.array(dtype=wp.vec3), a_n: wp.array(dtype=wp.int32),
        # state b
        b_x: wp.array(dtype=wp.vec3), b_q: wp.array(dtype=wp.quat), b_v: wp.array(dtype=wp.vec3),
        b_w: wp.array(dtype=wp.vec3), b_p: wp.array(dtype=wp.vec3),
        b_f: wp.array(dtype=wp.vec3), b_t: wp.array(dtype=wp.vec3), b_n: wp.array(dtype=wp.int32),
        # shared state and contacts
        clump_active: wp.array(dtype=wp.int32), clump_contact_count: wp.array(dtype=wp.int32),
        neighbour_count: wp.array(dtype=wp.int32), neighbour_index: wp.array(dtype=wp.int32),
        lower_count: wp.array(dtype=wp.int32), shear: wp.array(dtype=wp.vec3), roll: wp.array(dtype=wp.vec3),
        wall_shear: wp.array(dtype=wp.vec3), wall_roll: wp.array(dtype=wp.vec3),
        wall_near: wp.array(dtype=wp.int32), reference_position: wp.array(dtype=wp.vec3), half_skin: float,
        rebuild_flag: wp.array(dtype=wp.int32),
        # this member's part (see member_step) and every member's buffers
        own_f: wp.array(dtype=wp.vec3), own_t: wp.array(dtype=wp.vec3), own_n: wp.array(dtype=wp.int32),
        zero_first: int, zero_end: int, first_i: int, end_i: int, first_c: int, end_c: int,
        load_f: wp.array(dtype=wp.vec3), load_t: wp.array(dtype=wp.vec3), load_n: wp.array(dtype=wp.int32),
        copies: int, load_bounds: wp.array(dtype=wp.int32),
        # the steps, as fused_steps takes them
        n_steps: int, t0: wp.float64, dt: float, dt64: wp.float64,
        has_budget: int, built_at: wp.float64, budget: wp.float64,
        turn_lone_spheres: int,
        # the partners' records where packed != 0 (as fused_steps: packed at the first step, each
        # member its part, then kept current by each member's integration), and this member's
        # vector law buffers (kernels_vector_law; capacity 0: the scalar law)
        sphere_rec: wp.array(dtype=SphereRecord), clump_rec: wp.array(dtype=ClumpRecord), packed: int,
        lone_spheres: int,
        scratch: PairScratch,
        # out: the steps this member took
        steps_done: wp.array(dtype=wp.int32),
        # host-thread team (warpdem.engine.solver.team)
        sync: wp.array(dtype=wp.int32), sync_epoch: int, sync_role: int, sync_workers: int,
    ):
        team_begin(sync, sync_epoch, sync_role)
        member = sync_role - 1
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
            if k > 0:
                # the host would rebuild before this step (all members read the same values)
                if rebuild_flag[0] != 0:
                    break
                if has_budget != 0 and t - built_at >= budget:
                    break
            ok = int(0)
            if k % 2 == 0:
                ok = member_step(
                    sphere_clump, sphere_radius, sphere_material, clump_mass, clump_inertia, material_count,
                    pair_e_star, pair_g_star, pair_beta, pair_mu_s, pair_mu_r, pair_cohesion, walls_ref, walls,
                    has_moving, wall_count, slots, clump_sphere_start, clump_sphere_count, gravity,
                    sphere_offset, sphere_count, a_x, a_q, a_v, a_w, a_p, a_f, a_t, a_n, b_x, b_q, b_v, b_w, b_p,
                    clump_active, clump_contact_count, neighbour_count, neighbour_index, lower_count, shear, roll,
                    wall_shear, wall_roll, wall_near, reference_position, half_skin, rebuild_flag,
                    own_f, own_t, own_n, zero_first, zero_end, first_i, end_i, first_c, end_c,
                    load_f, load_t, load_n, copies, load_bounds, sync, sync_workers, member, 2 * k + first_count,
                    float(t), dt, turn_lone_spheres, sphere_rec, clump_rec, packed_k, lone_spheres, scratch)
            else:
                ok = member_step(
                    sphere_clump, sphere_radius, sphere_material, clump_mass, clump_inertia, material_count,
                    pair_e_star, pair_g_star, pair_beta, pair_mu_s, pair_mu_r, pair_cohesion, walls_ref, walls,
                    has_moving, wall_count, slots, clump_sphere_start, clump_sphere_count, gravity,
                    sphere_offset, sphere_count, b_x, b_q, b_v, b_w, b_p, b_f, b_t, b_n, a_x, a_q, a_v, a_w, a_p,
                    clump_active, clump_contact_count, neighbour_count, neighbour_index, lower_count, shear, roll,
                    wall_shear, wall_roll, wall_near, reference_position, half_skin, rebuild_flag,
                    own_f, own_t, own_n, zero_first, zero_end, first_i, end_i, first_c, end_c,
                    load_f, load_t, load_n, copies, load_bounds, sync, sync_workers, member, 2 * k + first_count,
                    float(t), dt, turn_lone_spheres, sphere_rec, clump_rec, packed_k, lone_spheres, scratch)
            if ok == 0:
                sync[SLOT_FAILED * LINE] = 1
                break
            t = t + dt64
            done += 1
        steps_done[member] = done
        team_end(sync, sync_epoch, sync_role, sync_workers)

    return team_fused_steps
