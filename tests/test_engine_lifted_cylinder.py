"""Lifted cylinder: 200 spheres poured into a CylinderWall standing on a PlaneWall stay inside
while it stands, then the cylinder is lifted (Translation with t_start) and the spheres spread
into a pile on the floor, none falling through it.

Soft material (E = 5e6 Pa) and dt from choose_dt (0.2 x Rayleigh time) keep it to ~6,500 steps.
"""

import math

import numpy as np

from engine_helpers import Sim, one_material_table
from warpdem.engine.builder import ModelBuilder
from warpdem.engine.contact.models import ContactLaw, RollingTypeA
from warpdem.engine.motion import Translation
from warpdem.engine.timestep import choose_dt
from warpdem.engine.walls import CylinderWall, PlaneWall

WALL_OVERLAP_TOL = 0.1   # standing: rho + r may exceed the cylinder radius by this x r (overlap)
FLOOR_OVERLAP_TOL = 0.1  # all the time: z >= r (1 - this)
SPREAD_FACTOR = 1.5      # after the lift: max radial distance >= this x cylinder radius

N = 200
r = 0.005
R_CYL = 0.04
H_CYL = 0.15
SOFT = dict(density=2500.0, youngs_modulus=5e6, poisson_ratio=0.3)
T_LIFT = 0.3    # [s] the pour has settled by then (kinetic energy down ~15x from its peak)
V_LIFT = 0.4    # [m/s]
T_END = 0.8


def build():
    rng = np.random.default_rng(1)
    mt = one_material_table(restitution=0.4, static_friction=0.5, rolling_friction=0.1, **SOFT)
    b = ModelBuilder(mt, gravity=(0, 0, -9.81))
    spacing = 2.1 * r
    placed, layer = 0, 0
    grid = np.arange(-R_CYL, R_CYL, spacing)
    while placed < N:
        z = 1.05 * r + layer * spacing
        layer += 1
        for x in grid:
            for y in grid:
                if math.hypot(x, y) < R_CYL - 1.2 * r and placed < N:
                    b.add_sphere(r, "m", (x + rng.uniform(-0.05, 0.05) * r, y, z),
                                 velocity=rng.normal(0, 0.05, 3))
                    placed += 1
    b.add_wall(PlaneWall("m", name="floor"))
    b.add_wall(CylinderWall("m", radius=R_CYL, height=H_CYL, name="cylinder",
                            motion=Translation(velocity=(0, 0, V_LIFT), t_start=T_LIFT)))
    return b.finalize()


def test_spheres_stay_in_the_standing_cylinder_and_spread_once_it_is_lifted():
    model = build()
    dt = choose_dt(model, v_max=1.0).dt
    sim = Sim(model, ContactLaw(rolling=RollingTypeA()))
    standing_excess = 0.0   # max over the standing phase of (rho + r - R_CYL) / r
    floor_min = math.inf    # min over the run of z / r
    top_standing = 0.0
    while sim.time < T_END:
        sim.run(dt, 50)
        p = sim.clump("sphere_position").astype(np.float64)
        rho = np.hypot(p[:, 0], p[:, 1])
        floor_min = min(floor_min, float(p[:, 2].min()) / r)
        if sim.time < T_LIFT:
            standing_excess = max(standing_excess, float((rho + r - R_CYL).max()) / r)
            top_standing = float(p[:, 2].max())
    spread = float(rho.max()) / R_CYL
    outside = float(np.mean(rho > R_CYL))
    print(f"lifted cylinder: {N} spheres, {sim.steps} steps of {dt:.3g} s; standing: max excess "
          f"{standing_excess:.3f} r; after lift: max radius {spread:.2f} R_cyl, {outside:.0%} outside "
          f"R_cyl, top {top_standing:.4f} -> {p[:, 2].max():.4f} m; lowest z {floor_min:.3f} r")
    assert standing_excess < WALL_OVERLAP_TOL
    assert floor_min > 1 - FLOOR_OVERLAP_TOL
    assert np.all(p[:, 2] < H_CYL)  # nothing left the system upwards
    assert spread > SPREAD_FACTOR
    assert outside > 0.2
    assert p[:, 2].max() < 0.8 * top_standing  # the column slumped into a lower pile
