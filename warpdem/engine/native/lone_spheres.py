"""integrate_lone_spheres: the integration pass where every clump is a lone sphere (one sphere
at its centre, isotropic inertia), in native code over raw pointers; its plain-Warp twin is
kernels_integrate.integrate_range (the same operations in the same order: the same bits)."""

import warp as wp

from warpdem.engine.native import cpu_only
from warpdem.engine.native.vector_law import with_record_offsets
from warpdem.types import ClumpRecord, SphereRecord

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
