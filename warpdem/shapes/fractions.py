"""From mass shares of particle types to the numbers of particles to generate.

A type with mass share w_i and mean particle mass m_i makes up a number fraction
n_i = (w_i / m_i) / sum_j (w_j / m_j). The mean particle mass of a type with size classes is
sum_k p_k m_k (class probabilities p_k, class template masses m_k). Masses are those of the
clump templates (sphere union x density), not of the idealised geometry, so the generated bulk
has the requested mass shares.
"""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from warpdem.errors import ConfigError, check_range

SHARE_SUM_TOLERANCE = 1e-3  # shares given to 3-4 digits (the study's percentages) must sum to 1


def _check_shares(mass_shares: Mapping[str, float]) -> dict[str, float]:
    if not mass_shares:
        raise ConfigError("mass_shares is empty; allowed: at least one type")
    shares = {k: check_range(f"mass_shares[{k!r}]", v, 0.0, 1.0) for k, v in mass_shares.items()}
    total = sum(shares.values())
    if abs(total - 1.0) > SHARE_SUM_TOLERANCE:
        raise ConfigError(f"mass_shares sum to {total!r}; allowed: 1 within {SHARE_SUM_TOLERANCE}")
    return {k: v / total for k, v in shares.items()}


def _check_masses(template_masses: Mapping[str, float], keys) -> dict[str, float]:
    missing = set(keys) - set(template_masses)
    if missing:
        raise ConfigError(f"template_masses lacks {sorted(missing)}; allowed: one mass per type in mass_shares")
    return {k: check_range(f"template_masses[{k!r}]", template_masses[k], 0.0, None, low_open=True)
            for k in keys}


def mean_particle_mass(class_masses, probabilities) -> float:
    """Mean mass [kg] of a type from its size classes: sum_k p_k m_k; arrays of shape (k,)."""
    m = np.asarray(class_masses, dtype=np.float64).reshape(-1)
    p = np.asarray(probabilities, dtype=np.float64).reshape(-1)
    if m.shape != p.shape:
        raise ConfigError(f"class_masses {m.shape} and probabilities {p.shape} differ; allowed: equal shapes")
    if np.any(m <= 0) or np.any(p < 0) or abs(p.sum() - 1.0) > 1e-9:
        raise ConfigError("class masses must be > 0 and probabilities >= 0 summing to 1")
    return float(m @ p)


def number_fractions(mass_shares: Mapping[str, float], template_masses: Mapping[str, float]) -> dict[str, float]:
    """Number fraction of each type {name: n_i}, summing to 1.

    mass_shares {name: w_i} (sum 1 within SHARE_SUM_TOLERANCE; renormalised);
    template_masses {name: mean particle mass [kg]}.
    """
    shares = _check_shares(mass_shares)
    masses = _check_masses(template_masses, shares)
    per_mass = {k: shares[k] / masses[k] for k in shares}
    total = sum(per_mass.values())
    return {k: v / total for k, v in per_mass.items()}


def particle_counts(total_mass: float, mass_shares: Mapping[str, float],
                    template_masses: Mapping[str, float]) -> dict[str, int]:
    """Whole particle counts {name: N_i} with N_i m_i closest to total_mass x w_i [kg]."""
    total_mass = check_range("total_mass", total_mass, 0.0, None, low_open=True)
    shares = _check_shares(mass_shares)
    masses = _check_masses(template_masses, shares)
    return {k: int(math.floor(total_mass * shares[k] / masses[k] + 0.5)) for k in shares}


def realised_mass_shares(counts: Mapping[str, int], template_masses: Mapping[str, float]) -> dict[str, float]:
    """Mass shares {name: w_i} that the given particle counts produce."""
    masses = _check_masses(template_masses, counts)
    mass = {k: int(counts[k]) * masses[k] for k in counts}
    total = sum(mass.values())
    if total <= 0:
        raise ConfigError("counts are all zero; allowed: at least one particle")
    return {k: v / total for k, v in mass.items()}


def shares_from_rates(rates: Mapping[str, float]) -> dict[str, float]:
    """Mass shares implied by factory mass rates {name: kg/s}."""
    r = {k: check_range(f"rates[{k!r}]", v, 0.0, None) for k, v in rates.items()}
    total = sum(r.values())
    if total <= 0:
        raise ConfigError("rates are all zero; allowed: at least one positive rate")
    return {k: v / total for k, v in r.items()}
