"""Storage order: clumps (and their spheres) laid out in memory in the order of the cells they sit in.

Neighbours in space are then neighbours in memory, so the contact kernel's reads of a sphere's
partners hit cache lines it has just used. LIGGGHTS does the same (``atom_modify sort``, every
1,000 steps by default). A model filled in random order (random sequential insertion, as the
cylinder lift's fill) runs its settled bed markedly slower than the same bed in cell order
(tools/PERFORMANCE.md).

NumPy only (no kernels): the solver applies the permutations to its own storage
(SolverDEM.reorder, permute_storage; the Model stays as built), the Simulation keeps the map
back to the order the model was built in, which is what every output uses.
"""

from __future__ import annotations

import numpy as np

from warpdem.errors import ConfigError


def cell_order(clump_position: np.ndarray, clump_active: np.ndarray, cell: float, slabs: bool = False) -> np.ndarray:
    """The clump permutation `order` (new slot s holds old slot order[s]) that sorts the active
    clumps by the cell of their centre (cells of edge `cell` [m]; z slowest, x fastest, the
    previous order kept within a cell). Inactive clumps keep their slots, so the set of active
    slots (what a particle factory fills next) does not change.

    slabs: the storage is cut into ranges, one per host thread (SolverDEM.storage_slabs). The
    slowest axis is then the one along which the active clumps extend over the most cells (the
    shortest next, the other fastest): each range is a slab across the smallest cross-section,
    so the partners a thread's spheres have past the end of its range, which its load buffer
    also covers and the integration reads from two buffers, are as few as can be (a settled bed
    ten spheres deep cut across z reaches 15,000 of 50,000 spheres past the cut, across its
    length 1,400)."""
    if not cell > 0:
        raise ConfigError(f"storage order cell = {cell!r} must be > 0")
    order = np.arange(len(clump_position))
    active = np.nonzero(np.asarray(clump_active) != 0)[0]
    if len(active) < 2:
        return order
    p = np.asarray(clump_position, np.float64)[active]
    ijk = np.floor((p - p.min(axis=0)) / cell).astype(np.int64)
    dims = ijk.max(axis=0) + 1
    slow, mid, fast = 2, 1, 0
    if slabs:
        longest_first = np.argsort(-dims, kind="stable")
        slow, mid, fast = (int(longest_first[0]), int(longest_first[2]), int(longest_first[1]))
    key = (ijk[:, slow] * dims[mid] + ijk[:, mid]) * dims[fast] + ijk[:, fast]
    order[active] = active[np.argsort(key, kind="stable")]
    return order


def sphere_order(order: np.ndarray, sphere_start: np.ndarray, sphere_count: np.ndarray):
    """(sphere permutation, new clump_sphere_start, new sphere_clump) for the clump permutation
    `order`: each clump's spheres stay contiguous and in their order, blocks follow the clumps."""
    counts = np.asarray(sphere_count, np.int64)[order]
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int64)
    ns = int(counts.sum())
    perm = np.repeat(np.asarray(sphere_start, np.int64)[order] - starts, counts) + np.arange(ns)
    clump = np.repeat(np.arange(len(order), dtype=np.int32), counts)
    return perm, starts.astype(np.int32), clump


def inverse(perm: np.ndarray) -> np.ndarray:
    inv = np.empty_like(perm)
    inv[perm] = np.arange(len(perm), dtype=perm.dtype)
    return inv


