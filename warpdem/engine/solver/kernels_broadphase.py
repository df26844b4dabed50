"""Verlet neighbour list on a wp.HashGrid, with per-contact history carried across rebuilds."""

import warp as wp

from warpdem.engine.native.half_lists import build_half_lists_in_cells
from warpdem.engine.native.team import team_begin, team_end
from warpdem.engine.solver.kernels_walls import sphere_wall_contact
from warpdem.types import MOTION_STATIC, WALL_LIST_STRIDE, WallData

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


@wp.func
def list_candidate(
    i: int, j: int, ci: int, pi: wp.vec3, ri: float, half_list: int, skin: float, slots: int,
    base: int, n: int,
    sphere_clump: wp.array(dtype=wp.int32),
    sphere_radius: wp.array(dtype=float),
    clump_active: wp.array(dtype=wp.int32),
    sphere_position: wp.array(dtype=wp.vec3),
    index: wp.array(dtype=wp.int32),
    overflow: wp.array(dtype=wp.int32),
):
    """Add candidate j to sphere i's sorted list if it is a partner (another active clump within
    the radii plus the skin); returns the new count. A half list (half_list != 0) keeps only
    j > i: the scatter kernel evaluates each pair from its lower sphere (tested first: it needs
    no load and rejects half the candidates)."""
    if j > i or (half_list == 0 and j != i):
        cj = sphere_clump[j]
        reach = ri + sphere_radius[j] + skin
        if cj != ci and clump_active[cj] != 0 and wp.length_sq(sphere_position[j] - pi) < reach * reach:
            if n < slots:
                # insertion sort keeps the list ascending: force sums then do not depend on the
                # traversal order of the grid (bit-identical across rebuild layouts)
                k = n
                while k > 0 and index[base + k - 1] > j:
                    index[base + k] = index[base + k - 1]
                    k -= 1
                index[base + k] = j
                return n + 1
            wp.atomic_add(overflow, 0, 1)
    return n


@wp.func
def carry_history(
    n: int, base: int,
    prev_count: int,
    prev_index: wp.array(dtype=wp.int32),
    prev_shear: wp.array(dtype=wp.vec3),
    prev_roll: wp.array(dtype=wp.vec3),
    index: wp.array(dtype=wp.int32),
    shear: wp.array(dtype=wp.vec3),
    roll: wp.array(dtype=wp.vec3),
):
    """The new list's history from the previous list's (both sorted: a merge); zero for new pairs."""
    a = int(0)
    for k in range(n):
        j = index[base + k]
        while a < prev_count and prev_index[base + a] < j:
            a += 1
        if a < prev_count and prev_index[base + a] == j:
            shear[base + k] = prev_shear[base + a]
            roll[base + k] = prev_roll[base + a]
        else:
            shear[base + k] = wp.vec3(0.0)
            roll[base + k] = wp.vec3(0.0)


@wp.func
def cell_coord(x: float, origin: float, inv_cell: float, dim: int):
    return wp.clamp(int(wp.floor((x - origin) * inv_cell)), 0, dim - 1)


@wp.func
def cell_index(p: wp.vec3, origin: wp.vec3, inv_cell: float, nx: int, ny: int, nz: int):
    """The flat index (x fastest) of the cell holding p, clamped into the box."""
    return (cell_coord(p[2], origin[2], inv_cell, nz) * ny
            + cell_coord(p[1], origin[1], inv_cell, ny)) * nx + cell_coord(p[0], origin[0], inv_cell, nx)


@wp.kernel
def bin_spheres(
    origin: wp.vec3,
    inv_cell: float,
    nx: int,
    ny: int,
    nz: int,
    sphere_count: int,
    sphere_clump: wp.array(dtype=wp.int32),
    clump_active: wp.array(dtype=wp.int32),
    sphere_position: wp.array(dtype=wp.vec3),
    # out
    cell_start: wp.array(dtype=wp.int32),
    cell_fill: wp.array(dtype=wp.int32),
    sorted_sphere: wp.array(dtype=wp.int32),
):
    """A dense cell list over the box [origin, origin + n cell): a counting sort of the active
    spheres by cell (one launch thread: O(spheres + cells)). Cell c holds sorted_sphere[
    cell_start[c] : cell_start[c + 1]], in ascending sphere index."""
    cells = nx * ny * nz
    for c in range(cells + 1):
        cell_start[c] = 0
    for i in range(sphere_count):
        if clump_active[sphere_clump[i]] != 0:
            c = cell_index(sphere_position[i], origin, inv_cell, nx, ny, nz)
            cell_start[c + 1] = cell_start[c + 1] + 1
    for c in range(cells):
        cell_start[c + 1] = cell_start[c + 1] + cell_start[c]
        cell_fill[c] = cell_start[c]
    for i in range(sphere_count):
        if clump_active[sphere_clump[i]] != 0:
            c = cell_index(sphere_position[i], origin, inv_cell, nx, ny, nz)
            sorted_sphere[cell_fill[c]] = i
            cell_fill[c] = cell_fill[c] + 1


