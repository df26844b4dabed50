"""Clump builders: rods (stems), flat rafts (leaves), spheres, and the study's four particle types.

Template frame conventions (SI units, metres):
* rod: axis along x, centred at the origin; the end spheres' outer surfaces at x = ±L/2.
* leaf: a raft of equal spheres in the xy plane (normal z), long axis x, centred at the origin,
  mirror-symmetric in x and y (so the template axes are the principal axes).
* sphere: one sphere at the origin.

Every builder takes a resolution (sphere count or spacing): clump resolution is one of the
effects the gap diagnosis varies, so it is never hidden.

Leaf thickness. The study does not give it; a sweet-potato leaf lamina is a few tenths of a
millimetre. A raft of spheres that thin is not affordable in DEM: the sphere count grows like
A/d^2 (about 1.8/d^2 per unit area at the default spacing: ~5000 spheres for a 2.4 cm^2 leaf at
d = 0.3 mm) and the time step shrinks like d. The default sphere diameter 1.5 mm (the thick end
of the 1.0-1.5 mm range) keeps the broken leaf near 190 spheres and the leaf smallest radius
(0.75 mm) within a factor of 3.3 of the short stem's (2.5 mm), while the raft stays thin against
its planform (1.5 mm against ~14 mm width). The price: the raft is ~4x the volume of a real leaf
piece of the same area, so at the leaf's measured density its mass is ~4x too (the number
fractions in ``fractions.py`` follow the template masses, so mass shares stay right). Expose the
thickness in config and treat it as a gap-diagnosis factor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from warpdem.errors import ConfigError, check_range

DEFAULT_ROD_OVERLAP = 0.5            # centre spacing = d (1 - overlap): ripple depth 0.13 r
DEFAULT_LEAF_THICKNESS = 1.5e-3      # raft sphere diameter [m]; see the module docstring
DEFAULT_LEAF_ASPECT = 1.5            # planform length / width (study gives none; leaf pieces are oblong)
DEFAULT_LEAF_SPACING_RATIO = 0.8     # in-plane centre spacing / sphere diameter (hex grid)
# A hexagonal grid of discs of diameter d leaves holes in the planform when spacing > sqrt(3)/2 d.
HOLE_FREE_SPACING_RATIO = math.sqrt(3.0) / 2.0
PLANFORM_PIXELS_PER_RADIUS = 16      # raster resolution of the covered-area computation
STL_SPACING_RATIOS = (0.8, 1.0, 1.2)  # grid spacing / radius tried when an STL fill aims at a count


@dataclass(frozen=True, eq=False)
class ClumpShape:
    """A clump template: spheres in the template frame and the geometry they approximate.

    name; kind ("rod", "leaf", "sphere", "stl"); centers (n, 3) [m]; radii (n,) [m];
    geometry: what it stands for (rod: length, diameter, spacing; leaf: area, thickness, aspect,
    planform, spacing, covered_area; sphere: diameter); build: the builder's arguments, so that
    a scaled copy can be rebuilt exactly (see ``distributions.scale_shape``).
    """

    name: str
    kind: str
    centers: np.ndarray
    radii: np.ndarray
    geometry: dict = field(default_factory=dict)
    build: dict = field(default_factory=dict)

    def __post_init__(self):
        c = np.array(self.centers, dtype=np.float64).reshape(-1, 3)
        r = np.array(self.radii, dtype=np.float64).reshape(-1)
        if len(c) != len(r) or len(r) == 0:
            raise ConfigError(f"ClumpShape {self.name!r}: {len(c)} centers and {len(r)} radii; allowed: equal, >= 1")
        c.setflags(write=False)
        r.setflags(write=False)
        object.__setattr__(self, "centers", c)
        object.__setattr__(self, "radii", r)

    @property
    def n_spheres(self) -> int:
        return int(len(self.radii))

    @property
    def min_radius(self) -> float:
        return float(self.radii.min())

    @property
    def half_extents(self) -> np.ndarray:
        """(3,) [m] half sizes of the axis-aligned box around the spheres, about the origin."""
        return np.abs(np.concatenate([self.centers - self.radii[:, None],
                                      self.centers + self.radii[:, None]])).max(axis=0)

    def mass_properties(self, density: float, **kwargs):
        """Mass properties of this clump at ``density`` [kg/m^3] (see ``mass.mass_properties``)."""
        from warpdem.shapes.mass import mass_properties
        return mass_properties(self.centers, self.radii, density, **kwargs)


def _positive_int(field_name: str, value, low: int = 1) -> int:
    if isinstance(value, bool) or int(value) != value:
        raise ConfigError(f"{field_name} = {value!r} must be an integer >= {low}")
    check_range(field_name, value, low, None)
    return int(value)


def sphere(diameter: float, *, name: str = "sphere") -> ClumpShape:
    """One sphere of ``diameter`` [m] at the origin."""
    d = check_range("diameter", diameter, 0.0, None, low_open=True)
    return ClumpShape(name=name, kind="sphere", centers=np.zeros((1, 3)), radii=np.array([d / 2]),
                      geometry={"diameter": d}, build={"diameter": d})


def rod(length: float, diameter: float, *, spheres: int | None = None, spacing: float | None = None,
        overlap: float = DEFAULT_ROD_OVERLAP, name: str = "rod") -> ClumpShape:
    """A straight stem: spheres of ``diameter`` [m] along x, envelope length exactly ``length`` [m].

    Centres run from -(L - d)/2 to +(L - d)/2 in equal steps. Resolution, one of:
    ``spheres`` (count), ``spacing`` [m] (largest allowed centre spacing; the actual one is the
    largest that fits a whole number of steps), or ``overlap`` (default; spacing = d (1 - overlap)).
    The spacing must not exceed d, so neighbours touch or overlap (a connected body).
    """
    d = check_range("diameter", diameter, 0.0, None, low_open=True)
    length = check_range("length", length, d, None)
    span = length - d
    if spheres is not None and spacing is not None:
        raise ConfigError(f"rod: give spheres ({spheres!r}) or spacing ({spacing!r}), not both")
    if spheres is not None:
        n = _positive_int("spheres", spheres)
        if n == 1 and span > 1e-12 * length:
            raise ConfigError(f"spheres = 1 cannot span length = {length!r} > diameter = {d!r}; allowed: spheres >= 2")
    else:
        if spacing is None:
            overlap = check_range("overlap", overlap, 0.0, 1.0, high_open=True)
            step = d * (1.0 - overlap)
        else:
            step = check_range("spacing", spacing, 0.0, d, low_open=True)
        n = int(math.ceil(span / step - 1e-9)) + 1
    step_actual = span / (n - 1) if n > 1 else 0.0
    if step_actual > d * (1 + 1e-12):
        raise ConfigError(f"spheres = {n} leaves gaps: spacing {step_actual!r} m > diameter {d!r} m; "
                          f"allowed: spheres >= {int(math.ceil(span / d - 1e-9)) + 1}")
    x = np.linspace(-span / 2, span / 2, n) if n > 1 else np.zeros(1)
    centers = np.column_stack([x, np.zeros(n), np.zeros(n)])
    geometry = {"length": length, "diameter": d, "spacing": step_actual,
                "cylinder_volume": math.pi * d * d / 4 * length}
    return ClumpShape(name=name, kind="rod", centers=centers, radii=np.full(n, d / 2), geometry=geometry,
                      build={"length": length, "diameter": d, "spheres": n})


def _hex_grid(half_x: float, half_y: float, spacing: float) -> np.ndarray:
    """Hexagonal grid points (m, 2) covering [-half_x, half_x] x [-half_y, half_y], rows along x,
    mirror-symmetric about both axes (odd rows shifted by half a spacing)."""
    row = spacing * math.sqrt(3.0) / 2.0
    nj = int(math.ceil(half_y / row)) + 1
    ni = int(math.ceil(half_x / spacing)) + 1
    even = np.arange(-ni, ni + 1) * spacing            # 0, ±s, ±2s, ...
    odd = (np.arange(-ni - 1, ni + 1) + 0.5) * spacing  # ±s/2, ±3s/2, ...
    pts = []
    for j in range(-nj, nj + 1):
        xs = odd if j % 2 else even
        pts.append(np.column_stack([xs, np.full(len(xs), j * row)]))
    return np.concatenate(pts)


def covered_planform_area(xy, radius: float, pixels_per_radius: int = PLANFORM_PIXELS_PER_RADIUS) -> float:
    """Area [m^2] of the union of discs of ``radius`` [m] at ``xy`` (m, 2): the raft's planform.

    Raster with anti-aliased coverage clip(1/2 - s/px, 0, 1) of the signed distance s (px the
    pixel edge); relative error ~ px^2 / (12 r^2), 3e-4 at the default.
    """
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    px = radius / pixels_per_radius
    lo = xy.min(axis=0) - radius - px
    hi = xy.max(axis=0) + radius + px
    counts = np.ceil((hi - lo) / px).astype(np.int64) + 1
    gx = lo[0] + np.arange(counts[0]) * px
    gy = lo[1] + np.arange(counts[1]) * px
    sdf = np.full((counts[0], counts[1]), np.inf)
    reach = radius + px
    for cx, cy in xy:
        a0, a1 = np.searchsorted(gx, [cx - reach, cx + reach])
        b0, b1 = np.searchsorted(gy, [cy - reach, cy + reach])
        dist = np.hypot(gx[a0:a1, None] - cx, gy[None, b0:b1] - cy) - radius
        view = sdf[a0:a1, b0:b1]
        np.minimum(view, dist, out=view)
    return float(np.clip(0.5 - sdf / px, 0.0, 1.0).sum() * px * px)


def leaf(area: float, thickness: float = DEFAULT_LEAF_THICKNESS, *, aspect: float = DEFAULT_LEAF_ASPECT,
         spacing_ratio: float = DEFAULT_LEAF_SPACING_RATIO, planform: str = "ellipse",
         name: str = "leaf") -> ClumpShape:
    """A flat leaf piece: a one-layer raft of spheres of diameter ``thickness`` [m] in the xy plane.

    Planform: an ``ellipse`` (default; semi-axes a = aspect b, pi a b = area) or a ``rectangle``
    (sides in ratio ``aspect``), long axis x. Centres lie on a hexagonal grid of spacing
    ``spacing_ratio`` x thickness; the centres kept are those innermost in the planform (shrunk
    by one sphere radius), added ring by ring (mirror-symmetric groups) until the covered
    planform area (union of the spheres' discs, see ``covered_planform_area``) is as close to
    ``area`` [m^2] as the grid allows (measured within 1.5 % for the
    study's ellipses, 2.3 % for a rectangle, whose corners the discs round off). ``geometry["covered_area"]`` records
    the area achieved. spacing_ratio <= sqrt(3)/2 ≈ 0.866 leaves no holes in the planform;
    up to 1 (touching spheres) is allowed.
    """
    area = check_range("area", area, 0.0, None, low_open=True)
    d = check_range("thickness", thickness, 0.0, None, low_open=True)
    aspect = check_range("aspect", aspect, 1.0, 100.0)
    ratio = check_range("spacing_ratio", spacing_ratio, 0.05, 1.0)
    if planform not in ("ellipse", "rectangle"):
        raise ConfigError(f"planform = {planform!r} is not allowed; allowed: 'ellipse', 'rectangle'")
    r = d / 2
    if planform == "ellipse":
        b = math.sqrt(area / (math.pi * aspect))
    else:
        b = 0.5 * math.sqrt(area / aspect)
    a = aspect * b
    if b <= r:
        raise ConfigError(f"thickness = {d!r} m is too large for area = {area!r} m^2 with aspect = {aspect!r}: "
                          f"the planform half-width {b:.4g} m must exceed the sphere radius {r:.4g} m")
    spacing = ratio * d
    pts = _hex_grid(a + spacing, b + spacing, spacing)
    ai, bi = a - r, b - r
    if planform == "ellipse":
        depth = np.hypot(pts[:, 0] / ai, pts[:, 1] / bi)
    else:
        depth = np.maximum(np.abs(pts[:, 0]) / ai, np.abs(pts[:, 1]) / bi)
    depth = np.round(depth, 9)  # mirror images share a group exactly
    order = np.lexsort((pts[:, 1], pts[:, 0], depth))
    pts, depth = pts[order], depth[order]
    group_ends = np.flatnonzero(np.diff(depth) > 0) + 1
    group_ends = np.append(group_ends, len(depth))

    def area_of(g: int) -> float:
        return covered_planform_area(pts[:group_ends[g]], r)

    # Smallest number of groups whose covered area reaches the target (area is monotone in it).
    lo_g, hi_g = 0, len(group_ends) - 1
    if area_of(hi_g) < area:
        raise ConfigError(f"leaf: candidate grid too small for area = {area!r} (internal); report this")
    while lo_g < hi_g:
        mid = (lo_g + hi_g) // 2
        if area_of(mid) >= area:
            hi_g = mid
        else:
            lo_g = mid + 1
    g = lo_g
    if g > 0 and abs(area_of(g - 1) - area) < abs(area_of(g) - area):
        g -= 1
    xy = pts[:group_ends[g]]
    covered = covered_planform_area(xy, r)
    n = len(xy)
    centers = np.column_stack([xy, np.zeros(n)])
    geometry = {"area": area, "thickness": d, "aspect": aspect, "planform": planform, "spacing": spacing,
                "covered_area": covered, "semi_axes": (a, b)}
    build = {"area": area, "thickness": d, "aspect": aspect, "spacing_ratio": ratio, "planform": planform}
    return ClumpShape(name=name, kind="leaf", centers=centers, radii=np.full(n, r), geometry=geometry,
                      build=build)


@dataclass(frozen=True)
class StudyType:
    """One of the study's particle types (Mu et al. 2021): model geometry, measured sizes, shares.

    Lengths [m], areas [m^2]; cv_* are coefficients of variation (fractions); mass_share is the
    fraction of the seedling mass (without impurities); factory_rate [kg/s] as in the study's
    simulation; material is "stem" or "leaf".
    """

    name: str
    kind: str
    material: str
    mass_share: float
    factory_rate: float
    model_length: float = float("nan")
    model_diameter: float = float("nan")
    measured_length: float = float("nan")
    measured_diameter: float = float("nan")
    cv_length: float = 0.0
    cv_diameter: float = 0.0
    area: float = float("nan")
    cv_area: float = 0.0

    @property
    def size_cvs(self) -> dict:
        """The CVs that define this type's size distribution, by scale-factor name."""
        if self.kind == "rod":
            return {"length": self.cv_length, "diameter": self.cv_diameter}
        return {"area": self.cv_area}


STUDY_TYPES: dict[str, StudyType] = {
    "long_stem": StudyType("long_stem", "rod", "stem", mass_share=0.2032, factory_rate=0.33,
                           model_length=30e-3, model_diameter=7e-3, measured_length=35.73e-3,
                           measured_diameter=6.7e-3, cv_length=0.1006, cv_diameter=0.0677),
    "short_stem": StudyType("short_stem", "rod", "stem", mass_share=0.1810, factory_rate=0.29,
                            model_length=15e-3, model_diameter=5e-3, measured_length=14.56e-3,
                            measured_diameter=4.56e-3, cv_length=0.0835, cv_diameter=0.0372),
    "broken_leaf": StudyType("broken_leaf", "leaf", "leaf", mass_share=0.3824, factory_rate=0.62,
                             area=2.40e-4, cv_area=0.0613),
    "fine_leaf": StudyType("fine_leaf", "leaf", "leaf", mass_share=0.2334, factory_rate=0.38,
                           area=1.5e-4, cv_area=0.0435),
}


def study_shape(name: str, resolution: float = 1.0, *, leaf_thickness: float = DEFAULT_LEAF_THICKNESS,
                leaf_aspect: float = DEFAULT_LEAF_ASPECT, leaf_planform: str = "ellipse") -> ClumpShape:
    """The clump of one of the study's types at its model size.

    name: "long_stem" (30 x 7 mm), "short_stem" (15 x 5 mm), "broken_leaf" (2.40 cm^2),
    "fine_leaf" (1.5 cm^2). resolution: linear sphere density relative to the defaults (1.0:
    rods at 50 % overlap, leaves at spacing 0.8 d; 2.0 halves the spacing). Allowed: rods
    [0.5, 20] (spacing <= d), leaves [0.8, 10] (spacing <= d).
    """
    if name not in STUDY_TYPES:
        raise ConfigError(f"study type = {name!r} is unknown; allowed: {', '.join(STUDY_TYPES)}")
    t = STUDY_TYPES[name]
    if t.kind == "rod":
        res = check_range("resolution", resolution, 0.5, 20.0)
        return rod(t.model_length, t.model_diameter, spacing=t.model_diameter * (1 - DEFAULT_ROD_OVERLAP) / res,
                   name=name)
    res = check_range("resolution", resolution, DEFAULT_LEAF_SPACING_RATIO, 10.0)
    return leaf(t.area, leaf_thickness, aspect=leaf_aspect, spacing_ratio=DEFAULT_LEAF_SPACING_RATIO / res,
                planform=leaf_planform, name=name)


# --------------------------------------------------------------------------------------------
# Filling a closed triangle mesh (STL) with spheres


def _winding_numbers(points: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Generalised winding number (m,) of closed mesh ``tri`` (t, 3, 3) at ``points`` (m, 3):
    ~1 inside, ~0 outside (solid angles by Van Oosterom & Strackee 1983)."""
    a = tri[None, :, 0, :] - points[:, None, :]
    b = tri[None, :, 1, :] - points[:, None, :]
    c = tri[None, :, 2, :] - points[:, None, :]
    la, lb, lc = (np.linalg.norm(v, axis=-1) for v in (a, b, c))
    det = np.einsum("ptk,ptk->pt", a, np.cross(b, c))
    den = (la * lb * lc + np.einsum("ptk,ptk->pt", a, b) * lc + np.einsum("ptk,ptk->pt", b, c) * la
           + np.einsum("ptk,ptk->pt", c, a) * lb)
    return (2.0 * np.arctan2(det, den)).sum(axis=1) / (4.0 * math.pi)


def _segment_distance(p, a, b):
    ab = b - a
    t = np.clip(np.einsum("ptk,ptk->pt", p - a, ab) / np.maximum(np.einsum("ptk,ptk->pt", ab, ab), 1e-300), 0, 1)
    return np.linalg.norm(p - (a + t[..., None] * ab), axis=-1)


def _surface_distance(points: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Unsigned distance (m,) from ``points`` (m, 3) to the triangles ``tri`` (t, 3, 3)."""
    p = points[:, None, :]
    a, b, c = (np.broadcast_to(tri[None, :, i, :], (len(points), len(tri), 3)) for i in range(3))
    n = np.cross(b - a, c - a)
    n = n / np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-300)
    h = np.einsum("ptk,ptk->pt", p - a, n)
    q = p - h[..., None] * n  # projection on the plane; inside iff on the inner side of all edges
    inside = np.ones(h.shape, dtype=bool)
    for u, v in ((a, b), (b, c), (c, a)):
        inside &= np.einsum("ptk,ptk->pt", np.cross(v - u, q - u), n) >= 0
    edge = np.minimum(np.minimum(_segment_distance(p, a, b), _segment_distance(p, b, c)),
                      _segment_distance(p, c, a))
    return np.where(inside, np.abs(h), edge).min(axis=1)


def load_closed_stl(path, scale: float = 1.0, *, field: str = "path") -> np.ndarray:
    """Triangles (t, 3, 3) [m] of a closed STL surface (ASCII or binary), times ``scale``.
    Closed: every edge (vertices merged at 1e-9 of the mesh size) belongs to exactly two
    triangles. ``field`` names the config field in error messages."""
    from stl import mesh as stl_mesh

    from warpdem.fileio import check_input_file

    path = check_input_file(field, path, suffixes=(".stl",))
    scale = check_range("scale", scale, 0.0, None, low_open=True)
    try:
        m = stl_mesh.Mesh.from_file(str(path))
    except (OSError, ValueError, AssertionError, RuntimeError, IndexError) as exc:
        raise ConfigError(f"{field} = {str(path)!r} is not a readable STL file: {exc}") from None
    tri = np.asarray(m.vectors, dtype=np.float64) * scale
    if len(tri) < 4 or not np.isfinite(tri).all():
        raise ConfigError(f"{field} = {str(path)!r} has {len(tri)} triangles (or non-finite vertices); "
                          f"allowed: a closed mesh (>= 4 finite triangles)")
    size = float(np.ptp(tri.reshape(-1, 3), axis=0).max())
    keys = np.round(tri.reshape(-1, 3) / (1e-9 * size)).astype(np.int64)
    _, vid = np.unique(keys, axis=0, return_inverse=True)
    vid = vid.reshape(-1, 3)
    edges = np.sort(np.concatenate([vid[:, [0, 1]], vid[:, [1, 2]], vid[:, [2, 0]]]), axis=1)
    _, edge_count = np.unique(edges, axis=0, return_counts=True)
    if np.any(edge_count != 2):
        raise ConfigError(f"{field} = {str(path)!r} is not a closed surface: {int(np.sum(edge_count != 2))} edges "
                          f"do not belong to exactly two triangles")
    return tri


def _grid_axes(tri: np.ndarray, r: float, step: float) -> list[np.ndarray]:
    lo = tri.reshape(-1, 3).min(axis=0)
    hi = tri.reshape(-1, 3).max(axis=0)
    mid = 0.5 * (lo + hi)
    axes = []
    for k in range(3):
        half = int(math.floor((0.5 * (hi[k] - lo[k]) - r) / step + 1e-9))
        axes.append(mid[k] + np.arange(-half, half + 1) * step if half >= 0 else np.array([]))
    return axes


def _fill_mesh(tri: np.ndarray, r: float, step: float, max_points: int, what: str) -> np.ndarray:
    """Centres (n, 3) on a cubic grid of ``step`` centred on the bounding box, inside the mesh
    and at least ``r`` from its surface (n may be 0)."""
    axes = _grid_axes(tri, r, step)
    n_grid = int(np.prod([len(ax) for ax in axes]))
    if n_grid == 0:
        return np.zeros((0, 3))
    if n_grid > max_points:
        raise ConfigError(f"spacing = {step!r} m gives {n_grid} candidate centres in {what}; allowed: at most "
                          f"{max_points} (increase spacing or sphere_radius)")
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    keep = np.zeros(len(grid), dtype=bool)
    chunk = max(1, 2_000_000 // len(tri))
    for i in range(0, len(grid), chunk):
        pts = grid[i:i + chunk]
        inside = _winding_numbers(pts, tri) > 0.5
        if inside.any():
            ok = _surface_distance(pts[inside], tri) >= r * (1 - 1e-9)
            idx = np.flatnonzero(inside)[ok]
            keep[i + idx] = True
    return grid[keep]


def _stl_shape(path, tri, centers, r, step, scale, name, target=None) -> ClumpShape:
    from warpdem.shapes.mass import mesh_moments

    vol, centroid, second = mesh_moments(tri)
    lo, hi = tri.reshape(-1, 3).min(axis=0), tri.reshape(-1, 3).max(axis=0)
    geometry = {"mesh_volume": vol, "mesh_centroid": centroid, "mesh_second_moment": second,
                "bounding_box": (lo, hi), "spacing": step, "source": str(path), "triangles": len(tri)}
    build = {"path": str(path), "sphere_radius": r, "spacing": step, "scale": scale}
    if target is not None:
        build["spheres"] = int(target)
    return ClumpShape(name=name or str(path), kind="stl", centers=centers, radii=np.full(len(centers), r),
                      geometry=geometry, build=build)


def from_stl(path, sphere_radius: float | None = None, *, spacing: float | None = None, scale: float = 1.0,
             name: str | None = None, max_points: int = 200_000, spheres: int | None = None) -> ClumpShape:
    """Fill a closed STL surface with equal spheres of ``sphere_radius`` [m], or of the radius
    whose fill comes closest to ``spheres`` spheres (give one of the two).

    Candidate centres lie on a cubic grid of ``spacing`` [m] (default: the radius, so neighbours
    overlap by half a diameter) centred on the mesh's bounding box; a centre is kept when it is
    inside the mesh (winding number > 1/2) and at least one radius from the surface, so every
    sphere lies inside the mesh and the envelope touches its faces. ``scale`` converts the file's
    units to metres (1e-3 for a file in mm). The template frame is the file's frame (times
    scale). geometry records the mesh's volume, centroid and second moment about the centroid
    (``mass.mesh_moments``), from which a model takes the clump's mass properties, and its
    bounding box. With ``spheres`` the radius (and spacing / radius among STL_SPACING_RATIOS) is
    searched; the count is not monotone in the radius, so the closest count found is kept
    (``shape.n_spheres``). Cost ~
    candidates x triangles: meant for coarse particle meshes (hundreds of triangles).
    """
    if (sphere_radius is None) == (spheres is None):
        raise ConfigError(f"from_stl({str(path)!r}): give exactly one of sphere_radius and spheres")
    tri = load_closed_stl(path, scale)
    if spheres is not None:
        target = _positive_int("spheres", spheres)
        if spacing is not None:
            raise ConfigError("spacing applies only with sphere_radius (with spheres it is searched)")
        return _stl_for_count(path, tri, target, scale, name, max_points)
    r = check_range("sphere_radius", sphere_radius, 0.0, None, low_open=True)
    step = r if spacing is None else check_range("spacing", spacing, 0.0, 2.0 * r, low_open=True)
    if any(len(ax) == 0 for ax in _grid_axes(tri, r, step)):
        lo, hi = tri.reshape(-1, 3).min(axis=0), tri.reshape(-1, 3).max(axis=0)
        raise ConfigError(f"sphere_radius = {r!r} m does not fit inside {str(path)!r} (bounding box "
                          f"{(hi - lo).tolist()} m)")
    centers = _fill_mesh(tri, r, step, max_points, str(path))
    if len(centers) == 0:
        raise ConfigError(f"sphere_radius = {r!r} m: no sphere fits inside {str(path)!r}; allowed: a smaller radius")
    return _stl_shape(path, tri, centers, r, step, scale, name)


def _stl_for_count(path, tri, target: int, scale: float, name, max_points: int) -> ClumpShape:
    from warpdem.shapes.mass import mesh_moments

    vol = mesh_moments(tri)[0]
    lo, hi = tri.reshape(-1, 3).min(axis=0), tri.reshape(-1, 3).max(axis=0)
    r_max = 0.5 * float((hi - lo).min())
    # the fill's spheres sit on a grid of step ~r inside the mesh: about vol / r^3 of them
    r0 = min((vol / target) ** (1.0 / 3.0), r_max)
    r_lo = r0 / 3.0
    while int(np.prod([len(ax) for ax in _grid_axes(tri, r_lo, STL_SPACING_RATIOS[0] * r_lo)])) > max_points:
        r_lo *= 1.1
    best = None
    # the count jumps as the grid's planes cross the mesh's faces: three spacings fill the gaps
    for ratio in STL_SPACING_RATIOS:
        for r in np.geomspace(r_lo, r_max, 32):
            step = ratio * float(r)
            c = _fill_mesh(tri, float(r), step, max_points, str(path))
            key = (abs(len(c) - target), -float(r), abs(ratio - 1.0))
            if len(c) > 0 and (best is None or key < best[0]):
                best = (key, float(r), step, c)
    if best is None:
        raise ConfigError(f"spheres = {target}: no sphere fits inside {str(path)!r}")
    _, r, step, centers = best
    return _stl_shape(path, tri, centers, r, step, scale, name, target=target)
