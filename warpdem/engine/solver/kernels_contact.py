"""Contact loads, each particle pair evaluated once, deterministically, by the composed law.

`contact_funcs(law)` builds, once per law, what every path evaluates:

- `touching_pair`: the law of contact/models.py (the only definition of the physics) on a
  touching pair (i, j) of slot s, owned by i: the force on i, the torques on i and on j;
- `evaluate_pair` / `evaluate_pair_packed`: the pair's geometry from the arrays or from packed
  partner records (the same values, so the same bits), then touching_pair;
- `add_walls`: a sphere's wall contacts, by the same law;
- `pair_forces` + `gather_forces` (kernels): the sequence a GPU runs. The pair kernel stores
  each pair's loads in its slot; the gather sums each sphere's slots in list order (its
  partners j < i through `reverse`, then its own), then its walls. Each thread writes only its
  own sphere and slots: no atomics, and the sums do not depend on how the range is split;
- `scatter_range` (the CPU's fused steps, kernels_step.py): a sphere's loads start from what
  its partners j < i already added, then it adds its own pairs, scatters each reaction to its
  j > i, and adds its walls (Newton's third law at once, as LIGGGHTS' `newton on`). One CPU
  thread runs a range in ascending order, so every sum is taken in the gather's order: the
  same bits as pair + gather. With the native layer and a law native/vector_law.py supports,
  its touching pairs go through the law eight at a time (the same bits again).

The lists are half lists: slot s of sphere i holds a partner j > i, sorted ascending.
"""

from __future__ import annotations

import functools
from types import SimpleNamespace

import warp as wp

from warpdem.engine.contact.models import ContactLaw, NullRolling, RollingTypeA
from warpdem.engine.native import vector_law as kv
from warpdem.engine.solver.kernels_walls import sphere_wall_contact
from warpdem.types import (WALL_LIST_STRIDE, Bodies, BodyState, ClumpRecord, ContactArrays, Loads, PairTable,
                           PartnerRecords, SphereRecord, StepClock, WallSet)