@wp.kernel
def build_neighbours(
    # where the candidates come from: the dense cell list (use_cells != 0, bin_spheres; cells
    # at least as wide as the largest reach ri + rj + skin) or a wp.HashGrid query
    use_cells: int,
    origin: wp.vec3,
    inv_cell: float,
    nx: int,
    ny: int,
    nz: int,
    cell_start: wp.array(dtype=wp.int32),
    sorted_sphere: wp.array(dtype=wp.int32),
    grid: wp.uint64,
    # model
    sphere_radius: wp.array(dtype=float),
    sphere_clump: wp.array(dtype=wp.int32),
    clump_sphere_start: wp.array(dtype=wp.int32),
    clump_sphere_count: wp.array(dtype=wp.int32),
    max_radius: float,
    skin: float,
    slots: int,
    half_list: int,
    native_lists: int,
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
    # host-thread team (warpdem.engine.native.team; role 0: none)
    sync: wp.array(dtype=wp.int32),
    sync_epoch: int,
    sync_role: int,
    sync_workers: int,
):
    """Verlet lists, sorted, with history carried over. The cell list reads the 3 x 3 contiguous
    x-runs of cells around a sphere's own (the CPU path: cheaper per candidate than a hash-grid
    query); the hash grid is the GPU's (and a sparse box's) path. A half list from the cell list
    is built by native code where native_lists != 0 (build_half_lists_in_cells), else by the
    Warp loop below, its plain-Warp twin (the same lists)."""
    # a block of spheres of [offset, end) per launch thread (a whole range on the CPU: see
    # SolverDEM._block); each sphere writes only its own slots, so ranges can run at once
    team_begin(sync, sync_epoch, sync_role)
    first_i = offset + wp.tid() * block
    if use_cells != 0 and half_list != 0 and native_lists != 0:   # (the cell list is the CPU's)
        build_half_lists_in_cells(origin, inv_cell, nx, ny, nz, cell_start, sorted_sphere, sphere_radius,
                                  sphere_clump, clump_sphere_start, clump_sphere_count, skin, slots, first_i,
                                  wp.min(first_i + block, end), sphere_position, clump_active, prev_count,
                                  prev_index, prev_shear, prev_roll, count, index, shear, roll,
                                  reference_position, overflow)
        team_end(sync, sync_epoch, sync_role, sync_workers)
        return
    for i in range(first_i, wp.min(first_i + block, end)):
        ci = sphere_clump[i]
        pi = sphere_position[i]
        reference_position[i] = pi
        base = i * slots
        n = int(0)
        if clump_active[ci] != 0:
            ri = sphere_radius[i]
            if use_cells != 0:
                # a half list takes only partners past i's own clump (a clump's spheres are
                # contiguous): j >= first_partner. Each cell holds its spheres in ascending
                # index, so for a half list it is read from the top down and left at the first j
                # below that, without loading anything for the rejected half and i's clump-mates
                # (most of a rod's or raft's candidates); a full list reads the 3 contiguous
                # cells of each x-run. The list is sorted on insertion, so either way it comes
                # out the same.
                first_partner = clump_sphere_start[ci] + clump_sphere_count[ci]
                cx = cell_coord(pi[0], origin[0], inv_cell, nx)
                cy = cell_coord(pi[1], origin[1], inv_cell, ny)
                cz = cell_coord(pi[2], origin[2], inv_cell, nz)
                x0 = wp.max(cx - 1, 0)
                x1 = wp.min(cx + 2, nx)
                for z in range(wp.max(cz - 1, 0), wp.min(cz + 2, nz)):
                    for y in range(wp.max(cy - 1, 0), wp.min(cy + 2, ny)):
                        row = (z * ny + y) * nx
                        if half_list != 0:
                            for x in range(x0, x1):
                                bottom = cell_start[row + x]
                                k = cell_start[row + x + 1] - 1
                                while k >= bottom:
                                    j = sorted_sphere[k]
                                    if j < first_partner:
                                        break
                                    n = list_candidate(i, j, ci, pi, ri, half_list, skin, slots, base, n,
                                                       sphere_clump, sphere_radius, clump_active,
                                                       sphere_position, index, overflow)
                                    k -= 1
                        else:
                            for k in range(cell_start[row + x0], cell_start[row + x1]):
                                n = list_candidate(i, sorted_sphere[k], ci, pi, ri, half_list, skin, slots,
                                                   base, n, sphere_clump, sphere_radius, clump_active,
                                                   sphere_position, index, overflow)
            else:
                query = wp.hash_grid_query(grid, pi, ri + max_radius + skin)
                j = int(0)
                while wp.hash_grid_query_next(query, j):
                    n = list_candidate(i, j, ci, pi, ri, half_list, skin, slots, base, n, sphere_clump,
                                       sphere_radius, clump_active, sphere_position, index, overflow)
        count[i] = n
        carry_history(n, base, prev_count[i], prev_index, prev_shear, prev_roll, index, shear, roll)
    team_end(sync, sync_epoch, sync_role, sync_workers)


