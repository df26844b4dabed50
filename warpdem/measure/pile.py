"""Angle of repose and shape of a pile from particle data.

Input: sphere centres (n,3) in m with z up, the base plane at z = z0, sphere radii (n,) in m,
optionally masses (n,) in kg (default: proportional to r^3) and type labels (n,). For clumps,
pass the member spheres (with each sphere's share of the clump mass) so the surface is right.

Method (each step's parameters in brackets):

1. Pile axis [axis]: the mass-weighted centre of the particles in xy ("mass"), the xy of the
   top of the pile ("apex": mass-weighted xy of the particles whose top lies within the upper
   `apex_fraction` of the pile height), or a given (x, y). Radius r and azimuth phi of each
   particle are taken about this vertical axis.
2. Pile height H: the highest particle surface point above z0, max(z + R) - z0.
3. Surface profile per azimuthal sector [n_sectors, sector_shape, sector_width, profile,
   bin_width]: n_sectors directions equally spaced in azimuth. With sector_shape="strip"
   (default) a sector holds the particles within sector_width / 2 (default 4 median diameters)
   of the vertical half-plane through the axis in that direction, like a slice photographed side
   on; with "wedge" it is the classic angular wedge of 2 pi / n_sectors. Strips are preferred: a
   wedge narrows toward the apex, so its upper bins hold fewer surface particles, their outermost
   one lies deeper (extreme-value statistics of the roughness) and the slope is biased low by a
   few tenths of a degree; a strip keeps the candidates per bin the same along the slope.
   With profile="height_bins" (default) the heights 0..H are split into bins of bin_width
   (default the median diameter) and in each (sector, bin) the outermost particle gives the
   surface point (r_i + R_i, z_i - z0): the "outermost particles" of the lab's silhouette; r is
   always the true radial distance from the axis. With profile="radial_bins" the radii are binned
   and the highest particle surface in each (sector, bin) gives (r_i, z_i + R_i - z0). Both
   points sit about one particle radius off the true surface, by nearly the same amount along
   the slope, so the slope is unaffected.
4. Line fit [fit_range, fit, min_points]: in each sector the surface points with height between
   fit_range[0] H and fit_range[1] H (default 0.2-0.8: away from the rounded top and the toe)
   are fitted with a straight line z(r): total least squares by default (the roughness scatters
   points in both r and z, which biases an ordinary regression of z on r towards flatter lines),
   or fit="ols". Sector angle = atan(|dz/dr|); sectors with fewer than min_points points are NaN.
   The result's angle is the mean +- sd over the valid sectors.
5. Base radius [base_mass_fraction]: the radius about the axis enclosing that fraction of the
   mass (default 0.99, by particle centres). toe_radius_fit: where each sector's line meets z0.
6. Height profile h(r) [profile_bin_width]: in radial bins, the highest particle surface per
   sector (0 where a sector has none), averaged over sectors; with its sd over sectors.
   `profile_heights` reads it at fixed fractions of the base radius, as scalar observables
   (pile_height_r25, pile_height_r50, pile_height_r75).
7. Segregation [toe_fraction, core_fraction]: mass fraction of each type among particles with
   r >= toe_fraction * base_radius (the toe) and r <= core_fraction * base_radius (the core).

`PileMeasurement.sector_lines` holds each sector's fitted segment in world coordinates
(n_sectors, 2, 3), so a viewer can draw them. `synthetic_cone_pile` builds a pile of known
angle for tests.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from warpdem.errors import ConfigError, check_range


def _jsonable(x):
    if isinstance(x, np.ndarray):
        return [_jsonable(v) for v in x.tolist()] if x.ndim else _jsonable(x.item())
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (float, np.floating)):
        return None if not math.isfinite(float(x)) else float(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    return x


@dataclass(frozen=True)
class PileMeasurement:
    """Result of `measure_pile`. Lengths in m, angles in degrees, azimuths in rad; z measured
    from the base plane. Arrays over sectors have shape (n_sectors,), NaN where a sector had
    fewer than min_points surface points in the fit range."""

    angle_deg: float                 # mean over valid sectors
    angle_sd_deg: float              # sd (ddof=1) over valid sectors; NaN with < 2 valid
    n_valid_sectors: int
    height: float                    # H
    base_radius: float               # radius enclosing base_mass_fraction of the mass
    axis_xy: np.ndarray              # (2,)
    z0: float
    sector_phi: np.ndarray           # (n_sectors,) sector mid-azimuths
    sector_angle_deg: np.ndarray     # (n_sectors,)
    sector_slope: np.ndarray         # dz/dr of the fitted line
    sector_intercept: np.ndarray     # z at r = 0 of the fitted line
    sector_n_points: np.ndarray      # surface points used per sector
    sector_lines: np.ndarray         # (n_sectors, 2, 3) fitted segment endpoints, world coordinates
    toe_radius_fit: np.ndarray       # (n_sectors,) r where each fitted line meets z0
    surface_points: list             # per sector: (k, 2) array of (r, z) surface points (all heights)
    profile_r: np.ndarray            # (n_bins,) radial bin centres
    profile_h: np.ndarray            # (n_bins,) azimuthally averaged surface height
    profile_h_sd: np.ndarray         # (n_bins,) its sd over sectors
    toe_type_fraction: dict          # type -> mass fraction among toe particles
    core_type_fraction: dict         # type -> mass fraction among core particles
    n_particles: int
    total_mass: float
    params: dict = field(default_factory=dict)

    def to_dict(self, arrays: bool = True) -> dict:
        """JSON-ready dict (NaN -> None). arrays=False leaves out profiles and surface points."""
        d = {
            "angle_of_repose_deg": self.angle_deg, "angle_sd_deg": self.angle_sd_deg,
            "n_valid_sectors": self.n_valid_sectors, "pile_height_m": self.height,
            "base_radius_m": self.base_radius, "axis_xy_m": self.axis_xy, "z0_m": self.z0,
            "sector_phi_rad": self.sector_phi, "sector_angle_deg": self.sector_angle_deg,
            "sector_slope": self.sector_slope, "sector_intercept_m": self.sector_intercept,
            "sector_n_points": self.sector_n_points, "sector_lines_m": self.sector_lines,
            "toe_radius_fit_m": self.toe_radius_fit,
            "toe_type_fraction": self.toe_type_fraction, "core_type_fraction": self.core_type_fraction,
            "n_particles": self.n_particles, "total_mass_kg": self.total_mass, "params": self.params,
        }
        if arrays:
            d.update({"profile_r_m": self.profile_r, "profile_h_m": self.profile_h,
                      "profile_h_sd_m": self.profile_h_sd,
                      "surface_points_m": [p for p in self.surface_points]})
        return _jsonable(d)


def _line_fit(r: np.ndarray, z: np.ndarray, method: str) -> tuple[float, float]:
    """(slope dz/dr, intercept) of a line through points (r, z)."""
    if method == "ols":
        slope, intercept = np.polyfit(r, z, 1)
        return float(slope), float(intercept)
    rm, zm = r.mean(), z.mean()
    cov = np.cov(np.vstack([r - rm, z - zm]))
    w, v = np.linalg.eigh(cov)
    dr, dz = v[:, np.argmax(w)]
    if abs(dr) < 1e-300:
        return float("inf"), float("nan")
    slope = dz / dr
    return float(slope), float(zm - slope * rm)


def _argmax_per_key(key: np.ndarray, value: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each distinct key, the index of the element with the largest value."""
    order = np.lexsort((value, key))
    ks = key[order]
    last = np.r_[ks[1:] != ks[:-1], True]
    return ks[last], order[last]


