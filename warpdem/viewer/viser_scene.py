"""The scene nodes on a viser server for one model: instanced spheres per type, walls, pile lines.

Shared by the live and the replay viewer. Only changed properties are sent: positions every
update, scales when the active set changes, colours when the colouring changes.
"""

from __future__ import annotations

import threading

import numpy as np
import viser

from warpdem.io.hdf5 import StaticData
from warpdem.viewer import scene as sc


class ViserScene:
    """Draws frames of `static` on `server`. ``update(frame, color_by)`` is thread safe."""

    def __init__(self, server: viser.ViserServer, static: StaticData, *, sphere_subdivisions: int = 2,
                 plane_half_size: float | None = None):
        self.server = server
        self.static = static
        self._lock = threading.Lock()
        self._type_idx = sc.type_sphere_indices(static)
        self._verts, self._faces = sc.unit_icosphere(sphere_subdivisions)
        self._spheres: dict[int, viser.BatchedMeshHandle] = {}
        self._last_scales: dict[int, np.ndarray] = {}
        self._last_colors: dict[int, np.ndarray] = {}
        self._last_active: np.ndarray | None = None
        self._walls = {}
        self._pile = None
        self.value_range: tuple | None = None
        self.color_by = "type"
        self._plane_half_size = plane_half_size
        self._wall_meshes = None
        # viser's default image-based lighting washes saturated colours out to pastels (and its
        # strength depends on when the HDRI finishes decoding); the plain default lights keep
        # the type colours recognisable.
        server.scene.configure_environment_map(hdri=None)
        server.scene.configure_default_lights(enabled=True, cast_shadow=False)

    def _create(self, frame: dict, color_by: str):
        colors, self.value_range = sc.sphere_colors(self.static, frame, color_by)
        pos = np.asarray(frame["sphere_position"], np.float32)
        scales = np.where(sc.sphere_active(self.static, frame), self.static.sphere_radius, 0).astype(np.float32)
        for t, idx in enumerate(self._type_idx):
            if not idx.size:
                continue
            name = self.static.type_names[t]
            self._spheres[t] = self.server.scene.add_batched_meshes_simple(
                f"/particles/{t}_{_node_name(name)}", self._verts, self._faces,
                batched_wxyzs=np.tile(np.array([1.0, 0, 0, 0], np.float32), (idx.size, 1)),
                batched_positions=pos[idx], batched_scales=scales[idx], batched_colors=colors[idx],
                lod="off", cast_shadow=False, receive_shadow=False)
            self._last_scales[t] = scales[idx]
            self._last_colors[t] = colors[idx]
        active = frame.get("active")
        self._last_active = None if active is None else np.array(active)
        if self._plane_half_size is None:
            lo, hi = sc.frame_bounds(self.static, frame)
            self._plane_half_size = float(max(0.1, 1.5 * np.max(hi[:2] - lo[:2])))
        self._wall_meshes = sc.wall_meshes(self.static, plane_half_size=self._plane_half_size)
        for wm in self._wall_meshes:
            self._walls[wm.index] = self.server.scene.add_mesh_simple(
                f"/walls/{wm.index}_{_node_name(wm.name)}", wm.vertices, wm.faces, color=wm.color,
                opacity=wm.opacity, side="double", cast_shadow=False, receive_shadow=False)

    def update(self, frame: dict, color_by: str = "type", value_range: tuple | None = None):
        """Show `frame` (arrays as in /frames of the results file) coloured by `color_by`."""
        if color_by not in sc.COLOR_MODES:
            raise ValueError(f"color_by = {color_by!r} is not one of {list(sc.COLOR_MODES)}")
        with self._lock, self.server.atomic():
            if not self._spheres:
                self._create(frame, color_by)
                self.color_by = color_by
                self._place_walls(frame)
                return
            pos = np.asarray(frame["sphere_position"], np.float32)
            active = frame.get("active")
            # Scales change only when clumps are inserted; type colours never change. Skipping
            # them keeps a push at ~one gather of the positions (see the viewer's cost notes).
            active_changed = active is None or self._last_active is None or not np.array_equal(
                active, self._last_active)
            recolor = color_by != "type" or self.color_by != "type" or value_range is not None
            scales = colors = None
            if active_changed:
                scales = np.where(sc.sphere_active(self.static, frame), self.static.sphere_radius,
                                  0).astype(np.float32)
                self._last_active = None if active is None else np.array(active)
            if recolor:
                colors, self.value_range = sc.sphere_colors(self.static, frame, color_by, value_range)
            for t, handle in self._spheres.items():
                idx = self._type_idx[t]
                handle.batched_positions = pos[idx]
                if scales is not None and not np.array_equal(scales[idx], self._last_scales[t]):
                    handle.batched_scales = scales[idx]
                    self._last_scales[t] = scales[idx]
                if colors is not None and not np.array_equal(colors[idx], self._last_colors[t]):
                    handle.batched_colors = colors[idx]
                    self._last_colors[t] = colors[idx]
            self.color_by = color_by
            self._place_walls(frame)

    def _place_walls(self, frame: dict):
        poses = frame.get("wall_pose")
        if poses is None or not len(poses):
            return
        for k, handle in self._walls.items():
            position, wxyz = sc.pose_to_viser(poses[k])
            if not np.allclose(handle.position, position) or not np.allclose(handle.wxyz, wxyz):
                handle.position = position
                handle.wxyz = wxyz

    def set_pile_lines(self, lines: np.ndarray | None, *, visible: bool = True, thickness: float = 0.002):
        """Draw fitted pile-surface segments (L, 2, 3) [m] (None removes them)."""
        with self._lock:
            if lines is None:
                if self._pile is not None:
                    self._pile.remove()
                    self._pile = None
                return
            seg = sc.pile_segments(lines)
            if self._pile is None:
                self._pile = self.server.scene.add_line_segments(
                    "/analysis/pile_lines", seg, colors=sc.PILE_LINE_COLOR, thickness=thickness)
            self._pile.visible = visible

    def look_at_frame(self, frame: dict):
        """Point the initial camera of new clients at the particles, from the side and above."""
        lo, hi = sc.frame_bounds(self.static, frame)
        centre = 0.5 * (lo + hi)
        size = float(max(np.max(hi - lo), 0.05))
        self.server.initial_camera.look_at = tuple(centre)
        self.server.initial_camera.position = tuple(centre + np.array([0.9, -0.9, 0.7]) * size)


def _node_name(name: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in name)
