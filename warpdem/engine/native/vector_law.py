"""The Hertz-Mindlin pair law on eight touching pairs at a time, for the CPU's vector units.

Warp's CPU backend compiles each thread's work as scalar code: the contact law of one pair is
a long chain of dependent float operations with eleven square roots and twenty-one
divisions, which no pair overlaps with the next (tools/PERFORMANCE.md). Here the law is evaluated for eight pairs per instruction
(clang's vector extensions, through ``wp.func_native``): the scatter loop first lists its
touching pairs (kernels_contact), this gathers their inputs into rows, runs the law on eight
lanes at once and writes each pair's force, torques and new history.

Every lane performs exactly the operations of the composed Warp law, in the same order, with
the same contractions into fused multiply-adds (written as Warp's own vec.h writes dot,
length and cross), and a branch of the scalar law becomes a select of both sides' results; so
the results are the scalar law's bits (tests/test_engine_vector_law.py).

Only the law `HertzNormal` + `MindlinTangential` + (`RollingTypeA` or `NullRolling`) +
`NullCohesion` has this form (`supports(law)`); every other law keeps the scalar path.

The scatter loop's other two passes on that path are native code here too, over raw pointers:
listing a sphere's touching pairs (`list_sphere_pairs`)
and adding each sphere's pairs and scattering the reactions (`sum_pair_loads`), with the same
operations in the same order.
"""

from __future__ import annotations

import re

import numpy as np
import warp as wp

from warpdem.engine.native import cpu_only

from warpdem.engine.contact.models import (DAMPING_PREFACTOR as _DAMPING_PREFACTOR, ContactLaw, HertzNormal,
                                           MindlinTangential, NullCohesion, NullRolling, RollingTypeA)
from warpdem.types import ClumpRecord, SphereRecord

#: pairs per vector (lanes of 32-bit floats in a 256-bit register)
LANES = 8
#: rows of gathered inputs per pair (see the gather below)
GATHERED_ROWS = 41
#: rows of results per pair: force on i, torque on i, torque on j
RESULT_ROWS = 9
#: the Hertz-Mindlin damping prefactor (contact.models) as the Warp law's float32 constant
DAMPING_PREFACTOR = float(np.float32(_DAMPING_PREFACTOR))


def supports(law: ContactLaw) -> bool:
    """Whether `law` is the one this module evaluates (exact types: an effect's subclass of a
    sub-model computes something else)."""
    return (type(law.normal) is HertzNormal and type(law.tangential) is MindlinTangential
            and type(law.rolling) in (RollingTypeA, NullRolling) and type(law.cohesion) is NullCohesion)


def _offsets(struct) -> dict:
    dtype = np.dtype(struct.numpy_dtype())
    return {name: dtype.fields[name][1] for name in dtype.names} | {"size": dtype.itemsize}


#: byte offsets of the records' fields that native code reads and writes (here and in
#: kernels_integrate): checked against their Warp layout on import
SPHERE_RECORD_LAYOUT = {"position": 0, "radius": 12, "clump": 16, "material": 20, "size": 24}
CLUMP_RECORD_LAYOUT = {"position": 0, "velocity": 12, "angular_velocity": 24, "inertia": 36, "mass": 48,
                       "contact_count": 52, "active": 56, "size": 60}
for _record, _layout in ((SphereRecord, SPHERE_RECORD_LAYOUT), (ClumpRecord, CLUMP_RECORD_LAYOUT)):
    if _offsets(_record) != _layout:
        raise RuntimeError(f"{_record.__name__}'s layout {_offsets(_record)} is not the {_layout} "
                           "that the native code of vector_law.py and lone_spheres.py reads: update them together")


def with_record_offsets(snippet: str) -> str:
    """`snippet` with each SPHERE_<FIELD> / CLUMP_<FIELD> token (FIELD a record field, or SIZE)
    replaced by that byte offset (or the record's size), for native code that reads records."""
    layouts = {"SPHERE": SPHERE_RECORD_LAYOUT, "CLUMP": CLUMP_RECORD_LAYOUT}

    def offset(match):
        layout = layouts[match.group(1)]
        field = match.group(2).lower()
        if field not in layout:
            raise KeyError(f"native snippet token {match.group(0)}: {match.group(1).lower()} records have "
                           f"no field {field!r} (fields: {', '.join(layout)})")
        return str(layout[field])

    return re.sub(r"\b(SPHERE|CLUMP)_([A-Z_]+)\b", offset, snippet)


