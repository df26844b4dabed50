"""Small drivers shared by the engine physics tests (tests/test_engine_*.py).

Everything here is plain test plumbing: build a one-material table, drive SolverDEM for n steps
with an optional per-step callback, and a few float64 closed forms used by several tests.
Units SI.
"""

from __future__ import annotations

import math

import numpy as np
import warp as wp

from warpdem.engine.contact.models import ContactLaw
from warpdem.engine.materials import Material, MaterialTable, PairProperties
from warpdem.engine.solver import SolverDEM

wp.config.quiet = True

# Chung & Ooi (2011) materials: (density [kg/m^3], Young's modulus [Pa], Poisson's ratio)
GLASS = dict(density=2800.0, youngs_modulus=4.8e10, poisson_ratio=0.2)
ALUMINIUM_ALLOY = dict(density=2700.0, youngs_modulus=7.0e10, poisson_ratio=0.33)


def one_material_table(name="m", *, density, youngs_modulus, poisson_ratio, restitution=0.5,
                       static_friction=0.0, rolling_friction=0.0, cohesion=0.0,
                       wall: dict | None = None) -> MaterialTable:
    """A table with material `name` (and optionally a wall material "wall" with its own elastic
    properties) where every pair gets the same contact properties."""
    mt = MaterialTable()
    mt.add_material(Material(name, density=density, youngs_modulus=youngs_modulus,
                             poisson_ratio=poisson_ratio))
    props = dict(restitution=restitution, static_friction=static_friction,
                 rolling_friction=rolling_friction, cohesion_energy_density=cohesion)
    mt.set_pair(name, name, PairProperties(**props))
    if wall is not None:
        mt.add_material(Material("wall", **wall))
        mt.set_pair(name, "wall", PairProperties(**props))
        mt.set_pair("wall", "wall", PairProperties(**props))
    return mt


def effective_modulus(e1, nu1, e2=None, nu2=None) -> float:
    """E* [Pa] of two elastic bodies (float64, independent of the engine's table)."""
    e2 = e1 if e2 is None else e2
    nu2 = nu1 if nu2 is None else nu2
    return 1.0 / ((1.0 - nu1 ** 2) / e1 + (1.0 - nu2 ** 2) / e2)


def hertz_impact(m_star, r_star, e_star, v):
    """Elastic Hertz impact at relative normal speed v [m/s]: (max overlap [m], max force [N],
    contact duration [s]) from the closed forms in physics.md."""
    d_max = (15.0 * m_star * v * v / (16.0 * e_star * math.sqrt(r_star))) ** 0.4
    f_max = 4.0 / 3.0 * e_star * math.sqrt(r_star) * d_max ** 1.5
    t_c = 2.868 * (m_star ** 2 / (r_star * e_star ** 2 * v)) ** 0.2
    return d_max, f_max, t_c


def sphere_mass(radius, density) -> float:
    return density * 4.0 / 3.0 * math.pi * radius ** 3


class Sim:
    """SolverDEM plus two ping-pong States and the contact store.

    After `step()`, `state` is the advanced state and `previous` is the state the step started
    from; `previous.sphere_force` / `sphere_torque` hold the contact loads evaluated at
    `previous`'s positions (the loads that drove the step).
    """

    def __init__(self, model, law: ContactLaw | None = None, **solver_kwargs):
        self.model = model
        self.solver = SolverDEM(model, law, **solver_kwargs)
        self.state = model.state()
        self.previous = model.state()
        # which clumps take part is not stepped: one array for both states, as in Simulation
        # (SolverDEM's fast step needs that; otherwise each step copies it)
        self.previous.clump_active = self.state.clump_active
        self.contacts = self.solver.make_contacts()
        self.solver.update_spheres(self.state)
        self.steps = 0

    @property
    def time(self) -> float:
        return self.state.time

    def step(self, dt: float):
        self.solver.step(self.state, self.previous, None, self.contacts, dt)
        self.state, self.previous = self.previous, self.state
        self.steps += 1

    def run(self, dt: float, n: int, callback=None):
        """Advance n steps of dt [s]; `callback(sim)` after each, a truthy return stops early.
        Returns the number of steps taken."""
        for k in range(n):
            self.step(dt)
            if callback is not None and callback(self):
                return k + 1
        return n

    # host views (copies: Warp CPU arrays share memory with the device buffers)
    def clump(self, name: str) -> np.ndarray:
        return getattr(self.state, name).numpy().copy()

    def kinetic_energy(self) -> float:
        """Translational + rotational kinetic energy [J] of all clumps (float64 on the host)."""
        m = self.model.host["clump_mass"]
        inertia = self.model.host["clump_inertia"]
        v = self.clump("clump_velocity").astype(np.float64)
        w = self.clump("clump_angular_velocity").astype(np.float64)
        q = self.clump("clump_orientation").astype(np.float64)
        from warpdem.engine.rotations import quat_to_matrix

        rot = quat_to_matrix(q)
        w_body = np.einsum("nji,nj->ni", rot, w)
        return float(0.5 * np.sum(m * np.sum(v * v, axis=1)) + 0.5 * np.sum(inertia * w_body ** 2))


