"""Chung & Ooi (2011) test 4: oblique impact of a sphere on a rigid plane at a constant resultant
speed and different incident angles, against rigid-body impact theory.

The paper's set: aluminium alloy sphere (E = 7.0e10 Pa, nu = 0.33, rho = 2700 kg/m^3),
R = 2.5 mm, |v| = 3.9 m/s, mu = 0.092, e = 0.98, the wall 1000x stiffer than the sphere (as in
the published re-runs of the benchmark). theta is measured from the wall normal.

Rigid-body theory with a Coulomb tangential impulse mu (1 + e) m vn:
  gross sliding for tan(theta) > 3.5 mu (1 + e), then
    rebound spin          omega' R / vn = 2.5 mu (1 + e)  (about n x t, i.e. the rolling sense;
                          the paper writes it with a minus sign in its 2-D convention)
    tangential restitution  vt' / vt  = 1 - mu (1 + e) vn / vt   (centre-of-mass velocities)
  sticking below: the tangential impulse is below the Coulomb bound, the spin grows with the
  incident angle up to the sliding plateau.
"""

import math

import numpy as np
import pytest

from engine_helpers import ALUMINIUM_ALLOY, Sim, effective_modulus, hertz_impact, one_material_table, sphere_mass
from warpdem.engine.builder import ModelBuilder
from warpdem.engine.walls import PlaneWall

SLIDING_RTOL = 0.05        # spin and tangential restitution in gross sliding (issue 2)
NORMAL_RESTITUTION_RTOL = 0.01
COULOMB_MARGIN = 0.98      # sticking: tangential impulse below 98 % of the Coulomb bound
STICK_CHECK_FRACTION = 0.8  # ... for tan(theta) below this fraction of the sliding limit
STEPS_PER_CONTACT = 200

R = 0.0025
SPEED = 3.9
MU = 0.092
E = 0.98
WALL = dict(ALUMINIUM_ALLOY, youngs_modulus=1000 * ALUMINIUM_ALLOY["youngs_modulus"])
MASS = sphere_mass(R, ALUMINIUM_ALLOY["density"])
E_STAR = effective_modulus(ALUMINIUM_ALLOY["youngs_modulus"], ALUMINIUM_ALLOY["poisson_ratio"],
                           WALL["youngs_modulus"], WALL["poisson_ratio"])
TAN_LIMIT = 3.5 * MU * (1 + E)  # gross sliding above this tan(theta)
SLIDING_ANGLES = [40, 50, 60, 70, 80]
STICKING_ANGLES = [2.5, 5, 10, 15, 20, 25, 30]


def oblique_impact(theta_deg: float):
    """(normal restitution, tangential restitution, rebound spin R/vn about y) of one impact:
    the sphere moves along +x tangentially and -z onto the plane z = 0."""
    th = math.radians(theta_deg)
    vn, vt = SPEED * math.cos(th), SPEED * math.sin(th)
    mt = one_material_table("al", restitution=E, static_friction=MU, wall=WALL, **ALUMINIUM_ALLOY)
    b = ModelBuilder(mt, gravity=(0, 0, 0))
    b.add_sphere(R, "al", (0, 0, R + 1e-7), velocity=(vt, 0, -vn))
    b.add_wall(PlaneWall("wall"))
    sim = Sim(b.finalize())
    dt = hertz_impact(MASS, R, E_STAR, vn)[2] / STEPS_PER_CONTACT
    seen = {"contact": False}

    def separated(s):
        z = float(s.state.sphere_position.numpy()[0, 2])
        seen["contact"] |= z < R
        return seen["contact"] and z > R

    sim.run(dt, 10 * STEPS_PER_CONTACT, separated)
    assert seen["contact"] and float(sim.clump("sphere_position")[0, 2]) > R
    v = sim.clump("clump_velocity")[0].astype(np.float64)
    w = sim.clump("clump_angular_velocity")[0].astype(np.float64)
    return v[2] / vn, v[0] / vt, w[1] * R / vn, vt / vn


@pytest.mark.parametrize("theta", SLIDING_ANGLES)
def test_gross_sliding_matches_rigid_body_theory(theta):
    e_n, e_t, spin, tan_theta = oblique_impact(theta)
    assert tan_theta > TAN_LIMIT
    spin_ref = 2.5 * MU * (1 + E)
    e_t_ref = 1 - MU * (1 + E) / tan_theta
    print(f"theta {theta}: e_n {e_n:.4f}; e_t {e_t:.4f} vs {e_t_ref:.4f}; "
          f"spin R/vn {spin:.4f} vs {spin_ref:.4f}")
    assert e_n == pytest.approx(E, rel=NORMAL_RESTITUTION_RTOL)
    assert spin == pytest.approx(spin_ref, rel=SLIDING_RTOL)
    assert e_t == pytest.approx(e_t_ref, rel=SLIDING_RTOL)


def test_sticking_regime_trend():
    rows = [(th, *oblique_impact(th)) for th in STICKING_ANGLES]
    plateau = 2.5 * MU * (1 + E)
    for th, e_n, e_t, spin, tan_theta in rows:
        print(f"theta {th}: e_n {e_n:.4f} e_t {e_t:.4f} spin R/vn {spin:.4f} "
              f"(rigid sticking {5 / 7 * tan_theta:.4f}, plateau {plateau:.4f})")
        assert tan_theta < TAN_LIMIT
        assert e_n == pytest.approx(E, rel=NORMAL_RESTITUTION_RTOL)
        # sticking: the tangential impulse m (1 - e_t) vt stays below the Coulomb bound
        # mu (1 + e) m vn, so e_t lies above the sliding formula's value. Checked well inside
        # the regime only: with tangential compliance the contact already slides for most of
        # the impact just below the rigid-body limit (Maw, Barber & Fawcett 1976).
        if tan_theta < STICK_CHECK_FRACTION * TAN_LIMIT:
            assert (1 - e_t) * tan_theta < COULOMB_MARGIN * MU * (1 + E)
        # the spin is in the rolling sense and never exceeds the sliding plateau
        assert 0 < spin <= plateau * (1 + SLIDING_RTOL)
    spins = np.array([r[3] for r in rows])
    e_ts = np.array([r[2] for r in rows])
    # spin grows with the incident angle towards the plateau
    assert np.all(np.diff(spins) > 0)
    assert spins[-1] == pytest.approx(plateau, rel=SLIDING_RTOL)
    # tangential compliance (Maw, Barber & Fawcett 1976; Chung & Ooi Fig. 9): e_t dips below
    # the rigid sticking value 5/7 at intermediate angles and rises towards 1 at grazing-normal
    # incidence
    assert e_ts.min() < 5 / 7
    assert e_ts[0] > e_ts[1] > e_ts.min()
    assert e_ts[0] > 5 / 7
