"""Verlet neighbour list on a wp.HashGrid, with per-contact history carried across rebuilds."""

import warp as wp

from warpdem.engine.solver.kernels_walls import sphere_wall_contact
from warpdem.types import MOTION_STATIC, WallData

# forward only (no autodiff): the adjoint code doubled build time and code size
wp.set_module_options({"enable_backward": False})


@wp.kernel
def update_sphere_positions(
    # model
    sphere_clump: wp.array(dtype=wp.int32),
    sphere_offset: wp.array(dtype=wp.vec3),
    # state in
    clump_position: wp.array(dtype=wp.vec3),
    clump_orientation: wp.array(dtype=wp.quat),
    # state out
    sphere_position: wp.array(dtype=wp.vec3),
):
    i = wp.tid()
    c = sphere_clump[i]
    sphere_position[i] = clump_position[c] + wp.quat_rotate(clump_orientation[c], sphere_offset[i])


@wp.kernel
def check_displacement(
    sphere_position: wp.array(dtype=wp.vec3),
    reference_position: wp.array(dtype=wp.vec3),
    half_skin: float,
    rebuild_flag: wp.array(dtype=wp.int32),
):
    i = wp.tid()
    if wp.length(sphere_position[i] - reference_position[i]) > half_skin:
        rebuild_flag[0] = 1


@wp.kernel
def build_neighbours(
    # model
    grid: wp.uint64,
    sphere_radius: wp.array(dtype=float),
    sphere_clump: wp.array(dtype=wp.int32),
    max_radius: float,
    skin: float,
    slots: int,
    half_list: int,
    offset: int,
    end: int,
    block: int,
    # state in
    sphere_position: wp.array(dtype=wp.vec3),
    clump_active: wp.array(dtype=wp.int32),
    prev_count: wp.array(dtype=wp.int32),
    prev_index: wp.array(dtype=wp.int32),
    prev_shear: wp.array(dtype=wp.vec3),
    prev_roll: wp.array(dtype=wp.vec3),
    # out
    count: wp.array(dtype=wp.int32),
    index: wp.array(dtype=wp.int32),
    shear: wp.array(dtype=wp.vec3),
    roll: wp.array(dtype=wp.vec3),
    reference_position: wp.array(dtype=wp.vec3),
    overflow: wp.array(dtype=wp.int32),
):
    # a block of spheres of [offset, end) per launch thread (a whole range on the CPU: see
    # SolverDEM._block); each sphere writes only its own slots, so ranges can run at once
    first_i = offset + wp.tid() * block
    for i in range(first_i, wp.min(first_i + block, end)):
        ci = sphere_clump[i]
        pi = sphere_position[i]
        reference_position[i] = pi
        base = i * slots
        n = int(0)
        if clump_active[ci] != 0:
            ri = sphere_radius[i]
            query = wp.hash_grid_query(grid, pi, ri + max_radius + skin)
            j = int(0)
            while wp.hash_grid_query_next(query, j):
                cj = sphere_clump[j]
                # a half list (half_list != 0) keeps only partners j > i: the scatter kernel
                # evaluates each pair from its lower sphere and never looks at the rest
                if j != i and cj != ci and clump_active[cj] != 0 and (half_list == 0 or j > i):
                    if wp.length(sphere_position[j] - pi) < ri + sphere_radius[j] + skin:
                        if n < slots:
                            # insertion sort keeps the list ascending: force sums then do not depend
                            # on the grid's traversal order (bit-identical across rebuild layouts)
                            k = n
                            while k > 0 and index[base + k - 1] > j:
                                index[base + k] = index[base + k - 1]
                                k -= 1
                            index[base + k] = j
                            n += 1
                        else:
                            wp.atomic_add(overflow, 0, 1)
        count[i] = n
        # carry history: both lists are sorted, merge
        m = prev_count[i]
        a = int(0)
        for k in range(n):
            j = index[base + k]
            while a < m and prev_index[base + a] < j:
                a += 1
            if a < m and prev_index[base + a] == j:
                shear[base + k] = prev_shear[base + a]
                roll[base + k] = prev_roll[base + a]
            else:
                shear[base + k] = wp.vec3(0.0)
                roll[base + k] = wp.vec3(0.0)


@wp.kernel
def build_wall_mask(
    walls: wp.array(dtype=WallData),
    wall_count: int,
    time: float,
    skin: float,
    offset: int,
    end: int,
    block: int,
    sphere_position: wp.array(dtype=wp.vec3),
    sphere_radius: wp.array(dtype=float),
    wall_mask: wp.array(dtype=wp.int32),
):
    """Bit k of wall_mask[i] (k < 32): wall k may touch sphere i before the next rebuild, i.e.
    it moves (always checked) or it is static and within the skin now. A static wall further
    away cannot be reached before a sphere has moved skin/2, which triggers a rebuild."""
    # a block of spheres of [offset, end) per launch thread (a whole range on the CPU)
    first_i = offset + wp.tid() * block
    for i in range(first_i, wp.min(first_i + block, end)):
        p = sphere_position[i]
        r = sphere_radius[i] + skin
        mask = int(0)
        for k in range(wp.min(wall_count, 32)):
            w = walls[k]
            near = int(1)
            if w.motion == MOTION_STATIC:
                delta, n, c, v, om = sphere_wall_contact(w, time, p, r)
                if delta <= 0.0:
                    near = 0
            if near != 0:
                mask = mask | (1 << k)
        wall_mask[i] = mask


@wp.kernel
def build_reverse_slots(
    slots: int,
    dummy: int,
    count: wp.array(dtype=wp.int32),
    index: wp.array(dtype=wp.int32),
    reverse: wp.array(dtype=wp.int32),
    lower_count: wp.array(dtype=wp.int32),
):
    """reverse[i*K + k] = the slot of i in the list of its partner j = index[i*K + k] when j < i
    (the slot that holds the pair's result in pair-once evaluation), `dummy` (an always-zero
    slot) otherwise; lower_count[i] = how many partners j < i lead i's sorted list. The lists
    are symmetric (the same distance test from both sides) and sorted, so a bisection finds it."""
    i = wp.tid()
    base = i * slots
    n_lower = int(0)
    for k in range(count[i]):
        j = index[base + k]
        r = dummy
        if j < i:
            n_lower += 1
            lo = int(0)
            hi = count[j]
            jb = j * slots
            while lo < hi:
                mid = (lo + hi) // 2
                if index[jb + mid] < i:
                    lo = mid + 1
                else:
                    hi = mid
            if lo < count[j]:
                if index[jb + lo] == i:
                    r = jb + lo
        reverse[base + k] = r
    lower_count[i] = n_lower


@wp.kernel
def count_lower_partners(
    slots: int,
    offset: int,
    end: int,
    block: int,
    count: wp.array(dtype=wp.int32),
    index: wp.array(dtype=wp.int32),
    lower_count: wp.array(dtype=wp.int32),
):
    """lower_count[i] = how many partners j < i lead i's sorted list (the scatter kernel owns
    the rest)."""
    # a block of spheres of [offset, end) per launch thread (a whole range on the CPU)
    first_i = offset + wp.tid() * block
    for i in range(first_i, wp.min(first_i + block, end)):
        base = i * slots
        n_lower = int(0)
        for k in range(count[i]):
            if index[base + k] < i:
                n_lower += 1
        lower_count[i] = n_lower
