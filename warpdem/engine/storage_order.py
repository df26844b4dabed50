"""Storage order: clumps (and their spheres) laid out in memory in the order of the cells they sit in.

Neighbours in space are then neighbours in memory, so the contact kernel's reads of a sphere's
partners hit cache lines it has just used. LIGGGHTS does the same (``atom_modify sort``, every
1,000 steps by default). A model filled in random order (random sequential insertion, as the
cylinder lift's fill) runs its settled bed markedly slower than the same bed in cell order
(tools/PERFORMANCE.md).

Pure NumPy: the solver applies the permutations (SolverDEM.reorder), the Simulation keeps the
map back to the order the model was built in, which is what every output uses.
"""

from __future__ import annotations

import numpy as np

from warpdem.errors import ConfigError


def cell_order(clump_position: np.ndarray, clump_active: np.ndarray, cell: float) -> np.ndarray:
    """The clump permutation `order` (new slot s holds old slot order[s]) that sorts the active
    clumps by the cell of their centre (cells of edge `cell` [m]; z slowest, x fastest, the
    previous order kept within a cell). Inactive clumps keep their slots, so the set of active
    slots (what a particle factory fills next) does not change."""
    if not cell > 0:
        raise ConfigError(f"storage order cell = {cell!r} must be > 0")
    order = np.arange(len(clump_position))
    active = np.nonzero(np.asarray(clump_active) != 0)[0]
    if len(active) < 2:
        return order
    p = np.asarray(clump_position, np.float64)[active]
    ijk = np.floor((p - p.min(axis=0)) / cell).astype(np.int64)
    nx, ny = int(ijk[:, 0].max()) + 1, int(ijk[:, 1].max()) + 1
    key = (ijk[:, 2] * ny + ijk[:, 1]) * nx + ijk[:, 0]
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

    A slot's history is its row sphere's view of the pair (the relative velocity i - j), so a
    full list (both sides listed) keeps each view with its sphere; a half list (only partners
    j > i, the pair's history kept by its lower sphere) moves a pair whose order flips to the
    new lower sphere with its history negated (exact in floating point: shear and the rolling
    history (type C: a spring torque) are odd in the pair's roles)."""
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
    if half:
        flip = row > partner
        row, partner = np.where(flip, partner, row), np.where(flip, row, partner)
        sh[flip] = -sh[flip]
        ro[flip] = -ro[flip]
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
