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

from warpdem.engine.solver.native import cpu_only

from warpdem.engine.solver.kernels_vector_law import with_record_offsets
from warpdem.engine.solver.team import team_begin, team_end
from warpdem.types import ClumpRecord, SphereRecord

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


_LONE_SPHERES_SNIPPET = cpu_only(r"""
typedef wp::vec_t<3, wp::float32> wd_V3;
typedef wp::quat_t<wp::float32> wd_Q;
const float* MASS = (const float*)clump_mass.data;
const wd_V3* INERT = (const wd_V3*)clump_inertia.data;
const int* START = (const int*)clump_sphere_start.data;
const wd_V3* XI = (const wd_V3*)position_in.data;
const wd_Q* QI = (const wd_Q*)orientation_in.data;
const wd_V3* VI = (const wd_V3*)velocity_in.data;
const wd_V3* WI = (const wd_V3*)angular_velocity_in.data;
const int* ACTIVE = (const int*)clump_active.data;
const wd_V3* LF = (const wd_V3*)load_force.data;
const wd_V3* LT = (const wd_V3*)load_torque.data;
const int* LN = (const int*)load_count.data;
const int* LB = (const int*)load_bounds.data;
const wd_V3* REF = (const wd_V3*)reference_position.data;
wd_V3* XO = (wd_V3*)position_out.data;
wd_Q* QO = (wd_Q*)orientation_out.data;
wd_V3* VO = (wd_V3*)velocity_out.data;
wd_V3* WO = (wd_V3*)angular_velocity_out.data;
wd_V3* PO = (wd_V3*)sphere_position_out.data;
int* CCC = (int*)clump_contact_count.data;
wd_V3* SF = (wd_V3*)sphere_force.data;
wd_V3* ST = (wd_V3*)sphere_torque.data;
int* SN = (int*)sphere_contact_count.data;
char* SR = (char*)sphere_rec.data;
char* CR = (char*)clump_rec.data;
const wp::float32 skin_sq = wp::mul(half_skin, half_skin);
int moved = 0;
for (int c = first; c < last; ++c) {
    wd_V3 x = XI[c];
    wd_Q q = QI[c];
    wd_V3 v = VI[c];
    wd_V3 w = WI[c];
    const wp::float32 m = MASS[c];
    wd_V3 f = wp::mul(gravity, m);
    wd_V3 t = wd_V3(wp::float32(0.0));
    int n_contacts = 0;
    const int s = START[c];
    wd_V3 fs, ts;
    int ns;
    if (load_copies == 1) {
        fs = LF[s];
        ts = LT[s];
        ns = LN[s];
    } else {   // summed_loads' sum, in buffer order, the first term as it is
        fs = wd_V3(wp::float32(0.0));
        ts = wd_V3(wp::float32(0.0));
        ns = 0;
        int started = 0;
        for (int k = 0; k < load_copies; ++k) {
            if (s >= LB[2 * k] && s < LB[2 * k + 1]) {
                const int o = k * load_stride + s;
                if (started == 0) {
                    fs = LF[o];
                    ts = LT[o];
                    ns = LN[o];
                    started = 1;
                } else {
                    fs = wp::add(fs, LF[o]);
                    ts = wp::add(ts, LT[o]);
                    ns = ns + LN[o];
                }
            }
        }
        SF[s] = fs;
        ST[s] = ts;
        SN[s] = ns;
    }
    f = wp::add(f, fs);
    t = wp::add(t, ts);
    n_contacts = n_contacts + ns;
    const int active = ACTIVE[c];
    if (active != 0) {
        CCC[c] = n_contacts;
        v = wp::add(v, wp::mul(f, wp::div(dt, m)));
        x = wp::add(x, wp::mul(v, dt));
        const wd_V3 inert = INERT[c];
        w = wp::add(w, wp::mul(t, wp::div(dt, inert[0])));
    }
    XO[c] = x;
    QO[c] = q;
    VO[c] = v;
    WO[c] = w;
    PO[s] = x;
    if (write_records != 0) {
        char* cr = CR + (size_t)CLUMP_SIZE * c;
        memcpy(cr + CLUMP_POSITION, &x, 12);
        memcpy(cr + CLUMP_VELOCITY, &v, 12);
        memcpy(cr + CLUMP_ANGULAR_VELOCITY, &w, 12);
        if (active != 0)
            memcpy(cr + CLUMP_CONTACT_COUNT, &n_contacts, 4);
        memcpy(SR + (size_t)SPHERE_SIZE * s + SPHERE_POSITION, &x, 12);
    }
    if (wp::length_sq(wp::sub(x, REF[s])) > skin_sq)
        moved = 1;
}
if (moved != 0)
    ((int*)rebuild_flag.data)[0] = 1;
if (turn_lone_spheres == 0)
    return;
// rotate_by_f32 on the active spheres, eight at a time: each lane does its operations in its
// order, with its contractions (dot and the quaternion product written as vec.h and quat.h
// write them, every other operation a statement of its own), so the same bits; a lane whose
// turn is too large for the Taylor polynomials takes the exact branch on its own
typedef float wd_v8 __attribute__((ext_vector_type(8)));
const wp::float32 h2_scale = wp::mul(wp::mul(wp::float32(0.25), dt), dt);
const wp::float32 half_dt = wp::mul(wp::float32(0.5), dt);
for (int c0 = first; c0 < last; c0 += 8) {
    wd_v8 qx, qy, qz, qw, wx, wy, wz;
    for (int l = 0; l < 8; ++l) {   // (lanes past the range repeat its last clump, not stored)
        const int c = c0 + l < last ? c0 + l : last - 1;
        const wd_Q qq = QO[c];
        const wd_V3 ww = WO[c];
        qx[l] = qq.x; qy[l] = qq.y; qz[l] = qq.z; qw[l] = qq.w;
        wx[l] = ww[0]; wy[l] = ww[1]; wz[l] = ww[2];
    }
    const wd_v8 w2 = wx * wx + wy * wy + wz * wz;
    const wd_v8 h2 = h2_scale * w2;
    const wd_v8 h2_6 = h2 / wp::float32(6.0);
    const wd_v8 one_minus = wp::float32(1.0) - h2_6;
    wd_v8 sin_over_w = half_dt * one_minus;
    const wd_v8 h2_24 = h2 / wp::float32(24.0);
    const wd_v8 half_minus = wp::float32(0.5) - h2_24;
    const wd_v8 h2_half = h2 * half_minus;
    wd_v8 cos_h = wp::float32(1.0) - h2_half;
    for (int l = 0; l < 8; ++l) {
        if (!(h2[l] < wp::float32(0.0001))) {
            const wp::float32 wl = wp::sqrt(w2[l]);
            const wp::float32 h = wp::mul(wp::mul(wp::float32(0.5), wl), dt);
            sin_over_w[l] = wp::div(wp::sin(h), wl);
            cos_h[l] = wp::cos(h);
        }
    }
    const wd_v8 rx = wx * sin_over_w;
    const wd_v8 ry = wy * sin_over_w;
    const wd_v8 rz = wz * sin_over_w;
    // quat(r, cos_h) * q
    const wd_v8 tx = cos_h * qx + qw * rx + ry * qz - qy * rz;
    const wd_v8 ty = cos_h * qy + qw * ry + rz * qx - qz * rx;
    const wd_v8 tz = cos_h * qz + qw * rz + rx * qy - qx * ry;
    const wd_v8 tw = cos_h * qw - rx * qx - ry * qy - rz * qz;
    const wd_v8 t2 = tx * tx + ty * ty + tz * tz + tw * tw;
    const wd_v8 half_t2 = wp::float32(0.5) * t2;
    const wd_v8 newton = wp::float32(1.5) - half_t2;
    const wd_v8 ox = tx * newton, oy = ty * newton, oz = tz * newton, ow = tw * newton;
    for (int l = 0; l < 8 && c0 + l < last; ++l) {
        if (ACTIVE[c0 + l] != 0)
            QO[c0 + l] = wd_Q(ox[l], oy[l], oz[l], ow[l]);
    }
}
""")
_LONE_SPHERES_SNIPPET = with_record_offsets(_LONE_SPHERES_SNIPPET)


