"""Particle factory: inserts a Model's inactive clumps into a region without overlap.

The model is built with its full capacity of clumps, inactive; the factory activates them in
order, each at a random position and orientation inside the region where none of its spheres
overlaps a sphere already present (random sequential addition, checked sphere by sphere, so
long rods pack far denser than bounding-sphere placement would). Batches can be inserted
repeatedly (a mass rate) while the simulation runs: insertion is a host-side step between
solver steps, followed by a neighbour-list rebuild.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from warpdem.engine.rotations import quat_to_matrix, random_quaternions
from warpdem.errors import ConfigError, check_range


@dataclass
class CylinderRegion:
    """Upright cylinder of `radius` about (cx, cy), from z_min to z_max [m]."""

    radius: float
    z_min: float
    z_max: float
    center: tuple = (0.0, 0.0)

    def __post_init__(self):
        check_range("factory.region.radius", self.radius, 0.0, None, low_open=True)
        if not self.z_max > self.z_min:
            raise ConfigError(f"factory.region: z_max = {self.z_max} must be > z_min = {self.z_min}")

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        r = self.radius * np.sqrt(rng.uniform(size=n))
        a = rng.uniform(0, 2 * np.pi, size=n)
        z = rng.uniform(self.z_min, self.z_max, size=n)
        return np.stack([self.center[0] + r * np.cos(a), self.center[1] + r * np.sin(a), z], 1)

    def contains(self, p: np.ndarray, r: np.ndarray) -> np.ndarray:
        rho = np.hypot(p[:, 0] - self.center[0], p[:, 1] - self.center[1])
        return (rho + r <= self.radius) & (p[:, 2] - r >= self.z_min) & (p[:, 2] + r <= self.z_max)


@dataclass
class BoxRegion:
    """Axis-aligned box [lo, hi] [m]."""

    lo: tuple
    hi: tuple

    def sample(self, rng, n):
        lo, hi = np.asarray(self.lo, float), np.asarray(self.hi, float)
        return lo + (hi - lo) * rng.uniform(size=(n, 3))

    def contains(self, p, r):
        lo, hi = np.asarray(self.lo, float), np.asarray(self.hi, float)
        return np.all((p - r[:, None] >= lo) & (p + r[:, None] <= hi), axis=1)


class ParticleFactory:
    """Activates inactive clumps of `sim.model` inside `region`.

    Args:
        sim: the Simulation whose state receives the particles.
        region: CylinderRegion or BoxRegion.
        rng: seeded numpy Generator (placement and orientation).
        velocity: (3,) initial velocity [m/s] of inserted clumps.
        attempts: placement tries per clump before the batch stops (region full).
    """

    def __init__(self, sim, region, rng: np.random.Generator, velocity=(0.0, 0.0, 0.0),
                 attempts: int = 200):
        self.sim = sim
        self.region = region
        self.rng = rng
        self.velocity = np.asarray(velocity, float)
        self.attempts = int(attempts)
        self._read_model()
        # inactive clumps keep their storage slots when the simulation sorts its storage
        # (storage_order.cell_order), so these stay the slots to fill
        self.pending = [int(c) for c in np.nonzero(sim.state.clump_active.numpy() == 0)[0]]

    def _read_model(self):
        """The model's sphere layout, read again before each insertion: a storage sort
        (Simulation.sort_storage) moves the spheres of the active clumps' blocks."""
        h = self.sim.host
        self._start = h["clump_sphere_start"]
        self._count = h["clump_sphere_count"]
        self._offset = h["sphere_offset"].astype(np.float64)
        self._radius = h["sphere_radius"].astype(np.float64)
        self._mass = h["clump_mass"]

    @property
    def inserted_mass(self) -> float:
        act = self.sim.state.clump_active.numpy() == 1
        return float(self._mass[act].sum())

    def insert(self, max_mass: float | None = None, max_count: int | None = None) -> int:
        """Insert pending clumps in order until `max_mass` [kg] or `max_count` is reached, no
        pending clump is left, or one cannot be placed. Returns the number inserted."""
        self._read_model()
        s = self.sim.state
        act = s.clump_active.numpy().copy()
        sph_act = act[self.sim.host["sphere_clump"]] == 1
        existing = s.sphere_position.numpy().astype(np.float64)[sph_act]
        existing_r = self._radius[sph_act]
        tree = cKDTree(existing) if len(existing) else None
        r_max = float(self._radius.max())
        new_p: list[np.ndarray] = []
        new_r: list[np.ndarray] = []
        placed = []
        mass = 0.0
        pos = s.clump_position.numpy().copy()
        quat = s.clump_orientation.numpy().copy()
        vel = s.clump_velocity.numpy().copy()
        omega = s.clump_angular_velocity.numpy().copy()
        while self.pending:
            c = self.pending[0]
            if max_count is not None and len(placed) >= max_count:
                break
            if max_mass is not None and mass + self._mass[c] > max_mass and placed:
                break
            sl = slice(self._start[c], self._start[c] + self._count[c])
            off, rad = self._offset[sl], self._radius[sl]
            ok = False
            cand_x = self.region.sample(self.rng, self.attempts)
            cand_q = random_quaternions(self.rng, self.attempts)
            rot = quat_to_matrix(cand_q)
            for k in range(self.attempts):
                p = cand_x[k] + off @ rot[k].T
                if not self.region.contains(p, rad).all():
                    continue
                if tree is not None:
                    hits = tree.query_ball_point(p, rad + r_max)
                    if any(len(hh) and np.any(np.linalg.norm(existing[hh] - p[i], axis=1)
                                              < existing_r[hh] + rad[i]) for i, hh in enumerate(hits)):
                        continue
                if new_p:
                    q_all = np.concatenate(new_p)
                    r_all = np.concatenate(new_r)
                    d = np.linalg.norm(q_all[None, :, :] - p[:, None, :], axis=2)
                    if np.any(d < r_all[None, :] + rad[:, None]):
                        continue
                ok = True
                break
            if not ok:
                break
            new_p.append(p)
            new_r.append(rad)
            if len(new_p) > 64:  # fold the batch into the tree to keep checks cheap
                existing = np.concatenate([existing] + new_p) if len(existing) else np.concatenate(new_p)
                existing_r = np.concatenate([existing_r] + new_r)
                tree = cKDTree(existing)
                new_p, new_r = [], []
            pos[c] = cand_x[k]
            quat[c] = cand_q[k]
            vel[c] = self.velocity
            omega[c] = 0.0
            act[c] = 1
            placed.append(c)
            mass += float(self._mass[c])
            self.pending.pop(0)
        if placed:
            s.clump_position.assign(pos.astype(np.float32))
            s.clump_orientation.assign(quat.astype(np.float32))
            s.clump_velocity.assign(vel.astype(np.float32))
            s.clump_angular_velocity.assign(omega.astype(np.float32))
            s.clump_active.assign(act)
            self.sim.solver.update_spheres(s)
            self.sim.solver.request_rebuild()
        return len(placed)
