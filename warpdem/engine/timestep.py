"""Critical time steps: Rayleigh and Hertz times, the damping's reduction of the explicit
stability limit, and the chosen dt with its safety fraction."""

from __future__ import annotations

import math
from dataclasses import dataclass

from warpdem.errors import ConfigError, check_range


def rayleigh_time(radius: float, density: float, shear_modulus: float, poisson_ratio: float) -> float:
    """tR = pi R sqrt(rho/G) / (0.1631 nu + 0.8766) [s]."""
    return math.pi * radius * math.sqrt(density / shear_modulus) / (0.1631 * poisson_ratio + 0.8766)


def hertz_time(m_star: float, r_star: float, e_star: float, v_max: float) -> float:
    """Hertz contact duration tH = 2.87 (m*^2 / (R* E*^2 v))^(1/5) [s]."""
    return 2.87 * (m_star ** 2 / (r_star * e_star ** 2 * v_max)) ** 0.2


def damping_reduction(beta: float) -> float:
    """Factor (<= 1) by which contact damping lowers the explicit (central-difference) stability
    limit: dt_crit = (2 / omega) (sqrt(1 + zeta^2) - zeta) (Belytschko), with the damping ratio of
    the Hertz-Mindlin dashpot -2 sqrt(5/6) beta sqrt(Sn m*) being zeta = sqrt(5/6) |beta|. For
    e = 0.5 / 0.3 / 0.1 (restitution_exact) it is 0.79 / 0.64 / 0.38: a strongly damped contact
    needs a much smaller step than the Rayleigh time suggests."""
    zeta = math.sqrt(5.0 / 6.0) * abs(float(beta))
    return math.sqrt(1.0 + zeta * zeta) - zeta


@dataclass
class TimeStep:
    dt: float
    rayleigh: float
    hertz: float
    fraction: float
    bound: float  # the smaller critical time: dt must stay below it
    damping_factor: float = 1.0  # applied to `bound` when dt was chosen by the fraction

    def as_dict(self) -> dict:
        return dict(dt=self.dt, rayleigh_time=self.rayleigh, hertz_time=self.hertz,
                    safety_fraction=self.fraction, stability_bound=self.bound,
                    damping_factor=self.damping_factor)


def choose_dt(model, v_max: float, fraction: float = 0.2, dt: float | None = None,
              max_fraction: float = 1.0) -> TimeStep:
    """The time step for `model`: `fraction` of min(tR, tH), lowered by the damping of the most
    damped pair (damping_reduction), unless `dt` is given, in which case it is checked against
    `max_fraction` x min(tR, tH) and rejected with both numbers if above.

    tR uses the smallest sphere of the stiffest material among those of spheres; tH the
    smallest and lightest pair with the stiffest E* at impact speed v_max [m/s].
    """
    check_range("timestep.fraction", fraction, 0.0, 1.0, low_open=True)
    check_range("timestep.v_max", v_max, 0.0, None, low_open=True)
    h = model.host
    mats = model.materials.materials
    t_r = math.inf
    t_h = math.inf
    used = sorted(set(int(m) for m in h["sphere_material"]))
    for mi in used:
        sel = h["sphere_material"] == mi
        r_min = float(h["sphere_radius"][sel].min())
        m = mats[mi]
        t_r = min(t_r, rayleigh_time(r_min, m.density, m.shear_modulus, m.poisson_ratio))
    e_star = float(max(h_e for h_e in _e_stars(model, used)))
    r_min = float(h["sphere_radius"].min())
    m_min = float(h["clump_mass"].min())
    # particle-particle (R*=r/2, m*=m/2) is the shorter of particle-particle and particle-wall
    t_h = hertz_time(0.5 * m_min, 0.5 * r_min, e_star, v_max)
    bound = min(t_r, t_h)
    if dt is None:
        # the most damped pair that can occur (particle-particle and particle-wall)
        beta = max((abs(b) for b in _pair_values(model, model.pair_beta, used)), default=0.0)
        factor = damping_reduction(beta)
        return TimeStep(fraction * factor * bound, t_r, t_h, fraction, bound, factor)
    dt = check_range("timestep.dt", dt, 0.0, None, low_open=True)
    if dt > max_fraction * bound:
        raise ConfigError(
            f"timestep.dt = {dt:.4g} s is above the stability bound {max_fraction:g} x min(Rayleigh "
            f"time {t_r:.4g} s, Hertz time {t_h:.4g} s) = {max_fraction * bound:.4g} s")
    return TimeStep(dt, t_r, t_h, dt / bound, bound)


def _pair_values(model, table, used):
    """A per-pair table's entries for the pairs that can touch: particle materials `used` with
    each other and with the walls' materials."""
    nm = model.material_count
    v = table.numpy()
    wall_mats = [model.materials.index(w.material) for w in model.wall_specs]
    for a in used:
        for b in list(used) + wall_mats:
            yield v[a * nm + b]


def _e_stars(model, used):
    return _pair_values(model, model.pair_e_star, used)