@wp.func_native(_LONE_SPHERES_SNIPPET)
def integrate_lone_spheres(
    clump_mass: wp.array(dtype=float), clump_inertia: wp.array(dtype=wp.vec3),
    clump_sphere_start: wp.array(dtype=wp.int32), gravity: wp.vec3,
    position_in: wp.array(dtype=wp.vec3), orientation_in: wp.array(dtype=wp.quat),
    velocity_in: wp.array(dtype=wp.vec3), angular_velocity_in: wp.array(dtype=wp.vec3),
    clump_active: wp.array(dtype=wp.int32), load_force: wp.array(dtype=wp.vec3),
    load_torque: wp.array(dtype=wp.vec3), load_count: wp.array(dtype=wp.int32), load_copies: int,
    load_stride: int, load_bounds: wp.array(dtype=wp.int32), dt: float, first: int, last: int,
    reference_position: wp.array(dtype=wp.vec3), half_skin: float,
    position_out: wp.array(dtype=wp.vec3), orientation_out: wp.array(dtype=wp.quat),
    velocity_out: wp.array(dtype=wp.vec3), angular_velocity_out: wp.array(dtype=wp.vec3),
    sphere_position_out: wp.array(dtype=wp.vec3), rebuild_flag: wp.array(dtype=wp.int32),
    clump_contact_count: wp.array(dtype=wp.int32), sphere_force: wp.array(dtype=wp.vec3),
    sphere_torque: wp.array(dtype=wp.vec3), sphere_contact_count: wp.array(dtype=wp.int32),
    turn_lone_spheres: int, sphere_rec: wp.array(dtype=SphereRecord), clump_rec: wp.array(dtype=ClumpRecord),
    write_records: int,
):
    """integrate_range's work where every clump is a lone sphere (one sphere at its centre,
    isotropic inertia: SolverDEM._lone_spheres), in native code over raw pointers: one pass
    for the motion, a second that turns the active spheres eight at a time; the same wp::
    operations in the same order, hence the same bits, without Warp's per-access array
    arithmetic on ~20 arrays. Contiguous arrays only; CPU only."""
    ...


