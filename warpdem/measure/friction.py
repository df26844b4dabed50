"""Static friction from the inclined-plane sliding test.

Lab: a plate faced with the partner material is tilted slowly until the body slides; the tilt
angle alpha at slide onset gives mu = tan(alpha) (`friction_from_angles`).

Simulation: `detect_slide_onset` finds the onset from a time series of the plate angle and the
body's position along the plate. The body *slides* when its contact point moves relative to the
plate; a round stem may instead *roll*, where its centre moves but the contact point does not.
They are told apart by the slip

    slip(t) = d(t) - R * (phi(t) - phi(t0)),

d = displacement of the body along the plate (downslope, m), phi = cumulative rotation about the
axis parallel to the tilt hinge (rad, positive in the sense that rolls the body downslope),
R = rolling radius (m). Pure rolling has slip = 0; pure sliding has slip = d.

Thresholds (all parameters):
* ``slide_threshold`` (m): |slip| must reach it for sliding; ``move_threshold`` (m): |d| must
  reach it for rolling (motion without enough slip). Pick them well above the position noise
  and creep (default 1 mm, a fraction of a stem diameter) and well below the plate length.
* ``slip_fraction``: sliding also requires |slip| >= slip_fraction * |d|, so a long roll with a
  little creep is not called sliding (default 0.5).
* ``min_consecutive``: the condition must hold that many samples in a row (default 3).
* ``backtrack_fraction``: once detected, the onset is moved back to the last sample where |slip|
  (|d| for rolling) was <= backtrack_fraction * threshold, i.e. where the motion began (0.1).
Without ``rotation``, all motion counts as slip (a block, or a body known not to roll).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from warpdem.errors import ConfigError, check_range
from warpdem.measure.stats import Summary, summarize

#: [deg/s] the tilt rates the inclined-plane test takes, (0, 90]
TILT_RATE_RANGE = (0.0, 90.0)


@dataclass(frozen=True)
class FrictionResult:
    """mu = tan(alpha) per trial (ndarray (n,)) with statistics of mu and of alpha (deg)."""

    mu: np.ndarray
    mu_summary: Summary
    angle_summary: Summary

    def to_dict(self) -> dict:
        return {"mu": self.mu_summary.to_dict(), "angle_deg": self.angle_summary.to_dict(),
                "range": [float(self.mu.min()), float(self.mu.max())]}


def friction_from_angles(angles_deg, field: str = "tilt angle") -> FrictionResult:
    """mu = tan(alpha) for each tilt angle at slide onset (degrees, each in (0, 90))."""
    a = np.asarray(angles_deg, dtype=np.float64).ravel()
    if a.size == 0:
        raise ConfigError(f"{field}: no readings")
    for i, v in enumerate(a):
        check_range(f"{field}[{i}] (deg)", float(v), 0.0, 90.0, low_open=True, high_open=True)
    mu = np.tan(np.radians(a))
    return FrictionResult(mu, summarize(mu, field="mu"), summarize(a, field=field))


def along_plate_coordinate(positions, plate_angle, hinge=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Downslope coordinate (m) of points (n,3) on a plate tilted about the world y axis through
    `hinge`, raised on its +x side: at angle alpha (rad, (n,) or scalar) the uphill unit vector is
    u = (cos alpha, 0, sin alpha); returns -(p - hinge) . u (grows as the body slides down)."""
    p = np.asarray(positions, dtype=np.float64) - np.asarray(hinge, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ConfigError(f"positions has shape {p.shape}, expected (n, 3)")
    a = np.broadcast_to(np.asarray(plate_angle, dtype=np.float64), (p.shape[0],))
    return -(p[:, 0] * np.cos(a) + p[:, 2] * np.sin(a))


def cumulative_rotation(time, angular_velocity, axis=(0.0, 1.0, 0.0)) -> np.ndarray:
    """Rotation angle (rad, (n,)) about a fixed unit `axis`, by trapezoidal integration of the
    world-frame angular velocity (n,3) rad/s over `time` (n,) s; starts at 0."""
    t = np.asarray(time, dtype=np.float64)
    w = np.asarray(angular_velocity, dtype=np.float64)
    ax = np.asarray(axis, dtype=np.float64)
    if w.shape != (t.size, 3):
        raise ConfigError(f"angular_velocity has shape {w.shape}, expected ({t.size}, 3)")
    ax = ax / np.linalg.norm(ax)
    wa = w @ ax
    out = np.zeros_like(t)
    out[1:] = np.cumsum(0.5 * (wa[1:] + wa[:-1]) * np.diff(t))
    return out


@dataclass(frozen=True)
class OnsetResult:
    """Slide onset found in a tilt log.

    mode: "sliding" if the body slid (possibly after rolling), "rolling" if it only rolled,
    "none" if it did not move. index/time/angle_deg/mu: the sliding onset (None unless it slid);
    rolling_index/rolling_angle_deg: the onset of rolling, if rolling came first.
    """

    mode: str
    index: int | None
    time: float | None
    angle_deg: float | None
    mu: float | None
    rolling_index: int | None
    rolling_angle_deg: float | None

    def to_dict(self) -> dict:
        return dict(self.__dict__)


def _first_run(cond: np.ndarray, length: int) -> int | None:
    """First index that starts `length` consecutive True values."""
    if cond.size < length:
        return None
    run = np.convolve(cond.astype(np.int64), np.ones(length, dtype=np.int64), mode="valid")
    hits = np.flatnonzero(run == length)
    return int(hits[0]) if hits.size else None


def _backtrack(magnitude: np.ndarray, k: int, level: float) -> int:
    quiet = np.flatnonzero(magnitude[: k + 1] <= level)
    return int(quiet[-1]) if quiet.size else 0


def detect_slide_onset(time, plate_angle, position_along_plate, rotation=None, radius: float | None = None,
                       *, angle_unit: str = "rad", slide_threshold: float = 1e-3,
                       move_threshold: float = 1e-3, slip_fraction: float = 0.5, min_consecutive: int = 3,
                       backtrack_fraction: float = 0.1) -> OnsetResult:
    """Onset of sliding (not rolling) of a body on a slowly tilting plate.

    time (n,) s increasing; plate_angle (n,) in `angle_unit` ("rad" or "deg");
    position_along_plate (n,) m, downslope (see `along_plate_coordinate`); rotation (n,) rad,
    cumulative about the hinge axis, positive rolling downslope (see `cumulative_rotation`),
    with radius (m) the rolling radius. Thresholds: see the module docstring.
    Returns an OnsetResult; mu = tan(plate angle at the sliding onset).
    """
    t = np.asarray(time, dtype=np.float64).ravel()
    ang = np.asarray(plate_angle, dtype=np.float64).ravel()
    d = np.asarray(position_along_plate, dtype=np.float64).ravel()
    n = t.size
    if angle_unit not in ("rad", "deg"):
        raise ConfigError(f"angle_unit = {angle_unit!r} is not one of ['rad', 'deg']")
    for name, arr in (("plate_angle", ang), ("position_along_plate", d)):
        if arr.size != n:
            raise ConfigError(f"{name} has {arr.size} samples, time has {n}")
        if not np.isfinite(arr).all():
            raise ConfigError(f"{name}[{int(np.flatnonzero(~np.isfinite(arr))[0])}] is not finite")
    if n < 2 or np.any(np.diff(t) <= 0):
        raise ConfigError("time must hold >= 2 strictly increasing samples")
    check_range("slide_threshold", slide_threshold, 0.0, None, low_open=True)
    check_range("move_threshold", move_threshold, 0.0, None, low_open=True)
    check_range("slip_fraction", slip_fraction, 0.0, 1.0)
    check_range("backtrack_fraction", backtrack_fraction, 0.0, 1.0)
    check_range("min_consecutive", min_consecutive, 1, n)
    min_consecutive = int(min_consecutive)
    ang_rad = np.radians(ang) if angle_unit == "deg" else ang

    disp = d - d[0]
    if rotation is None:
        roll = np.zeros(n)
    else:
        phi = np.asarray(rotation, dtype=np.float64).ravel()
        if phi.size != n:
            raise ConfigError(f"rotation has {phi.size} samples, time has {n}")
        if radius is None:
            raise ConfigError("radius is required with rotation (the rolling radius, m)")
        check_range("radius", radius, 0.0, None, low_open=True)
        roll = radius * (phi - phi[0])
    slip = np.abs(disp - roll)
    moved = np.abs(disp)

    sliding = (slip >= slide_threshold) & (slip >= slip_fraction * moved)
    rolling = (moved >= move_threshold) & ~sliding
    k_slide = _first_run(sliding, min_consecutive)
    k_roll = _first_run(rolling, min_consecutive)

    roll_idx = roll_ang = None
    if k_roll is not None and (k_slide is None or k_roll < k_slide):
        roll_idx = _backtrack(moved, k_roll, backtrack_fraction * move_threshold)
        roll_ang = math.degrees(ang_rad[roll_idx])
    if k_slide is None:
        return OnsetResult("rolling" if roll_idx is not None else "none", None, None, None, None,
                           roll_idx, roll_ang)
    j = _backtrack(slip, k_slide, backtrack_fraction * slide_threshold)
    if roll_idx is not None:
        j = max(j, roll_idx)
    alpha = float(ang_rad[j])
    return OnsetResult("sliding", j, float(t[j]), math.degrees(alpha), math.tan(alpha), roll_idx, roll_ang)