@wp.kernel
def build_wall_list(
    walls: wp.array(dtype=WallData),
    wall_count: int,
    time: float,
    skin: float,
    offset: int,
    end: int,
    block: int,
    sphere_position: wp.array(dtype=wp.vec3),
    sphere_radius: wp.array(dtype=float),
    mask_moving: int,
    wall_near: wp.array(dtype=wp.int32),
    # host-thread team (warpdem.engine.native.team; role 0: none)
    sync: wp.array(dtype=wp.int32),
    sync_epoch: int,
    sync_role: int,
    sync_workers: int,
):
    """The walls that may touch sphere i before the next rebuild, in ascending order, into its
    wall_near entry (layout: warpdem.types.WALL_LIST_STRIDE): those within the skin now, and the
    moving ones when mask_moving is 0 (always checked). A static wall further away cannot be
    reached before a sphere has moved skin/2, which triggers a rebuild; with mask_moving the
    solver also rebuilds before any moving wall's surface near the spheres can have moved skin/2
    (SolverDEM: the walls' travel budget). More than WALL_NEAR_SLOTS near: count -1, every wall."""
    # a block of spheres of [offset, end) per launch thread (a whole range on the CPU)
    team_begin(sync, sync_epoch, sync_role)
    first_i = offset + wp.tid() * block
    for i in range(first_i, wp.min(first_i + block, end)):
        p = sphere_position[i]
        r = sphere_radius[i] + skin
        base = i * WALL_LIST_STRIDE
        n_near = int(0)
        for k in range(wall_count):
            w = walls[k]
            near = int(1)
            if w.motion == MOTION_STATIC or mask_moving != 0:
                delta, n, c, v, om = sphere_wall_contact(w, time, p, r)
                if delta <= 0.0:
                    near = 0
            if near != 0:
                if n_near < WALL_LIST_STRIDE - 1:
                    wall_near[base + 1 + n_near] = k
                n_near += 1
        if n_near > WALL_LIST_STRIDE - 1:
            n_near = -1
        wall_near[base] = n_near
    team_end(sync, sync_epoch, sync_role, sync_workers)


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
    # host-thread team (warpdem.engine.native.team; role 0: none)
    sync: wp.array(dtype=wp.int32),
    sync_epoch: int,
    sync_role: int,
    sync_workers: int,
):
    """lower_count[i] = how many partners j < i lead i's sorted list (the scatter kernel owns
    the rest)."""
    # a block of spheres of [offset, end) per launch thread (a whole range on the CPU)
    team_begin(sync, sync_epoch, sync_role)
    first_i = offset + wp.tid() * block
    for i in range(first_i, wp.min(first_i + block, end)):
        base = i * slots
        n_lower = int(0)
        for k in range(count[i]):
            if index[base + k] < i:
                n_lower += 1
        lower_count[i] = n_lower
    team_end(sync, sync_epoch, sync_role, sync_workers)


# the contact kernel's cost of a sphere, in units: each listed partner j > i and each such
# partner it overlapped at the build (the contact law, its history, the reaction), in the
# ratio of a non-negative least-squares fit of the two threads' kernel times on a settled bed
# under several cuts (tools/PERFORMANCE.md); the sphere's own small unit splits a
# free-flying packing (no partners) evenly
WORK_SPHERE = 2
WORK_LISTED = 5
WORK_TOUCHING = 11


@wp.kernel(enable_backward=False)
def scatter_work(
    slots: int,
    sphere_count: int,
    count: wp.array(dtype=wp.int32),
    index: wp.array(dtype=wp.int32),
    lower_count: wp.array(dtype=wp.int32),
    reference_position: wp.array(dtype=wp.vec3),
    sphere_radius: wp.array(dtype=float),
    work: wp.array(dtype=wp.int64),
):
    """work[i] = the scatter kernel's cost of sphere i (WORK_* units) summed over spheres 0..i,
    from the list and the positions of the last build only (both in a checkpoint, so a
    resumed run cuts the threads' ranges as the uninterrupted one did). One launch thread."""
    total = wp.int64(0)
    for i in range(sphere_count):
        base = i * slots
        p = reference_position[i]
        r = sphere_radius[i]
        touching = int(0)
        for s in range(base + lower_count[i], base + count[i]):
            j = index[s]
            d = p - reference_position[j]
            reach = r + sphere_radius[j]
            if wp.dot(d, d) < reach * reach:
                touching += 1
        total += wp.int64(WORK_SPHERE + WORK_LISTED * (count[i] - lower_count[i]) + WORK_TOUCHING * touching)
        work[i] = total
