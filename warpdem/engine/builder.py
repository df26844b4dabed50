"""ModelBuilder: materials, clump templates, clumps, walls -> a static Model on a device."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import warp as wp

from warpdem.engine.materials import MaterialTable
from warpdem.engine.rotations import quat_from_matrix, quat_multiply, quat_to_matrix
from warpdem.engine.walls import MeshWall, PlaneWall
from warpdem.errors import ConfigError, check_range
from warpdem.types import Model, WallData


@dataclass
class ClumpTemplate:
    """A rigid multi-sphere shape after mass analysis.

    Attributes:
        name: template name.
        type_index: particle type (index into the builder's type names).
        material: material name.
        offsets: (n,3) float64 [m] sphere centres in the principal frame, COM at the origin.
        radii: (n,) float64 [m].
        mass: [kg]; inertia: (3,) principal moments [kg m^2].
        template_to_principal: quaternion (x,y,z,w) q_tp with R(q_tp) = principal axes (columns)
            in the template frame, so q_body = q_template * q_tp.
        com_in_template: (3,) [m] the centre of mass in the template frame.
    """

    name: str
    type_index: int
    material: str
    offsets: np.ndarray
    radii: np.ndarray
    mass: float
    inertia: np.ndarray
    template_to_principal: np.ndarray
    com_in_template: np.ndarray


_MASS_CACHE: dict = {}


def clump_mass_properties(centers: np.ndarray, radii: np.ndarray, density: float):
    """(mass, com, principal moments, principal axes) of the union of spheres (cached per
    process: sweeps rebuild the same templates many times)."""
    key = (np.asarray(centers, np.float64).tobytes(), np.asarray(radii, np.float64).tobytes(), float(density))
    if key not in _MASS_CACHE:
        _MASS_CACHE[key] = _clump_mass_properties(centers, radii, density)
    return _MASS_CACHE[key]


def _clump_mass_properties(centers: np.ndarray, radii: np.ndarray, density: float):
    if len(radii) == 1:
        r = float(radii[0])
        m = density * 4.0 / 3.0 * math.pi * r ** 3
        return m, centers[0].copy(), np.full(3, 0.4 * m * r * r), np.eye(3)
    from warpdem.shapes.mass import mass_properties

    mp = mass_properties(centers, radii, density)
    return mp.mass, np.asarray(mp.com), np.asarray(mp.principal_moments), np.asarray(mp.principal_axes)


def wall_data(w, materials: MaterialTable, mesh_id: int = 0) -> WallData:
    """The device record of a wall spec (geometry + motion)."""
    g = w.geometry()
    wd = WallData()
    wd.kind = int(w.kind)
    wd.material = materials.index(w.material)
    wd.origin = wp.vec3(*g["origin"])
    wd.normal = wp.vec3(*g["normal"])
    wd.axis_u = wp.vec3(*g["axis_u"])
    wd.half_extent = wp.vec2(*g["half_extent"])
    wd.radius = float(g["radius"])
    wd.height = float(g["height"])
    wd.mesh = wp.uint64(mesh_id)
    mf = w.motion.fields()
    wd.motion = int(mf["motion"])
    wd.velocity = wp.vec3(*mf["velocity"])
    wd.pivot = wp.vec3(*mf["pivot"])
    wd.axis = wp.vec3(*mf["axis"])
    wd.rate = float(mf["rate"])
    wd.max_angle = float(mf["max_angle"])
    wd.t_start = float(mf["t_start"])
    wd.t_end = float(mf["t_end"])
    return wd


class ModelBuilder:
    """Collects the static description of a DEM system, then `finalize()` makes a Model.

    Args:
        materials: the MaterialTable (walls use its materials too).
        gravity: (3,) [m/s^2].
        device: Warp device name ("cpu" default, "cuda" when present).
    """

    def __init__(self, materials: MaterialTable, gravity=(0.0, 0.0, -9.81), device: str = "cpu"):
        self.materials = materials
        self.gravity = tuple(float(g) for g in gravity)
        self.device = device
        self.templates: list[ClumpTemplate] = []
        self.type_names: list[str] = []
        self.walls: list = []
        self._clump_template: list[int] = []
        self._pos: list = []
        self._quat: list = []
        self._vel: list = []
        self._omega: list = []
        self._active: list = []

    # ----------------------------------------------------------------- templates
    def add_template(self, name: str, centers, radii, material: str, type_name: str | None = None,
                     solid_moments=None) -> int:
        """Register a clump shape; centres (n,3) and radii (n,) in metres, any frame.
        solid_moments: (volume [m^3], centroid (3,) [m], second moment about the centroid (3,3)
        [m^5]) of the solid the spheres stand for (a mesh: shapes.mass.mesh_moments), whose
        mass properties the clump then takes instead of the sphere union's."""
        c = np.asarray(centers, np.float64).reshape(-1, 3)
        r = np.asarray(radii, np.float64).reshape(-1)
        if len(c) != len(r) or len(r) == 0:
            raise ConfigError(f"shape.{name}: {len(c)} centres but {len(r)} radii (need equal, >= 1)")
        for k, rk in enumerate(r.tolist()):  # plain floats, so the message reads "= -0.01"
            check_range(f"shape.{name}.radius[{k}]", rk, 0.0, None, low_open=True)
        mat = self.materials.materials[self.materials.index(material)]
        if solid_moments is None:
            mass, com, inertia, axes = clump_mass_properties(c, r, mat.density)
        else:
            from warpdem.shapes.mass import _principal

            vol, com, second = solid_moments
            check_range(f"shape.{name}.volume", float(vol), 0.0, None, low_open=True)
            second = np.asarray(second, np.float64).reshape(3, 3)
            mass = mat.density * float(vol)
            com = np.asarray(com, np.float64).reshape(3)
            inertia, axes = _principal(mat.density * (np.trace(second) * np.eye(3) - second))
        if np.linalg.det(axes) < 0:
            axes = axes.copy()
            axes[:, 2] *= -1
        offsets = (c - com) @ axes  # principal-frame coordinates
        tname = type_name or name
        if tname not in self.type_names:
            self.type_names.append(tname)
        self.templates.append(ClumpTemplate(
            name=name, type_index=self.type_names.index(tname), material=material, offsets=offsets,
            radii=r, mass=mass, inertia=np.asarray(inertia, float), com_in_template=com,
            template_to_principal=quat_from_matrix(axes)))
        return len(self.templates) - 1

    def sphere_template(self, radius: float, material: str, type_name: str = "sphere") -> int:
        """A single-sphere template (reused for equal radius, material and type)."""
        for k, t in enumerate(self.templates):
            if (len(t.radii) == 1 and t.radii[0] == radius and t.material == material
                    and self.type_names[t.type_index] == type_name):
                return k
        return self.add_template(f"{type_name}_{radius:g}", [[0, 0, 0]], [radius], material, type_name)

    # -------------------------------------------------------------------- clumps
    def add_clump(self, template: int, position, orientation=(0, 0, 0, 1), velocity=(0, 0, 0),
                  angular_velocity=(0, 0, 0), active: bool = True) -> int:
        """Add a clump with its centre of mass at `position` and its template frame rotated by
        `orientation` (x,y,z,w). Returns the clump index."""
        if not 0 <= template < len(self.templates):
            raise ConfigError(f"template index {template} out of range [0, {len(self.templates) - 1}]")
        t = self.templates[template]
        q = np.asarray(orientation, float)
        q = q / np.linalg.norm(q)
        self._clump_template.append(template)
        self._pos.append(np.asarray(position, float))
        self._quat.append(quat_multiply(q, t.template_to_principal))
        self._vel.append(np.asarray(velocity, float))
        self._omega.append(np.asarray(angular_velocity, float))
        self._active.append(1 if active else 0)
        return len(self._pos) - 1

    def add_sphere(self, radius: float, material: str, position, velocity=(0, 0, 0),
                   angular_velocity=(0, 0, 0), type_name: str = "sphere", active: bool = True) -> int:
        return self.add_clump(self.sphere_template(radius, material, type_name), position,
                              velocity=velocity, angular_velocity=angular_velocity, active=active)

    def add_wall(self, wall) -> int:
        self.materials.index(wall.material)
        self.walls.append(wall)
        return len(self.walls) - 1

    # ------------------------------------------------------------------ finalize
    def _host_arrays(self):
        nc = len(self._pos)
        if nc == 0:
            raise ConfigError("the model has no particles (add clumps before finalize)")
        tmpl = [self.templates[k] for k in self._clump_template]
        counts = np.array([len(t.radii) for t in tmpl], np.int32)
        starts = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int32)
        h = {
            "clump_mass": np.array([t.mass for t in tmpl]),
            "clump_inertia": np.array([t.inertia for t in tmpl]),
            "clump_sphere_start": starts, "clump_sphere_count": counts,
            "clump_type": np.array([t.type_index for t in tmpl], np.int32),
            "clump_template": np.array(self._clump_template, np.int32),
            "sphere_clump": np.repeat(np.arange(nc, dtype=np.int32), counts),
            "sphere_offset": np.concatenate([t.offsets for t in tmpl]),
            "sphere_radius": np.concatenate([t.radii for t in tmpl]),
            "sphere_material": np.concatenate(
                [np.full(len(t.radii), self.materials.index(t.material), np.int32) for t in tmpl]),
            "clump_position": np.array(self._pos), "clump_orientation": np.array(self._quat),
            "clump_velocity": np.array(self._vel), "clump_angular_velocity": np.array(self._omega),
            "clump_active": np.array(self._active, np.int32),
        }
        rot = quat_to_matrix(h["clump_orientation"])[h["sphere_clump"]]
        h["sphere_position"] = h["clump_position"][h["sphere_clump"]] + np.einsum(
            "nij,nj->ni", rot, h["sphere_offset"])
        return h

    def _check_initial_overlaps(self, h, allow_overlap: bool):
        """Walls that trap particles at start, or overlapping particles, are errors."""
        from scipy.spatial import cKDTree

        act = h["clump_active"][h["sphere_clump"]] == 1
        p, r = h["sphere_position"], h["sphere_radius"]
        for w in self.walls:
            if isinstance(w, PlaneWall):
                d = w.signed_distance(p)
                bad = np.nonzero(act & (d < r))[0]
                if len(bad):
                    k = bad[np.argmin(d[bad] - r[bad])]
                    raise ConfigError(
                        f"wall {w.name!r} traps particles at start: sphere {k} of clump "
                        f"{h['sphere_clump'][k]} at {p[k].round(6).tolist()} has its centre "
                        f"{d[k]:.4g} m from the plane, radius {r[k]:.4g} m (need distance > radius)")
        if allow_overlap or act.sum() < 2:
            return
        idx = np.nonzero(act)[0]
        tree = cKDTree(p[idx])
        pairs = tree.query_pairs(2 * r.max(), output_type="ndarray")
        if len(pairs):
            a, b = idx[pairs[:, 0]], idx[pairs[:, 1]]
            other = h["sphere_clump"][a] != h["sphere_clump"][b]
            over = (r[a] + r[b] - np.linalg.norm(p[a] - p[b], axis=1)) * other
            k = int(np.argmax(over))
            if over[k] > 1e-9 * r.max():
                raise ConfigError(
                    f"particles overlap at start: spheres {a[k]} and {b[k]} (clumps "
                    f"{h['sphere_clump'][a[k]]}, {h['sphere_clump'][b[k]]}) overlap by {over[k]:.4g} m; "
                    "place them apart or pass allow_initial_overlap=True")

    def finalize(self, allow_initial_overlap: bool = False, damping: str = "restitution_exact") -> Model:
        h = self._host_arrays()
        self._check_initial_overlaps(h, allow_initial_overlap)
        d = self.device
        mt = self.materials
        used = {(int(a), int(b)) for a in np.unique(h["sphere_material"])
                for b in np.unique(h["sphere_material"])}
        used |= {(int(a), mt.index(w.material)) for a in np.unique(h["sphere_material"]) for w in self.walls}
        pairs = mt.effective_arrays(used, damping)
        walls_np, meshes = [], []
        for w in self.walls:
            mesh_id = 0
            if isinstance(w, MeshWall):
                v, t = w.load()
                mesh = wp.Mesh(points=wp.array(v, dtype=wp.vec3, device=d),
                               indices=wp.array(t.reshape(-1), dtype=wp.int32, device=d))
                meshes.append(mesh)
                mesh_id = mesh.id
            walls_np.append(wall_data(w, mt, mesh_id))
        if not walls_np:  # keep a valid (unused) array
            walls_arr = wp.empty(1, dtype=WallData, device=d)
        else:
            walls_arr = wp.array(walls_np, dtype=WallData, device=d)
        f32 = lambda a: wp.array(np.asarray(a, np.float32), dtype=float, device=d)  # noqa: E731
        i32 = lambda a: wp.array(np.asarray(a, np.int32), dtype=wp.int32, device=d)  # noqa: E731
        v3 = lambda a: wp.array(np.asarray(a, np.float32), dtype=wp.vec3, device=d)  # noqa: E731
        r = h["sphere_radius"]
        return Model(
            device=d, clump_capacity=len(h["clump_mass"]), sphere_count=len(r),
            clump_mass=f32(h["clump_mass"]), clump_inertia=v3(h["clump_inertia"]),
            clump_sphere_start=i32(h["clump_sphere_start"]),
            clump_sphere_count=i32(h["clump_sphere_count"]), clump_type=i32(h["clump_type"]),
            sphere_clump=i32(h["sphere_clump"]), sphere_offset=v3(h["sphere_offset"]),
            sphere_radius=f32(r), sphere_material=i32(h["sphere_material"]),
            material_count=len(mt.materials), pair_e_star=f32(pairs["e_star"]),
            pair_g_star=f32(pairs["g_star"]), pair_beta=f32(pairs["beta"]),
            pair_mu_s=f32(pairs["mu_s"]), pair_mu_r=f32(pairs["mu_r"]),
            pair_cohesion=f32(pairs["cohesion"]), walls=walls_arr, wall_count=len(walls_np),
            gravity=wp.vec3(*self.gravity), max_radius=float(r.max()), min_radius=float(r.min()),
            type_names=list(self.type_names), materials=mt, wall_specs=list(self.walls),
            meshes=meshes, host={**h, "pair_restitution": pairs["restitution"]},
        )
