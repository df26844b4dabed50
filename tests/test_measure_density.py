import math

import numpy as np
import pytest

from warpdem.errors import ConfigError
from warpdem.measure.density import bulk_density_in_cylinder, density_from_displacement


def test_displacement_density():
    res = density_from_displacement([0.99e-3, 1.0e-3, 0.97e-3], [1.0e-6, 1.01e-6, 0.99e-6])
    rho = np.array([990.0, 1.0e-3 / 1.01e-6, 0.97e-3 / 0.99e-6])
    np.testing.assert_allclose(res.density, rho, rtol=1e-12)
    assert res.summary.mean == pytest.approx(rho.mean(), rel=1e-12)
    with pytest.raises(ConfigError, match=r"volume\[1\] \(m\^3\) = 0.0"):
        density_from_displacement([1.0, 1.0], [1.0, 0.0])
    with pytest.raises(ConfigError, match="must be equal"):
        density_from_displacement([1.0], [1.0, 2.0])


def test_bulk_density_of_uniform_random_bed():
    rng = np.random.default_rng(2)
    side, height, n, mass = 0.2, 0.1, 200_000, 2e-4
    p = np.column_stack([rng.uniform(-side / 2, side / 2, n), rng.uniform(-side / 2, side / 2, n),
                         rng.uniform(0.0, height, n)])
    rho_true = n * mass / (side * side * height)
    res = bulk_density_in_cylinder(p, np.full(n, mass), (0.0, 0.0), 0.08, 0.0, z_top=0.08)
    expected_count = n * math.pi * 0.08 ** 2 * 0.08 / (side * side * height)
    poisson_rel_sd = 1 / math.sqrt(expected_count)
    assert res.bulk_density == pytest.approx(rho_true, rel=4 * poisson_rel_sd)
    est = bulk_density_in_cylinder(p, np.full(n, mass), (0.0, 0.0), 0.08, 0.0)
    assert est.z_top_estimated
    assert est.z_top == pytest.approx(height, rel=4 * poisson_rel_sd)   # uniform bed: 2 * mean height
    assert est.bulk_density == pytest.approx(rho_true, rel=8 * poisson_rel_sd)


def test_bulk_density_counts_only_inside():
    p = np.array([[0.0, 0.0, 0.5], [0.9, 0.0, 0.5], [1.1, 0.0, 0.5], [0.0, 0.0, 1.5]])
    res = bulk_density_in_cylinder(p, [1.0, 2.0, 4.0, 8.0], (0.0, 0.0), 1.0, 0.0, z_top=1.0)
    assert res.n_inside == 2 and res.mass_inside == 3.0
    assert res.bulk_density == pytest.approx(3.0 / math.pi, rel=1e-12)
    with pytest.raises(ConfigError, match="z_top = -1"):
        bulk_density_in_cylinder(p, [1.0] * 4, (0.0, 0.0), 1.0, 0.0, z_top=-1.0)
