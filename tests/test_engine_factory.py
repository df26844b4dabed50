"""Particle factory: no overlaps, inside the region, mass budget respected, seeded."""

from __future__ import annotations

import numpy as np
import pytest

from warpdem.engine.builder import ModelBuilder
from warpdem.engine.factory import CylinderRegion, ParticleFactory
from warpdem.engine.materials import Material, MaterialTable, PairProperties
from warpdem.engine.simulation import Simulation
from warpdem.engine.walls import PlaneWall

R = 2.0e-3
ROD = [[-3 * R, 0, 0], [-R, 0, 0], [R, 0, 0], [3 * R, 0, 0]]


def _sim(n=120, seed=0):
    mt = MaterialTable()
    mt.add_material(Material("stem", density=1000.0, shear_modulus=2e6, poisson_ratio=0.3))
    mt.set_pair("stem", "stem", PairProperties(0.5, 0.5))
    b = ModelBuilder(mt)
    rod = b.add_template("rod", ROD, [R] * 4, "stem")
    ball = b.sphere_template(1.5 * R, "stem")
    for k in range(n):
        b.add_clump(rod if k % 2 else ball, (0, 0, -1.0 - k), active=False)
    b.add_wall(PlaneWall("stem"))
    return Simulation(b.finalize(), dt=1e-5)


def _placed(sim):
    h = sim.model.host
    act = sim.state.clump_active.numpy() == 1
    sph = act[h["sphere_clump"]]
    return act, sim.state.sphere_position.numpy()[sph].astype(np.float64), h["sphere_radius"][sph], h["sphere_clump"][sph]


def test_factory_places_without_overlap_inside_region():
    sim = _sim()
    region = CylinderRegion(0.03, 0.0, 0.06)
    f = ParticleFactory(sim, region, np.random.default_rng(1))
    n = f.insert()
    assert n > 50
    act, p, r, c = _placed(sim)
    assert act.sum() == n
    # float32 storage of positions: allow a rounding-sized overlap only
    d = np.linalg.norm(p[:, None] - p[None], axis=2)
    other = c[:, None] != c[None]
    assert (np.min(np.where(other, d - r[:, None] - r[None], np.inf)) > -1e-6)
    rho = np.hypot(p[:, 0], p[:, 1])
    assert (rho + r <= 0.03 + 1e-6).all() and (p[:, 2] - r >= -1e-6).all() and (p[:, 2] + r <= 0.06 + 1e-6).all()


def test_factory_respects_mass_budget_and_seed():
    masses = _sim().model.host["clump_mass"]
    sim = _sim()
    f = ParticleFactory(sim, CylinderRegion(0.03, 0.0, 0.06), np.random.default_rng(7))
    budget = 10 * masses.mean()
    f.insert(max_mass=budget)
    assert f.inserted_mass <= budget + 1e-12
    assert f.inserted_mass > budget - masses.max()
    again = _sim()
    ParticleFactory(again, CylinderRegion(0.03, 0.0, 0.06), np.random.default_rng(7)).insert(max_mass=budget)
    assert np.array_equal(sim.state.clump_position.numpy(), again.state.clump_position.numpy())
    # a second batch adds to the first without overlapping it
    f.insert(max_mass=budget)
    _, p, r, c = _placed(sim)
    d = np.linalg.norm(p[:, None] - p[None], axis=2)
    other = c[:, None] != c[None]
    assert np.min(np.where(other, d - r[:, None] - r[None], np.inf)) > -1e-6


def test_factory_region_rejects_bad_bounds():
    from warpdem.errors import ConfigError

    with pytest.raises(ConfigError, match="z_max"):
        CylinderRegion(0.03, 0.1, 0.05)
