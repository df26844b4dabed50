"""Rigid clump integration: symplectic Euler for translation; for rotation the world angular
momentum is advanced by the torque and the quaternion by a midpoint exponential map in the
principal frame, so a free clump conserves angular momentum exactly and energy closely.

The rotational update runs in float64 (state stays float32): in float32 the round trip
omega -> L -> omega through quat_rotate / quat_rotate_inv is biased by a few ulp per step, which
made a free tumbling clump gain angular momentum and energy steadily (0.4 % and 0.7 % over
10,000 steps; tests/test_engine_clumps.py). In float64 only the unbiased float32 rounding of
the stored q and omega remains (a random walk, ~1e-5 over 10,000 steps).
"""

import warp as wp

from warpdem.engine.native.lone_spheres import integrate_lone_spheres
from warpdem.types import Bodies, BodyState, ContactArrays, Loads, PartnerRecords, StepClock

# forward only (no autodiff): the adjoint code doubled build time and code size
wp.set_module_options({"enable_backward": False})


@wp.func
def world_angular_velocity(q: wp.quatd, inertia: wp.vec3d, angular_momentum: wp.vec3d):
    # divide by |q|^4: rotate and rotate_inv each scale by |q|^2 when q is not exactly unit
    s = wp.length_sq(q)
    body_l = wp.quat_rotate_inv(q, angular_momentum)
    body_w = wp.cw_div(body_l, inertia)
    return wp.quat_rotate(q, body_w) / (s * s)


@wp.func
def rotate_by(q: wp.quatd, omega: wp.vec3d, dt: wp.float64):
    w = wp.length(omega)
    out = q
    if w > wp.float64(0.0):
        out = wp.normalize(wp.quat_from_axis_angle(omega / w, w * dt) * q)
    return out


@wp.func
def rotate_by_f32(q: wp.quat, omega: wp.vec3, dt: float):
    """q turned by the rotation vector omega dt: the exact rotation quaternion
    (omega/|omega| sin(h), cos(h)) with h = |omega| dt / 2, then one Newton step back to unit
    length. Below h = 0.01 sin(h)/|omega| and cos(h) are their Taylor polynomials in h^2
    (truncation < 1e-10 relative, far below float32 rounding), which needs no square root,
    division or trigonometry: a DEM step turns a particle by far less than that, and that
    chain of dependent sqrt/div/sin/cos was half of the integration pass."""
    h2 = 0.25 * dt * dt * wp.dot(omega, omega)
    sin_over_w = float(0.0)  # sin(h) / |omega|
    cos_h = float(1.0)
    if h2 < 1.0e-4:
        sin_over_w = 0.5 * dt * (1.0 - h2 / 6.0)
        cos_h = 1.0 - h2 * (0.5 - h2 / 24.0)
    else:
        w = wp.sqrt(wp.dot(omega, omega))
        h = 0.5 * w * dt
        sin_over_w = wp.sin(h) / w
        cos_h = wp.cos(h)
    v = omega * sin_over_w
    out = wp.quat(v[0], v[1], v[2], cos_h) * q
    # |out|^2 = 1 + eps with eps ~ float32 rounding: x (3 - |x|^2) / 2 is a Newton step for
    # x / |x| with error O(eps^2)
    return out * (1.5 - 0.5 * wp.dot(out, out))


@wp.func
def summed_loads(s: int, copies: int, stride: int, bounds: wp.array(dtype=wp.int32),
                 load_force: wp.array(dtype=wp.vec3), load_torque: wp.array(dtype=wp.vec3),
                 load_count: wp.array(dtype=wp.int32)):
    """Sphere s's force, torque and contact count summed over `copies` buffers `stride` apart,
    in buffer order (one per host thread that scattered): deterministic for a thread count.
    Buffer k holds sphere s only for bounds[2k] <= s < bounds[2k + 1] (the spheres its thread
    wrote: its range and the partners beyond it); elsewhere it is stale and not read. One
    buffer (the state's own) is read as it is."""
    if copies == 1:
        return load_force[s], load_torque[s], load_count[s]
    f = wp.vec3(0.0)
    t = wp.vec3(0.0)
    n = int(0)
    started = int(0)
    for k in range(copies):
        if s >= bounds[2 * k] and s < bounds[2 * k + 1]:
            if started == 0:
                # (the first term as it is, not 0 + it: one copy's sum keeps its bits)
                f = load_force[k * stride + s]
                t = load_torque[k * stride + s]
                n = load_count[k * stride + s]
                started = 1
            else:
                f += load_force[k * stride + s]
                t += load_torque[k * stride + s]
                n += load_count[k * stride + s]
    return f, t, n