def _weighted_quantile(x: np.ndarray, w: np.ndarray, q: float) -> float:
    order = np.argsort(x)
    cw = np.cumsum(w[order])
    i = int(np.searchsorted(cw, q * cw[-1], side="left"))
    return float(x[order][min(i, x.size - 1)])


def measure_pile(centres, radii, masses=None, types=None, *, z0: float = 0.0, axis="mass",
                 n_sectors: int = 16, sector_shape: str = "strip", sector_width: float | None = None,
                 profile: str = "height_bins", bin_width: float | None = None,
                 fit_range: tuple[float, float] = (0.2, 0.8), fit: str = "tls", min_points: int = 4,
                 base_mass_fraction: float = 0.99, apex_fraction: float = 0.05,
                 profile_bin_width: float | None = None, toe_fraction: float = 0.75,
                 core_fraction: float = 0.5) -> PileMeasurement:
    """Angle of repose, height, base radius, h(r) and toe/core composition of a pile.

    centres (n,3) m, z up; radii (n,) or scalar m; masses (n,) kg or None (∝ r^3); types (n,)
    labels or None. z0: base plane height (m); particles entirely below it (z + R < z0, e.g.
    fallen off the plate) are left out. bin_width / profile_bin_width default to the median
    particle diameter. See the module docstring for the method and every parameter.
    """
    c = np.asarray(centres, dtype=np.float64)
    if c.ndim != 2 or c.shape[1] != 3 or c.shape[0] == 0:
        raise ConfigError(f"centres has shape {c.shape}, expected (n, 3) with n >= 1")
    n_all = c.shape[0]
    rad = np.broadcast_to(np.asarray(radii, dtype=np.float64), (n_all,)).copy()
    if not np.isfinite(c).all():
        raise ConfigError(f"centres[{int(np.argwhere(~np.isfinite(c))[0, 0])}] is not finite")
    if not (np.isfinite(rad).all() and (rad > 0).all()):
        raise ConfigError(f"radii[{int(np.flatnonzero(~(rad > 0) | ~np.isfinite(rad))[0])}] must be > 0")
    if masses is None:
        m = rad ** 3
    else:
        m = np.asarray(masses, dtype=np.float64).ravel()
        if m.size != n_all:
            raise ConfigError(f"masses has {m.size} entries, centres has {n_all}")
        if not (np.isfinite(m).all() and (m >= 0).all()):
            raise ConfigError("masses must be finite and >= 0")
    labels = None
    if types is not None:
        labels = np.asarray(types)
        if labels.shape != (n_all,):
            raise ConfigError(f"types has shape {labels.shape}, expected ({n_all},)")
    n_sectors = int(check_range("n_sectors", n_sectors, 1, 3600))
    if profile not in ("height_bins", "radial_bins"):
        raise ConfigError(f"profile = {profile!r} is not one of ['height_bins', 'radial_bins']")
    if fit not in ("tls", "ols"):
        raise ConfigError(f"fit = {fit!r} is not one of ['tls', 'ols']")
    lo, hi = (check_range("fit_range[0]", fit_range[0], 0.0, 1.0), check_range("fit_range[1]", fit_range[1], 0.0, 1.0))
    if not lo < hi:
        raise ConfigError(f"fit_range = {tuple(fit_range)!r}: need fit_range[0] < fit_range[1]")
    min_points = int(check_range("min_points", min_points, 2, None))
    check_range("base_mass_fraction", base_mass_fraction, 0.0, 1.0, low_open=True)
    check_range("apex_fraction", apex_fraction, 0.0, 1.0, low_open=True)
    check_range("toe_fraction", toe_fraction, 0.0, None)
    check_range("core_fraction", core_fraction, 0.0, None, low_open=True)

    keep = c[:, 2] + rad >= z0
    c, rad, m = c[keep], rad[keep], m[keep]
    if labels is not None:
        labels = labels[keep]
    if c.shape[0] == 0 or m.sum() <= 0:
        raise ConfigError(f"no particle mass above the base plane z0 = {z0!r}")
    zc = c[:, 2] - z0
    top = zc + rad
    height = float(top.max())
    d_med = 2.0 * float(np.median(rad))
    bw = d_med if bin_width is None else check_range("bin_width", bin_width, 0.0, None, low_open=True)
    pbw = d_med if profile_bin_width is None else check_range("profile_bin_width", profile_bin_width, 0.0,
                                                              None, low_open=True)

    if sector_shape not in ("strip", "wedge"):
        raise ConfigError(f"sector_shape = {sector_shape!r} is not one of ['strip', 'wedge']")
    sw = None
    if sector_shape == "strip":
        sw = (4.0 * d_med if sector_width is None
              else check_range("sector_width", sector_width, 0.0, None, low_open=True))

    if isinstance(axis, str):
        if axis == "mass":
            axis_xy = np.average(c[:, :2], axis=0, weights=m)
        elif axis == "apex":
            near_top = top >= (1.0 - apex_fraction) * height
            axis_xy = np.average(c[near_top, :2], axis=0, weights=m[near_top] + 1e-300)
        else:
            raise ConfigError(f"axis = {axis!r} is not one of ['mass', 'apex'] or an (x, y) pair")
    else:
        axis_xy = np.asarray(axis, dtype=np.float64).ravel()
        if axis_xy.shape != (2,) or not np.isfinite(axis_xy).all():
            raise ConfigError(f"axis = {axis!r}: expected 'mass', 'apex' or a finite (x, y) pair")
    dx, dy = c[:, 0] - axis_xy[0], c[:, 1] - axis_xy[1]
    r = np.hypot(dx, dy)
    phi = np.mod(np.arctan2(dy, dx), 2.0 * np.pi)
    sector = np.minimum((phi * n_sectors / (2.0 * np.pi)).astype(np.int64), n_sectors - 1)
    sector_phi = (np.arange(n_sectors) + 0.5) * 2.0 * np.pi / n_sectors

    # surface points per sector
    if profile == "height_bins":
        kbin = np.floor(zc / bw).astype(np.int64)
        value, pr, pz = r + rad, r + rad, zc
    else:
        kbin = np.floor(r / bw).astype(np.int64)
        value, pr, pz = top, r, top
    dphi = np.mod(phi[None, :] - sector_phi[:, None] + np.pi, 2.0 * np.pi) - np.pi   # (n_sectors, n)

    slopes = np.full(n_sectors, np.nan)
    intercepts = np.full(n_sectors, np.nan)
    npts = np.zeros(n_sectors, dtype=np.int64)
    lines = np.full((n_sectors, 2, 3), np.nan)
    surface = []
    z_lo, z_hi = lo * height, hi * height
    for s in range(n_sectors):
        if sw is None:
            member = np.flatnonzero(sector == s)
        else:
            member = np.flatnonzero((np.abs(r * np.sin(dphi[s])) <= 0.5 * sw) & (np.cos(dphi[s]) > 0.0))
        if member.size == 0:
            surface.append(np.zeros((0, 2)))
            continue
        _, win = _argmax_per_key(kbin[member], value[member])
        idx = member[win]
        pts = np.column_stack([pr[idx], pz[idx]])
        surface.append(pts[np.argsort(pts[:, 1])])
        sel = (pts[:, 1] >= z_lo) & (pts[:, 1] <= z_hi)
        npts[s] = int(sel.sum())
        if npts[s] < min_points:
            continue
        slope, icpt = _line_fit(pts[sel, 0], pts[sel, 1], fit)
        if not (np.isfinite(slope) and slope != 0.0):
            continue
        slopes[s], intercepts[s] = slope, icpt
        for j, zz in enumerate((z_lo, z_hi)):
            rr = (zz - icpt) / slope
            lines[s, j] = (axis_xy[0] + rr * math.cos(sector_phi[s]), axis_xy[1] + rr * math.sin(sector_phi[s]),
                           z0 + zz)
    angles = np.degrees(np.arctan(np.abs(slopes)))
    valid = np.isfinite(angles)
    if not valid.any():
        raise ConfigError(f"no sector has >= min_points = {min_points} surface points between "
                          f"{lo} H and {hi} H (H = {height:.4g} m): pile too small for bin_width = {bw:.4g} m "
                          f"and n_sectors = {n_sectors}")
    toe_fit = np.where(valid, -intercepts / slopes, np.nan)

    # azimuthally averaged height profile
    rbin = np.floor(r / pbw).astype(np.int64)
    n_r = int(rbin.max()) + 1
    keys_h, win_h = _argmax_per_key(sector * n_r + rbin, top)
    grid = np.zeros((n_sectors, n_r))
    grid[keys_h // n_r, keys_h % n_r] = top[win_h]
    profile_r = (np.arange(n_r) + 0.5) * pbw
    profile_h = grid.mean(axis=0)
    profile_h_sd = grid.std(axis=0, ddof=1) if n_sectors > 1 else np.zeros(n_r)

    base_radius = _weighted_quantile(r, m, base_mass_fraction)
    toe_frac, core_frac = {}, {}
    if labels is not None:
        for name, mask, out in (("toe", r >= toe_fraction * base_radius, toe_frac),
                                ("core", r <= core_fraction * base_radius, core_frac)):
            total = m[mask].sum()
            for t in np.unique(labels):
                out[str(t)] = float(m[mask & (labels == t)].sum() / total) if total > 0 else float("nan")

    va = angles[valid]
    return PileMeasurement(
        angle_deg=float(va.mean()), angle_sd_deg=float(va.std(ddof=1)) if va.size > 1 else float("nan"),
        n_valid_sectors=int(valid.sum()), height=height, base_radius=base_radius, axis_xy=axis_xy,
        z0=float(z0), sector_phi=sector_phi, sector_angle_deg=angles, sector_slope=slopes,
        sector_intercept=intercepts, sector_n_points=npts, sector_lines=lines, toe_radius_fit=toe_fit,
        surface_points=surface, profile_r=profile_r, profile_h=profile_h, profile_h_sd=profile_h_sd,
        toe_type_fraction=toe_frac, core_type_fraction=core_frac, n_particles=int(c.shape[0]),
        total_mass=float(m.sum()),
        params={"axis": axis if isinstance(axis, str) else list(map(float, axis_xy)), "n_sectors": n_sectors,
                "sector_shape": sector_shape, "sector_width": sw, "profile": profile, "bin_width": bw, "fit_range": [lo, hi], "fit": fit, "min_points": min_points,
                "base_mass_fraction": float(base_mass_fraction), "apex_fraction": float(apex_fraction),
                "profile_bin_width": pbw, "toe_fraction": float(toe_fraction),
                "core_fraction": float(core_fraction)})


#: observables a pile measurement gives, under the cylinder-lift experiment's names
PILE_OBSERVABLES = ("angle_of_repose", "angle_of_repose_sd", "pile_height", "base_radius")

#: the radii, as fractions of the pile's base radius, where the height profile h(r) is read as
#: scalar observables (PROFILE_OBSERVABLES: pile_height_r25 is h at r = 0.25 base_radius, in m)
PROFILE_FRACTIONS = (0.25, 0.5, 0.75)
PROFILE_OBSERVABLES = tuple(f"pile_height_r{round(100 * f):02d}" for f in PROFILE_FRACTIONS)


def profile_heights(pile: PileMeasurement, fractions=PROFILE_FRACTIONS) -> dict:
    """The height profile read at fixed radii: {"pile_height_rNN": h [m]} at r = NN/100 of the
    pile's base radius, h linearly interpolated between the profile's radial bin centres (the
    first bin's height inside its centre). NaN where the profile is empty or the base radius is
    not a positive number."""
    out = {}
    r, h = np.asarray(pile.profile_r, np.float64), np.asarray(pile.profile_h, np.float64)
    usable = r.size > 0 and math.isfinite(pile.base_radius) and pile.base_radius > 0
    for f in fractions:
        f = check_range("profile fraction", f, 0.0, 1.0)
        out[f"pile_height_r{round(100 * f):02d}"] = (float(np.interp(f * pile.base_radius, r, h)) if usable
                                                     else float("nan"))
    return out


def measure_pile_robust(centres, radii, masses=None, types=None, *, z0: float = 0.0,
                        measure: dict | None = None) -> tuple[PileMeasurement, dict | None]:
    """`measure_pile` with the cylinder-lift experiment's fallback for flat piles.

    measure: keyword arguments of measure_pile. A flat pile (a few particle diameters high) has
    too few surface points per sector at the default bin width: then the bins and the sectors
    (down to 4) are halved, up to three times. Returns (measurement, fallback), fallback None or
    {"reason": the first error, "params": the parameters that measured}.
    """
    params = dict(measure or {})
    try:
        return measure_pile(centres, radii, masses, types, z0=z0, **params), None
    except ConfigError as err:
        if "pile too small" not in str(err):
            raise
        first_error = str(err)
    d_med = float(np.median(2 * np.broadcast_to(np.asarray(radii, np.float64), (len(centres),))))
    for level in (1, 2, 3):
        params["n_sectors"] = max(4, int((measure or {}).get("n_sectors", 16)) >> level)
        params["bin_width"] = d_med / 2 ** level
        fallback = {"reason": first_error, "params": dict(params)}
        try:
            return measure_pile(centres, radii, masses, types, z0=z0, **params), fallback
        except ConfigError as err:
            if "pile too small" not in str(err) or level == 3:
                raise


def pile_observables(pile: PileMeasurement, type_names=()) -> dict:
    """The cylinder-lift experiment's pile observables: angle_of_repose [deg],
    angle_of_repose_sd [deg], pile_height [m], base_radius [m], the profile heights
    pile_height_r25, _r50, _r75 [m] (`profile_heights`), and toe_fraction_<type> /
    core_fraction_<type> for each of type_names (in that order) the pile has."""
    obs = {"angle_of_repose": pile.angle_deg, "angle_of_repose_sd": pile.angle_sd_deg,
           "pile_height": pile.height, "base_radius": pile.base_radius, **profile_heights(pile)}
    for tname in type_names:
        if tname in pile.toe_type_fraction:
            obs[f"toe_fraction_{tname}"] = pile.toe_type_fraction[tname]
            obs[f"core_fraction_{tname}"] = pile.core_type_fraction.get(tname, float("nan"))
    return obs


def carried_clumps(clump_position, active, radius: float, rim_z: float, axis_xy=(0.0, 0.0)) -> np.ndarray:
    """(nc,) bool: active clumps whose centre is inside a raised cylinder of `radius` about the
    vertical axis through axis_xy, above its rim at rim_z: in the lab those leave with the tube."""
    x = np.asarray(clump_position, dtype=np.float64)
    inside = (np.hypot(x[:, 0] - axis_xy[0], x[:, 1] - axis_xy[1]) < radius) & (x[:, 2] > rim_z)
    return (np.asarray(active) == 1) & inside


def synthetic_cone_pile(angle_deg: float, height: float, radius: float, *, radius_cv: float = 0.1,
                        angle2_deg: float | None = None, top_height: float | None = None,
                        roughness: float = 0.3, packing: float = 0.55, seed: int = 0):
    """A pile of spheres of known angle, for testing the measurement.

    Ideal surface: r_s(z, phi) = (height - z) / tan(theta(phi)), theta = angle_deg where
    cos(phi) >= 0 and angle2_deg (default angle_deg) elsewhere; truncated flat at top_height if
    given (a frustum). Spheres: radii ~ normal(radius, radius_cv * radius), clipped to +-3 sd.
    A skin layer with one sphere per (2 radius)^2 of surface rests against the slope (centre one
    radius inside it along the normal, plus normal noise of sd roughness * radius), and the volume
    is filled with random centres to the given packing fraction (spheres wholly inside the cone,
    overlaps allowed: only the surface matters for the angle). Returns (centres (n,3), radii (n,)).
    """
    rng = np.random.default_rng(seed)
    th1 = math.radians(angle_deg)
    th2 = math.radians(angle_deg if angle2_deg is None else angle2_deg)
    zt = height if top_height is None else float(top_height)
    r_base = height / math.tan(min(th1, th2))

    def theta(phi):
        return np.where(np.cos(phi) >= 0.0, th1, th2)

    def draw_radii(k):
        return radius * np.clip(1.0 + radius_cv * rng.standard_normal(k), 1 - 3 * radius_cv, 1 + 3 * radius_cv)

    # skin: uniform over the lateral surface. With r_s = (height - z) / tan(theta) the area element
    # is dA = r_s dphi dz / sin(theta) = (height - z) cos(theta) / sin(theta)^2 dz dphi: sample z with
    # density ∝ (height - z) on [0, zt] and accept phi with probability ∝ cos(theta) / sin(theta)^2
    area = sum(0.5 * math.pi * (height + (height - zt)) / math.tan(t) * zt / math.sin(t) for t in (th1, th2))
    n_skin = int(area / (2 * radius) ** 2)
    phi = rng.uniform(0, 2 * np.pi, 4 * n_skin)
    u = rng.uniform(0, 1, 4 * n_skin)
    z = height - height * np.sqrt(1 - u * (1 - ((height - zt) / height) ** 2))

    def weight(t):
        return np.cos(t) / np.sin(t) ** 2

    acc = rng.uniform(0, 1, phi.size) < weight(theta(phi)) / max(weight(th1), weight(th2))
    phi, z = phi[acc][:n_skin], z[acc][:n_skin]
    th = theta(phi)
    rs = (height - z) / np.tan(th)
    rad_skin = draw_radii(phi.size)
    depth = rad_skin * (1.0 + roughness * rng.standard_normal(phi.size))
    # inward normal of the slope in the (r, z) plane is (-sin th, -cos th)
    r_c = rs - depth * np.sin(th)
    z_c = z - depth * np.cos(th)
    ok = (z_c >= rad_skin) & (r_c >= 0) & (z_c + rad_skin <= zt + roughness * radius * 3)
    skin = (r_c[ok], phi[ok], z_c[ok], rad_skin[ok])

    # interior fill
    vol = sum(math.pi / 3 * ((height / math.tan(t)) ** 2 * height - ((height - zt) / math.tan(t)) ** 2
                             * (height - zt)) / 2 for t in (th1, th2))
    n_fill = int(packing * vol / (4 / 3 * math.pi * radius ** 3))
    k = 3 * n_fill
    rr = r_base * np.sqrt(rng.uniform(0, 1, k))
    pp = rng.uniform(0, 2 * np.pi, k)
    zz = rng.uniform(0, zt, k)
    ra = draw_radii(k)
    t = theta(pp)
    inside = ((height - zz) / np.tan(t) - rr) * np.sin(t) >= ra
    inside &= (zz >= ra) & (zz + ra <= zt)
    sel = np.flatnonzero(inside)[:n_fill]
    r_all = np.concatenate([skin[0], rr[sel]])
    p_all = np.concatenate([skin[1], pp[sel]])
    z_all = np.concatenate([skin[2], zz[sel]])
    rad_all = np.concatenate([skin[3], ra[sel]])
    centres = np.column_stack([r_all * np.cos(p_all), r_all * np.sin(p_all), z_all])
    return centres, rad_all