@wp.struct
class SlotLoads:
    """The pair kernel's results per slot (ns * K + 1 entries; the last, never written, is the
    zero that a slot without a partner slot points to): the force on i, the torques on i and
    on j, whether they touch; reverse[s]: the partner's slot of the same pair."""

    force: wp.array(dtype=wp.vec3)
    torque_i: wp.array(dtype=wp.vec3)
    torque_j: wp.array(dtype=wp.vec3)
    touch: wp.array(dtype=wp.int32)
    reverse: wp.array(dtype=wp.int32)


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
def contact_funcs(law: ContactLaw) -> SimpleNamespace:
    """The contact functions and kernels for `law` (see the module)."""
    # type A and no rolling resistance keep no rolling history (they return zero): the roll
    # slots then stay zero and are neither read nor written
    roll_history = type(law.rolling) not in (RollingTypeA, NullRolling)
    # pair quantities only some rolling models use (a model that does not say gets both)
    needs_roll_inertia = getattr(law.rolling, "uses_roll_inertia", True)
    needs_guard = getattr(law.rolling, "uses_guard", True)
    vector_law = kv.supports(law)
    vector_rolling = int(type(law.rolling) is RollingTypeA)
    pair_law = law.make(reaction=True)
    wall_law = law.make()

    @wp.func
    def add_walls(i: int, pi: wp.vec3, ri: float, xi: wp.vec3, vi: wp.vec3, wi: wp.vec3, mi: float, ii: float,
                  imin_i: float, n_i: float, mat_i: int, pairs: PairTable, walls: WallSet,
                  wall_near: wp.array(dtype=wp.int32), wall_shear: wp.array(dtype=wp.vec3),
                  wall_roll: wp.array(dtype=wp.vec3), time: float, dt: float, force_in: wp.vec3, torque_in: wp.vec3,
                  count_in: int):
        """Sphere i's wall contacts added to (force, torque, count), wall after wall: only the walls
        near i at the last rebuild (a wall further away cannot touch before the next). (The
        per-contact functions take the arrays they use, not whole structs: each call copies its
        arguments.)"""
        force = force_in
        torque = torque_in
        count = count_in
        wbase = i * walls.count
        lbase = i * WALL_LIST_STRIDE
        n_near = wall_near[lbase]
        n_walls = n_near
        if n_near < 0:
            n_walls = walls.count
        for q in range(n_walls):
            k = q
            if n_near >= 0:
                k = wall_near[lbase + 1 + q]
            s = wbase + k
            w = walls.posed[k]
            delta, n, c, v_wall, w_wall = sphere_wall_contact(w, time, pi, ri)
            if delta <= 0.0:
                wall_shear[s] = wp.vec3(0.0)
                wall_roll[s] = wp.vec3(0.0)
                continue
            v_rel = (vi + wp.cross(wi, c - xi)) - v_wall
            lever_i = wp.length(c - xi)
            pair = mat_i * pairs.material_count + w.material
            d_centre = ri - delta
            area = wp.pi * wp.max(ri * ri - d_centre * d_centre, 0.0)
            f, t, _, sh, ro = wall_law(
                delta, n, v_rel, wi - w_wall, ri, mi, lever_i, 0.0, ii + mi * lever_i * lever_i,
                pairs.e_star[pair], pairs.g_star[pair], pairs.beta[pair], pairs.mu_s[pair], pairs.mu_r[pair],
                pairs.cohesion[pair], area, wall_shear[s], wall_roll[s], dt, imin_i / n_i)
            wall_shear[s] = sh
            wall_roll[s] = ro
            force += f
            torque += wp.cross(c - xi, f) + t
            count += 1
        return force, torque, count

    @wp.func
    def sphere_walls(i: int, ci: int, pi: wp.vec3, ri: float, mat_i: int, xi: wp.vec3, vi: wp.vec3, wi: wp.vec3,
                     mi: float, inert: wp.vec3, count_i: int, pairs: PairTable, walls: WallSet,
                     wall_near: wp.array(dtype=wp.int32), wall_shear: wp.array(dtype=wp.vec3),
                     wall_roll: wp.array(dtype=wp.vec3), time: float, dt: float, force: wp.vec3, torque: wp.vec3,
                     count: int):
        """add_walls for sphere i from its clump's values."""
        return add_walls(i, pi, ri, xi, vi, wi, mi, (inert[0] + inert[1] + inert[2]) / 3.0,
                         wp.min(inert[0], wp.min(inert[1], inert[2])), float(wp.max(count_i, 1)), mat_i, pairs, walls,
                         wall_near, wall_shear, wall_roll, time, dt, force, torque, count)

    @wp.func
    def touching_pair(s: int, pi: wp.vec3, ri: float, xi: wp.vec3, vi: wp.vec3, wi: wp.vec3, mi: float, ii: float,
                      imin_i: float, n_i: float, mat_i: int, rj: float, dvec: wp.vec3, dist: float, delta: float,
                      xj: wp.vec3, vj: wp.vec3, wj: wp.vec3, mj: float, inert_j: wp.vec3, count_j: int, mat_j: int,
                      pairs: PairTable, shear: wp.array(dtype=wp.vec3), roll: wp.array(dtype=wp.vec3), dt: float):
        """A touching pair (i, j) of slot s, owned by i, from its partner's values (however they
        were read): updates the slot's history, returns (force on i, torque on i, torque on j)."""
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
        pair = mat_i * pairs.material_count + mat_j
        roll_old = wp.vec3(0.0)
        if wp.static(roll_history):
            roll_old = roll[s]
        fp, tp_i, tp_j, sh, ro = pair_law(
            delta, n, v_rel, wi - wj, ri * rj / (ri + rj), mi * mj / (mi + mj), lever_i, lever_j, i_roll,
            pairs.e_star[pair], pairs.g_star[pair], pairs.beta[pair], pairs.mu_s[pair], pairs.mu_r[pair],
            pairs.cohesion[pair], pair_contact_area(ri, rj, dist), shear[s], roll_old, dt, i_guard)
        shear[s] = sh
        if wp.static(roll_history):
            roll[s] = ro
        return fp, wp.cross(c - xi, fp) + tp_i, wp.cross(c - xj, -fp) + tp_j

    @wp.func
    def apart(s: int, shear: wp.array(dtype=wp.vec3), roll: wp.array(dtype=wp.vec3)):
        """A listed pair apart loses its history."""
        shear[s] = wp.vec3(0.0)
        if wp.static(roll_history):
            roll[s] = wp.vec3(0.0)

    @wp.func
    def evaluate_pair(s: int, j: int, pi: wp.vec3, ri: float, xi: wp.vec3, vi: wp.vec3, wi: wp.vec3, mi: float,
                      ii: float, imin_i: float, n_i: float, mat_i: int, bodies: Bodies, pairs: PairTable,
                      st: BodyState, contacts: ContactArrays, dt: float):
        """Pair (i, j) of slot s, owned by i, its partner read from the arrays: (touch, force on
        i, torque on i, torque on j), zeros when apart."""
        rj = bodies.sphere_radius[j]
        dvec = st.sphere_position[j] - pi
        r_sum = ri + rj
        d2 = wp.dot(dvec, dvec)
        touch = int(0)
        cj = int(0)
        dist = float(0.0)
        delta = float(0.0)
        # about half the listed pairs are apart (within the skin only): no square root and no
        # read of the partner's clump for them
        if d2 < r_sum * r_sum:
            cj = bodies.sphere_clump[j]
            dist = wp.sqrt(d2)
            delta = r_sum - dist
            if delta > 0.0 and dist > 0.0 and st.active[cj] != 0:
                touch = 1
        f = wp.vec3(0.0)
        t_i = wp.vec3(0.0)
        t_j = wp.vec3(0.0)
        if touch == 0:
            apart(s, contacts.shear, contacts.roll)
        else:
            inert_j = wp.vec3(0.0)
            if wp.static(needs_roll_inertia or needs_guard):
                inert_j = bodies.clump_inertia[cj]
            count_j = int(0)
            if wp.static(needs_guard):
                count_j = contacts.clump_contact_count[cj]
            f, t_i, t_j = touching_pair(
                s, pi, ri, xi, vi, wi, mi, ii, imin_i, n_i, mat_i, rj, dvec, dist, delta, st.position[cj],
                st.velocity[cj], st.angular_velocity[cj], bodies.clump_mass[cj], inert_j, count_j,
                bodies.sphere_material[j], pairs, contacts.shear, contacts.roll, dt)
        return touch, f, t_i, t_j

    @wp.func
    def evaluate_pair_packed(s: int, j: int, pi: wp.vec3, ri: float, xi: wp.vec3, vi: wp.vec3, wi: wp.vec3,
                             mi: float, ii: float, imin_i: float, n_i: float, mat_i: int, records: PartnerRecords,
                             pairs: PairTable, shear: wp.array(dtype=wp.vec3), roll: wp.array(dtype=wp.vec3),
                             dt: float):
        """evaluate_pair with the partner read from packed records: the same arithmetic on the
        same values, from two cache lines instead of up to eleven arrays."""
        sj = records.spheres[j]
        rj = sj.radius
        dvec = sj.position - pi
        r_sum = ri + rj
        d2 = wp.dot(dvec, dvec)
        touch = int(0)
        dist = float(0.0)
        delta = float(0.0)
        cr = ClumpRecord()
        if d2 < r_sum * r_sum:
            cr = records.clumps[sj.clump]
            dist = wp.sqrt(d2)
            delta = r_sum - dist
            if delta > 0.0 and dist > 0.0 and cr.active != 0:
                touch = 1
        f = wp.vec3(0.0)
        t_i = wp.vec3(0.0)
        t_j = wp.vec3(0.0)
        if touch == 0:
            apart(s, shear, roll)
        else:
            f, t_i, t_j = touching_pair(
                s, pi, ri, xi, vi, wi, mi, ii, imin_i, n_i, mat_i, rj, dvec, dist, delta, cr.position, cr.velocity,
                cr.angular_velocity, cr.mass, cr.inertia, cr.contact_count, sj.material, pairs, shear, roll, dt)
        return touch, f, t_i, t_j

    @wp.kernel(module="unique", enable_backward=False)
    def pair_forces(bodies: Bodies, pairs: PairTable, st: BodyState, contacts: ContactArrays, clock: StepClock,
                    dt: float, offset: int, end: int, block: int, slot: SlotLoads):
        """Each sphere's own pairs (j > i) into their slots (nothing once the clock stopped)."""
        if clock.go[0] == 0:
            return
        # a block of spheres per launch thread (a whole range on the CPU: SolverDEM._block)
        first_i = offset + wp.tid() * block
        for i in range(first_i, wp.min(first_i + block, end)):
            ci = bodies.sphere_clump[i]
            base = i * contacts.slots
            # the sorted list holds the partners j < i first: i owns slots lower_count[i] ..
            first = base + contacts.lower_count[i]
            last = base + contacts.neighbour_count[i]
            if st.active[ci] == 0:
                # deactivated since the last build: none of its pairs act (its partners read these)
                for s in range(first, last):
                    slot.force[s] = wp.vec3(0.0)
                    slot.torque_i[s] = wp.vec3(0.0)
                    slot.torque_j[s] = wp.vec3(0.0)
                    slot.touch[s] = 0
                continue
            inert_i = bodies.clump_inertia[ci]
            for s in range(first, last):
                # a slot that does not touch stores zeros, so the gather adds it without a branch
                touch, f, t_i, t_j = evaluate_pair(
                    s, contacts.neighbour_index[s], st.sphere_position[i], bodies.sphere_radius[i], st.position[ci],
                    st.velocity[ci], st.angular_velocity[ci], bodies.clump_mass[ci],
                    (inert_i[0] + inert_i[1] + inert_i[2]) / 3.0, wp.min(inert_i[0], wp.min(inert_i[1], inert_i[2])),
                    float(wp.max(contacts.clump_contact_count[ci], 1)), bodies.sphere_material[i], bodies, pairs,
                    st, contacts, dt)
                slot.force[s] = f
                slot.torque_i[s] = t_i
                slot.torque_j[s] = t_j
                slot.touch[s] = touch

    @wp.kernel(module="unique", enable_backward=False)
    def gather_forces(bodies: Bodies, pairs: PairTable, walls: WallSet, st: BodyState, contacts: ContactArrays,
                      clock: StepClock, dt: float, offset: int, end: int, block: int, slot: SlotLoads):
        """Each sphere's loads: its slots in list order, then its walls at the clock's time, into
        the state's loads (nothing once the clock stopped)."""
        if clock.go[0] == 0:
            return
        time = float(clock.time[0])
        first_i = offset + wp.tid() * block
        for i in range(first_i, wp.min(first_i + block, end)):
            force = wp.vec3(0.0)
            torque = wp.vec3(0.0)
            count = int(0)
            ci = bodies.sphere_clump[i]
            if st.active[ci] != 0:
                # branch-free sums in list order: partners j < i (their slots, via reverse; a
                # slot that does not touch holds zeros), then i's own slots
                base = i * contacts.slots
                split = base + contacts.lower_count[i]
                for s in range(base, split):
                    r = slot.reverse[s]
                    force -= slot.force[r]
                    torque += slot.torque_j[r]
                    count += slot.touch[r]
                for s in range(split, base + contacts.neighbour_count[i]):
                    force += slot.force[s]
                    torque += slot.torque_i[s]
                    count += slot.touch[s]
                force, torque, count = sphere_walls(
                    i, ci, st.sphere_position[i], bodies.sphere_radius[i], bodies.sphere_material[i], st.position[ci],
                    st.velocity[ci], st.angular_velocity[ci], bodies.clump_mass[ci], bodies.clump_inertia[ci],
                    contacts.clump_contact_count[ci], pairs, walls, contacts.wall_near, contacts.wall_shear,
                    contacts.wall_roll, time, dt, force, torque, count)
            st.sphere_force[i] = force
            st.sphere_torque[i] = torque
            st.sphere_contact_count[i] = count

    @wp.func
    def scatter_range_vector(bodies: Bodies, pairs: PairTable, walls: WallSet, st: BodyState,
                             contacts: ContactArrays, time: float, dt: float, first_i: int, end_i: int,
                             records: PartnerRecords, scratch: kv.PairScratch, out: Loads):
        """scatter_range's loop in chunks of spheres, three passes each (native/vector_law.py):
        list the chunk's touching pairs (zeroing the history of those apart), evaluate the law
        on them eight at a time, then add each sphere's pairs in list order and scatter the
        reactions, sphere after sphere; last the walls of the spheres near one. Every sum is
        taken in scatter_range's order, and the law gives its bits."""
        i = first_i
        while i < end_i:
            chunk_start = i
            count = int(0)
            # (a sphere lists at most `slots` pairs: the chunk ends before one could overflow)
            while i < end_i and count + contacts.slots <= scratch.capacity:
                if st.active[bodies.sphere_clump[i]] != 0:
                    base = i * contacts.slots
                    count = kv.list_sphere_pairs(i, base + contacts.lower_count[i], base + contacts.neighbour_count[i],
                                                 count, contacts.neighbour_index, st.sphere_position,
                                                 bodies.sphere_radius, records.spheres, records.clumps,
                                                 scratch.pair_index, scratch.pair_dist, contacts.shear)
                i += 1
            if count > 0:
                kv.vector_pair_law(scratch.pair_index, scratch.pair_dist, count, records.spheres, records.clumps,
                                   pairs.e_star, pairs.g_star, pairs.beta, pairs.mu_s, pairs.mu_r,
                                   pairs.material_count, contacts.shear, dt, wp.static(kv.DAMPING_PREFACTOR),
                                   wp.static(vector_rolling), scratch.gathered, scratch.result, scratch.capacity)
            kv.sum_pair_loads(bodies.sphere_clump, st.active, contacts.lower_count, contacts.neighbour_count,
                              scratch.pair_index, scratch.result, count, chunk_start, i, out.force, out.torque,
                              out.count)
            for k in range(chunk_start, i):
                if contacts.wall_near[k * WALL_LIST_STRIDE] != 0:
                    ck = bodies.sphere_clump[k]
                    if st.active[ck] != 0:
                        force, torque, n = sphere_walls(
                            k, ck, st.sphere_position[k], bodies.sphere_radius[k], bodies.sphere_material[k],
                            st.position[ck], st.velocity[ck], st.angular_velocity[ck], bodies.clump_mass[ck],
                            bodies.clump_inertia[ck], contacts.clump_contact_count[ck], pairs, walls,
                            contacts.wall_near, contacts.wall_shear, contacts.wall_roll, time, dt, out.force[k],
                            out.torque[k], out.count[k])
                        out.force[k] = force
                        out.torque[k] = torque
                        out.count[k] = n

    @wp.func
    def scatter_range(bodies: Bodies, pairs: PairTable, walls: WallSet, st: BodyState, contacts: ContactArrays,
                      time: float, dt: float, first_i: int, end_i: int, records: PartnerRecords, packed: int,
                      scratch: kv.PairScratch, out: Loads):
        """The loads of the spheres [first_i, end_i) into `out` (zeroed before; partners j > i
        receive their reactions there). packed != 0: partners read from `records`; with a
        vector-law scratch (capacity > 0) too, scatter_range_vector does it, to the same bits."""
        if wp.static(vector_law):
            if packed != 0 and scratch.capacity > 0:
                scatter_range_vector(bodies, pairs, walls, st, contacts, time, dt, first_i, end_i, records, scratch,
                                     out)
                return
        for i in range(first_i, end_i):
            ci = bodies.sphere_clump[i]
            # the reactions of i's partners j < i, added in ascending j (the gather's order)
            force = out.force[i]
            torque = out.torque[i]
            count = out.count[i]
            base = i * contacts.slots
            first = base + contacts.lower_count[i]
            last = base + contacts.neighbour_count[i]
            if st.active[ci] == 0:
                # none of its pairs act: its partners j < i found it inactive and added zeros
                force = wp.vec3(0.0)
                torque = wp.vec3(0.0)
                count = 0
            elif first < last or contacts.wall_near[i * WALL_LIST_STRIDE] != 0:
                # (a sphere with no partner of its own and no wall near keeps what it received:
                # most spheres in free flight)
                pi = st.sphere_position[i]
                ri = bodies.sphere_radius[i]
                xi = st.position[ci]
                vi = st.velocity[ci]
                wi = st.angular_velocity[ci]
                mi = bodies.clump_mass[ci]
                inert_i = bodies.clump_inertia[ci]
                ii = (inert_i[0] + inert_i[1] + inert_i[2]) / 3.0
                n_i = float(wp.max(contacts.clump_contact_count[ci], 1))  # previous step's contacts
                imin_i = wp.min(inert_i[0], wp.min(inert_i[1], inert_i[2]))
                mat_i = bodies.sphere_material[i]
                for s in range(first, last):
                    j = contacts.neighbour_index[s]
                    touch = int(0)
                    f = wp.vec3(0.0)
                    t_i = wp.vec3(0.0)
                    t_j = wp.vec3(0.0)
                    if packed != 0:
                        touch, f, t_i, t_j = evaluate_pair_packed(s, j, pi, ri, xi, vi, wi, mi, ii, imin_i, n_i, mat_i,
                                                                  records, pairs, contacts.shear, contacts.roll, dt)
                    else:
                        touch, f, t_i, t_j = evaluate_pair(s, j, pi, ri, xi, vi, wi, mi, ii, imin_i, n_i, mat_i,
                                                           bodies, pairs, st, contacts, dt)
                    if touch != 0:
                        force += f
                        torque += t_i
                        count += 1
                        # j > i has not run yet: plain read-modify-write, no other writer (one range)
                        out.force[j] = out.force[j] - f
                        out.torque[j] = out.torque[j] + t_j
                        out.count[j] = out.count[j] + 1
                force, torque, count = add_walls(i, pi, ri, xi, vi, wi, mi, ii, imin_i, n_i, mat_i, pairs, walls,
                                                 contacts.wall_near, contacts.wall_shear, contacts.wall_roll, time,
                                                 dt, force, torque, count)
            out.force[i] = force
            out.torque[i] = torque
            out.count[i] = count

    return SimpleNamespace(pair_forces=pair_forces, gather_forces=gather_forces, scatter_range=scatter_range)


@wp.func
def pack_partner_records(bodies: Bodies, st: BodyState, contacts: ContactArrays, first_sphere: int,
                         end_sphere: int, first_clump: int, end_clump: int, records: PartnerRecords):
    """The records scatter_range reads with packed != 0, copied from the model and the state for
    the spheres [first_sphere, end_sphere) and the clumps [first_clump, end_clump)."""
    for i in range(first_sphere, end_sphere):
        r = SphereRecord()
        r.position = st.sphere_position[i]
        r.radius = bodies.sphere_radius[i]
        r.clump = bodies.sphere_clump[i]
        r.material = bodies.sphere_material[i]
        records.spheres[i] = r
    for c in range(first_clump, end_clump):
        q = ClumpRecord()
        q.position = st.position[c]
        q.velocity = st.velocity[c]
        q.angular_velocity = st.angular_velocity[c]
        q.inertia = bodies.clump_inertia[c]
        q.mass = bodies.clump_mass[c]
        q.contact_count = contacts.clump_contact_count[c]
        q.active = st.active[c]
        records.clumps[c] = q