def run(model, law, dt, n, callback=None, **solver_kwargs) -> Sim:
    """Build a Sim for `model` with contact `law`, run n steps of dt, return the Sim."""
    sim = Sim(model, law, **solver_kwargs)
    sim.run(dt, n, callback)
    return sim


def granular_box(seed=5, n_side=4, rolling_friction=0.0, cohesion=0.0):
    """n_side^3 spheres (R = 1 cm, soft: E = 1 MPa) on a jittered lattice in a cylinder on a
    floor, random velocities towards each other, gravity on: many simultaneous contacts within
    a few hundred steps of dt = 1e-4 s."""
    from warpdem.engine.builder import ModelBuilder
    from warpdem.engine.walls import CylinderWall, PlaneWall

    R = 0.01
    SOFT = dict(density=2500.0, youngs_modulus=1e6, poisson_ratio=0.3)
    rng = np.random.default_rng(seed)
    mt = one_material_table(restitution=0.5, static_friction=0.5, rolling_friction=rolling_friction,
                            cohesion=cohesion, **SOFT)
    b = ModelBuilder(mt, gravity=(0, 0, -9.81))
    spacing = 2.1 * R
    for i in range(n_side):
        for j in range(n_side):
            for k in range(n_side):
                pos = np.array([i, j, k], float) * spacing - (n_side - 1) / 2 * spacing * np.array([1, 1, 0])
                pos += np.array([0, 0, 1.05 * R]) + rng.uniform(-0.02 * R, 0.02 * R, 3)
                b.add_sphere(R * rng.uniform(0.9, 1.0), "m", pos, velocity=rng.normal(0, 0.3, 3),
                             angular_velocity=rng.normal(0, 10, 3))
    b.add_wall(PlaneWall("m"))
    b.add_wall(CylinderWall("m", radius=0.06, height=0.2))
    return b.finalize()


def rod_box(seed=3, n_side=4, spheres_per_rod=4):
    """n_side^3 rods of overlapping spheres (R = 1 cm, 1.2 R apart; soft) at random orientations
    on a jittered lattice in a cylinder on a floor, thrown at each other: clumps whose
    clump-mates share cells, for the neighbour-list paths."""
    from warpdem.engine.builder import ModelBuilder
    from warpdem.engine.rotations import random_quaternions
    from warpdem.engine.walls import CylinderWall, PlaneWall

    R = 0.01
    rng = np.random.default_rng(seed)
    mt = one_material_table(restitution=0.5, static_friction=0.5, density=2500.0, youngs_modulus=1e6,
                            poisson_ratio=0.3)
    b = ModelBuilder(mt, gravity=(0, 0, -9.81))
    rod = b.add_template("rod", [[1.2 * R * (k - (spheres_per_rod - 1) / 2), 0, 0] for k in range(spheres_per_rod)],
                         [R] * spheres_per_rod, "m")
    spacing = 1.2 * R * (spheres_per_rod - 1) + 2.4 * R   # a rod's length and a gap
    for i in range(n_side):
        for j in range(n_side):
            for k in range(n_side):
                pos = np.array([i, j, k], float) * spacing - (n_side - 1) / 2 * spacing * np.array([1, 1, 0])
                pos += np.array([0, 0, 0.5 * spacing]) + rng.uniform(-0.05 * R, 0.05 * R, 3)
                b.add_clump(rod, pos, orientation=random_quaternions(rng, 1)[0], velocity=rng.normal(0, 1.0, 3))
    b.add_wall(PlaneWall("m"))
    b.add_wall(CylinderWall("m", radius=0.6 * spacing * n_side, height=0.4))
    return b.finalize()


def tilting_rods():
    """24 rods of three spheres (R = 3 mm) falling onto a plate that starts tilting at 10 ms and a
    static floor below it, plus a lone sphere: rebuilds, a moving wall and its budget."""
    from warpdem.engine.builder import ModelBuilder
    from warpdem.engine.motion import TiltRamp
    from warpdem.engine.walls import PlaneWall, RectangleWall

    R = 0.003
    mt = one_material_table(density=1000.0, youngs_modulus=5e6, poisson_ratio=0.3, restitution=0.5,
                            static_friction=0.4, rolling_friction=0.05)
    b = ModelBuilder(mt, gravity=(0, 0, -9.81))
    rod = b.add_template("rod", [[k * 1.5 * R, 0, 0] for k in range(3)], [R] * 3, "m")
    b.add_wall(RectangleWall("m", origin=(0.0, 0.0, 0.0), normal=(0, 0, 1), axis_u=(1, 0, 0), half_extent=(0.05, 0.05),
                             motion=TiltRamp(axis=(1, 0, 0), pivot=(0, 0, 0), rate=2.0, max_angle=0.4, t_start=0.01)))
    b.add_wall(PlaneWall("m", origin=(0.0, 0.0, -0.03), normal=(0, 0, 1)))
    rng = np.random.default_rng(3)
    for k in range(24):
        b.add_clump(rod, (rng.uniform(-0.03, 0.03), rng.uniform(-0.03, 0.03), 0.004 + 0.007 * k),
                    velocity=(0.0, 0.0, -0.3))
    b.add_sphere(R, "m", (0.0, 0.0, 0.25))
    return b.finalize()