@wp.func
def integrate_range(bodies: Bodies, st_in: BodyState, loads: Loads, dt: float, first: int, last: int,
                    contacts: ContactArrays, st_out: BodyState, turn_lone_spheres: int, records: PartnerRecords,
                    write_records: int, lone_spheres: int):
    """The integration of the clumps [first, last): from st_in and the spheres' loads (`loads`:
    summed over its buffers in buffer order, and then written back into st_in's loads when there
    are several) to st_out, with the sphere placement and the Verlet half-skin check fused in.

    turn_lone_spheres 0: a lone sphere (one sphere at its clump's centre) keeps its orientation,
    which nothing in the dynamics reads. write_records != 0: the partner records are kept current
    with the new pose. lone_spheres != 0 (every clump a lone sphere, the native layer on):
    native/lone_spheres.py does it all, to the same bits.

    Two passes over the range: the first moves every clump and turns the anisotropic ones; the
    second turns the isotropic ones (spheres) and places the spheres. The isotropic turn is one
    long chain of dependent float operations, which the CPU overlaps across clumps in a pass of
    its own (tools/PERFORMANCE.md, entry 44); the same bits."""
    if lone_spheres != 0:
        integrate_lone_spheres(bodies.clump_mass, bodies.clump_inertia, bodies.clump_sphere_start, bodies.gravity,
                               st_in.position, st_in.orientation, st_in.velocity, st_in.angular_velocity,
                               st_in.active, loads.force, loads.torque, loads.count, loads.copies, loads.stride,
                               loads.bounds, dt, first, last, contacts.reference_position, contacts.half_skin,
                               st_out.position, st_out.orientation, st_out.velocity, st_out.angular_velocity,
                               st_out.sphere_position, contacts.rebuild_flag, contacts.clump_contact_count,
                               st_in.sphere_force, st_in.sphere_torque, st_in.sphere_contact_count, turn_lone_spheres,
                               records.spheres, records.clumps, write_records)
        return
    for c in range(first, last):
        x = st_in.position[c]
        q = st_in.orientation[c]
        v = st_in.velocity[c]
        w = st_in.angular_velocity[c]
        m = bodies.clump_mass[c]
        f = bodies.gravity * m
        t = wp.vec3(0.0)
        start = bodies.clump_sphere_start[c]
        n_contacts = int(0)
        for s in range(start, start + bodies.clump_sphere_count[c]):
            fs, ts, ns = summed_loads(s, loads.copies, loads.stride, loads.bounds, loads.force, loads.torque,
                                      loads.count)
            if loads.copies > 1:
                st_in.sphere_force[s] = fs
                st_in.sphere_torque[s] = ts
                st_in.sphere_contact_count[s] = ns
            f += fs
            t += ts
            n_contacts += ns
        if st_in.active[c] != 0:
            # read by the next step's rolling guard (its torque is shared by all contacts)
            contacts.clump_contact_count[c] = n_contacts
            v = v + f * (dt / m)
            x = x + v * dt
            inert = bodies.clump_inertia[c]
            if inert[0] == inert[1] and inert[1] == inert[2]:
                # isotropic body (a sphere): omega = L / I in any frame, so the general update
                # below reduces to omega += tau dt / I and one exact rotation; no frame round trip,
                # hence no float32 bias and no need for float64
                w = w + t * (dt / inert[0])   # (q is turned in the second pass)
            else:
                inertia = wp.vec3d(inert)
                qd = wp.quatd(q)
                s2 = wp.length_sq(qd)
                body_w = wp.quat_rotate_inv(qd, wp.vec3d(w))
                dtd = wp.float64(dt)
                ang_mom = wp.quat_rotate(qd, wp.cw_mul(inertia, body_w)) / (s2 * s2) + wp.vec3d(t) * dtd
                w0 = world_angular_velocity(qd, inertia, ang_mom)
                q_half = rotate_by(qd, w0, wp.float64(0.5) * dtd)
                w_half = world_angular_velocity(q_half, inertia, ang_mom)
                qd = rotate_by(qd, w_half, dtd)
                q = wp.quat(qd)
                w = wp.vec3(world_angular_velocity(qd, inertia, ang_mom))
        st_out.position[c] = x
        st_out.orientation[c] = q
        st_out.velocity[c] = v
        st_out.angular_velocity[c] = w
        if write_records != 0:
            rec = records.clumps[c]
            rec.position = x
            rec.velocity = v
            rec.angular_velocity = w
            if st_in.active[c] != 0:
                rec.contact_count = n_contacts
            records.clumps[c] = rec
    moved = int(0)
    half_skin = contacts.half_skin
    for c in range(first, last):
        x = st_out.position[c]
        q = st_out.orientation[c]
        start = bodies.clump_sphere_start[c]
        if st_in.active[c] != 0:
            inert = bodies.clump_inertia[c]
            if inert[0] == inert[1] and inert[1] == inert[2]:
                turn = turn_lone_spheres
                if turn == 0:
                    if bodies.clump_sphere_count[c] != 1:
                        turn = 1
                    else:
                        o = bodies.sphere_offset[start]
                        if o[0] != 0.0 or o[1] != 0.0 or o[2] != 0.0:
                            turn = 1
                if turn != 0:
                    q = rotate_by_f32(q, st_out.angular_velocity[c], dt)
                    st_out.orientation[c] = q
        # world sphere centres of the new pose, and whether one moved half the skin since the
        # last neighbour-list build
        for s in range(start, start + bodies.clump_sphere_count[c]):
            offset_s = bodies.sphere_offset[s]
            p = x
            if offset_s[0] != 0.0 or offset_s[1] != 0.0 or offset_s[2] != 0.0:
                p = x + wp.quat_rotate(q, offset_s)  # (a lone sphere sits at its clump's centre)
            st_out.sphere_position[s] = p
            if write_records != 0:
                srec = records.spheres[s]
                srec.position = p
                records.spheres[s] = srec
            if wp.length_sq(p - contacts.reference_position[s]) > half_skin * half_skin:
                moved = 1
    if moved != 0:
        contacts.rebuild_flag[0] = 1   # (a benign race between threads: every writer stores 1)