@wp.func
def integrate_range(
    # model
    clump_mass: wp.array(dtype=float),
    clump_inertia: wp.array(dtype=wp.vec3),
    clump_sphere_start: wp.array(dtype=wp.int32),
    clump_sphere_count: wp.array(dtype=wp.int32),
    gravity: wp.vec3,
    # state in
    position_in: wp.array(dtype=wp.vec3),
    orientation_in: wp.array(dtype=wp.quat),
    velocity_in: wp.array(dtype=wp.vec3),
    angular_velocity_in: wp.array(dtype=wp.vec3),
    clump_active: wp.array(dtype=wp.int32),
    # the spheres' loads: load_copies buffers of load_stride entries each (one per host thread
    # that scattered, summed here in thread order, buffer k over the spheres
    # [load_bounds[2k], load_bounds[2k + 1]); one buffer, the state's own, otherwise)
    load_force: wp.array(dtype=wp.vec3),
    load_torque: wp.array(dtype=wp.vec3),
    load_count: wp.array(dtype=wp.int32),
    load_copies: int,
    load_stride: int,
    load_bounds: wp.array(dtype=wp.int32),
    dt: float,
    first: int,
    last: int,
    # sphere placement and the Verlet displacement check, fused into this pass
    sphere_offset: wp.array(dtype=wp.vec3),
    reference_position: wp.array(dtype=wp.vec3),
    half_skin: float,
    # state out
    position_out: wp.array(dtype=wp.vec3),
    orientation_out: wp.array(dtype=wp.quat),
    velocity_out: wp.array(dtype=wp.vec3),
    angular_velocity_out: wp.array(dtype=wp.vec3),
    sphere_position_out: wp.array(dtype=wp.vec3),
    rebuild_flag: wp.array(dtype=wp.int32),
    clump_contact_count: wp.array(dtype=wp.int32),
    # the summed loads, written back when load_copies > 1 (each sphere by its clump's thread)
    sphere_force: wp.array(dtype=wp.vec3),
    sphere_torque: wp.array(dtype=wp.vec3),
    sphere_contact_count: wp.array(dtype=wp.int32),
    # 0: a lone sphere (a clump of one sphere at its centre) keeps its orientation, which
    # nothing in the dynamics reads (SolverDEM's sphere_orientation)
    turn_lone_spheres: int,
    # the contact partners' records (kernels_contact.pack_partner_records), kept current with the
    # new pose where write_records != 0 (the fused one-thread steps; any arrays otherwise)
    sphere_rec: wp.array(dtype=SphereRecord),
    clump_rec: wp.array(dtype=ClumpRecord),
    write_records: int,
    # 1: every clump is a lone sphere (SolverDEM._lone_spheres): integrate_lone_spheres does it all
    lone_spheres: int,
):
    """integrate_clumps' work on the clumps [first, last) (also called by the fused multi-step
    kernel, kernels_contact.fused_steps_kernel).

    Two passes over the range: the first moves every clump and turns the anisotropic ones; the
    second turns the isotropic ones (spheres) and places the spheres. The isotropic turn is one
    long chain of dependent float operations; in a pass of its own the CPU overlaps it across
    clumps (tools/PERFORMANCE.md); the same bits."""
    if lone_spheres != 0:
        integrate_lone_spheres(clump_mass, clump_inertia, clump_sphere_start, gravity, position_in, orientation_in,
                               velocity_in, angular_velocity_in, clump_active, load_force, load_torque, load_count,
                               load_copies, load_stride, load_bounds, dt, first, last, reference_position, half_skin,
                               position_out, orientation_out, velocity_out, angular_velocity_out,
                               sphere_position_out, rebuild_flag, clump_contact_count, sphere_force, sphere_torque,
                               sphere_contact_count, turn_lone_spheres, sphere_rec, clump_rec, write_records)
        return
    for c in range(first, last):
        x = position_in[c]
        q = orientation_in[c]
        v = velocity_in[c]
        w = angular_velocity_in[c]
        m = clump_mass[c]
        f = gravity * m
        t = wp.vec3(0.0)
        start = clump_sphere_start[c]
        n_contacts = int(0)
        for s in range(start, start + clump_sphere_count[c]):
            fs, ts, ns = summed_loads(s, load_copies, load_stride, load_bounds, load_force, load_torque, load_count)
            if load_copies > 1:
                sphere_force[s] = fs
                sphere_torque[s] = ts
                sphere_contact_count[s] = ns
            f += fs
            t += ts
            n_contacts += ns
        if clump_active[c] != 0:
            # read by the next step's rolling guard (its torque is shared by all contacts)
            clump_contact_count[c] = n_contacts
            v = v + f * (dt / m)
            x = x + v * dt
            inert = clump_inertia[c]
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
        position_out[c] = x
        orientation_out[c] = q
        velocity_out[c] = v
        angular_velocity_out[c] = w
        if write_records != 0:
            rec = clump_rec[c]
            rec.position = x
            rec.velocity = v
            rec.angular_velocity = w
            if clump_active[c] != 0:
                rec.contact_count = n_contacts
            clump_rec[c] = rec
    moved = int(0)
    for c in range(first, last):
        x = position_out[c]
        q = orientation_out[c]
        start = clump_sphere_start[c]
        if clump_active[c] != 0:
            inert = clump_inertia[c]
            if inert[0] == inert[1] and inert[1] == inert[2]:
                turn = turn_lone_spheres
                if turn == 0:
                    if clump_sphere_count[c] != 1:
                        turn = 1
                    else:
                        o = sphere_offset[start]
                        if o[0] != 0.0 or o[1] != 0.0 or o[2] != 0.0:
                            turn = 1
                if turn != 0:
                    q = rotate_by_f32(q, angular_velocity_out[c], dt)
                    orientation_out[c] = q
        # world sphere centres of the new pose, and whether one moved half the skin since the
        # last neighbour-list build
        for s in range(start, start + clump_sphere_count[c]):
            offset_s = sphere_offset[s]
            p = x
            if offset_s[0] != 0.0 or offset_s[1] != 0.0 or offset_s[2] != 0.0:
                p = x + wp.quat_rotate(q, offset_s)  # (a lone sphere sits at its clump's centre)
            sphere_position_out[s] = p
            if write_records != 0:
                srec = sphere_rec[s]
                srec.position = p
                sphere_rec[s] = srec
            if wp.length_sq(p - reference_position[s]) > half_skin * half_skin:
                moved = 1
    if moved != 0:
        rebuild_flag[0] = 1   # (a benign race between threads: every writer stores 1)