@wp.struct
class PairScratch:
    """Per-launch-thread buffers of the vector law: the touching pairs listed by the scatter loop
    (slot, sphere i, partner j per pair; their centre distance [m]), the gathered inputs and the
    results, each in blocks of LANES pairs: row q of pair e at (e // LANES) * LANES * rows +
    LANES * q + e % LANES (GATHERED_ROWS rows in, RESULT_ROWS out; see result_index).
    capacity 0: no buffers (the scalar path)."""

    pair_index: wp.array(dtype=wp.int32)
    pair_dist: wp.array(dtype=float)
    gathered: wp.array(dtype=float)
    result: wp.array(dtype=float)
    capacity: int


#: touching pairs per chunk of spheres: the chunk's rows stay in L2 (41 + 9 rows of 512 floats:
#: 100 KiB), and the law runs on full vectors but for the last few pairs of a chunk
CHUNK_PAIRS = 512


def scratch_capacity(slots: int) -> int:
    """Pairs a chunk may list: CHUNK_PAIRS, or more where one sphere's list could be longer."""
    return max(CHUNK_PAIRS, -(-slots // LANES) * LANES)


def make_scratch(capacity: int, device) -> PairScratch:
    """Buffers for up to `capacity` touching pairs (a multiple of LANES); 0: stand-ins."""
    s = PairScratch()
    if capacity % LANES:
        raise ValueError(f"vector law scratch capacity = {capacity} must be a multiple of {LANES}")
    n = max(capacity, LANES)
    s.pair_index = wp.zeros(3 * n, dtype=wp.int32, device=device)
    s.pair_dist = wp.zeros(n, dtype=float, device=device)
    s.gathered = wp.zeros(GATHERED_ROWS * n, dtype=float, device=device) if capacity else s.pair_dist
    s.result = wp.zeros(RESULT_ROWS * n, dtype=float, device=device) if capacity else s.pair_dist
    s.capacity = int(capacity)
    return s


@wp.func
def result_index(e: int, row: int) -> int:
    """Where row `row` (0-2 force on i, 3-5 torque on i, 6-8 torque on j) of pair e lies."""
    return (e // 8) * (8 * 9) + 8 * row + e % 8


_SNIPPET = cpu_only(r"""
typedef float wd_v8 __attribute__((ext_vector_type(8)));
typedef float wd_v8u __attribute__((ext_vector_type(8), aligned(4)));
typedef int wd_v8i __attribute__((ext_vector_type(8)));
struct wd_V3 { wd_v8 x, y, z; };
const int* P = (const int*)pair_index.data;
const float* D = (const float*)pair_dist.data;
const char* S = (const char*)sphere_rec.data;
const char* C = (const char*)clump_rec.data;
const float* PE = (const float*)pair_e_star.data;
const float* PG = (const float*)pair_g_star.data;
const float* PB = (const float*)pair_beta.data;
const float* PM = (const float*)pair_mu_s.data;
const float* PR = (const float*)pair_mu_r.data;
float* SH = (float*)shear.data;
float* G = (float*)gathered.data;
float* O = (float*)result.data;
// the lanes past the last pair repeat it (their results are not used)
const int padded = ((count + 7) / 8) * 8;
// gather: each pair's inputs into its block of eight pairs, row q at G[(e / 8) * 8 * ROWS + 8 * q + e % 8]
// (a block's rows are contiguous: rows a chunk apart would share a few L1 sets)
for (int e = 0; e < padded; ++e) {
    const int src = e < count ? e : count - 1;
    const int s = P[3 * src], i = P[3 * src + 1], j = P[3 * src + 2];
    const char* si = S + 24 * i;
    const char* sj = S + 24 * j;
    const float* fi = (const float*)si;
    const float* fj = (const float*)sj;
    const int mat_i = *(const int*)(si + 20), mat_j = *(const int*)(sj + 20);
    const float* ci = (const float*)(C + 60 * (long long)(*(const int*)(si + 16)));
    const float* cj = (const float*)(C + 60 * (long long)(*(const int*)(sj + 16)));
    const int p = mat_i * material_count + mat_j;
    float* g = G + (e / 8) * (8 * 41) + (e % 8);
    g[0] = D[src];
    g[1 * 8] = fi[0]; g[2 * 8] = fi[1]; g[3 * 8] = fi[2]; g[4 * 8] = fi[3];
    g[5 * 8] = fj[0]; g[6 * 8] = fj[1]; g[7 * 8] = fj[2]; g[8 * 8] = fj[3];
    for (int q = 0; q < 9; ++q) g[(9 + q) * 8] = ci[q];    // position, velocity, angular velocity
    for (int q = 0; q < 9; ++q) g[(18 + q) * 8] = cj[q];
    g[27 * 8] = wp::min(ci[9], wp::min(ci[10], ci[11]));  // smallest principal inertia
    g[28 * 8] = wp::min(cj[9], wp::min(cj[10], cj[11]));
    g[29 * 8] = static_cast<float>(wp::max(*(const int*)(ci + 13), 1));  // previous contacts
    g[30 * 8] = static_cast<float>(wp::max(*(const int*)(cj + 13), 1));
    g[31 * 8] = ci[12]; g[32 * 8] = cj[12];              // masses
    g[33 * 8] = PE[p]; g[34 * 8] = PG[p]; g[35 * 8] = PB[p]; g[36 * 8] = PM[p]; g[37 * 8] = PR[p];
    g[38 * 8] = SH[3 * s]; g[39 * 8] = SH[3 * s + 1]; g[40 * 8] = SH[3 * s + 2];
}
#define WD_LD(q) (*(const wd_v8u*)(G + e * 41 + 8 * (q)))
#define WD_SUB(a, b) wd_V3{(a).x - (b).x, (a).y - (b).y, (a).z - (b).z}
#define WD_ADD(a, b) wd_V3{(a).x + (b).x, (a).y + (b).y, (a).z + (b).z}
#define WD_MULS(a, k) wd_V3{(a).x * (k), (a).y * (k), (a).z * (k)}
#define WD_DIVS(a, k) wd_V3{(a).x / (k), (a).y / (k), (a).z / (k)}
#define WD_NEG(a) wd_V3{-(a).x, -(a).y, -(a).z}
// vec.h's dot and cross, each one expression (so contracted as Warp's are)
#define WD_DOT(a, b) ((a).x * (b).x + (a).y * (b).y + (a).z * (b).z)
#define WD_CROSS(a, b) wd_V3{(a).y * (b).z - (a).z * (b).y, (a).z * (b).x - (a).x * (b).z, (a).x * (b).y - (a).y * (b).x}
#define WD_SEL(c, a, b) wd_V3{(c) ? (a).x : (b).x, (c) ? (a).y : (b).y, (c) ? (a).z : (b).z}
// vec.h's length (range_safe_length_sq: the first square, then += each further square)
auto wd_length = [](const wd_V3& a) -> wd_v8 {
    wd_v8 c = a.x; wd_v8 r = c * c; c = a.y; r += c * c; c = a.z; r += c * c;
    return __builtin_elementwise_sqrt(r);
};
// builtin.h's float min / max (the non-NaN operand where one is NaN)
auto wd_min = [](wd_v8 a, wd_v8 b) -> wd_v8 { return (a <= b) ? a : ((b == b) ? b : a); };
auto wd_max = [](wd_v8 a, wd_v8 b) -> wd_v8 { return (a >= b) ? a : ((b == b) ? b : a); };
const wd_v8 zero = 0.0f;
const wd_V3 zero3 = {zero, zero, zero};
const wd_v8 neg_damp = -damp;
for (int e = 0; e < padded; e += 8) {
    wd_v8 dist = WD_LD(0);
    wd_V3 pi = {WD_LD(1), WD_LD(2), WD_LD(3)}; wd_v8 ri = WD_LD(4);
    wd_V3 pj = {WD_LD(5), WD_LD(6), WD_LD(7)}; wd_v8 rj = WD_LD(8);
    wd_V3 xi = {WD_LD(9), WD_LD(10), WD_LD(11)}, vi = {WD_LD(12), WD_LD(13), WD_LD(14)}, wi = {WD_LD(15), WD_LD(16), WD_LD(17)};
    wd_V3 xj = {WD_LD(18), WD_LD(19), WD_LD(20)}, vj = {WD_LD(21), WD_LD(22), WD_LD(23)}, wj = {WD_LD(24), WD_LD(25), WD_LD(26)};
    wd_v8 imin_i = WD_LD(27), imin_j = WD_LD(28), n_i = WD_LD(29), n_j = WD_LD(30), mi = WD_LD(31), mj = WD_LD(32);
    wd_v8 e_star = WD_LD(33), g_star = WD_LD(34), beta = WD_LD(35), mu_s = WD_LD(36), mu_r = WD_LD(37);
    wd_V3 shear_old = {WD_LD(38), WD_LD(39), WD_LD(40)};
    // touching_pair: normal, contact point, relative velocity, levers, the rolling guard
    wd_V3 dvec = WD_SUB(pj, pi);
    wd_v8 r_sum = ri + rj;
    wd_v8 delta = r_sum - dist;
    wd_V3 n = WD_DIVS(dvec, dist);
    wd_v8 half_delta = 0.5f * delta;
    wd_v8 arm = ri - half_delta;
    wd_V3 n_arm = WD_MULS(n, arm);
    wd_V3 cp = WD_ADD(pi, n_arm);
    wd_V3 ai = WD_SUB(cp, xi);
    wd_V3 aj = WD_SUB(cp, xj);
    wd_V3 wai = WD_CROSS(wi, ai);
    wd_V3 waj = WD_CROSS(wj, aj);
    wd_V3 vci = WD_ADD(vi, wai);
    wd_V3 vcj = WD_ADD(vj, waj);
    wd_V3 v_rel = WD_SUB(vci, vcj);
    wd_v8 lever_i = wd_length(ai);
    wd_v8 lever_j = wd_length(aj);
    wd_v8 inv_i = 1.0f / imin_i;
    wd_v8 inv_j = 1.0f / imin_j;
    wd_v8 inv_sum = inv_i + inv_j;
    wd_v8 series = 1.0f / inv_sum;
    wd_v8 share = wd_max(n_i, n_j);
    wd_v8 i_guard = series / share;
    wd_v8 rr = ri * rj;
    wd_v8 r_sum2 = ri + rj;
    wd_v8 r_star = rr / r_sum2;
    wd_v8 mm = mi * mj;
    wd_v8 m_sum = mi + mj;
    wd_v8 m_star = mm / m_sum;
    wd_V3 w_rel = WD_SUB(wi, wj);
    // pair_law: normal and tangential velocity
    wd_v8 vn = WD_DOT(v_rel, n);
    wd_V3 vn_n = WD_MULS(n, vn);
    wd_V3 vt = WD_SUB(v_rel, vn_n);
    // _hertz_normal
    wd_v8 rd = r_star * delta;
    wd_v8 sqrt_rd = __builtin_elementwise_sqrt(rd);
    wd_v8 two_e = 2.0f * e_star;
    wd_v8 s_n = two_e * sqrt_rd;
    wd_v8 four_thirds = 4.0f / 3.0f;
    wd_v8 ke = four_thirds * e_star;
    wd_v8 k_secant = ke * sqrt_rd;
    wd_v8 f_elastic = k_secant * delta;
    wd_v8 damp_beta = neg_damp * beta;
    wd_v8 snm = s_n * m_star;
    wd_v8 root_snm = __builtin_elementwise_sqrt(snm);
    wd_v8 damp_n = damp_beta * root_snm;
    wd_v8 f_damp = damp_n * vn;
    wd_v8 f_sum = f_elastic + f_damp;
    wd_v8 f_rep = wd_max(f_sum, zero);
    // _mindlin_tangential (rotate_into_tangent_plane, spring, damping, Coulomb cap)
    wd_v8 mag_old = wd_length(shear_old);
    wd_v8 h_n = WD_DOT(shear_old, n);
    wd_V3 h_nn = WD_MULS(n, h_n);
    wd_V3 h = WD_SUB(shear_old, h_nn);
    wd_v8 mag_new = wd_length(h);
    wd_v8 ratio = mag_old / mag_new;
    wd_V3 h_scaled = WD_MULS(h, ratio);
    wd_v8i h_rotates = mag_new > 0.0f;
    h = WD_SEL(h_rotates, h_scaled, h);
    wd_V3 vt_dt = WD_MULS(vt, dt);
    wd_V3 s = WD_ADD(h, vt_dt);
    wd_v8 eight_g = 8.0f * g_star;
    wd_v8 rd_t = r_star * delta;
    wd_v8 sqrt_rd_t = __builtin_elementwise_sqrt(rd_t);
    wd_v8 s_t = eight_g * sqrt_rd_t;
    wd_v8 stm = s_t * m_star;
    wd_v8 root_stm = __builtin_elementwise_sqrt(stm);
    wd_v8 c_t = damp_beta * root_stm;
    wd_v8 neg_s_t = -s_t;
    wd_V3 spring = WD_MULS(s, neg_s_t);
    wd_V3 dashpot = WD_MULS(vt, c_t);
    wd_V3 ft = WD_SUB(spring, dashpot);
    wd_v8 ft_mag = wd_length(ft);
    wd_v8 cap_t = mu_s * f_rep;
    wd_v8 cap_ratio = cap_t / ft_mag;
    wd_V3 ft_scaled = WD_MULS(ft, cap_ratio);
    wd_v8i ft_nonzero = ft_mag > 0.0f;
    wd_V3 ft_capped = WD_SEL(ft_nonzero, ft_scaled, ft);
    wd_V3 dashpot2 = WD_MULS(vt, c_t);
    wd_V3 spring_force = WD_ADD(ft_capped, dashpot2);
    wd_V3 neg_spring = WD_NEG(spring_force);
    wd_V3 s_slip = WD_DIVS(neg_spring, s_t);
    wd_v8i stiff = s_t > 0.0f;
    s_slip = WD_SEL(stiff, s_slip, zero3);
    wd_v8i slips = ft_mag > cap_t;
    ft = WD_SEL(slips, ft_capped, ft);
    s = WD_SEL(slips, s_slip, s);
    // _rolling_type_a for i, and for j's view (normal and relative rotation negated)
    wd_V3 t_i = zero3, t_j = zero3;
    if (rolling) {
        wd_v8 w_mag = wd_length(w_rel);
        wd_v8i no_roll = (w_mag <= 0.0f) | (mu_r <= 0.0f);
        wd_v8 w_guard = w_mag * i_guard;
        wd_v8 limit = w_guard / dt;
        wd_v8 mu_f = mu_r * f_rep;
        wd_v8 tq_i = mu_f * lever_i;
        tq_i = wd_min(tq_i, limit);
        wd_v8 tq_j = mu_f * lever_j;
        tq_j = wd_min(tq_j, limit);
        wd_V3 u_i = WD_DIVS(w_rel, w_mag);
        wd_v8 neg_tq_i = -tq_i;
        wd_V3 roll_i = WD_MULS(u_i, neg_tq_i);
        wd_V3 w_rel_j = WD_NEG(w_rel);
        wd_V3 u_j = WD_DIVS(w_rel_j, w_mag);
        wd_v8 neg_tq_j = -tq_j;
        wd_V3 roll_j = WD_MULS(u_j, neg_tq_j);
        t_i = WD_SEL(no_roll, zero3, roll_i);
        t_j = WD_SEL(no_roll, zero3, roll_j);
    }
    // the pair's force on i and the torques about each centre of mass
    wd_v8 neg_f_rep = -f_rep;
    wd_V3 f_normal = WD_MULS(n, neg_f_rep);
    wd_V3 f = WD_ADD(f_normal, ft);
    wd_V3 arm_f_i = WD_CROSS(ai, f);
    wd_V3 torque_i = WD_ADD(arm_f_i, t_i);
    wd_V3 neg_f = WD_NEG(f);
    wd_V3 arm_f_j = WD_CROSS(aj, neg_f);
    wd_V3 torque_j = WD_ADD(arm_f_j, t_j);
    const wd_v8 rows[9] = {f.x, f.y, f.z, torque_i.x, torque_i.y, torque_i.z, torque_j.x, torque_j.y, torque_j.z};
    for (int q = 0; q < 9; ++q) *(wd_v8u*)(O + e * 9 + 8 * q) = rows[q];
    // the new history, straight into each pair's own slot
    float sx[8], sy[8], sz[8];
    *(wd_v8u*)sx = s.x; *(wd_v8u*)sy = s.y; *(wd_v8u*)sz = s.z;
    for (int l = 0; l < 8 && e + l < count; ++l) {
        const int slot = P[3 * (e + l)];
        SH[3 * slot] = sx[l]; SH[3 * slot + 1] = sy[l]; SH[3 * slot + 2] = sz[l];
    }
}
#undef WD_LD
#undef WD_SUB
#undef WD_ADD
#undef WD_MULS
#undef WD_DIVS
#undef WD_NEG
#undef WD_DOT
#undef WD_CROSS
#undef WD_SEL
""")


@wp.func_native(_SNIPPET)
def vector_pair_law(
    pair_index: wp.array(dtype=wp.int32), pair_dist: wp.array(dtype=float), count: int,
    sphere_rec: wp.array(dtype=SphereRecord), clump_rec: wp.array(dtype=ClumpRecord),
    pair_e_star: wp.array(dtype=float), pair_g_star: wp.array(dtype=float), pair_beta: wp.array(dtype=float),
    pair_mu_s: wp.array(dtype=float), pair_mu_r: wp.array(dtype=float), material_count: int,
    shear: wp.array(dtype=wp.vec3), dt: float, damp: float, rolling: int,
    gathered: wp.array(dtype=float), result: wp.array(dtype=float), capacity: int,
):
    """The law for the `count` (>= 1) listed touching pairs (slot, i, j; distance) from the
    partner records: each pair's force on i, torque on i and torque on j into `result`
    (result_index), its new tangential history into its slot. rolling: 1 for type A, 0 for
    none. CPU only."""
    ...


_SUM_SNIPPET = cpu_only(r"""
typedef wp::vec_t<3, wp::float32> wd_V3;
const int* CLUMP = (const int*)sphere_clump.data;
const int* ACTIVE = (const int*)clump_active.data;
const int* LOWER = (const int*)lower_count.data;
const int* COUNT = (const int*)neighbour_count.data;
const int* P = (const int*)pair_index.data;
const float* R = (const float*)result.data;
wd_V3* SF = (wd_V3*)sphere_force.data;
wd_V3* ST = (wd_V3*)sphere_torque.data;
int* SN = (int*)sphere_contact_count.data;
int e = 0;
for (int k = chunk_start; k < chunk_end; ++k) {
    wd_V3 force = SF[k];
    wd_V3 torque = ST[k];
    int contacts = SN[k];
    if (ACTIVE[CLUMP[k]] == 0) {
        force = wd_V3(wp::float32(0.0));
        torque = wd_V3(wp::float32(0.0));
        contacts = 0;
    } else if (LOWER[k] < COUNT[k]) {
        while (e < count && P[3 * e + 1] == k) {
            const int j = P[3 * e + 2];
            const float* r = R + (e / 8) * (8 * 9) + e % 8;
            const wd_V3 f(r[0], r[8], r[16]);
            force = wp::add(force, f);
            torque = wp::add(torque, wd_V3(r[24], r[32], r[40]));
            contacts = contacts + 1;
            SF[j] = wp::sub(SF[j], f);
            ST[j] = wp::add(ST[j], wd_V3(r[48], r[56], r[64]));
            SN[j] = SN[j] + 1;
            ++e;
        }
    }
    SF[k] = force;
    ST[k] = torque;
    SN[k] = contacts;
}
""")


@wp.func_native(_SUM_SNIPPET)
def sum_pair_loads(
    sphere_clump: wp.array(dtype=wp.int32), clump_active: wp.array(dtype=wp.int32),
    lower_count: wp.array(dtype=wp.int32), neighbour_count: wp.array(dtype=wp.int32),
    pair_index: wp.array(dtype=wp.int32), result: wp.array(dtype=float), count: int, chunk_start: int,
    chunk_end: int, sphere_force: wp.array(dtype=wp.vec3), sphere_torque: wp.array(dtype=wp.vec3),
    sphere_contact_count: wp.array(dtype=wp.int32),
):
    """The chunk's spheres [chunk_start, chunk_end) in order: each adds its listed pairs' force,
    torque and count (in list order, from `result`) to what its lower partners scattered into it
    and scatters the reactions into the partners; an inactive one gets zeros. The walls are added
    after (kernels_contact), which keeps each sum's order: nothing scatters into a sphere after
    its own turn. CPU only."""
    ...


_LIST_SNIPPET = cpu_only(r"""
typedef wp::vec_t<3, wp::float32> wd_V3;
const int* NI = (const int*)neighbour_index.data;
const char* S = (const char*)sphere_rec.data;
const char* C = (const char*)clump_rec.data;
int* P = (int*)pair_index.data;
float* D = (float*)pair_dist.data;
wd_V3* SH = (wd_V3*)shear.data;
const wd_V3 pi = ((const wd_V3*)sphere_position.data)[i];
const wp::float32 ri = ((const float*)sphere_radius.data)[i];
const wd_V3 zero(wp::float32(0.0));
int c = count;
for (int s = first_slot; s < end_slot; ++s) {
    const int j = NI[s];
    const char* sj = S + SPHERE_SIZE * j;
    wd_V3 pj;
    memcpy(&pj, sj + SPHERE_POSITION, 12);
    const wp::float32 rj = *(const float*)(sj + SPHERE_RADIUS);
    const int cj = *(const int*)(sj + SPHERE_CLUMP);
    const wd_V3 dvec = wp::sub(pj, pi);
    const wp::float32 r_sum = wp::add(ri, rj);
    const wp::float32 d2 = wp::dot(dvec, dvec);
    if (d2 < wp::mul(r_sum, r_sum)) {
        const wp::float32 dist = wp::sqrt(d2);
        const wp::float32 delta = wp::sub(r_sum, dist);
        const int partner_active = *(const int*)(C + (size_t)CLUMP_SIZE * cj + CLUMP_ACTIVE);
        const int touch = (delta > wp::float32(0.0)) & (dist > wp::float32(0.0)) & (partner_active != 0);
        // (written whether or not it touches: the next pair overwrites a pair apart)
        P[3 * c] = s;
        P[3 * c + 1] = i;
        P[3 * c + 2] = j;
        D[c] = dist;
        c += touch;
        if (!touch)
            SH[s] = zero;
    } else {
        SH[s] = zero;   // a pair apart loses its history
    }
}
return c;
""") + "return count;\n"   # (unreached on CUDA: the trap comes first)
_LIST_SNIPPET = with_record_offsets(_LIST_SNIPPET)


@wp.func_native(_LIST_SNIPPET)
def list_sphere_pairs(
    i: int, first_slot: int, end_slot: int, count: int, neighbour_index: wp.array(dtype=wp.int32),
    sphere_position: wp.array(dtype=wp.vec3), sphere_radius: wp.array(dtype=float),
    sphere_rec: wp.array(dtype=SphereRecord), clump_rec: wp.array(dtype=ClumpRecord),
    pair_index: wp.array(dtype=wp.int32), pair_dist: wp.array(dtype=float), shear: wp.array(dtype=wp.vec3),
) -> int:
    """Sphere i's listed pairs in slots [first_slot, end_slot): each touching one (centres
    closer than the radii, the partner's clump active) appended to the chunk's list after its
    `count` pairs (slot, i, partner; centre distance), each one apart with its history zeroed;
    returns the new count. The scalar law's test, operation for operation. CPU only."""
    ...