@wp.kernel
def integrate_clumps(bodies: Bodies, st_in: BodyState, loads: Loads, clock: StepClock, dt: float, offset: int, end: int,
                     block: int, contacts: ContactArrays, st_out: BodyState, turn_lone_spheres: int,
                     records: PartnerRecords):
    """integrate_range over a block of clumps per launch thread (the whole range on the CPU);
    nothing once the clock stopped."""
    if clock.go[0] == 0:
        return
    first = offset + wp.tid() * block
    integrate_range(bodies, st_in, loads, dt, first, wp.min(first + block, end), contacts, st_out, turn_lone_spheres,
                    records, 0, 0)


@wp.kernel
def find_non_finite(
    position: wp.array(dtype=wp.vec3),
    velocity: wp.array(dtype=wp.vec3),
    angular_velocity: wp.array(dtype=wp.vec3),
    clump_active: wp.array(dtype=wp.int32),
    first_bad: wp.array(dtype=wp.int32),
):
    c = wp.tid()
    if clump_active[c] != 0:
        x = position[c]
        v = velocity[c]
        w = angular_velocity[c]
        s = x[0] + x[1] + x[2] + v[0] + v[1] + v[2] + w[0] + w[1] + w[2]
        if not wp.isfinite(s):
            wp.atomic_min(first_bad, 0, c)