@wp.kernel
def integrate_clumps(
    # model
    clump_mass: wp.array(dtype=float),
    clump_inertia: wp.array(dtype=wp.vec3),
    clump_sphere_start: wp.array(dtype=wp.int32),
    clump_sphere_count: wp.array(dtype=wp.int32),
    gravity: wp.vec3,
    # state in
    position_in: wp.array(dtype=wp.vec3),
    orientation_in: wp.array(dtype=wp.quat),
    velocity_in: wp.array(dtype=wp.vec3),
    angular_velocity_in: wp.array(dtype=wp.vec3),
    clump_active: wp.array(dtype=wp.int32),
    # the spheres' loads: load_copies buffers of load_stride entries each (one per host thread
    # that scattered, summed here in thread order, buffer k over the spheres
    # [load_bounds[2k], load_bounds[2k + 1]); one buffer, the state's own, otherwise)
    load_force: wp.array(dtype=wp.vec3),
    load_torque: wp.array(dtype=wp.vec3),
    load_count: wp.array(dtype=wp.int32),
    load_copies: int,
    load_stride: int,
    load_bounds: wp.array(dtype=wp.int32),
    dt: float,
    offset: int,
    end: int,
    block: int,
    # sphere placement and the Verlet displacement check, fused into this pass
    sphere_offset: wp.array(dtype=wp.vec3),
    reference_position: wp.array(dtype=wp.vec3),
    half_skin: float,
    # state out
    position_out: wp.array(dtype=wp.vec3),
    orientation_out: wp.array(dtype=wp.quat),
    velocity_out: wp.array(dtype=wp.vec3),
    angular_velocity_out: wp.array(dtype=wp.vec3),
    sphere_position_out: wp.array(dtype=wp.vec3),
    rebuild_flag: wp.array(dtype=wp.int32),
    clump_contact_count: wp.array(dtype=wp.int32),
    # the summed loads, written back when load_copies > 1 (each sphere by its clump's thread)
    sphere_force: wp.array(dtype=wp.vec3),
    sphere_torque: wp.array(dtype=wp.vec3),
    sphere_contact_count: wp.array(dtype=wp.int32),
    turn_lone_spheres: int,
    sphere_rec: wp.array(dtype=SphereRecord),
    clump_rec: wp.array(dtype=ClumpRecord),
    write_records: int,
    lone_spheres: int,
    # host-thread team (warpdem.engine.solver.team; role 0: none)
    sync: wp.array(dtype=wp.int32),
    sync_epoch: int,
    sync_role: int,
    sync_workers: int,
):
    # each launch thread integrates a block of clumps (lo + t*block ..): on the CPU one thread
    # takes the whole range, so Warp's per-thread setup (a copy of every argument) is paid
    # once per launch instead of once per clump
    team_begin(sync, sync_epoch, sync_role)
    first = offset + wp.tid() * block
    integrate_range(clump_mass, clump_inertia, clump_sphere_start, clump_sphere_count, gravity,
        position_in, orientation_in, velocity_in, angular_velocity_in, clump_active, load_force,
        load_torque, load_count, load_copies, load_stride, load_bounds, dt, first, wp.min(first + block, end),
        sphere_offset, reference_position, half_skin, position_out, orientation_out, velocity_out,
        angular_velocity_out, sphere_position_out, rebuild_flag, clump_contact_count, sphere_force,
        sphere_torque, sphere_contact_count, turn_lone_spheres, sphere_rec, clump_rec, write_records,
        lone_spheres)
    team_end(sync, sync_epoch, sync_role, sync_workers)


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
