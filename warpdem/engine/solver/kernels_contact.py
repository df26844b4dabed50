"""Contact forces: one thread per sphere gathers all its contacts (particles, then walls).

Gather-only: each thread writes only its own sphere's force, torque, contact count and its
own history slots, so there are no atomics and the result is deterministic; a pair is
evaluated from both sides with exactly negated inputs. `offset` lets the solver split the
sphere range over several host threads on the CPU.

The kernel is composed from the contact sub-models by `contact_kernel(law)`, cached per law.
Kernels are forward only (enable_backward=False): no autodiff, half the code to build.
"""

from __future__ import annotations

import functools

import warp as wp

from warpdem.engine.contact.models import ContactLaw, NullRolling, RollingTypeA
from warpdem.engine.solver.kernels_integrate import summed_loads
from warpdem.engine.solver import kernels_vector_law as kv
from warpdem.engine.solver.kernels_walls import sphere_wall_contact
from warpdem.engine.solver.team import team_begin, team_end
from warpdem.types import WALL_LIST_STRIDE, ClumpRecord, SphereRecord, WallData


@wp.func
def pair_contact_area(ri: float, rj: float, dist: float):
    """Area [m^2] of the intersection disc of two overlapping spheres."""
    x = (dist * dist - rj * rj + ri * ri) / (2.0 * dist)
    a2 = ri * ri - x * x
    return wp.pi * wp.max(a2, 0.0)


@wp.func
def guard_inertia(imin_i: float, inert_j: wp.vec3, n_i: float, count_j: int):
    """Inertia one contact may use to stop a pair's relative rotation within a step: the
    pair's smallest principal inertias in series, shared among the contacts of the
    more-contacted clump."""
    imin_j = wp.min(inert_j[0], wp.min(inert_j[1], inert_j[2]))
    return 1.0 / (1.0 / imin_i + 1.0 / imin_j) / wp.max(n_i, float(wp.max(count_j, 1)))


@functools.cache
def wall_loads_func(law: ContactLaw):
    """Sphere i's wall contacts as one wp.func (cached per law), for both contact kernels:
    (force, torque, contacts) in, the same with each near wall added, wall after wall."""
    wall_law = law.make()

    @wp.func
    def add_walls(
        i: int, pi: wp.vec3, ri: float, xi: wp.vec3, vi: wp.vec3, wi: wp.vec3, mi: float, ii: float,
        imin_i: float, n_i: float, mat_i: int,
        material_count: int,
        pair_e_star: wp.array(dtype=float),
        pair_g_star: wp.array(dtype=float),
        pair_beta: wp.array(dtype=float),
        pair_mu_s: wp.array(dtype=float),
        pair_mu_r: wp.array(dtype=float),
        pair_cohesion: wp.array(dtype=float),
        walls: wp.array(dtype=WallData),
        wall_count: int,
        wall_shear: wp.array(dtype=wp.vec3),
        wall_roll: wp.array(dtype=wp.vec3),
        wall_near: wp.array(dtype=wp.int32),
        time: float,
        dt: float,
        force_in: wp.vec3,
        torque_in: wp.vec3,
        contacts_in: int,
    ):
        """Sphere i's wall contacts added to (force, torque, contacts), wall after wall."""
        force = force_in
        torque = torque_in
        contacts = contacts_in
        wbase = i * wall_count
        # only the walls near i at the last rebuild (build_wall_list): one further away cannot
        # touch before the next (most spheres are near none: no loop at all)
        lbase = i * WALL_LIST_STRIDE
        n_near = wall_near[lbase]
        n_walls = n_near
        if n_near < 0:
            n_walls = wall_count
        for q in range(n_walls):
            k = q
            if n_near >= 0:
                k = wall_near[lbase + 1 + q]
            s = wbase + k
            w = walls[k]
            delta, n, c, v_wall, w_wall = sphere_wall_contact(w, time, pi, ri)
            if delta <= 0.0:
                wall_shear[s] = wp.vec3(0.0)
                wall_roll[s] = wp.vec3(0.0)
                continue
            v_rel = (vi + wp.cross(wi, c - xi)) - v_wall
            lever_i = wp.length(c - xi)
            pair = mat_i * material_count + w.material
            d_centre = ri - delta
            area = wp.pi * wp.max(ri * ri - d_centre * d_centre, 0.0)
            f, t, _, sh, ro = wall_law(
                delta, n, v_rel, wi - w_wall, ri, mi, lever_i, 0.0, ii + mi * lever_i * lever_i,
                pair_e_star[pair], pair_g_star[pair], pair_beta[pair], pair_mu_s[pair],
                pair_mu_r[pair], pair_cohesion[pair], area, wall_shear[s], wall_roll[s], dt,
                imin_i / n_i)
            wall_shear[s] = sh
            wall_roll[s] = ro
            force += f
            torque += wp.cross(c - xi, f) + t
            contacts += 1
        return force, torque, contacts

    return add_walls


