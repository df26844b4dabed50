"""Scene building for the viewer, pure NumPy (no viser import): what to draw for one frame.

Spheres are drawn as one instanced mesh per particle type (a unit icosphere scaled by each
sphere's radius; inactive clumps get scale 0, so the instance count per type stays the model's
and updates only move data). Walls are meshes in their reference pose; the viewer places them
with the frame's wall pose (position + quaternion, see warpdem.io.hdf5).

Shapes: ns spheres, nc clumps, nw walls; positions [m], colours uint8 RGB.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from warpdem.io.hdf5 import StaticData, quat_rotate

COLOR_MODES = ("type", "speed", "height", "contacts")

# Saturated, well separated hues so types stay distinguishable under shading (and the browser
# test can find them): orange, blue, green, magenta, yellow, cyan, red, violet.
TYPE_PALETTE = np.array([[240, 110, 20], [30, 100, 235], [40, 175, 60], [215, 40, 180],
                         [235, 200, 20], [20, 190, 200], [200, 30, 40], [120, 60, 210]], np.uint8)

# Viridis at 9 stops (matplotlib's table, sampled), interpolated linearly.
_VIRIDIS = np.array([[68, 1, 84], [71, 44, 122], [59, 81, 139], [44, 113, 142], [33, 144, 141],
                     [39, 173, 129], [92, 200, 99], [170, 220, 50], [253, 231, 37]], np.float64)

WALL_COLOR = np.array([150, 155, 165], np.uint8)
WALL_OPACITY = {"plane": 0.5, "rectangle": 0.6, "cylinder": 0.25, "disc": 0.8, "mesh": 0.6}
PILE_LINE_COLOR = (220, 20, 60)


def type_colors(n_types: int) -> np.ndarray:
    """(n_types, 3) uint8 colour of each particle type (the palette repeats after 8)."""
    return TYPE_PALETTE[np.arange(n_types) % len(TYPE_PALETTE)]


_LUT_STEPS = 1024  # multiple of the 8 stop intervals, so every stop is a LUT entry exactly
_VIRIDIS_LUT = np.round(np.stack([np.interp(np.linspace(0, len(_VIRIDIS) - 1, _LUT_STEPS + 1),
                                            np.arange(len(_VIRIDIS)), _VIRIDIS[:, k]) for k in range(3)],
                                 axis=1)).astype(np.uint8)


def colormap(values: np.ndarray, vmin: float, vmax: float) -> np.ndarray:
    """(n, 3) uint8 viridis colours of values clipped to [vmin, vmax] (a 1025-entry table:
    colours within half a table step, 1/2048 of the range, of the exact map)."""
    span = vmax - vmin if vmax > vmin else 1.0
    s = (np.asarray(values, np.float32) - np.float32(vmin)) * np.float32(_LUT_STEPS / span)
    idx = np.clip(np.rint(s), 0, _LUT_STEPS).astype(np.intp)
    return _VIRIDIS_LUT[idx]


def unit_icosphere(subdivisions: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """Unit-radius icosphere: vertices (V, 3) float32, faces (F, 3) uint32, outward winding.
    subdivisions = 2 gives 162 vertices and 320 faces."""
    t = (1.0 + 5 ** 0.5) / 2.0
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t),
         (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
             (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
             (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    verts = [np.array(p, np.float64) / np.linalg.norm(p) for p in v]
    for _ in range(subdivisions):
        cache: dict = {}

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in cache:
                m = verts[a] + verts[b]
                verts.append(m / np.linalg.norm(m))
                cache[key] = len(verts) - 1
            return cache[key]

        new = []
        for a, b, c in faces:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            new += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = new
    return np.array(verts, np.float32), np.array(faces, np.uint32)


# ---------------------------------------------------------------------------------- spheres

def sphere_values(static: StaticData, frame: dict, mode: str) -> np.ndarray | None:
    """Per-sphere scalar (float32) that colour mode `mode` maps (None for "type"), shape (ns,):
    speed [m/s] of the sphere centre (v + w x r), height z [m], or its clump's contact count."""
    if mode not in COLOR_MODES:
        raise ValueError(f"color_by = {mode!r} is not one of {list(COLOR_MODES)}")
    c = static.sphere_clump
    if mode == "type":
        return None
    if mode == "height":
        return np.asarray(frame["sphere_position"], np.float64)[:, 2]
    if mode == "speed":
        # float32 is plenty for a colour and keeps a 100k-sphere frame at a few ms.
        r = np.asarray(frame["sphere_position"], np.float32) - np.asarray(frame["clump_position"], np.float32)[c]
        w = np.asarray(frame["clump_angular_velocity"], np.float32)[c]
        v = np.asarray(frame["clump_velocity"], np.float32)[c]
        vx = v[:, 0] + w[:, 1] * r[:, 2] - w[:, 2] * r[:, 1]
        vy = v[:, 1] + w[:, 2] * r[:, 0] - w[:, 0] * r[:, 2]
        vz = v[:, 2] + w[:, 0] * r[:, 1] - w[:, 1] * r[:, 0]
        return np.sqrt(vx * vx + vy * vy + vz * vz)
    if frame.get("clump_contacts") is None:
        raise ValueError("color_by = 'contacts' needs per-clump contact counts (clump_contacts), "
                         "which this run did not record")
    return np.asarray(frame["clump_contacts"], np.float64)[c]


