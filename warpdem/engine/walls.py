"""Wall geometries. Each has a material name and a motion (warpdem.engine.motion).

The same contact law as particle-particle applies, with the wall as a body of infinite
radius and mass moving with its prescribed velocity at the contact point.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from warpdem.engine.motion import Static
from warpdem.errors import ConfigError, check_range, unit_vector


@dataclass
class PlaneWall:
    """Infinite plane through `origin` with unit `normal` pointing to the particle side."""

    material: str
    origin: tuple = (0.0, 0.0, 0.0)
    normal: tuple = (0.0, 0.0, 1.0)
    motion: object = field(default_factory=Static)
    name: str = "plane"
    kind = 0

    def geometry(self) -> dict:
        return dict(origin=tuple(np.asarray(self.origin, float)),
                    normal=tuple(unit_vector(f"wall.{self.name}.normal", self.normal)),
                    axis_u=(1, 0, 0), half_extent=(0, 0), radius=0.0, height=0.0)

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        n = unit_vector("normal", self.normal)
        return (points - np.asarray(self.origin)) @ n


@dataclass
class RectangleWall:
    """Finite rectangle (two-sided), centre `origin`, unit `normal`, in-plane `axis_u`,
    half extents (a along axis_u, b along normal x axis_u) [m]."""

    material: str
    origin: tuple = (0.0, 0.0, 0.0)
    normal: tuple = (0.0, 0.0, 1.0)
    axis_u: tuple = (1.0, 0.0, 0.0)
    half_extent: tuple = (0.1, 0.1)
    motion: object = field(default_factory=Static)
    name: str = "rectangle"
    kind = 1

    def geometry(self) -> dict:
        n = unit_vector(f"wall.{self.name}.normal", self.normal)
        u = np.asarray(self.axis_u, float)
        u = u - n * (u @ n)
        u = unit_vector(f"wall.{self.name}.axis_u (must not be parallel to normal)", u)
        a = check_range(f"wall.{self.name}.half_extent[0]", self.half_extent[0], 0.0, None, low_open=True)
        b = check_range(f"wall.{self.name}.half_extent[1]", self.half_extent[1], 0.0, None, low_open=True)
        return dict(origin=tuple(np.asarray(self.origin, float)), normal=tuple(n), axis_u=tuple(u),
                    half_extent=(a, b), radius=0.0, height=0.0)


@dataclass
class CylinderWall:
    """Lateral surface of a cylinder (zero thickness, both sides), bottom centre `origin`,
    unit `axis`, `radius` and `height` [m]. Particles inside see the inner surface."""

    material: str
    origin: tuple = (0.0, 0.0, 0.0)
    axis: tuple = (0.0, 0.0, 1.0)
    radius: float = 0.08
    height: float = 0.48
    motion: object = field(default_factory=Static)
    name: str = "cylinder"
    kind = 2

    def geometry(self) -> dict:
        r = check_range(f"wall.{self.name}.radius", self.radius, 0.0, None, low_open=True)
        h = check_range(f"wall.{self.name}.height", self.height, 0.0, None, low_open=True)
        return dict(origin=tuple(np.asarray(self.origin, float)),
                    normal=tuple(unit_vector(f"wall.{self.name}.axis", self.axis)), axis_u=(1, 0, 0),
                    half_extent=(0, 0), radius=r, height=h)


@dataclass
class DiscWall:
    """Flat disc (two-sided), centre `origin`, unit `normal`, `radius` [m] (a base plate)."""

    material: str
    origin: tuple = (0.0, 0.0, 0.0)
    normal: tuple = (0.0, 0.0, 1.0)
    radius: float = 0.2
    motion: object = field(default_factory=Static)
    name: str = "disc"
    kind = 3

    def geometry(self) -> dict:
        r = check_range(f"wall.{self.name}.radius", self.radius, 0.0, None, low_open=True)
        return dict(origin=tuple(np.asarray(self.origin, float)),
                    normal=tuple(unit_vector(f"wall.{self.name}.normal", self.normal)), axis_u=(1, 0, 0),
                    half_extent=(0, 0), radius=r, height=0.0)


@dataclass
class MeshWall:
    """Triangle mesh (two-sided), vertices (n,3) [m] and triangles (m,3) int, or an STL path
    (ASCII or binary; need not be closed). The vertices are scaled by `scale` (file units to
    metres), then shifted by `offset` [m]. A sphere touches a mesh at its closest point (one
    contact per sphere and mesh)."""

    material: str
    vertices: np.ndarray | None = None
    triangles: np.ndarray | None = None
    stl_path: str | None = None
    scale: float = 1.0
    motion: object = field(default_factory=Static)
    name: str = "mesh"
    offset: tuple = (0.0, 0.0, 0.0)
    kind = 4

    def load(self) -> tuple[np.ndarray, np.ndarray]:
        check_range(f"wall.{self.name}.scale", self.scale, 0.0, None, low_open=True)
        off = np.asarray(self.offset, np.float64).reshape(3)
        if self.stl_path is not None:
            from stl import mesh as stl_mesh

            from warpdem.fileio import check_input_file

            path = check_input_file("path", self.stl_path, suffixes=(".stl",))
            try:
                m = stl_mesh.Mesh.from_file(str(path))
            except (OSError, ValueError, AssertionError, RuntimeError, IndexError) as exc:
                raise ConfigError(f"path = {str(self.stl_path)!r} is not a readable STL file: {exc}") from None
            tri_pts = m.vectors.reshape(-1, 3).astype(np.float64) * self.scale
            if len(tri_pts) == 0 or not np.isfinite(tri_pts).all():
                raise ConfigError(f"path = {str(self.stl_path)!r} has no triangles or non-finite vertices")
            verts, inverse = np.unique(np.round(tri_pts, 12), axis=0, return_inverse=True)
            tris = inverse.reshape(-1, 3)
            return verts + off, tris.astype(np.int32)
        if self.vertices is None or self.triangles is None:
            raise ConfigError(f"wall.{self.name}: give stl_path or vertices and triangles")
        v = np.asarray(self.vertices, np.float64) * self.scale
        t = np.asarray(self.triangles, np.int32)
        if v.ndim != 2 or v.shape[1] != 3 or t.ndim != 2 or t.shape[1] != 3:
            raise ConfigError(f"wall.{self.name}: vertices must be (n,3) and triangles (m,3); "
                              f"got {v.shape} and {t.shape}")
        if t.min() < 0 or t.max() >= len(v):
            raise ConfigError(f"wall.{self.name}.triangles index out of range [0, {len(v) - 1}]")
        return v + off, t

    def geometry(self) -> dict:
        return dict(origin=(0, 0, 0), normal=(0, 0, 1), axis_u=(1, 0, 0), half_extent=(0, 0),
                    radius=0.0, height=0.0)
