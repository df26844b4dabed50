"""build_half_lists_in_cells: half neighbour lists from the dense cell list, in native code over
raw pointers; its plain-Warp twin is the cell-list loop of kernels_broadphase.build_neighbours
(the same candidates in the same order, the same tests and history merge: the same lists)."""

import warp as wp

from warpdem.engine.native import cpu_only

_HALF_LISTS_SNIPPET = cpu_only(r"""
typedef wp::vec_t<3, wp::float32> wd_V3;
const wd_V3* P = (const wd_V3*)sphere_position.data;
const float* RAD = (const float*)sphere_radius.data;
const int* CLUMP = (const int*)sphere_clump.data;
const int* CSTART = (const int*)clump_sphere_start.data;
const int* CCOUNT = (const int*)clump_sphere_count.data;
const int* ACTIVE = (const int*)clump_active.data;
const int* CS = (const int*)cell_start.data;
const int* SS = (const int*)sorted_sphere.data;
const int* PCOUNT = (const int*)prev_count.data;
const int* PINDEX = (const int*)prev_index.data;
const wd_V3* PSHEAR = (const wd_V3*)prev_shear.data;
const wd_V3* PROLL = (const wd_V3*)prev_roll.data;
int* COUNT = (int*)count.data;
int* INDEX = (int*)index.data;
wd_V3* SHEAR = (wd_V3*)shear.data;
wd_V3* ROLL = (wd_V3*)roll.data;
wd_V3* REF = (wd_V3*)reference_position.data;
const wd_V3 zero(wp::float32(0.0));
for (int i = first; i < last; ++i) {
    const int ci = CLUMP[i];
    const wd_V3 pi = P[i];
    REF[i] = pi;
    const int base = i * slots;
    int n = 0;
    if (ACTIVE[ci] != 0) {
        const wp::float32 ri = RAD[i];
        const int first_partner = CSTART[ci] + CCOUNT[ci];
        // cell_coord, operation for operation
        const int cx = wp::clamp((int)(wp::floor(wp::mul(wp::sub(pi[0], origin[0]), inv_cell))), 0, nx - 1);
        const int cy = wp::clamp((int)(wp::floor(wp::mul(wp::sub(pi[1], origin[1]), inv_cell))), 0, ny - 1);
        const int cz = wp::clamp((int)(wp::floor(wp::mul(wp::sub(pi[2], origin[2]), inv_cell))), 0, nz - 1);
        const int x0 = wp::max(cx - 1, 0), x1 = wp::min(cx + 2, nx);
        for (int z = wp::max(cz - 1, 0); z < wp::min(cz + 2, nz); ++z) {
            for (int y = wp::max(cy - 1, 0); y < wp::min(cy + 2, ny); ++y) {
                const int row = (z * ny + y) * nx;
                for (int x = x0; x < x1; ++x) {
                    const int bottom = CS[row + x];
                    for (int k = CS[row + x + 1] - 1; k >= bottom; --k) {
                        const int j = SS[k];
                        if (j < first_partner)
                            break;
                        if (j <= i)
                            continue;
                        const int cj = CLUMP[j];
                        const wp::float32 reach = wp::add(wp::add(ri, RAD[j]), skin);
                        if (cj != ci && ACTIVE[cj] != 0
                                && wp::length_sq(wp::sub(P[j], pi)) < wp::mul(reach, reach)) {
                            if (n < slots) {   // insertion sort: the list ascending
                                int q = n;
                                while (q > 0 && INDEX[base + q - 1] > j) {
                                    INDEX[base + q] = INDEX[base + q - 1];
                                    --q;
                                }
                                INDEX[base + q] = j;
                                ++n;
                            } else {
                                __atomic_fetch_add((int*)overflow.data, 1, __ATOMIC_RELAXED);
                            }
                        }
                    }
                }
            }
        }
    }
    COUNT[i] = n;
    // carry_history: a merge of the two sorted lists
    const int prev = PCOUNT[i];
    int a = 0;
    for (int k = 0; k < n; ++k) {
        const int j = INDEX[base + k];
        while (a < prev && PINDEX[base + a] < j)
            ++a;
        if (a < prev && PINDEX[base + a] == j) {
            SHEAR[base + k] = PSHEAR[base + a];
            ROLL[base + k] = PROLL[base + a];
        } else {
            SHEAR[base + k] = zero;
            ROLL[base + k] = zero;
        }
    }
}
""")


@wp.func_native(_HALF_LISTS_SNIPPET)
def build_half_lists_in_cells(
    origin: wp.vec3, inv_cell: float, nx: int, ny: int, nz: int, cell_start: wp.array(dtype=wp.int32),
    sorted_sphere: wp.array(dtype=wp.int32), sphere_radius: wp.array(dtype=float),
    sphere_clump: wp.array(dtype=wp.int32), clump_sphere_start: wp.array(dtype=wp.int32),
    clump_sphere_count: wp.array(dtype=wp.int32), skin: float, slots: int, first: int, last: int,
    sphere_position: wp.array(dtype=wp.vec3), clump_active: wp.array(dtype=wp.int32),
    prev_count: wp.array(dtype=wp.int32), prev_index: wp.array(dtype=wp.int32),
    prev_shear: wp.array(dtype=wp.vec3), prev_roll: wp.array(dtype=wp.vec3), count: wp.array(dtype=wp.int32),
    index: wp.array(dtype=wp.int32), shear: wp.array(dtype=wp.vec3), roll: wp.array(dtype=wp.vec3),
    reference_position: wp.array(dtype=wp.vec3), overflow: wp.array(dtype=wp.int32),
):
    """build_neighbours' work on the spheres [first, last) for a half list from the dense cell
    list, in native code over raw pointers: the same candidates in the same order, the same
    tests operation for operation (list_candidate, cell_coord), the same history merge
    (carry_history), so the same lists. CPU only."""
    ...