def sphere_active(static: StaticData, frame: dict) -> np.ndarray:
    """(ns,) bool: the sphere's clump is active (all active when the frame has no mask)."""
    active = frame.get("active")
    if active is None:
        return np.ones(static.ns, bool)
    return np.asarray(active).astype(bool)[static.sphere_clump]


def sphere_colors(static: StaticData, frame: dict, mode: str = "type",
                  value_range: tuple[float, float] | None = None) -> tuple[np.ndarray, tuple | None]:
    """(ns, 3) uint8 colours and the (vmin, vmax) used (None for "type"). The default range is
    that of the active spheres: [0, max] for speed and contacts, [min, max] for height."""
    values = sphere_values(static, frame, mode)
    if values is None:
        return type_colors(len(static.type_names))[static.sphere_type], None
    if value_range is None:
        act = sphere_active(static, frame)
        vals = values[act] if act.any() else values
        lo = 0.0 if mode in ("speed", "contacts") else float(vals.min())
        hi = float(vals.max())
        value_range = (lo, hi if hi > lo else lo + 1.0)
    return colormap(values, *value_range), (float(value_range[0]), float(value_range[1]))


@dataclass
class SphereBatch:
    """The instances of one particle type: sphere_index (k,) into the model's spheres,
    positions (k, 3) float32 [m], scales (k,) float32 = radius [m] (0 when inactive), colors
    (k, 3) uint8."""

    type_index: int
    type_name: str
    sphere_index: np.ndarray
    positions: np.ndarray
    scales: np.ndarray
    colors: np.ndarray

    @property
    def n_instances(self) -> int:
        return int(self.sphere_index.size)

    @property
    def n_visible(self) -> int:
        return int(np.count_nonzero(self.scales))


def type_sphere_indices(static: StaticData) -> list[np.ndarray]:
    """For each particle type, the indices of its spheres (possibly empty)."""
    st = static.sphere_type
    return [np.flatnonzero(st == t) for t in range(len(static.type_names))]


def sphere_batches(static: StaticData, frame: dict, color_by: str = "type",
                   value_range: tuple[float, float] | None = None) -> list[SphereBatch]:
    """One SphereBatch per particle type that has spheres."""
    colors, _ = sphere_colors(static, frame, color_by, value_range)
    pos = np.asarray(frame["sphere_position"], np.float32)
    scale = np.where(sphere_active(static, frame), static.sphere_radius, 0.0).astype(np.float32)
    out = []
    for t, idx in enumerate(type_sphere_indices(static)):
        if idx.size:
            out.append(SphereBatch(t, static.type_names[t], idx, pos[idx], scale[idx], colors[idx]))
    return out


def frame_bounds(static: StaticData, frame: dict) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned box (lo (3,), hi (3,)) [m] around the active spheres (all if none active)."""
    pos = np.asarray(frame["sphere_position"], np.float64)
    act = sphere_active(static, frame)
    if act.any():
        pos, r = pos[act], static.sphere_radius[act]
    else:
        r = static.sphere_radius
    return (pos - r[:, None]).min(0), (pos + r[:, None]).max(0)


# ------------------------------------------------------------------------------------ walls

@dataclass
class WallMesh:
    """A wall's triangles in its reference pose: vertices (V, 3) float32 [m], faces (F, 3)
    uint32; placed at a frame with that frame's wall pose."""

    index: int
    name: str
    kind: str
    vertices: np.ndarray
    faces: np.ndarray
    color: tuple
    opacity: float


def _plane_axes(normal) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = np.asarray(normal, np.float64)
    n = n / np.linalg.norm(n)
    helper = np.eye(3)[np.argmin(np.abs(n))]
    u = np.cross(n, helper)
    u /= np.linalg.norm(u)
    return n, u, np.cross(n, u)