def remap_pair_lists(count: np.ndarray, index: np.ndarray, shear: np.ndarray, roll: np.ndarray,
                     perm: np.ndarray, slots: int, half: bool):
    """The neighbour lists and their history after the spheres are permuted (new sphere a is
    old sphere perm[a]): (count, index, shear, roll) in the new numbering, each row sorted
    ascending as the list builder makes them.

    A pair's history is kept by its lower sphere (the relative velocity i - j, i < j), in a half
    list (only partners j > i listed) and in a full one (both sides listed, the higher sphere's
    slot holding no history). A pair whose order flips moves its history to the new lower
    sphere, negated (exact in floating point: shear and the rolling history (type C: a spring
    torque) are odd in the pair's roles)."""
    ns = len(count)
    count = np.asarray(count, np.int64)
    inv = inverse(np.asarray(perm, np.int64))
    k = np.arange(slots)
    used = (k[None, :] < count[:, None]).ravel()
    slot = np.nonzero(used)[0]
    row = inv[slot // slots]
    partner = inv[np.asarray(index, np.int64)[slot]]
    sh = np.asarray(shear).reshape(-1, 3)[slot].copy()
    ro = np.asarray(roll).reshape(-1, 3)[slot].copy()
    if not half:   # the pairs from their owners' slots (i < j); the mirrored slots are added below
        owner = slot // slots < np.asarray(index, np.int64)[slot]
        row, partner, sh, ro = row[owner], partner[owner], sh[owner], ro[owner]
    flip = row > partner
    row, partner = np.where(flip, partner, row), np.where(flip, row, partner)
    sh[flip] = -sh[flip]
    ro[flip] = -ro[flip]
    if not half:
        row, partner = np.concatenate([row, partner]), np.concatenate([partner, row])
        sh = np.concatenate([sh, np.zeros_like(sh)])
        ro = np.concatenate([ro, np.zeros_like(ro)])
    o = np.lexsort((partner, row))
    row, partner, sh, ro = row[o], partner[o], sh[o], ro[o]
    new_count = np.bincount(row, minlength=ns)
    if len(new_count) and new_count.max() > slots:
        worst = int(np.argmax(new_count))
        raise ConfigError(f"solver.slots = {slots} is too small for the reordered lists: sphere {worst} "
                          f"lists {int(new_count[worst])} partners; raise solver.slots")
    first = np.concatenate([[0], np.cumsum(new_count)[:-1]])
    dest = row * slots + (np.arange(len(row)) - first[row])
    out_index = np.zeros(ns * slots, np.int32)
    out_shear = np.zeros((ns * slots, 3), np.float32)
    out_roll = np.zeros((ns * slots, 3), np.float32)
    out_index[dest] = partner
    out_shear[dest] = sh
    out_roll[dest] = ro
    return new_count.astype(np.int32), out_index, out_shear, out_roll


def permute_storage(order: np.ndarray, bodies, host: dict, states, contacts, slots: int) -> np.ndarray:
    """Apply the clump permutation `order` to a solver's storage: the per-clump and per-sphere
    arrays of `bodies` (warpdem.types.Bodies) and their NumPy copies `host`, each of `states`
    and `contacts` (its lists renumbered with their history); in place, so every reference to
    them stays valid. Returns the sphere permutation (new sphere a is old sphere perm[a])."""
    nc, ns = bodies.clump_count, bodies.sphere_count
    if order.shape != (nc,) or not np.array_equal(np.sort(order), np.arange(nc)):
        raise ConfigError(f"reorder: order must be a permutation of the {nc} clump slots")
    perm, starts, new_sphere_clump = sphere_order(order, host["clump_sphere_start"], host["clump_sphere_count"])

    def permute(a, p: np.ndarray, rows: int):
        v = a.numpy()   # (rows * per_row, ...) -> rows of per_row entries, moved together
        a.assign(np.ascontiguousarray(v.reshape((rows, -1) + v.shape[1:])[p].reshape(v.shape)))

    # host copies: clump_* by clump, sphere_* by sphere; the block layout anew
    for key, v in host.items():
        if key == "clump_sphere_start":
            v[...] = starts
        elif key == "sphere_clump":
            v[...] = new_sphere_clump
        elif key.startswith("clump_") and len(v) == nc:
            v[...] = v[order]
        elif key.startswith("sphere_") and len(v) == ns:
            v[...] = v[perm]
    for name in ("clump_mass", "clump_inertia", "clump_sphere_count"):
        permute(getattr(bodies, name), order, nc)
    bodies.clump_sphere_start.assign(starts)
    bodies.sphere_clump.assign(new_sphere_clump)
    for name in ("sphere_offset", "sphere_radius", "sphere_material"):
        permute(getattr(bodies, name), perm, ns)
    done = set()
    for s in states:
        for name in ("clump_position", "clump_orientation", "clump_velocity", "clump_angular_velocity",
                     "clump_active"):
            a = getattr(s, name)
            if id(a) not in done:   # two states may share an array (clump_active)
                done.add(id(a))
                permute(a, order, nc)
        for name in ("sphere_position", "sphere_force", "sphere_torque", "sphere_contact_count"):
            a = getattr(s, name)
            if id(a) not in done:
                done.add(id(a))
                permute(a, perm, ns)
    c = contacts
    count = c.neighbour_count.numpy()
    index = c.neighbour_index.numpy()
    used = np.arange(slots)[None, :] < count[:, None]
    rows = np.broadcast_to(np.arange(ns)[:, None], used.shape)[used]
    # a half list holds only partners above their sphere (a full list also those below)
    half = bool(np.all(index.reshape(ns, slots)[used] > rows))
    new = remap_pair_lists(count, index, c.shear.numpy(), c.roll.numpy(), perm, slots, half)
    for a, v in zip((c.neighbour_count, c.neighbour_index, c.shear, c.roll), new):
        a.assign(v)
    for a in (c.wall_shear, c.wall_roll, c.reference_position):
        permute(a, perm, ns)
    permute(c.clump_contact_count, order, nc)
    return perm