@functools.cache
def contact_kernel(law: ContactLaw):
    """Compile (once per law) the gather-only contact kernel (pair_once=False)."""
    composed_law = law.make()
    add_walls = wall_loads_func(law)

    @wp.kernel(module="unique", enable_backward=False)
    def compute_contact_forces(
        # model
        sphere_clump: wp.array(dtype=wp.int32),
        sphere_radius: wp.array(dtype=float),
        sphere_material: wp.array(dtype=wp.int32),
        clump_mass: wp.array(dtype=float),
        clump_inertia: wp.array(dtype=wp.vec3),
        material_count: int,
        pair_e_star: wp.array(dtype=float),
        pair_g_star: wp.array(dtype=float),
        pair_beta: wp.array(dtype=float),
        pair_mu_s: wp.array(dtype=float),
        pair_mu_r: wp.array(dtype=float),
        pair_cohesion: wp.array(dtype=float),
        walls: wp.array(dtype=WallData),
        wall_count: int,
        slots: int,
        # state in
        clump_position: wp.array(dtype=wp.vec3),
        clump_velocity: wp.array(dtype=wp.vec3),
        clump_angular_velocity: wp.array(dtype=wp.vec3),
        clump_active: wp.array(dtype=wp.int32),
        clump_contact_count: wp.array(dtype=wp.int32),
        sphere_position: wp.array(dtype=wp.vec3),
        time: float,
        dt: float,
        offset: int,
        end: int,
        block: int,
        # contacts (history updated in place, each slot owned by one thread)
        neighbour_count: wp.array(dtype=wp.int32),
        neighbour_index: wp.array(dtype=wp.int32),
        shear: wp.array(dtype=wp.vec3),
        roll: wp.array(dtype=wp.vec3),
        wall_shear: wp.array(dtype=wp.vec3),
        wall_roll: wp.array(dtype=wp.vec3),
        wall_near: wp.array(dtype=wp.int32),
        # out
        sphere_force: wp.array(dtype=wp.vec3),
        sphere_torque: wp.array(dtype=wp.vec3),
        sphere_contact_count: wp.array(dtype=wp.int32),
    ):
        # a block of spheres per launch thread (a whole range on the CPU: SolverDEM._block)
        first_i = offset + wp.tid() * block
        for i in range(first_i, wp.min(first_i + block, end)):
            ci = sphere_clump[i]
            force = wp.vec3(0.0)
            torque = wp.vec3(0.0)
            contacts = int(0)
            if clump_active[ci] != 0:
                pi = sphere_position[i]
                ri = sphere_radius[i]
                xi = clump_position[ci]
                vi = clump_velocity[ci]
                wi = clump_angular_velocity[ci]
                mi = clump_mass[ci]
                inert_i = clump_inertia[ci]
                ii = (inert_i[0] + inert_i[1] + inert_i[2]) / 3.0
                n_i = float(wp.max(clump_contact_count[ci], 1))  # previous step's contacts
                imin_i = wp.min(inert_i[0], wp.min(inert_i[1], inert_i[2]))
                mat_i = sphere_material[i]
                base = i * slots
                for k in range(neighbour_count[i]):
                    s = base + k
                    j = neighbour_index[s]
                    cj = sphere_clump[j]
                    rj = sphere_radius[j]
                    dvec = sphere_position[j] - pi
                    dist = wp.length(dvec)
                    delta = ri + rj - dist
                    if delta <= 0.0 or dist <= 0.0:
                        shear[s] = wp.vec3(0.0)
                        roll[s] = wp.vec3(0.0)
                        continue
                    n = dvec / dist
                    c = pi + n * (ri - 0.5 * delta)
                    xj = clump_position[cj]
                    wj = clump_angular_velocity[cj]
                    v_rel = (vi + wp.cross(wi, c - xi)) - (clump_velocity[cj] + wp.cross(wj, c - xj))
                    mj = clump_mass[cj]
                    inert_j = clump_inertia[cj]
                    ij = (inert_j[0] + inert_j[1] + inert_j[2]) / 3.0
                    lever_i = wp.length(c - xi)
                    lever_j = wp.length(c - xj)
                    i_roll = 1.0 / (1.0 / (ii + mi * lever_i * lever_i) + 1.0 / (ij + mj * lever_j * lever_j))
                    pair = mat_i * material_count + sphere_material[j]
                    f, t, _, sh, ro = composed_law(
                        delta, n, v_rel, wi - wj, ri * rj / (ri + rj), mi * mj / (mi + mj), lever_i,
                        lever_j, i_roll, pair_e_star[pair], pair_g_star[pair], pair_beta[pair], pair_mu_s[pair],
                        pair_mu_r[pair], pair_cohesion[pair], pair_contact_area(ri, rj, dist),
                        shear[s], roll[s], dt,
                        guard_inertia(imin_i, inert_j, n_i, clump_contact_count[cj]))
                    shear[s] = sh
                    roll[s] = ro
                    force += f
                    torque += wp.cross(c - xi, f) + t
                    contacts += 1
                force, torque, contacts = add_walls(
                    i, pi, ri, xi, vi, wi, mi, ii, imin_i, n_i, mat_i, material_count,
                    pair_e_star, pair_g_star, pair_beta, pair_mu_s, pair_mu_r, pair_cohesion, walls,
                    wall_count, wall_shear, wall_roll, wall_near, time, dt, force, torque, contacts)
            sphere_force[i] = force
            sphere_torque[i] = torque
            sphere_contact_count[i] = contacts

    return compute_contact_forces


@wp.kernel(enable_backward=False)
def sum_thread_loads(
    sphere_count: int,
    threads: int,
    offset: int,
    end: int,
    block: int,
    thread_force: wp.array(dtype=wp.vec3),
    thread_torque: wp.array(dtype=wp.vec3),
    thread_count: wp.array(dtype=wp.int32),
    thread_bounds: wp.array(dtype=wp.int32),
    sphere_force: wp.array(dtype=wp.vec3),
    sphere_torque: wp.array(dtype=wp.vec3),
    sphere_contact_count: wp.array(dtype=wp.int32),
):
    """Loads of each sphere = the sum, in thread order, of what each host thread's scatter
    kernel added into its own buffers (thread t's buffer is [t*ns, (t+1)*ns), written for the
    spheres [thread_bounds[2t], thread_bounds[2t + 1])). Deterministic for a thread count."""
    first_i = offset + wp.tid() * block
    for i in range(first_i, wp.min(first_i + block, end)):
        f, t, n = summed_loads(i, threads, sphere_count, thread_bounds, thread_force, thread_torque,
                               thread_count)
        sphere_force[i] = f
        sphere_torque[i] = t
        sphere_contact_count[i] = n