def _in_plane_axes(wall: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n, u, v = _plane_axes(wall.get("normal", (0, 0, 1)))
    if "axis_u" in wall:
        a = np.asarray(wall["axis_u"], np.float64)
        a = a - n * (a @ n)
        if np.linalg.norm(a) > 1e-12:
            u = a / np.linalg.norm(a)
            v = np.cross(n, u)
    return n, u, v


def _quad(origin, u, v, a, b):
    o = np.asarray(origin, np.float64)
    verts = np.array([o - a * u - b * v, o + a * u - b * v, o + a * u + b * v, o - a * u + b * v])
    return verts, np.array([[0, 1, 2], [0, 2, 3]])


def _disc(origin, n, u, v, radius, segments):
    ang = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    ring = np.asarray(origin, np.float64) + radius * (np.cos(ang)[:, None] * u + np.sin(ang)[:, None] * v)
    verts = np.vstack([np.asarray(origin, np.float64)[None], ring])
    k = np.arange(segments)
    return verts, np.stack([np.zeros(segments, int), 1 + k, 1 + (k + 1) % segments], 1)


def _cylinder(origin, axis, radius, height, segments):
    n, u, v = _plane_axes(axis)
    ang = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    ring = radius * (np.cos(ang)[:, None] * u + np.sin(ang)[:, None] * v)
    o = np.asarray(origin, np.float64)
    verts = np.vstack([o + ring, o + height * n + ring])
    k = np.arange(segments)
    k1 = (k + 1) % segments
    faces = np.vstack([np.stack([k, k1, segments + k1], 1), np.stack([k, segments + k1, segments + k], 1)])
    return verts, faces


def wall_mesh(index: int, wall: dict, *, plane_half_size: float = 0.5, segments: int = 64) -> WallMesh:
    """Triangles of one wall (layout of warpdem.io.hdf5) in its reference pose. An infinite
    plane is drawn as a square of half side wall["draw_half_size"] (else plane_half_size) [m]."""
    kind = wall["kind"]
    origin = wall.get("origin", (0.0, 0.0, 0.0))
    if kind == "plane":
        n, u, v = _in_plane_axes(wall)
        h = float(wall.get("draw_half_size", plane_half_size))
        verts, faces = _quad(origin, u, v, h, h)
    elif kind == "rectangle":
        n, u, v = _in_plane_axes(wall)
        a, b = (float(x) for x in wall["half_extent"])
        verts, faces = _quad(origin, u, v, a, b)
    elif kind == "disc":
        n, u, v = _in_plane_axes(wall)
        verts, faces = _disc(origin, n, u, v, float(wall["radius"]), segments)
    elif kind == "cylinder":
        axis = wall.get("axis", wall.get("normal", (0, 0, 1)))
        verts, faces = _cylinder(origin, axis, float(wall["radius"]), float(wall["height"]), segments)
    elif kind == "mesh":
        verts, faces = np.asarray(wall["vertices"], np.float64), np.asarray(wall["triangles"])
    else:
        raise ValueError(f"walls[{index}].kind = {kind!r} is not drawable")
    return WallMesh(index, str(wall.get("name", f"wall{index}")), kind, verts.astype(np.float32),
                    faces.astype(np.uint32), tuple(int(c) for c in WALL_COLOR), WALL_OPACITY[kind])


def wall_meshes(static: StaticData, *, plane_half_size: float = 0.5) -> list[WallMesh]:
    """WallMesh of every wall of the model, index = wall index."""
    return [wall_mesh(k, w, plane_half_size=plane_half_size) for k, w in enumerate(static.walls)]


def pose_to_viser(pose7) -> tuple[np.ndarray, np.ndarray]:
    """Wall pose (x, y, z, qx, qy, qz, qw) -> (position (3,), wxyz (4,)) as viser nodes take it."""
    p = np.asarray(pose7, np.float64)
    return p[:3].copy(), np.array([p[6], p[3], p[4], p[5]])


def apply_pose(vertices: np.ndarray, pose7) -> np.ndarray:
    """World coordinates (V, 3) of reference-pose vertices under a wall pose: R(q) x + p."""
    p = np.asarray(pose7, np.float64)
    q = np.broadcast_to(p[3:7], (len(vertices), 4))
    return quat_rotate(q, vertices) + p[:3]


def pile_segments(lines) -> np.ndarray:
    """Validated (L, 2, 3) float32 pile-surface segments for drawing."""
    a = np.asarray(lines, np.float32)
    if a.ndim != 3 or a.shape[1:] != (2, 3):
        raise ValueError(f"pile lines have shape {a.shape}, expected (L, 2, 3)")
    return a
