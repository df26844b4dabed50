"""Mass shares to number fractions and particle counts."""

import pytest

from warpdem.errors import ConfigError
from warpdem.shapes.builders import STUDY_TYPES
from warpdem.shapes.fractions import (
    mean_particle_mass,
    number_fractions,
    particle_counts,
    realised_mass_shares,
    shares_from_rates,
)


def test_number_fractions_closed_form():
    # equal mass shares, the second type twice as heavy: twice as many of the first
    n = number_fractions({"a": 0.5, "b": 0.5}, {"a": 1e-4, "b": 2e-4})
    assert n["a"] == pytest.approx(2 / 3, rel=1e-12)
    assert n["b"] == pytest.approx(1 / 3, rel=1e-12)


def test_counts_reproduce_the_mass_shares():
    shares = {k: t.mass_share for k, t in STUDY_TYPES.items()}
    masses = {"long_stem": 1.02e-3, "short_stem": 2.5e-4, "broken_leaf": 2.2e-4, "fine_leaf": 1.3e-4}
    counts = particle_counts(5.0, shares, masses)
    realised = realised_mass_shares(counts, masses)
    for k in shares:
        # rounding one particle per type moves its share by at most m_i / (2 M)
        assert realised[k] == pytest.approx(shares[k], abs=masses[k] / 5.0)
    fractions = number_fractions(shares, masses)
    total = sum(counts.values())
    for k in shares:
        assert counts[k] / total == pytest.approx(fractions[k], abs=2 / total)


def test_study_factory_rates_match_its_mass_shares():
    # The study's factory rates (two digits) should realise its stated mass shares: allow half a
    # unit of the rates' last digit over the total rate.
    rates = {k: t.factory_rate for k, t in STUDY_TYPES.items()}
    tolerance = 0.005 / sum(rates.values())
    shares = shares_from_rates(rates)
    for k, t in STUDY_TYPES.items():
        assert shares[k] == pytest.approx(t.mass_share, abs=tolerance)


def test_mean_particle_mass():
    assert mean_particle_mass([1.0, 2.0, 3.0], [0.25, 0.5, 0.25]) == pytest.approx(2.0)
    with pytest.raises(ConfigError):
        mean_particle_mass([1.0, 2.0], [0.5, 0.4])


@pytest.mark.parametrize("shares, masses, field", [
    ({"a": 0.5, "b": 0.4}, {"a": 1.0, "b": 1.0}, "sum"),
    ({"a": 1.2, "b": -0.2}, {"a": 1.0, "b": 1.0}, "mass_shares"),
    ({"a": 0.5, "b": 0.5}, {"a": 1.0}, "template_masses"),
    ({"a": 0.5, "b": 0.5}, {"a": 1.0, "b": 0.0}, "template_masses"),
])
def test_bad_input(shares, masses, field):
    with pytest.raises(ConfigError, match=field):
        number_fractions(shares, masses)
