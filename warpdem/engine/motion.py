"""Prescribed wall motions: a plugin family separate from wall geometry (as in LIGGGHTS'
fix move/mesh). Each motion fills the motion fields of a WallData; the device evaluates the
pose and the velocity at a contact point from the simulation time, so no host round trip.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from warpdem.errors import ConfigError, check_range, unit_vector


@dataclass
class Static:
    """No motion."""

    kind: int = 0

    def fields(self) -> dict:
        return dict(motion=0, velocity=(0, 0, 0), pivot=(0, 0, 0), axis=(0, 0, 1), rate=0.0,
                    max_angle=0.0, t_start=0.0, t_end=0.0)


@dataclass
class Translation:
    """Constant velocity [m/s] between t_start and t_end [s] (e.g. the lifted cylinder)."""

    velocity: tuple = (0.0, 0.0, 0.0)
    t_start: float = 0.0
    t_end: float = math.inf

    def fields(self) -> dict:
        if self.t_end < self.t_start:
            raise ConfigError(f"motion.t_end = {self.t_end} must be >= motion.t_start = {self.t_start}")
        return dict(motion=1, velocity=tuple(np.asarray(self.velocity, float)), pivot=(0, 0, 0),
                    axis=(0, 0, 1), rate=0.0, max_angle=0.0, t_start=float(self.t_start),
                    t_end=float(min(self.t_end, 1e30)))


@dataclass
class Rotation:
    """Constant angular velocity `rate` [rad/s] about `axis` through `pivot`."""

    axis: tuple = (0.0, 0.0, 1.0)
    pivot: tuple = (0.0, 0.0, 0.0)
    rate: float = 0.0
    t_start: float = 0.0
    t_end: float = math.inf

    def fields(self) -> dict:
        return dict(motion=2, velocity=(0, 0, 0), pivot=tuple(np.asarray(self.pivot, float)),
                    axis=tuple(unit_vector("motion.axis", self.axis)), rate=float(self.rate),
                    max_angle=1e30, t_start=float(self.t_start), t_end=float(min(self.t_end, 1e30)))


@dataclass
class TiltRamp:
    """Tilt about `axis` through `pivot` at `rate` [rad/s] from t_start up to `max_angle` [rad]
    (the inclined-plane friction test)."""

    axis: tuple = (1.0, 0.0, 0.0)
    pivot: tuple = (0.0, 0.0, 0.0)
    rate: float = 0.0
    max_angle: float = math.pi / 2
    t_start: float = 0.0

    def fields(self) -> dict:
        check_range("motion.max_angle", self.max_angle, 0.0, math.pi)
        return dict(motion=3, velocity=(0, 0, 0), pivot=tuple(np.asarray(self.pivot, float)),
                    axis=tuple(unit_vector("motion.axis", self.axis)), rate=float(self.rate),
                    max_angle=float(self.max_angle), t_start=float(self.t_start), t_end=1e30)


def wall_pose_host(fields: dict, t: float) -> tuple[np.ndarray, np.ndarray]:
    """Host (float64) mirror of the device wall pose: (p, q_xyzw) such that a reference point x
    maps to R(q) (x - pivot) + pivot + d = R(q) x + p."""
    from warpdem.engine.rotations import quat_from_axis_angle, rotate

    kind = fields["motion"]
    d = np.zeros(3)
    q = np.array([0.0, 0.0, 0.0, 1.0])
    if kind == 1:
        d = np.asarray(fields["velocity"]) * (np.clip(t, fields["t_start"], fields["t_end"]) - fields["t_start"])
    elif kind in (2, 3):
        if kind == 2:
            angle = fields["rate"] * (np.clip(t, fields["t_start"], fields["t_end"]) - fields["t_start"])
        else:
            angle = min(fields["rate"] * max(t - fields["t_start"], 0.0), fields["max_angle"])
        q = quat_from_axis_angle(fields["axis"], angle)
        pivot = np.asarray(fields["pivot"], float)
        d = pivot - rotate(q, pivot)
    return d, q
