"""Mass properties of a multi-sphere clump: the union of its spheres, overlaps counted once.

Method
------
* One sphere, or spheres that are pairwise disjoint (touching allowed): exact closed form
  (sum of spheres, parallel-axis theorem).
* Otherwise: integrate the union on a regular voxel grid (edge h = smallest radius /
  ``voxels_per_min_radius``). The signed distance s of a point to the union is the minimum of
  the spheres' signed distances (exact outside, a safe bound inside). Voxels farther than about
  h from the surface are full or empty cells (exact cell moments). Voxels in the narrow band
  around the surface are split into ``supersample``^3 sub-cells, each weighted by the
  anti-aliased occupancy ``clip(1/2 - s/h_sub, 0, 1)``; this ramp is exact for a cell-aligned
  plane and unbiased on average for any plane, so the staircase error of a plain inside/outside
  test disappears and what is left is a curvature bias of about h_sub^2/(4 R^2) in volume
  (measured for one sphere at the defaults 12 x 3: 2.5e-4 in volume, 1.1e-3 in inertia; at
  12 x 4: 1.4e-4 and 6e-4 for 2.5x the time).
  The grid is processed in slabs, band voxels in chunks, and each sphere only touches the
  voxels of its own bounding box, so memory is bounded by ``max_chunk_voxels`` and the work
  scales with the clump's volume and surface, not with spheres x grid.

Spheres lying wholly inside another sphere are dropped first (exact: they add nothing to the
union).

Units: SI. ``centers`` (n, 3) [m], ``radii`` (n,) [m], ``density`` [kg/m^3].
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from warpdem.diskcache import cache_path, ignore_entry, load_json, source_fingerprint, store_json
from warpdem.errors import ConfigError, check_range

# Largest voxel grid (all slabs together) that mass_properties will integrate. Beyond this the
# run time (not the memory, which is chunked) becomes minutes; ask for a coarser grid instead.
MAX_TOTAL_VOXELS = 400_000_000
# Off-diagonal inertia below this fraction of the trace is treated as zero, so that shapes that
# are symmetric in the template frame keep the template axes as principal axes.
DIAGONAL_TOLERANCE = 1e-9


@dataclass(frozen=True)
class MassProperties:
    """Mass properties of a rigid clump in its template frame.

    mass [kg]; volume [m^3]; com (3,) [m]; inertia_tensor (3, 3) [kg m^2] about the COM, template
    axes; principal_moments (3,) [kg m^2] ascending; principal_axes (3, 3): its COLUMNS are the
    principal axes expressed in the template frame, right-handed (det = +1), so that
    ``inertia_tensor == principal_axes @ diag(principal_moments) @ principal_axes.T``.
    method: "analytic-sphere", "analytic-disjoint", "voxel" or "mesh"; voxel_size [m] (nan if analytic);
    n_spheres: spheres given (before dropping contained ones).
    """

    mass: float
    volume: float
    com: np.ndarray
    inertia_tensor: np.ndarray
    principal_moments: np.ndarray
    principal_axes: np.ndarray
    density: float
    method: str
    voxel_size: float
    n_spheres: int


def _validate(centers, radii, density, voxels_per_min_radius, max_chunk_voxels):
    c = np.asarray(centers, dtype=np.float64)
    r = np.asarray(radii, dtype=np.float64)
    if c.ndim == 1 and c.shape == (3,):
        c = c[None, :]
    if c.ndim != 2 or c.shape[1] != 3 or c.shape[0] == 0:
        raise ConfigError(f"centers has shape {np.shape(centers)}; allowed: (n, 3) with n >= 1")
    r = np.atleast_1d(r)
    if r.shape != (c.shape[0],):
        raise ConfigError(f"radii has shape {np.shape(radii)}; allowed: ({c.shape[0]},) to match centers")
    if not np.all(np.isfinite(c)):
        raise ConfigError("centers contains non-finite values; allowed: finite coordinates [m]")
    bad = np.flatnonzero(~np.isfinite(r) | (r <= 0))
    if bad.size:
        i = int(bad[0])
        raise ConfigError(f"radii[{i}] = {r[i]!r} is outside the allowed range (0, inf) [m]")
    check_range("density", density, 0.0, None, low_open=True)
    if int(voxels_per_min_radius) != voxels_per_min_radius:
        raise ConfigError(f"voxels_per_min_radius = {voxels_per_min_radius!r} must be an integer in [2, 400]")
    check_range("voxels_per_min_radius", voxels_per_min_radius, 2, 400)
    check_range("max_chunk_voxels", max_chunk_voxels, 1000, None)
    return c, r


def _drop_contained(c: np.ndarray, r: np.ndarray):
    """Remove spheres wholly inside another sphere (keep one of exact duplicates)."""
    n = len(r)
    if n == 1:
        return c, r
    tree = cKDTree(c)
    keep = np.ones(n, dtype=bool)
    rmax = float(r.max())
    for i in np.argsort(r):  # smallest first: only a larger-or-equal sphere can contain it
        for j in tree.query_ball_point(c[i], rmax):
            if j == i or not keep[j]:
                continue
            d = float(np.linalg.norm(c[i] - c[j]))
            # i inside j; for equal spheres at the same place keep the later one in argsort order
            if d + r[i] <= r[j] * (1 + 1e-12) and (r[i] < r[j] or d > 0 or j > i):
                keep[i] = False
                break
    return c[keep], r[keep]


def _pairwise_disjoint(c: np.ndarray, r: np.ndarray) -> bool:
    if len(r) == 1:
        return True
    tree = cKDTree(c)
    for i, j in tree.query_pairs(2.0 * float(r.max())):
        if np.linalg.norm(c[i] - c[j]) < r[i] + r[j]:
            return False
    return True


def _spheres_exact(c: np.ndarray, r: np.ndarray, density: float):
    """Exact mass, COM, inertia about the COM of disjoint spheres."""
    vols = 4.0 / 3.0 * math.pi * r**3
    masses = density * vols
    m = float(masses.sum())
    com = (masses[:, None] * c).sum(axis=0) / m
    d = c - com
    inertia = np.zeros((3, 3))
    eye = np.eye(3)
    for mi, ri, di in zip(masses, r, d):
        inertia += 0.4 * mi * ri**2 * eye + mi * (float(di @ di) * eye - np.outer(di, di))
    return m, float(vols.sum()), com, inertia


def _voxel_moments(c: np.ndarray, r: np.ndarray, voxels_per_min_radius: int, supersample: int,
                   max_chunk_voxels: int):
    """Volume, first and second moments of the union by narrow-band anti-aliased voxel integration.

    Returns (volume, first (3,), second (3, 3), origin (3,), h): moments are about ``origin`` (the
    grid centre, kept near the shape to avoid cancellation): first = ∫ x dV, second = ∫ x x^T dV.
    """
    h = float(r.min()) / voxels_per_min_radius
    k = int(supersample)
    lo = (c - r[:, None]).min(axis=0) - h
    hi = (c + r[:, None]).max(axis=0) + h
    origin = 0.5 * (lo + hi)
    # Grid symmetric about the box centre, so shapes symmetric in the template frame give
    # symmetric sums (zero products of inertia to round-off).
    counts = np.ceil((hi - lo) / h).astype(np.int64) + 1
    total = int(np.prod(counts))
    if total > MAX_TOTAL_VOXELS:
        raise ConfigError(
            f"voxels_per_min_radius = {voxels_per_min_radius} needs a {counts[0]}x{counts[1]}x{counts[2]} "
            f"grid ({total:.3g} voxels) for this clump; allowed: at most {MAX_TOTAL_VOXELS:.3g} voxels "
            f"(lower voxels_per_min_radius)")
    x_all, y, z = [(np.arange(n) - 0.5 * (n - 1)) * h for n in counts]  # relative to origin
    cr = c - origin
    slab = max(1, int(max_chunk_voxels) // int(counts[1] * counts[2]))
    # A voxel whose centre is farther than this from the surface lies wholly on one side of it,
    # including the half-width ramp of its sub-samples.
    band = 0.5 * math.sqrt(3.0) * h + 0.5 * h / k
    hs = h / k
    sub = (np.arange(k) + 0.5) * hs - 0.5 * h
    sub_offsets = np.stack(np.meshgrid(sub, sub, sub, indexing="ij"), axis=-1).reshape(-1, 3)
    sub_chunk = max(1, int(max_chunk_voxels) // k**3)

    def sphere_boxes(x):
        """Per sphere: index slices of its reach (radius + h) in the slab, or None."""
        boxes = []
        for ci, ri in zip(cr, r):
            reach = ri + h
            if ci[0] + reach < x[0] or ci[0] - reach > x[-1]:
                boxes.append(None)
                continue
            sl = []
            for ax, coord in enumerate((x, y, z)):
                a = int(np.searchsorted(coord, ci[ax] - reach, side="left"))
                b = int(np.searchsorted(coord, ci[ax] + reach, side="right"))
                sl.append(slice(a, b))
            boxes.append(tuple(sl))
        return boxes

    vol = 0.0
    first = np.zeros(3)
    second = np.zeros((3, 3))
    cell = h**3
    for i0 in range(0, int(counts[0]), slab):
        i1 = min(int(counts[0]), i0 + slab)
        x = x_all[i0:i1]
        boxes = sphere_boxes(x)
        sdf = np.full((i1 - i0, counts[1], counts[2]), np.inf)
        for ci, ri, box in zip(cr, r, boxes):
            if box is None:
                continue
            dx = x[box[0]] - ci[0]
            dy = y[box[1]] - ci[1]
            dz = z[box[2]] - ci[2]
            dist = np.sqrt(dx[:, None, None] ** 2 + dy[None, :, None] ** 2 + dz[None, None, :] ** 2) - ri
            view = sdf[box]
            np.minimum(view, dist, out=view)

        # Interior voxels: full cells. Separable sums of the marginals give all moments.
        f = (sdf <= -band).astype(np.float64)
        fx, fy, fz = f.sum(axis=(1, 2)), f.sum(axis=(0, 2)), f.sum(axis=(0, 1))
        fxy, fxz, fyz = f.sum(axis=2), f.sum(axis=1), f.sum(axis=0)
        n_full = fx.sum()
        vol += n_full * cell
        first += np.array([x @ fx, y @ fy, z @ fz]) * cell
        self_term = n_full * h**2 / 12.0  # each cell's own second moment about its centre
        second += np.array([[(x**2) @ fx + self_term, x @ fxy @ y, x @ fxz @ z],
                            [0.0, (y**2) @ fy + self_term, y @ fyz @ z],
                            [0.0, 0.0, (z**2) @ fz + self_term]]) * cell
        del f

        # Boundary voxels: k^3 sub-samples each, with the linear ramp at the sub-sample spacing.
        bidx = np.argwhere(np.abs(sdf) < band)
        del sdf
        band_id = np.full((i1 - i0, counts[1], counts[2]), -1, dtype=np.int64)
        for j0 in range(0, len(bidx), sub_chunk):
            chunk = bidx[j0:j0 + sub_chunk]
            band_id[chunk[:, 0], chunk[:, 1], chunk[:, 2]] = np.arange(len(chunk))
            centres = np.stack([x[chunk[:, 0]], y[chunk[:, 1]], z[chunk[:, 2]]], axis=1)
            pts = centres[:, None, :] + sub_offsets[None, :, :]  # (m, k^3, 3)
            sub_sdf = np.full(pts.shape[:2], np.inf)
            for ci, ri, box in zip(cr, r, boxes):
                if box is None:
                    continue
                ids = band_id[box]
                # Only a sphere whose own surface passes within the band of a voxel can change
                # its sub-samples (deeper inside it would be an interior voxel, farther out, no
                # effect); this skips most of each sphere's bounding box.
                dx = x[box[0]] - ci[0]
                dy = y[box[1]] - ci[1]
                dz = z[box[2]] - ci[2]
                near = np.abs(np.sqrt(dx[:, None, None] ** 2 + dy[None, :, None] ** 2
                                      + dz[None, None, :] ** 2) - ri) < band
                ids = ids[near & (ids >= 0)]
                if ids.size == 0:
                    continue
                d = np.sqrt(((pts[ids] - ci) ** 2).sum(axis=-1)) - ri
                sub_sdf[ids] = np.minimum(sub_sdf[ids], d)
            w = np.clip(0.5 - sub_sdf / hs, 0.0, 1.0).reshape(-1)
            p = pts.reshape(-1, 3)
            wsum = w.sum()
            vol += wsum * hs**3
            first += (w @ p) * hs**3
            second += ((p * w[:, None]).T @ p + np.eye(3) * wsum * hs**2 / 12.0) * hs**3
            band_id[chunk[:, 0], chunk[:, 1], chunk[:, 2]] = -1
    second = np.triu(second) + np.triu(second, 1).T
    return vol, first, second, origin, h


_VOXEL_SOURCE = (_voxel_moments,)   # names the cache section (bound here: a test may swap the global)


def cached_voxel_moments(c: np.ndarray, r: np.ndarray, voxels_per_min_radius: int, supersample: int,
                         max_chunk_voxels: int):
    """_voxel_moments, kept on disk (warpdem.diskcache) by a hash of its exact inputs: the
    integration takes ~0.1-1 s per template and every run of a sweep builds the same templates.
    The values read back are the floats stored, so the same bits as computing them."""
    c = np.ascontiguousarray(c, dtype=np.float64)
    r = np.ascontiguousarray(r, dtype=np.float64)
    h = hashlib.sha256()
    for part in (c.shape, c.tobytes(), r.tobytes(), (voxels_per_min_radius, supersample, max_chunk_voxels)):
        h.update(repr(part).encode() if not isinstance(part, bytes) else part)
    name, section = h.hexdigest()[:32], f"voxel_moments-{source_fingerprint(*_VOXEL_SOURCE)}-numpy{np.__version__}"
    doc = load_json(section, name)
    try:
        if doc is not None:
            vol, first, second, origin, size = (float(doc["volume"]), np.array(doc["first"], dtype=np.float64),
                                                np.array(doc["second"], dtype=np.float64),
                                                np.array(doc["origin"], dtype=np.float64), float(doc["h"]))
            if (first.shape == (3,) and second.shape == (3, 3) and origin.shape == (3,)
                    and all(np.all(np.isfinite(a)) for a in (first, second, origin))
                    and math.isfinite(vol) and vol > 0.0 and math.isfinite(size) and size > 0.0):
                return vol, first, second, origin, size
            ignore_entry(cache_path(section, name), "not the shape or values of voxel moments")
    except (KeyError, TypeError, ValueError):
        ignore_entry(cache_path(section, name), "not the fields of voxel moments")
    vol, first, second, origin, size = _voxel_moments(c, r, voxels_per_min_radius, supersample, max_chunk_voxels)
    store_json(section, name, {"volume": float(vol), "first": np.asarray(first).tolist(),
                               "second": np.asarray(second).tolist(), "origin": np.asarray(origin).tolist(),
                               "h": float(size)})
    return vol, first, second, origin, size


def _principal(inertia: np.ndarray):
    """Ascending principal moments and right-handed axes (columns), deterministic signs."""
    trace = float(np.trace(inertia))
    off = np.abs(inertia - np.diag(np.diag(inertia))).max()
    if trace > 0 and off <= DIAGONAL_TOLERANCE * trace:
        diag = np.diag(inertia)
        # Moments equal to round-off keep the template order (a rod along x keeps y, z).
        order = np.argsort(np.round(diag / trace / DIAGONAL_TOLERANCE), kind="stable")
        moments = diag[order].copy()
        axes = np.eye(3)[:, order]
    else:
        moments, axes = np.linalg.eigh(0.5 * (inertia + inertia.T))
        for k in range(3):
            col = axes[:, k]
            if col[np.argmax(np.abs(col))] < 0:
                axes[:, k] = -col
    if np.linalg.det(axes) < 0:
        axes[:, 2] = -axes[:, 2]
    return moments, axes


def mass_properties(centers, radii, density: float, *, voxels_per_min_radius: int = 12,
                    supersample: int = 3, method: str = "auto",
                    max_chunk_voxels: int = 4_000_000) -> MassProperties:
    """Mass, volume, COM and inertia of the union of spheres (overlaps once) times ``density``.

    centers (n, 3) [m] and radii (n,) [m] in the template frame; density [kg/m^3].
    voxels_per_min_radius: voxel edge = smallest radius / this (used only when spheres overlap).
    supersample: sub-cells per axis in the voxels that the surface crosses.
    method: "auto" (exact when one sphere or all disjoint, else voxel) or "voxel" (always
    integrate; for convergence studies). max_chunk_voxels bounds the memory of one slab
    (about 16 bytes per voxel).
    """
    if method not in ("auto", "voxel"):
        raise ConfigError(f"method = {method!r} is not allowed; allowed: 'auto', 'voxel'")
    c, r = _validate(centers, radii, density, voxels_per_min_radius, max_chunk_voxels)
    if int(supersample) != supersample:
        raise ConfigError(f"supersample = {supersample!r} must be an integer in [1, 8]")
    check_range("supersample", supersample, 1, 8)
    n_given = len(r)
    density = float(density)
    voxel_size = float("nan")
    if method == "auto":
        c, r = _drop_contained(c, r)
    if method == "auto" and (len(r) == 1 or _pairwise_disjoint(c, r)):
        m, vol, com, inertia = _spheres_exact(c, r, density)
        kind = "analytic-sphere" if len(r) == 1 else "analytic-disjoint"
    else:
        vol, first, second, origin, voxel_size = cached_voxel_moments(
            c, r, int(voxels_per_min_radius), int(supersample), int(max_chunk_voxels))
        com_rel = first / vol
        # Second moment about the COM (parallel-axis shift), then inertia = tr(S) I - S.
        s_com = second - vol * np.outer(com_rel, com_rel)
        inertia = density * (np.trace(s_com) * np.eye(3) - s_com)
        m = density * vol
        com = origin + com_rel
        kind = "voxel"
    inertia = 0.5 * (inertia + inertia.T)
    moments, axes = _principal(inertia)
    return MassProperties(mass=float(m), volume=float(vol), com=np.asarray(com, dtype=np.float64),
                          inertia_tensor=inertia, principal_moments=moments, principal_axes=axes,
                          density=density, method=kind, voxel_size=voxel_size, n_spheres=n_given)


def to_principal_frame(centers, mp: MassProperties) -> np.ndarray:
    """Sphere centres (n, 3) [m] expressed in the principal frame, COM at the origin.

    x_body = R^T (x - com) with R = mp.principal_axes; in this frame the inertia tensor is
    diag(mp.principal_moments).
    """
    c = np.asarray(centers, dtype=np.float64)
    if c.ndim != 2 or c.shape[1] != 3:
        raise ConfigError(f"centers has shape {np.shape(centers)}; allowed: (n, 3)")
    return (c - mp.com) @ mp.principal_axes


def mesh_moments(triangles) -> tuple[float, np.ndarray, np.ndarray]:
    """Volume [m^3], centroid (3,) [m] and second moment S = integral of (x - c)(x - c)^T dV
    (3, 3) [m^5] about the centroid of the solid bounded by a closed, consistently oriented
    triangle mesh (t, 3, 3), exactly: the signed tetrahedra (origin, a, b, c) summed (the
    divergence theorem; inward-facing meshes give the same values). The inertia at density rho
    is rho (tr(S) I - S)."""
    tri = np.asarray(triangles, dtype=np.float64).reshape(-1, 3, 3)
    # shift to a vertex first: the tetrahedra then stay small for a mesh far from the origin
    ref = tri[0, 0].copy()
    a, b, c = (tri[:, k] - ref for k in range(3))
    det = np.einsum("tk,tk->t", a, np.cross(b, c))      # 6 x signed tetrahedron volume
    vol = float(det.sum() / 6.0)
    if not abs(vol) > 0:
        raise ConfigError("mesh volume = 0; allowed: a closed mesh that encloses a solid")
    first = (det[:, None] * (a + b + c)).sum(axis=0) / 24.0
    # integral of x x^T over the tetrahedron (0, a, b, c): det/120 (sum_i v_i v_i^T + s s^T), s = a + b + c
    s = a + b + c
    second = np.einsum("t,tij->ij", det, np.einsum("ti,tj->tij", a, a) + np.einsum("ti,tj->tij", b, b)
                       + np.einsum("ti,tj->tij", c, c) + np.einsum("ti,tj->tij", s, s)) / 120.0
    sign = 1.0 if vol > 0 else -1.0
    vol, first, second = sign * vol, sign * first, sign * second
    c_rel = first / vol
    s_com = second - vol * np.outer(c_rel, c_rel)
    return vol, ref + c_rel, 0.5 * (s_com + s_com.T)


def mesh_mass_properties(triangles, density: float) -> MassProperties:
    """Mass properties of the solid a closed triangle mesh encloses at ``density`` [kg/m^3]
    (see ``mesh_moments``)."""
    density = check_range("density", density, 0.0, None, low_open=True)
    vol, com, s_com = mesh_moments(triangles)
    inertia = density * (np.trace(s_com) * np.eye(3) - s_com)
    moments, axes = _principal(inertia)
    return MassProperties(mass=density * vol, volume=vol, com=com, inertia_tensor=inertia,
                          principal_moments=moments, principal_axes=axes, density=float(density),
                          method="mesh", voxel_size=float("nan"), n_spheres=0)
