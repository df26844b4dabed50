"""Chung & Ooi (2011) tests 1-3: normal impact of two glass spheres and of a glass sphere on a
glass wall, against the Hertz closed forms; restitution recovered for e in {0.1 ... 0.9}.

Glass: E = 4.8e10 Pa, nu = 0.2, rho = 2800 kg/m^3, R = 0.01 m. Sphere-sphere: both spheres move
at 10 m/s towards each other, so the closed forms use the relative speed 20 m/s, m* = m/2,
R* = R/2. Sphere-wall: 10 m/s onto a plane of the same glass, m* = m, R* = R. E* is computed
here in float64 from E and nu, independently of the engine's material table.
"""


import numpy as np
import pytest

from engine_helpers import GLASS, Sim, effective_modulus, hertz_impact, one_material_table, sphere_mass
from warpdem.engine.builder import ModelBuilder
from warpdem.engine.walls import PlaneWall

HERTZ_RTOL = 0.02        # max overlap, max force, contact duration vs closed form (issue 2)
RESTITUTION_RTOL = 0.01  # recovered e vs input e (issue 2)
STEPS_PER_CONTACT = 400  # dt = t_c / 400: the sampling error of t_c is <= 0.25 %

R = 0.01
V = 10.0
E_STAR = effective_modulus(GLASS["youngs_modulus"], GLASS["poisson_ratio"])
MASS = sphere_mass(R, GLASS["density"])
GAP = 1e-6  # initial surface gap [m], a few steps of approach


def build(kind: str, restitution: float):
    mt = one_material_table("glass", restitution=restitution, **GLASS)
    b = ModelBuilder(mt, gravity=(0, 0, 0))
    if kind == "pair":
        b.add_sphere(R, "glass", (-R - GAP / 2, 0, 0), velocity=(V, 0, 0))
        b.add_sphere(R, "glass", (R + GAP / 2, 0, 0), velocity=(-V, 0, 0))
        closed = hertz_impact(MASS / 2, R / 2, E_STAR, 2 * V)
    else:
        b.add_sphere(R, "glass", (0, 0, R + GAP), velocity=(0, 0, -V))
        b.add_wall(PlaneWall("glass"))
        closed = hertz_impact(MASS, R, E_STAR, V)
    return b.finalize(), closed


def overlap(kind: str, state) -> float:
    """Overlap [m] of the two spheres, or of the sphere with the plane z = 0."""
    p = state.sphere_position.numpy()
    if kind == "pair":
        return 2 * R - float(np.linalg.norm(p[1] - p[0]))
    return R - float(p[0, 2])


def impact(kind: str, restitution: float):
    """Run one impact to separation. Returns (max overlap, max force, contact duration,
    rebound / impact normal speed, closed-form triple)."""
    model, closed = build(kind, restitution)
    dt = closed[2] / STEPS_PER_CONTACT
    sim = Sim(model)
    rec = {"dmax": 0.0, "fmax": 0.0, "t": [0.0], "d": [overlap(kind, sim.state)]}

    def watch(s):
        # the force of this step was evaluated at `previous`'s positions
        d_prev = rec["d"][-1]
        if d_prev > 0:
            f = float(np.linalg.norm(s.previous.sphere_force.numpy()[0]))
            rec["dmax"] = max(rec["dmax"], d_prev)
            rec["fmax"] = max(rec["fmax"], f)
        rec["t"].append(s.time)
        rec["d"].append(overlap(kind, s.state))
        return max(rec["d"]) > 0 and rec["d"][-1] <= 0

    sim.run(dt, 4 * STEPS_PER_CONTACT, watch)
    d = np.array(rec["d"])
    t = np.array(rec["t"])
    assert d.max() > 0 and d[-1] <= 0, "the contact did not end within 4 t_c"
    inside = np.nonzero(d > 0)[0]
    a, b = inside[0], inside[-1]
    # contact start and end by linear interpolation of the overlap between samples
    t_start = t[a - 1] + (t[a] - t[a - 1]) * (-d[a - 1]) / (d[a] - d[a - 1])
    t_end = t[b] + (t[b + 1] - t[b]) * d[b] / (d[b] - d[b + 1])
    v = sim.clump("clump_velocity").astype(np.float64)
    if kind == "pair":
        e = (v[1, 0] - v[0, 0]) / (2 * V)
    else:
        e = v[0, 2] / V
    return rec["dmax"], rec["fmax"], t_end - t_start, e, closed


@pytest.mark.parametrize("kind", ["pair", "wall"])
def test_elastic_impact_matches_hertz(kind):
    d_max, f_max, t_c, e, (d_ref, f_ref, t_ref) = impact(kind, 1.0)
    print(f"{kind}: dmax {d_max:.6g} vs {d_ref:.6g}, Fmax {f_max:.6g} vs {f_ref:.6g}, "
          f"tc {t_c:.6g} vs {t_ref:.6g}, e {e:.6f}")
    assert d_max == pytest.approx(d_ref, rel=HERTZ_RTOL)
    assert f_max == pytest.approx(f_ref, rel=HERTZ_RTOL)
    assert t_c == pytest.approx(t_ref, rel=HERTZ_RTOL)
    assert e == pytest.approx(1.0, rel=RESTITUTION_RTOL)


@pytest.mark.parametrize("kind", ["pair", "wall"])
@pytest.mark.parametrize("restitution", [0.1, 0.3, 0.5, 0.7, 0.9])
def test_restitution_recovered(kind, restitution):
    *_, e, _ = impact(kind, restitution)
    print(f"{kind}: input e {restitution}, measured {e:.5f}")
    assert e == pytest.approx(restitution, rel=RESTITUTION_RTOL)
