"""Several steps in one CPU launch, for models small enough that a step's Python (launch
replays, the rebuild check, the time bookkeeping: ~13-30 us) costs as much as its kernels.

`fused_steps_kernel(law)` runs, on one launch thread, up to n_steps of exactly what
SolverDEM.step does with one thread on the scatter kernel: zero the loads, scatter the contacts
(kernels_contact's scatter_range), integrate and place the spheres (kernels_integrate's
integrate_range), with the two states ping-ponging (state a -> b on even steps, b -> a on odd).
It stops before a step that needs a neighbour-list rebuild, which only the host does: a sphere
moved half the skin (the flag the integration sets) or a moving wall's budget is used up. The
time is accumulated in float64 as the host does (t + dt per step) and handed to the contact law
as float32, so the steps are the host's bit for bit (tests/test_engine_fused_steps.py).
"""

from __future__ import annotations

import functools

import warp as wp

from warpdem.engine.contact.models import ContactLaw
from warpdem.engine.solver.kernels_contact import pair_once_kernels
from warpdem.engine.solver.kernels_integrate import integrate_range
from warpdem.engine.solver.kernels_walls import posed_wall
from warpdem.types import WallData


@functools.cache
def fused_steps_kernel(law: ContactLaw):
    scatter_range = pair_once_kernels(law)[2].scatter_range

    @wp.func
    def one_step(
        sphere_clump: wp.array(dtype=wp.int32), sphere_radius: wp.array(dtype=float),
        sphere_material: wp.array(dtype=wp.int32), clump_mass: wp.array(dtype=float),
        clump_inertia: wp.array(dtype=wp.vec3), material_count: int, pair_e_star: wp.array(dtype=float),
        pair_g_star: wp.array(dtype=float), pair_beta: wp.array(dtype=float), pair_mu_s: wp.array(dtype=float),
        pair_mu_r: wp.array(dtype=float), pair_cohesion: wp.array(dtype=float),
        walls_ref: wp.array(dtype=WallData), walls: wp.array(dtype=WallData), has_moving: int,
        wall_count: int, slots: int, clump_sphere_start: wp.array(dtype=wp.int32),
        clump_sphere_count: wp.array(dtype=wp.int32), gravity: wp.vec3, sphere_offset: wp.array(dtype=wp.vec3),
        sphere_count: int, clump_count: int,
        # state in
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
        rebuild_flag: wp.array(dtype=wp.int32), time: float, dt: float,
    ):
        if has_moving != 0:   # what SolverDEM._posed_walls does before the contacts
            for k in range(wall_count):
                walls[k] = posed_wall(walls_ref[k], time)
        for s in range(sphere_count):   # what SolverDEM._zero does before the scatter launch
            f_in[s] = wp.vec3(0.0)
            t_in[s] = wp.vec3(0.0)
            n_in[s] = 0
        scatter_range(sphere_clump, sphere_radius, sphere_material, clump_mass, clump_inertia, material_count,
                      pair_e_star, pair_g_star, pair_beta, pair_mu_s, pair_mu_r, pair_cohesion, walls, wall_count,
                      slots, x_in, v_in, w_in, clump_active, clump_contact_count, p_in, time, dt, 0, sphere_count,
                      neighbour_count, neighbour_index, lower_count, shear, roll, wall_shear, wall_roll, wall_near,
                      f_in, t_in, n_in)
        # (one load buffer: its bounds are not read, any int array stands in for them)
        integrate_range(clump_mass, clump_inertia, clump_sphere_start, clump_sphere_count, gravity, x_in, q_in,
                        v_in, w_in, clump_active, f_in, t_in, n_in, 1, sphere_count, lower_count, dt, 0,
                        clump_count,
                        sphere_offset, reference_position, half_skin, x_out, q_out, v_out, w_out, p_out,
                        rebuild_flag, clump_contact_count, f_in, t_in, n_in)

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
        # out: the steps taken
        steps_done: wp.array(dtype=wp.int32),
    ):
        t = t0
        done = int(0)
        for k in range(n_steps):
            if k > 0:
                # the host would rebuild before this step: stop and let it
                if rebuild_flag[0] != 0:
                    break
                if has_budget != 0 and t - built_at >= budget:
                    break
            if k % 2 == 0:
                one_step(sphere_clump, sphere_radius, sphere_material, clump_mass, clump_inertia, material_count,
                         pair_e_star, pair_g_star, pair_beta, pair_mu_s, pair_mu_r, pair_cohesion, walls_ref,
                         walls, has_moving, wall_count, slots, clump_sphere_start, clump_sphere_count, gravity,
                         sphere_offset, sphere_count, clump_count,
                         a_x, a_q, a_v, a_w, a_p, a_f, a_t, a_n, b_x, b_q, b_v, b_w, b_p,
                         clump_active, clump_contact_count, neighbour_count, neighbour_index, lower_count, shear,
                         roll, wall_shear, wall_roll, wall_near, reference_position, half_skin, rebuild_flag,
                         float(t), dt)
            else:
                one_step(sphere_clump, sphere_radius, sphere_material, clump_mass, clump_inertia, material_count,
                         pair_e_star, pair_g_star, pair_beta, pair_mu_s, pair_mu_r, pair_cohesion, walls_ref,
                         walls, has_moving, wall_count, slots, clump_sphere_start, clump_sphere_count, gravity,
                         sphere_offset, sphere_count, clump_count,
                         b_x, b_q, b_v, b_w, b_p, b_f, b_t, b_n, a_x, a_q, a_v, a_w, a_p,
                         clump_active, clump_contact_count, neighbour_count, neighbour_index, lower_count, shear,
                         roll, wall_shear, wall_roll, wall_near, reference_position, half_skin, rebuild_flag,
                         float(t), dt)
            t = t + dt64
            done += 1
        steps_done[0] = done

    return fused_steps
