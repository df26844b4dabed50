"""SJKR cohesion: a sphere on a wall and an unequal sphere pair, without gravity and damped,
settle at the overlap where the Hertz repulsion equals the cohesive pull k A(delta).

  4/3 E* sqrt(R*) delta^1.5 = k A(delta)
  wall: A = pi (R^2 - (R - delta)^2);  pair: A = pi a^2, a the radius of the intersection
  circle of the two spheres at centre distance d = R1 + R2 - delta:
  a^2 = (4 d^2 R1^2 - (d^2 - R2^2 + R1^2)^2) / (4 d^2)
solved here in float64 with brentq. The balance is the model's own prediction (the geometry is
exact), so a soft material (E = 1e7 Pa) is used to keep the steps cheap.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from engine_helpers import Sim, effective_modulus, one_material_table
from warpdem.engine.builder import ModelBuilder
from warpdem.engine.contact.models import ContactLaw, SJKRCohesion
from warpdem.engine.walls import PlaneWall

OVERLAP_RTOL = 0.01        # settled overlap vs the force balance (issue 2)
SETTLED_RANGE = 2e-3       # settled: overlap range over the last SETTLED_WINDOW / its mean
SETTLED_WINDOW = 0.05      # [s], ~4 periods of the free oscillation about the balance

SOFT = dict(density=2500.0, youngs_modulus=1e7, poisson_ratio=0.3)
K_COHESION = 1e5           # [J/m^3]
R1, R2 = 0.01, 0.006
V0 = 1e-3                  # [m/s] gentle approach, far below the escape speed of the well
DT = 5e-5                  # ~1/200 of the oscillation period about the equilibrium
DURATION = 0.3             # [s] ~25 periods, damped with e = 0.3


def balance_overlap(kind):
    e_star = effective_modulus(SOFT["youngs_modulus"], SOFT["poisson_ratio"])
    if kind == "wall":
        r_star = R1

        def area(d):
            return math.pi * (R1 ** 2 - (R1 - d) ** 2)
    else:
        r_star = R1 * R2 / (R1 + R2)

        def area(d):
            dist = R1 + R2 - d
            return math.pi * (4 * dist ** 2 * R1 ** 2 - (dist ** 2 - R2 ** 2 + R1 ** 2) ** 2) / (4 * dist ** 2)

    def net_repulsion(d):
        return 4.0 / 3.0 * e_star * math.sqrt(r_star) * d ** 1.5 - K_COHESION * area(d)

    lo, hi = 1e-12, 0.5 * min(R1, R2)
    assert net_repulsion(lo) < 0 < net_repulsion(hi)
    return brentq(net_repulsion, lo, hi, xtol=1e-16, rtol=1e-14)


@pytest.mark.parametrize("kind", ["wall", "pair"])
def test_sjkr_settles_at_force_balance(kind):
    mt = one_material_table(restitution=0.3, static_friction=0.3, cohesion=K_COHESION, **SOFT)
    b = ModelBuilder(mt, gravity=(0, 0, 0))
    if kind == "wall":
        b.add_sphere(R1, "m", (0, 0, R1), velocity=(0, 0, -V0))  # just touching
        b.add_wall(PlaneWall("m"))
    else:
        b.add_sphere(R1, "m", (0, 0, 0), velocity=(V0, 0, 0))
        b.add_sphere(R2, "m", (R1 + R2, 0, 0), velocity=(-V0, 0, 0))
    sim = Sim(b.finalize(), ContactLaw(cohesion=SJKRCohesion()))

    def overlap():
        p = sim.clump("sphere_position").astype(np.float64)
        if kind == "wall":
            return R1 - p[0, 2]
        return R1 + R2 - float(np.linalg.norm(p[1] - p[0]))

    sim.run(DT, int(round((DURATION - SETTLED_WINDOW) / DT)))
    late = []
    sim.run(DT, int(round(SETTLED_WINDOW / DT)), lambda s: late.append(overlap()))
    late = np.array(late)
    spread = float(np.ptp(late) / late.mean())
    settled = float(late.mean())
    ref = balance_overlap(kind)
    print(f"{kind}: settled overlap {settled:.6g} m vs balance {ref:.6g} m ({settled / ref - 1:+.3%}), "
          f"range over the last {SETTLED_WINDOW} s {spread:.1e} of it")
    assert spread < SETTLED_RANGE
    assert settled == pytest.approx(ref, rel=OVERLAP_RTOL)