@wp.func
def pack_partner_records(
    sphere_clump: wp.array(dtype=wp.int32), sphere_radius: wp.array(dtype=float),
    sphere_material: wp.array(dtype=wp.int32), clump_mass: wp.array(dtype=float),
    clump_inertia: wp.array(dtype=wp.vec3), clump_position: wp.array(dtype=wp.vec3),
    clump_velocity: wp.array(dtype=wp.vec3), clump_angular_velocity: wp.array(dtype=wp.vec3),
    clump_active: wp.array(dtype=wp.int32), clump_contact_count: wp.array(dtype=wp.int32),
    sphere_position: wp.array(dtype=wp.vec3), first_sphere: int, end_sphere: int, first_clump: int,
    end_clump: int, sphere_rec: wp.array(dtype=SphereRecord), clump_rec: wp.array(dtype=ClumpRecord),
):
    """The records scatter_range reads with packed != 0, copied from the model and the state for
    the spheres [first_sphere, end_sphere) and the clumps [first_clump, end_clump) (all of them
    on one thread; each team member its part, then a barrier)."""
    for i in range(first_sphere, end_sphere):
        r = SphereRecord()
        r.position = sphere_position[i]
        r.radius = sphere_radius[i]
        r.clump = sphere_clump[i]
        r.material = sphere_material[i]
        sphere_rec[i] = r
    for c in range(first_clump, end_clump):
        q = ClumpRecord()
        q.position = clump_position[c]
        q.velocity = clump_velocity[c]
        q.angular_velocity = clump_angular_velocity[c]
        q.inertia = clump_inertia[c]
        q.mass = clump_mass[c]
        q.contact_count = clump_contact_count[c]
        q.active = clump_active[c]
        clump_rec[c] = q


