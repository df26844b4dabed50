"""Densities: particle density by water displacement, bulk density of a particle bed.

* `density_from_displacement(masses, volumes)`: rho_i = m_i / V_i per sample (kg, m^3 ->
  kg/m^3), with the study's statistics (mean, sd, CV, 95 % interval).
* `bulk_density_in_cylinder(...)`: mass of the bodies whose centres of mass lie inside an
  upright cylindrical region, divided by the region's volume pi R^2 (z_top - z_bottom).
  Bodies are counted whole by their centre, so the region should be many particle sizes wide;
  to avoid the loose layer at walls and floor, use a region smaller than the container.
  Without z_top the bed top is estimated as z_bottom + 2 * (mass-weighted mean height of the
  contained centres above z_bottom), exact for a bed of uniform density; it ignores the rough
  top surface, and the layering at the floor biases it by about a particle radius.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from warpdem.errors import ConfigError, check_range
from warpdem.measure.stats import Summary, summarize


@dataclass(frozen=True)
class DensityResult:
    """Per-sample densities (ndarray (n,), kg/m^3) and their Summary."""

    density: np.ndarray
    summary: Summary

    def to_dict(self) -> dict:
        return {"unit": "kg/m^3", **self.summary.to_dict()}


def density_from_displacement(masses, volumes) -> DensityResult:
    """Particle density of each sample: mass (kg) / displaced volume (m^3). Shapes (n,)."""
    m = np.asarray(masses, dtype=np.float64).ravel()
    v = np.asarray(volumes, dtype=np.float64).ravel()
    if m.size != v.size or m.size == 0:
        raise ConfigError(f"masses ({m.size}) and volumes ({v.size}) must be equal, non-zero in number")
    for i in range(m.size):
        check_range(f"mass[{i}] (kg)", float(m[i]), 0.0, None, low_open=True)
        check_range(f"volume[{i}] (m^3)", float(v[i]), 0.0, None, low_open=True)
    rho = m / v
    return DensityResult(rho, summarize(rho, field="density"))


@dataclass(frozen=True)
class BulkDensityResult:
    """Bulk density (kg/m^3) of the bodies inside the region, the mass (kg) and count inside,
    the region (z_bottom, z_top in m; z_top_estimated says whether z_top came from the data)."""

    bulk_density: float
    mass_inside: float
    n_inside: int
    volume: float
    z_bottom: float
    z_top: float
    z_top_estimated: bool

    def to_dict(self) -> dict:
        return dict(self.__dict__)


def bulk_density_in_cylinder(positions, masses, center_xy, radius: float, z_bottom: float,
                             z_top: float | None = None) -> BulkDensityResult:
    """Bulk density of bodies (centres of mass `positions` (n,3) m, z up; `masses` (n,) kg)
    inside the upright cylinder of `radius` (m) about `center_xy` (2,) from z_bottom to z_top (m).
    z_top None: estimated from the bed (see module docstring)."""
    p = np.asarray(positions, dtype=np.float64)
    m = np.asarray(masses, dtype=np.float64).ravel()
    if p.ndim != 2 or p.shape[1] != 3:
        raise ConfigError(f"positions has shape {p.shape}, expected (n, 3)")
    if m.size != p.shape[0]:
        raise ConfigError(f"masses has {m.size} entries, positions has {p.shape[0]}")
    if np.any(~np.isfinite(m)) or np.any(m < 0):
        raise ConfigError("masses must be finite and >= 0")
    check_range("radius", radius, 0.0, None, low_open=True)
    c = np.asarray(center_xy, dtype=np.float64)
    r2 = (p[:, 0] - c[0]) ** 2 + (p[:, 1] - c[1]) ** 2
    in_tube = (r2 <= radius * radius) & (p[:, 2] >= z_bottom)
    estimated = z_top is None
    if estimated:
        if not in_tube.any() or m[in_tube].sum() == 0:
            raise ConfigError("no mass inside the cylinder above z_bottom: cannot estimate the bed top")
        z_top = z_bottom + 2.0 * float(np.average(p[in_tube, 2] - z_bottom, weights=m[in_tube]))
    check_range("z_top", z_top, z_bottom, None, low_open=True)
    inside = in_tube & (p[:, 2] <= z_top)
    volume = math.pi * radius * radius * (z_top - z_bottom)
    mass = float(m[inside].sum())
    return BulkDensityResult(mass / volume, mass, int(inside.sum()), volume, float(z_bottom),
                             float(z_top), estimated)