@functools.cache
def pair_once_kernels(law: ContactLaw):
    """(pair_kernel, gather_kernel, scatter_kernel) for `law`: each particle pair evaluated once,
    deterministically.

    pair_kernel (one thread per sphere i) evaluates the contacts of i with its listed partners
    j > i and stores, in i's slot s, the force on i, the torques on i and on j (about their
    centres of mass) and whether they touch; it alone owns the pair's history in slot s.
    gather_kernel (one thread per sphere) sums its slots in list order: its own entries for
    j > i, and the negated force and the partner's torque on it from the partner's slot
    `reverse[s]` for j < i; then its walls, as the gather-only kernel does. Each thread writes
    only its own sphere and its own slots, so the result does not depend on how the sphere
    range is split over threads, and forces on the two bodies are exactly opposite.
    Both sides' rolling torque use their own lever, as in the gather-only kernel.

    scatter_kernel fuses the two for one CPU thread (Newton's third law applied at once, as
    LIGGGHTS does with `newton on`): sphere i's loads start from what its partners j < i have
    already added, then it adds its own pairs (and scatters the reaction to each j > i) and its
    walls. Warp's CPU backend runs a launch's threads in ascending order, so every sum is taken
    in the same order as the gather's: the result is bit-identical to pair_kernel +
    gather_kernel, without their slot arrays. CPU only (GPU threads would race on the partner's
    sums); the loads must be zeroed before the launch. With several host threads each range
    scatters into its own buffers and sum_thread_loads adds them (deterministic, but the sums
    are then grouped by thread, so not bit-identical to one thread).
    """
    # type A and no rolling resistance keep no rolling history (they return zero): the roll
    # slots then stay zero and are neither read nor written (24 bytes less per contact)
    roll_history = type(law.rolling) not in (RollingTypeA, NullRolling)
    # pair quantities only some rolling models use (a model that does not say gets both)
    needs_roll_inertia = getattr(law.rolling, "uses_roll_inertia", True)
    needs_guard = getattr(law.rolling, "uses_guard", True)
    # the law on eight pairs at a time where packed records are read (kernels_vector_law)
    vector_law = kv.supports(law)
    vector_rolling = int(type(law.rolling) is RollingTypeA)

    pair_law = law.make(reaction=True)

    add_walls = wall_loads_func(law)  # the same law as for particle pairs

    @wp.func
    def touching_pair(
        s: int, pi: wp.vec3, ri: float, xi: wp.vec3, vi: wp.vec3, wi: wp.vec3, mi: float,
        ii: float, imin_i: float, n_i: float, mat_i: int, rj: float, dvec: wp.vec3, dist: float,
        delta: float, xj: wp.vec3, vj: wp.vec3, wj: wp.vec3, mj: float, inert_j: wp.vec3, count_j: int,
        mat_j: int, material_count: int,
        pair_e_star: wp.array(dtype=float),
        pair_g_star: wp.array(dtype=float),
        pair_beta: wp.array(dtype=float),
        pair_mu_s: wp.array(dtype=float),
        pair_mu_r: wp.array(dtype=float),
        pair_cohesion: wp.array(dtype=float),
        shear: wp.array(dtype=wp.vec3),
        roll: wp.array(dtype=wp.vec3),
        dt: float,
    ):
        """A touching pair (i, j) of slot s, owned by i, from its partner's values (however they
        were read): updates the slot's history and returns (force on i, torque on i, torque on j)."""
        n = dvec / dist
        c = pi + n * (ri - 0.5 * delta)
        v_rel = (vi + wp.cross(wi, c - xi)) - (vj + wp.cross(wj, c - xj))
        lever_i = wp.length(c - xi)
        lever_j = wp.length(c - xj)
        i_roll = float(0.0)
        if wp.static(needs_roll_inertia):
            ij = (inert_j[0] + inert_j[1] + inert_j[2]) / 3.0
            i_roll = 1.0 / (1.0 / (ii + mi * lever_i * lever_i) + 1.0 / (ij + mj * lever_j * lever_j))
        i_guard = float(0.0)
        if wp.static(needs_guard):
            i_guard = guard_inertia(imin_i, inert_j, n_i, count_j)
        pair = mat_i * material_count + mat_j
        roll_old = wp.vec3(0.0)
        if wp.static(roll_history):
            roll_old = roll[s]
        fp, tp_i, tp_j, sh, ro = pair_law(
            delta, n, v_rel, wi - wj, ri * rj / (ri + rj), mi * mj / (mi + mj), lever_i, lever_j,
            i_roll, pair_e_star[pair], pair_g_star[pair], pair_beta[pair], pair_mu_s[pair],
            pair_mu_r[pair], pair_cohesion[pair], pair_contact_area(ri, rj, dist),
            shear[s], roll_old, dt, i_guard)
        shear[s] = sh
        if wp.static(roll_history):
            roll[s] = ro
        return fp, wp.cross(c - xi, fp) + tp_i, wp.cross(c - xj, -fp) + tp_j

    @wp.func
    def evaluate_pair(
        s: int, j: int, pi: wp.vec3, ri: float, xi: wp.vec3, vi: wp.vec3, wi: wp.vec3, mi: float,
        ii: float, imin_i: float, n_i: float, mat_i: int,
        sphere_clump: wp.array(dtype=wp.int32),
        sphere_radius: wp.array(dtype=float),
        sphere_material: wp.array(dtype=wp.int32),
        clump_mass: wp.array(dtype=float),
        clump_inertia: wp.array(dtype=wp.vec3),
        material_count: int,
        pair_e_star: wp.array(dtype=float),
        pair_g_star: wp.array(dtype=float),
        pair_beta: wp.array(dtype=float),
        pair_mu_s: wp.array(dtype=float),
        pair_mu_r: wp.array(dtype=float),
        pair_cohesion: wp.array(dtype=float),
        clump_position: wp.array(dtype=wp.vec3),
        clump_velocity: wp.array(dtype=wp.vec3),
        clump_angular_velocity: wp.array(dtype=wp.vec3),
        clump_active: wp.array(dtype=wp.int32),
        clump_contact_count: wp.array(dtype=wp.int32),
        sphere_position: wp.array(dtype=wp.vec3),
        shear: wp.array(dtype=wp.vec3),
        roll: wp.array(dtype=wp.vec3),
        dt: float,
    ):
        """Pair (i, j) of slot s, owned by i: updates the slot's history in place and returns
        (touch, force on i, torque on i, torque on j); zeros when apart."""
        rj = sphere_radius[j]
        dvec = sphere_position[j] - pi
        r_sum = ri + rj
        d2 = wp.dot(dvec, dvec)
        touch = int(0)
        cj = int(0)
        dist = float(0.0)
        delta = float(0.0)
        # about half the listed pairs are apart (within the skin only): no square root and no
        # read of the partner's clump for them
        if d2 < r_sum * r_sum:
            cj = sphere_clump[j]
            dist = wp.sqrt(d2)
            delta = r_sum - dist
            if delta > 0.0 and dist > 0.0 and clump_active[cj] != 0:
                touch = 1
        f = wp.vec3(0.0)
        t_i = wp.vec3(0.0)
        t_j = wp.vec3(0.0)
        if touch == 0:
            shear[s] = wp.vec3(0.0)
            if wp.static(roll_history):
                roll[s] = wp.vec3(0.0)
        else:
            inert_j = wp.vec3(0.0)
            if wp.static(needs_roll_inertia or needs_guard):
                inert_j = clump_inertia[cj]
            count_j = int(0)
            if wp.static(needs_guard):
                count_j = clump_contact_count[cj]
            f, t_i, t_j = touching_pair(
                s, pi, ri, xi, vi, wi, mi, ii, imin_i, n_i, mat_i, rj, dvec, dist, delta,
                clump_position[cj], clump_velocity[cj], clump_angular_velocity[cj], clump_mass[cj], inert_j,
                count_j, sphere_material[j], material_count, pair_e_star, pair_g_star, pair_beta, pair_mu_s,
                pair_mu_r, pair_cohesion, shear, roll, dt)
        return touch, f, t_i, t_j

    @wp.func
    def evaluate_pair_packed(
        s: int, j: int, pi: wp.vec3, ri: float, xi: wp.vec3, vi: wp.vec3, wi: wp.vec3, mi: float,
        ii: float, imin_i: float, n_i: float, mat_i: int,
        sphere_rec: wp.array(dtype=SphereRecord),
        clump_rec: wp.array(dtype=ClumpRecord),
        material_count: int,
        pair_e_star: wp.array(dtype=float),
        pair_g_star: wp.array(dtype=float),
        pair_beta: wp.array(dtype=float),
        pair_mu_s: wp.array(dtype=float),
        pair_mu_r: wp.array(dtype=float),
        pair_cohesion: wp.array(dtype=float),
        shear: wp.array(dtype=wp.vec3),
        roll: wp.array(dtype=wp.vec3),
        dt: float,
    ):
        """evaluate_pair with the partner read from packed records (SphereRecord, ClumpRecord):
        the same arithmetic on the same values, so the same bits, from two cache lines instead
        of up to eleven arrays."""
        sj = sphere_rec[j]
        rj = sj.radius
        dvec = sj.position - pi
        r_sum = ri + rj
        d2 = wp.dot(dvec, dvec)
        touch = int(0)
        dist = float(0.0)
        delta = float(0.0)
        cr = ClumpRecord()
        if d2 < r_sum * r_sum:
            cr = clump_rec[sj.clump]
            dist = wp.sqrt(d2)
            delta = r_sum - dist
            if delta > 0.0 and dist > 0.0 and cr.active != 0:
                touch = 1
        f = wp.vec3(0.0)
        t_i = wp.vec3(0.0)
        t_j = wp.vec3(0.0)
        if touch == 0:
            shear[s] = wp.vec3(0.0)
            if wp.static(roll_history):
                roll[s] = wp.vec3(0.0)
        else:
            f, t_i, t_j = touching_pair(
                s, pi, ri, xi, vi, wi, mi, ii, imin_i, n_i, mat_i, rj, dvec, dist, delta,
                cr.position, cr.velocity, cr.angular_velocity, cr.mass, cr.inertia, cr.contact_count,
                sj.material, material_count, pair_e_star, pair_g_star, pair_beta, pair_mu_s, pair_mu_r,
                pair_cohesion, shear, roll, dt)
        return touch, f, t_i, t_j

    @wp.kernel(module="unique", enable_backward=False)
    def pair_forces(
        # model
        sphere_clump: wp.array(dtype=wp.int32),
        sphere_radius: wp.array(dtype=float),
        sphere_material: wp.array(dtype=wp.int32),
        clump_mass: wp.array(dtype=float),
        clump_inertia: wp.array(dtype=wp.vec3),
        material_count: int,
        pair_e_star: wp.array(dtype=float),
        pair_g_star: wp.array(dtype=float),
        pair_beta: wp.array(dtype=float),
        pair_mu_s: wp.array(dtype=float),
        pair_mu_r: wp.array(dtype=float),
        pair_cohesion: wp.array(dtype=float),
        slots: int,
        # state in
        clump_position: wp.array(dtype=wp.vec3),
        clump_velocity: wp.array(dtype=wp.vec3),
        clump_angular_velocity: wp.array(dtype=wp.vec3),
        clump_active: wp.array(dtype=wp.int32),
        clump_contact_count: wp.array(dtype=wp.int32),
        sphere_position: wp.array(dtype=wp.vec3),
        dt: float,
        offset: int,
        end: int,
        block: int,
        # contacts (history of slot s owned by this thread)
        neighbour_count: wp.array(dtype=wp.int32),
        neighbour_index: wp.array(dtype=wp.int32),
        lower_count: wp.array(dtype=wp.int32),
        shear: wp.array(dtype=wp.vec3),
        roll: wp.array(dtype=wp.vec3),
        # out, per slot
        slot_force: wp.array(dtype=wp.vec3),
        slot_torque_i: wp.array(dtype=wp.vec3),
        slot_torque_j: wp.array(dtype=wp.vec3),
        slot_touch: wp.array(dtype=wp.int32),
    ):
        # a block of spheres per launch thread (a whole range on the CPU: SolverDEM._block)
        first_i = offset + wp.tid() * block
        for i in range(first_i, wp.min(first_i + block, end)):
            ci = sphere_clump[i]
            base = i * slots
            # the sorted list holds the partners j < i first: i owns slots lower_count[i] ..
            first = base + lower_count[i]
            last = base + neighbour_count[i]
            if clump_active[ci] == 0:
                # deactivated since the last build: none of its pairs act (its partners read these)
                for s in range(first, last):
                    slot_force[s] = wp.vec3(0.0)
                    slot_torque_i[s] = wp.vec3(0.0)
                    slot_torque_j[s] = wp.vec3(0.0)
                    slot_touch[s] = 0
                continue
            pi = sphere_position[i]
            ri = sphere_radius[i]
            xi = clump_position[ci]
            vi = clump_velocity[ci]
            wi = clump_angular_velocity[ci]
            mi = clump_mass[ci]
            inert_i = clump_inertia[ci]
            ii = (inert_i[0] + inert_i[1] + inert_i[2]) / 3.0
            n_i = float(wp.max(clump_contact_count[ci], 1))  # previous step's contacts
            imin_i = wp.min(inert_i[0], wp.min(inert_i[1], inert_i[2]))
            mat_i = sphere_material[i]
            for s in range(first, last):
                # a slot that does not touch stores zeros, so the gather adds it without a branch
                touch, f, t_i, t_j = evaluate_pair(
                    s, neighbour_index[s], pi, ri, xi, vi, wi, mi, ii, imin_i, n_i, mat_i,
                    sphere_clump, sphere_radius, sphere_material, clump_mass, clump_inertia,
                    material_count, pair_e_star, pair_g_star, pair_beta, pair_mu_s, pair_mu_r,
                    pair_cohesion, clump_position, clump_velocity, clump_angular_velocity,
                    clump_active, clump_contact_count, sphere_position, shear, roll, dt)
                slot_force[s] = f
                slot_torque_i[s] = t_i
                slot_torque_j[s] = t_j
                slot_touch[s] = touch

    @wp.kernel(module="unique", enable_backward=False)
    def gather_forces(
        # model
        sphere_clump: wp.array(dtype=wp.int32),
        sphere_radius: wp.array(dtype=float),
        sphere_material: wp.array(dtype=wp.int32),
        clump_mass: wp.array(dtype=float),
        clump_inertia: wp.array(dtype=wp.vec3),
        material_count: int,
        pair_e_star: wp.array(dtype=float),
        pair_g_star: wp.array(dtype=float),
        pair_beta: wp.array(dtype=float),
        pair_mu_s: wp.array(dtype=float),
        pair_mu_r: wp.array(dtype=float),
        pair_cohesion: wp.array(dtype=float),
        walls: wp.array(dtype=WallData),
        wall_count: int,
        slots: int,
        # state in
        clump_position: wp.array(dtype=wp.vec3),
        clump_velocity: wp.array(dtype=wp.vec3),
        clump_angular_velocity: wp.array(dtype=wp.vec3),
        clump_active: wp.array(dtype=wp.int32),
        clump_contact_count: wp.array(dtype=wp.int32),
        sphere_position: wp.array(dtype=wp.vec3),
        time: float,
        dt: float,
        offset: int,
        end: int,
        block: int,
        # contacts
        neighbour_count: wp.array(dtype=wp.int32),
        lower_count: wp.array(dtype=wp.int32),
        reverse: wp.array(dtype=wp.int32),
        slot_force: wp.array(dtype=wp.vec3),
        slot_torque_i: wp.array(dtype=wp.vec3),
        slot_torque_j: wp.array(dtype=wp.vec3),
        slot_touch: wp.array(dtype=wp.int32),
        wall_shear: wp.array(dtype=wp.vec3),
        wall_roll: wp.array(dtype=wp.vec3),
        wall_near: wp.array(dtype=wp.int32),
        # out
        sphere_force: wp.array(dtype=wp.vec3),
        sphere_torque: wp.array(dtype=wp.vec3),
        sphere_contact_count: wp.array(dtype=wp.int32),
    ):
        # a block of spheres per launch thread (a whole range on the CPU: SolverDEM._block)
        first_i = offset + wp.tid() * block
        for i in range(first_i, wp.min(first_i + block, end)):
            ci = sphere_clump[i]
            force = wp.vec3(0.0)
            torque = wp.vec3(0.0)
            contacts = int(0)
            if clump_active[ci] != 0:
                # branch-free sums in list order: partners j < i (their slots, via reverse; a
                # slot that does not touch holds zeros), then i's own slots
                base = i * slots
                split = base + lower_count[i]
                for s in range(base, split):
                    r = reverse[s]
                    force -= slot_force[r]
                    torque += slot_torque_j[r]
                    contacts += slot_touch[r]
                for s in range(split, base + neighbour_count[i]):
                    force += slot_force[s]
                    torque += slot_torque_i[s]
                    contacts += slot_touch[s]
                inert_i = clump_inertia[ci]
                force, torque, contacts = add_walls(
                    i, sphere_position[i], sphere_radius[i], clump_position[ci], clump_velocity[ci],
                    clump_angular_velocity[ci], clump_mass[ci], (inert_i[0] + inert_i[1] + inert_i[2]) / 3.0,
                    wp.min(inert_i[0], wp.min(inert_i[1], inert_i[2])),
                    float(wp.max(clump_contact_count[ci], 1)), sphere_material[i], material_count,
                    pair_e_star, pair_g_star, pair_beta, pair_mu_s, pair_mu_r, pair_cohesion, walls,
                    wall_count, wall_shear, wall_roll, wall_near, time, dt, force, torque, contacts)
            sphere_force[i] = force
            sphere_torque[i] = torque
            sphere_contact_count[i] = contacts

    @wp.func
    def scatter_range_vector(
        sphere_clump: wp.array(dtype=wp.int32),
        sphere_radius: wp.array(dtype=float),
        sphere_material: wp.array(dtype=wp.int32),
        clump_mass: wp.array(dtype=float),
        clump_inertia: wp.array(dtype=wp.vec3),
        material_count: int,
        pair_e_star: wp.array(dtype=float),
        pair_g_star: wp.array(dtype=float),
        pair_beta: wp.array(dtype=float),
        pair_mu_s: wp.array(dtype=float),
        pair_mu_r: wp.array(dtype=float),
        pair_cohesion: wp.array(dtype=float),
        walls: wp.array(dtype=WallData),
        wall_count: int,
        slots: int,
        clump_position: wp.array(dtype=wp.vec3),
        clump_velocity: wp.array(dtype=wp.vec3),
        clump_angular_velocity: wp.array(dtype=wp.vec3),
        clump_active: wp.array(dtype=wp.int32),
        clump_contact_count: wp.array(dtype=wp.int32),
        sphere_position: wp.array(dtype=wp.vec3),
        time: float,
        dt: float,
        first_i: int,
        end_i: int,
        neighbour_count: wp.array(dtype=wp.int32),
        neighbour_index: wp.array(dtype=wp.int32),
        lower_count: wp.array(dtype=wp.int32),
        shear: wp.array(dtype=wp.vec3),
        roll: wp.array(dtype=wp.vec3),
        wall_shear: wp.array(dtype=wp.vec3),
        wall_roll: wp.array(dtype=wp.vec3),
        wall_near: wp.array(dtype=wp.int32),
        sphere_rec: wp.array(dtype=SphereRecord),
        clump_rec: wp.array(dtype=ClumpRecord),
        scratch: kv.PairScratch,
        sphere_force: wp.array(dtype=wp.vec3),
        sphere_torque: wp.array(dtype=wp.vec3),
        sphere_contact_count: wp.array(dtype=wp.int32)
    ):
        """scatter_range's loop in chunks of spheres, three passes each: list the chunk's touching
        pairs (zeroing the history of the pairs apart, as evaluate_pair_packed does), evaluate the
        law on them eight at a time (kernels_vector_law), then add each sphere's pairs in list
        order and scatter the reactions, sphere after sphere (kernels_vector_law.sum_pair_loads),
        and last add the walls of the spheres near one. Every sum is taken in scatter_range's
        order (nothing scatters into a sphere after its own turn), and the law gives the scalar law's bits, so the loads and the
        histories are scatter_range's bits."""
        pair_index = scratch.pair_index
        pair_dist = scratch.pair_dist
        result = scratch.result
        capacity = scratch.capacity
        i = first_i
        while i < end_i:
            chunk_start = i
            count = int(0)
            # (a sphere lists at most `slots` pairs: the chunk ends before one could overflow)
            while i < end_i and count + slots <= capacity:
                if clump_active[sphere_clump[i]] != 0:
                    base = i * slots
                    count = kv.list_sphere_pairs(i, base + lower_count[i], base + neighbour_count[i], count,
                                                 neighbour_index, sphere_position, sphere_radius, sphere_rec,
                                                 clump_rec, pair_index, pair_dist, shear)
                i += 1
            if count > 0:
                kv.vector_pair_law(pair_index, pair_dist, count, sphere_rec, clump_rec, pair_e_star, pair_g_star,
                                   pair_beta, pair_mu_s, pair_mu_r, material_count, shear, dt,
                                   wp.static(kv.DAMPING_PREFACTOR), wp.static(vector_rolling),
                                   scratch.gathered, result, capacity)
            kv.sum_pair_loads(sphere_clump, clump_active, lower_count, neighbour_count, pair_index, result, count,
                              chunk_start, i, sphere_force, sphere_torque, sphere_contact_count)
            for k in range(chunk_start, i):
                if wall_near[k * WALL_LIST_STRIDE] != 0:
                    ck = sphere_clump[k]
                    if clump_active[ck] != 0:
                        inert_k = clump_inertia[ck]
                        force, torque, contacts = add_walls(
                            k, sphere_position[k], sphere_radius[k], clump_position[ck], clump_velocity[ck],
                            clump_angular_velocity[ck], clump_mass[ck], (inert_k[0] + inert_k[1] + inert_k[2]) / 3.0,
                            wp.min(inert_k[0], wp.min(inert_k[1], inert_k[2])),
                            float(wp.max(clump_contact_count[ck], 1)), sphere_material[k], material_count,
                            pair_e_star, pair_g_star, pair_beta, pair_mu_s, pair_mu_r, pair_cohesion, walls,
                            wall_count, wall_shear, wall_roll, wall_near, time, dt, sphere_force[k],
                            sphere_torque[k], sphere_contact_count[k])
                        sphere_force[k] = force
                        sphere_torque[k] = torque
                        sphere_contact_count[k] = contacts

    @wp.func
    def scatter_range(
        # model
        sphere_clump: wp.array(dtype=wp.int32),
        sphere_radius: wp.array(dtype=float),
        sphere_material: wp.array(dtype=wp.int32),
        clump_mass: wp.array(dtype=float),
        clump_inertia: wp.array(dtype=wp.vec3),
        material_count: int,
        pair_e_star: wp.array(dtype=float),
        pair_g_star: wp.array(dtype=float),
        pair_beta: wp.array(dtype=float),
        pair_mu_s: wp.array(dtype=float),
        pair_mu_r: wp.array(dtype=float),
        pair_cohesion: wp.array(dtype=float),
        walls: wp.array(dtype=WallData),
        wall_count: int,
        slots: int,
        # state in
        clump_position: wp.array(dtype=wp.vec3),
        clump_velocity: wp.array(dtype=wp.vec3),
        clump_angular_velocity: wp.array(dtype=wp.vec3),
        clump_active: wp.array(dtype=wp.int32),
        clump_contact_count: wp.array(dtype=wp.int32),
        sphere_position: wp.array(dtype=wp.vec3),
        time: float,
        dt: float,
        first_i: int,
        end_i: int,
        # contacts (history of slot s owned by this thread)
        neighbour_count: wp.array(dtype=wp.int32),
        neighbour_index: wp.array(dtype=wp.int32),
        lower_count: wp.array(dtype=wp.int32),
        shear: wp.array(dtype=wp.vec3),
        roll: wp.array(dtype=wp.vec3),
        wall_shear: wp.array(dtype=wp.vec3),
        wall_roll: wp.array(dtype=wp.vec3),
        wall_near: wp.array(dtype=wp.int32),
        # the partners' data packed (pack_partner_records), read instead of the arrays where
        # packed != 0 (the same bits; any arrays otherwise)
        sphere_rec: wp.array(dtype=SphereRecord),
        clump_rec: wp.array(dtype=ClumpRecord),
        packed: int,
        # the vector law's buffers (capacity 0: the scalar law)
        scratch: kv.PairScratch,
        # out: zeroed before the launch; partners j > i receive their reactions here
        sphere_force: wp.array(dtype=wp.vec3),
        sphere_torque: wp.array(dtype=wp.vec3),
        sphere_contact_count: wp.array(dtype=wp.int32)
    ):
        """The scatter kernel's work on the spheres [first_i, end_i) (see scatter_kernel), also
        called by the fused multi-step kernel (fused_steps_kernel). With packed records and a
        law kernels_vector_law evaluates, scatter_range_vector does it, to the same bits."""
        if wp.static(vector_law):
            if packed != 0 and scratch.capacity > 0:
                scatter_range_vector(
                    sphere_clump, sphere_radius, sphere_material, clump_mass, clump_inertia, material_count,
                    pair_e_star, pair_g_star, pair_beta, pair_mu_s, pair_mu_r, pair_cohesion, walls, wall_count,
                    slots, clump_position, clump_velocity, clump_angular_velocity, clump_active,
                    clump_contact_count, sphere_position, time, dt, first_i, end_i, neighbour_count,
                    neighbour_index, lower_count, shear, roll, wall_shear, wall_roll, wall_near, sphere_rec,
                    clump_rec, scratch, sphere_force, sphere_torque, sphere_contact_count)
                return
        for i in range(first_i, end_i):
            ci = sphere_clump[i]
            # the reactions of i's partners j < i, added in ascending j (the gather's order)
            force = sphere_force[i]
            torque = sphere_torque[i]
            contacts = sphere_contact_count[i]
            base = i * slots
            first = base + lower_count[i]
            last = base + neighbour_count[i]
            if clump_active[ci] == 0:
                # none of its pairs act: its partners j < i found it inactive and added zeros
                force = wp.vec3(0.0)
                torque = wp.vec3(0.0)
                contacts = 0
            elif first < last or wall_near[i * WALL_LIST_STRIDE] != 0:
                # (a sphere with no partner of its own and no wall near keeps what it received:
                # most spheres in free flight, which then load nothing more)
                pi = sphere_position[i]
                ri = sphere_radius[i]
                xi = clump_position[ci]
                vi = clump_velocity[ci]
                wi = clump_angular_velocity[ci]
                mi = clump_mass[ci]
                inert_i = clump_inertia[ci]
                ii = (inert_i[0] + inert_i[1] + inert_i[2]) / 3.0
                n_i = float(wp.max(clump_contact_count[ci], 1))  # previous step's contacts
                imin_i = wp.min(inert_i[0], wp.min(inert_i[1], inert_i[2]))
                mat_i = sphere_material[i]
                for s in range(first, last):
                    j = neighbour_index[s]
                    touch = int(0)
                    f = wp.vec3(0.0)
                    t_i = wp.vec3(0.0)
                    t_j = wp.vec3(0.0)
                    if packed != 0:
                        touch, f, t_i, t_j = evaluate_pair_packed(
                            s, j, pi, ri, xi, vi, wi, mi, ii, imin_i, n_i, mat_i, sphere_rec, clump_rec,
                            material_count, pair_e_star, pair_g_star, pair_beta, pair_mu_s, pair_mu_r,
                            pair_cohesion, shear, roll, dt)
                    else:
                        touch, f, t_i, t_j = evaluate_pair(
                            s, j, pi, ri, xi, vi, wi, mi, ii, imin_i, n_i, mat_i,
                            sphere_clump, sphere_radius, sphere_material, clump_mass, clump_inertia,
                            material_count, pair_e_star, pair_g_star, pair_beta, pair_mu_s, pair_mu_r,
                            pair_cohesion, clump_position, clump_velocity, clump_angular_velocity,
                            clump_active, clump_contact_count, sphere_position, shear, roll, dt)
                    if touch != 0:
                        # (most listed pairs are apart: they add zeros, so skip them)
                        force += f
                        torque += t_i
                        contacts += 1
                        # j > i has not run yet: plain read-modify-write, no other writer (one range)
                        sphere_force[j] = sphere_force[j] - f
                        sphere_torque[j] = sphere_torque[j] + t_j
                        sphere_contact_count[j] = sphere_contact_count[j] + 1
                force, torque, contacts = add_walls(
                    i, pi, ri, xi, vi, wi, mi, ii, imin_i, n_i, mat_i, material_count,
                    pair_e_star, pair_g_star, pair_beta, pair_mu_s, pair_mu_r, pair_cohesion, walls,
                    wall_count, wall_shear, wall_roll, wall_near, time, dt, force, torque, contacts)
            sphere_force[i] = force
            sphere_torque[i] = torque
            sphere_contact_count[i] = contacts

    @wp.kernel(module="unique", enable_backward=False)
    def scatter_forces(
        # model
        sphere_clump: wp.array(dtype=wp.int32),
        sphere_radius: wp.array(dtype=float),
        sphere_material: wp.array(dtype=wp.int32),
        clump_mass: wp.array(dtype=float),
        clump_inertia: wp.array(dtype=wp.vec3),
        material_count: int,
        pair_e_star: wp.array(dtype=float),
        pair_g_star: wp.array(dtype=float),
        pair_beta: wp.array(dtype=float),
        pair_mu_s: wp.array(dtype=float),
        pair_mu_r: wp.array(dtype=float),
        pair_cohesion: wp.array(dtype=float),
        walls: wp.array(dtype=WallData),
        wall_count: int,
        slots: int,
        # state in
        clump_position: wp.array(dtype=wp.vec3),
        clump_velocity: wp.array(dtype=wp.vec3),
        clump_angular_velocity: wp.array(dtype=wp.vec3),
        clump_active: wp.array(dtype=wp.int32),
        clump_contact_count: wp.array(dtype=wp.int32),
        sphere_position: wp.array(dtype=wp.vec3),
        time: float,
        dt: float,
        offset: int,
        end: int,
        block: int,
        # contacts (history of slot s owned by this thread)
        neighbour_count: wp.array(dtype=wp.int32),
        neighbour_index: wp.array(dtype=wp.int32),
        lower_count: wp.array(dtype=wp.int32),
        shear: wp.array(dtype=wp.vec3),
        roll: wp.array(dtype=wp.vec3),
        wall_shear: wp.array(dtype=wp.vec3),
        wall_roll: wp.array(dtype=wp.vec3),
        wall_near: wp.array(dtype=wp.int32),
        sphere_rec: wp.array(dtype=SphereRecord),
        clump_rec: wp.array(dtype=ClumpRecord),
        packed: int,
        scratch: kv.PairScratch,
        # out: zeroed before the launch; partners j > i receive their reactions here
        sphere_force: wp.array(dtype=wp.vec3),
        sphere_torque: wp.array(dtype=wp.vec3),
        sphere_contact_count: wp.array(dtype=wp.int32),
        # host-thread team (warpdem.engine.solver.team; role 0: none)
        sync: wp.array(dtype=wp.int32),
        sync_epoch: int,
        sync_role: int,
        sync_workers: int,
    ):
        # one launch thread per block of spheres (the whole range on the CPU): Warp copies
        # every argument per launch thread, which cost as much as a free sphere's work
        team_begin(sync, sync_epoch, sync_role)
        first_i = offset + wp.tid() * block
        scatter_range(sphere_clump, sphere_radius, sphere_material, clump_mass, clump_inertia,
            material_count, pair_e_star, pair_g_star, pair_beta, pair_mu_s, pair_mu_r, pair_cohesion, walls,
            wall_count, slots, clump_position, clump_velocity, clump_angular_velocity, clump_active,
            clump_contact_count, sphere_position, time, dt, first_i, wp.min(first_i + block, end),
            neighbour_count, neighbour_index, lower_count, shear, roll, wall_shear, wall_roll, wall_near,
            sphere_rec, clump_rec, packed, scratch, sphere_force, sphere_torque, sphere_contact_count)
        team_end(sync, sync_epoch, sync_role, sync_workers)

    scatter_forces.scatter_range = scatter_range   # (for fused_steps_kernel)
    return pair_forces, gather_forces, scatter_forces
