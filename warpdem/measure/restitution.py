"""Coefficient of restitution from the inclined-plate collision test.

The test (reference study): a body falls from rest through a height h0 onto a plate inclined
at 45 deg, rebounds on a parabola and lands on a horizontal receiving plate. The horizontal
landing distance from the impact point is read with the receiving plate at two depths below
the impact point, h1 and h2, giving s1 and s2.

Conventions (derived below and tested by round trip against closed-form and numerically
integrated projectile motion):

* x is horizontal, pointing the way the 45 deg plate deflects the body (its downhill side);
  s1, s2 > 0 are horizontal distances from the impact point to the landing point, in m.
* h0 > 0 is the fall height above the impact point; h1, h2 > 0 are the depths of the receiving
  plate *below* the impact point, in m (h1 != h2; either may be the larger).
* vy is the vertical rebound velocity, positive *downward*. Then the fall to depth h after a
  horizontal run s takes t = s / vx and h = vy t + g t^2 / 2, so with a = vy / vx and
  b = g / (2 vx^2) the two readings give h1 = a s1 + b s1^2 and h2 = a s2 + b s2^2, whence
      vx = sqrt( g s1 s2 (s1 - s2) / (2 (h1 s2 - h2 s1)) ),   vy = h1 vx / s1 - g s1 / (2 vx),
  the study's two equations.
* The plate's outward normal points up and toward +x, 45 deg above the horizontal; the rebound
  velocity points atan(vy / vx) below the horizontal, i.e. 45 deg + atan(vy / vx) away from the
  normal, so its normal component is |v| cos(45 deg + atan(vy / vx)). The incoming velocity
  v0 = sqrt(2 g h0) (straight down) has normal component v0 sin 45 deg. Their ratio is the
  study's e, and equals (vx - vy) / v0. It is the *normal* restitution of a point mass: the
  tangential rebound (friction, tangential restitution) drops out, so the formula is exact for
  any tangential loss; rotation of a real stem after impact is what it ignores.
* Another plate angle a (`plate_angle` [deg], in (0, 90), default 45; the test itself is run on
  PLATE_ANGLE_RANGE, 20 to 80 deg): the outward normal stands
  b = 90 deg - a above the horizontal, the rebound is b + atan(vy / vx) away from it, the
  incoming normal component is v0 cos a = v0 sin b, and e = |v| cos(b + atan(vy / vx)) / (v0 sin b).

Pairing: the study read s1 at h1 for 25 throws and s2 at h2 for 25 *other* throws, so the
natural estimate is e from the group means (`restitution_mean_of_groups`). With per-throw pairs
(both distances for the same throw, as a simulation can record), `restitution_pairs` gives one
e per throw and their statistics. Both call the one formula, `restitution_from_distances`.

Band filter: throws landing outside a marked band (lateral offset from the flight line beyond
a set half width, e.g. because the stem spun off sideways) are discarded (`band_mask`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from warpdem.errors import ConfigError, check_range
from warpdem.measure.stats import Summary, summarize

G = 9.81  # m/s^2
#: plate angle [deg] from the horizontal: the study's 45
PLATE_ANGLE = 45.0
#: [deg] the plate angles the test takes, closed: on a flatter plate a weak rebound falls back
#: onto the plate, on a steeper one the body barely leaves it. The formula holds on (0, 90).
PLATE_ANGLE_RANGE = (20.0, 80.0)


def check_plate_angle(plate_angle, field: str = "plate_angle", test_range: bool = False) -> float:
    """The plate angle [deg] as float, or ConfigError naming `field`, the value and the range:
    (0, 90) for the formula, PLATE_ANGLE_RANGE with test_range=True (a test to run)."""
    if test_range:
        return check_range(field, plate_angle, *PLATE_ANGLE_RANGE)
    return check_range(field, plate_angle, 0.0, 90.0, low_open=True, high_open=True)


def _normal_elevation(plate_angle) -> float:
    """[rad] the elevation of the plate's outward normal above the horizontal, pi/2 - angle
    (pi/4 exactly for the 45 deg plate)."""
    return np.pi / 2 - np.radians(check_plate_angle(plate_angle))


def _as_arrays(**named):
    try:
        arrays = np.broadcast_arrays(*[np.asarray(v, dtype=np.float64) for v in named.values()])
    except ValueError:
        shapes = {k: np.shape(v) for k, v in named.items()}
        raise ConfigError(f"restitution inputs have shapes {shapes} that do not broadcast") from None
    return dict(zip(named, arrays))


def _first_bad(mask, arrays, why):
    idx = np.argwhere(mask)[0]
    where = tuple(int(i) for i in idx)
    label = f"throw {where[0]}" if len(where) == 1 else f"throw {where}" if where else "the throw"
    values = ", ".join(f"{k}={float(a[tuple(idx)]):.6g}" for k, a in arrays.items())
    return ConfigError(f"{label}: {why} ({values}); {int(mask.sum())} such throw(s) in all")


def rebound_velocity(h1, h2, s1, s2, g: float = G, on_invalid: str = "raise"):
    """(vx, vy) of the rebound from the two landing readings, in m/s; vy positive downward.
    Inputs broadcast (any shape, m). Invalid throws raise ConfigError naming the throw index and
    its values, or become NaN with on_invalid="nan"."""
    if on_invalid not in ("raise", "nan"):
        raise ConfigError(f"on_invalid = {on_invalid!r} is not one of ['raise', 'nan']")
    check_range("g", g, 0.0, None, low_open=True)
    a = _as_arrays(h1=h1, h2=h2, s1=s1, s2=s2)
    h1, h2, s1, s2 = a["h1"], a["h2"], a["s1"], a["s2"]
    with np.errstate(divide="ignore", invalid="ignore"):
        radicand = g * s1 * s2 * (s1 - s2) / (2.0 * (h1 * s2 - h2 * s1))
    checks = [
        (~np.isfinite(h1 + h2 + s1 + s2), "a reading is not a finite number"),
        ((h1 <= 0) | (h2 <= 0), "receiving-plate depths h1, h2 must be > 0 (below the impact point)"),
        ((s1 <= 0) | (s2 <= 0), "landing distances s1, s2 must be > 0"),
        (h1 == h2, "h1 == h2: the two receiving-plate depths must differ"),
        (~(radicand > 0) | ~np.isfinite(radicand),
         "g s1 s2 (s1 - s2) / (2 (h1 s2 - h2 s1)) is not > 0, so vx = sqrt(...) is undefined: "
         "the deeper plate must give the longer distance, and by less than a straight line allows"),
    ]
    invalid = np.zeros(h1.shape, dtype=bool)
    for mask, why in checks:
        mask = mask & ~invalid
        if on_invalid == "raise" and mask.any():
            raise _first_bad(mask, a, why)
        invalid |= mask
    with np.errstate(divide="ignore", invalid="ignore"):
        vx = np.sqrt(np.where(invalid, np.nan, radicand))
        vy = h1 * vx / s1 - g * s1 / (2.0 * vx)
    return vx, vy


def restitution_from_distances(h0, h1, h2, s1, s2, g: float = G, on_invalid: str = "raise",
                               plate_angle: float = PLATE_ANGLE):
    """The study's e from fall height h0 and landing distances s1, s2 at depths h1, h2 (all m).

    e = sqrt(vx^2 + vy^2) cos(45 deg + atan(vy / vx)) / (v0 sin 45 deg), v0 = sqrt(2 g h0),
    with vx, vy from `rebound_velocity`. On a plate at plate_angle a [deg] from the horizontal
    (in (0, 90)) the outward normal stands b = 90 deg - a above the horizontal, and
    e = sqrt(vx^2 + vy^2) cos(b + atan(vy / vx)) / (v0 sin b): the rebound's normal component
    over the incoming one, v0 cos a (the 45 deg formula at a = 45). Inputs broadcast; returns a float for scalar inputs,
    else an ndarray of the broadcast shape (one e per throw). A throw where a square root is
    undefined, or whose rebound would point into the plate (e < 0), raises ConfigError naming
    the throw index and values; with on_invalid="nan" it gives NaN instead (for filtering).
    on_invalid="signed" keeps the formula's negative values (NaN only where a square root is
    undefined): no reading, but a continuous one for fitting a simulation that barely rebounds.
    """
    if on_invalid not in ("raise", "nan", "signed"):
        raise ConfigError(f"on_invalid = {on_invalid!r} is not one of ['raise', 'nan', 'signed']")
    beta = _normal_elevation(plate_angle)
    a = _as_arrays(h0=h0, h1=h1, h2=h2, s1=s1, s2=s2)
    scalar = a["h0"].ndim == 0
    vx, vy = rebound_velocity(a["h1"], a["h2"], a["s1"], a["s2"], g=g,
                              on_invalid="nan" if on_invalid == "signed" else on_invalid)
    h0 = a["h0"]
    bad_h0 = ~(h0 > 0) | ~np.isfinite(h0)
    if on_invalid == "raise" and bad_h0.any():
        raise _first_bad(bad_h0, a, "fall height h0 must be a finite number > 0")
    with np.errstate(divide="ignore", invalid="ignore"):
        v0 = np.sqrt(np.where(bad_h0, np.nan, 2.0 * g * h0))
        speed = np.hypot(vx, vy)
        e = speed * np.cos(beta + np.arctan(vy / vx)) / (v0 * np.sin(beta))
    into_plate = e < 0
    if on_invalid == "raise" and into_plate.any():
        raise _first_bad(into_plate, a, "the rebound velocity points into the plate (e < 0): "
                         f"the readings are inconsistent with a rebound off a {float(plate_angle):g} deg plate")
    if on_invalid != "signed":
        e = np.where(into_plate, np.nan, e)
    return float(e) if scalar else e


def forward_rebound_velocity(e, h0, g: float = G, tangential_ratio=1.0, plate_angle: float = PLATE_ANGLE):
    """Forward model: rebound (vx, vy) in m/s, vy positive downward, of a point mass falling from
    rest through h0 (m) onto a plate at plate_angle a [deg] (default 45) with normal restitution e
    and tangential velocity ratio tangential_ratio (1 = frictionless; the study's formula does not
    depend on it).

    Incoming v = (0, -v0) (x, up); plate normal n = (sin a, cos a), downhill tangent
    t = (cos a, -sin a). v.n = -v0 cos a, v.t = v0 sin a; after impact e v0 cos a along n and
    r v0 sin a along t: vx = v0 sin a cos a (e + r) = v0 sin 2a (e + r) / 2,
    vy(down) = v0 (r sin^2 a - e cos^2 a) = v0 (r (1 - cos 2a) - e (1 + cos 2a)) / 2;
    at 45 deg vx = v0 (e + r)/2, vy(down) = v0 (r - e)/2.
    """
    e = np.asarray(e, dtype=np.float64)
    r = np.asarray(tangential_ratio, dtype=np.float64)
    v0 = np.sqrt(2.0 * g * np.asarray(h0, dtype=np.float64))
    a = np.radians(check_plate_angle(plate_angle))
    # cos 2a as sin(pi/2 - 2a): exactly 0 (and sin 2a exactly 1) on the 45 deg plate
    sin2a, cos2a = np.sin(2.0 * a), np.sin(np.pi / 2 - 2.0 * a)
    return 0.5 * sin2a * v0 * (e + r), 0.5 * v0 * (r * (1.0 - cos2a) - e * (1.0 + cos2a))


def forward_landing_distances(e, h0, h1, h2, g: float = G, tangential_ratio=1.0, plate_angle: float = PLATE_ANGLE):
    """Closed-form landing distances (s1, s2) in m at depths h1, h2 (m) below the impact point
    for the forward model of `forward_rebound_velocity`. Solves h = vy t + g t^2/2 for t > 0,
    s = vx t. Inputs broadcast."""
    vx, vy = forward_rebound_velocity(e, h0, g, tangential_ratio, plate_angle)
    if np.any(vx <= 0):
        raise ConfigError("forward model: e + tangential_ratio must be > 0 so the body leaves the plate")

    def distance(h):
        h = np.asarray(h, dtype=np.float64)
        t = (-vy + np.sqrt(vy * vy + 2.0 * g * h)) / g
        return vx * t

    return distance(h1), distance(h2)


def band_mask(lateral_offset, half_width: float) -> np.ndarray:
    """True for throws whose landing point lies inside the marked band: |lateral offset from the
    flight line| <= half_width (m). Non-finite offsets (no landing recorded) are outside."""
    check_range("band half_width", half_width, 0.0, None, low_open=True)
    off = np.asarray(lateral_offset, dtype=np.float64)
    return np.isfinite(off) & (np.abs(off) <= half_width)


@dataclass(frozen=True)
class PairsResult:
    """Per-throw e (ndarray (n,), NaN where discarded) and the Summary of the valid ones."""

    e: np.ndarray
    valid: np.ndarray
    summary: Summary

    def to_dict(self) -> dict:
        return {"method": "per_throw_pairs", "n_throws": int(self.e.size),
                "n_valid": int(self.valid.sum()), **self.summary.to_dict()}


def restitution_pairs(h0, h1, h2, s1, s2, g: float = G, keep=None, on_invalid: str = "raise",
                      plate_angle: float = PLATE_ANGLE) -> PairsResult:
    """e per throw from per-throw pairs (s1[i], s2[i]) and its statistics.
    keep: optional boolean mask (n,) (e.g. `band_mask`); on_invalid="nan" drops throws where
    the formula is undefined instead of raising; plate_angle [deg] as in restitution_from_distances."""
    e = np.atleast_1d(restitution_from_distances(h0, h1, h2, s1, s2, g=g, on_invalid=on_invalid,
                                                 plate_angle=plate_angle))
    valid = np.isfinite(e)
    if keep is not None:
        keep = np.asarray(keep, dtype=bool)
        if keep.shape != e.shape:
            raise ConfigError(f"keep has shape {keep.shape}, expected {e.shape} (one per throw)")
        valid &= keep
    if not valid.any():
        raise ConfigError("no valid throw left after filtering: cannot compute e")
    return PairsResult(np.where(valid, e, np.nan), valid, summarize(e[valid], field="e"))


@dataclass(frozen=True)
class GroupsResult:
    """e from the group means of s1 (n1 throws at h1) and s2 (n2 throws at h2).
    sem: standard deviation of e propagated linearly from the standard errors of the two means."""

    e: float
    sem: float
    s1: Summary
    s2: Summary
    h0: float
    h1: float
    h2: float

    @property
    def n(self) -> int:
        return self.s1.n + self.s2.n

    def to_dict(self) -> dict:
        return {"method": "mean_of_groups", "e": self.e, "sem": self.sem, "n": self.n,
                "h0": self.h0, "h1": self.h1, "h2": self.h2,
                "s1": self.s1.to_dict(), "s2": self.s2.to_dict()}


def restitution_mean_of_groups(h0: float, h1: float, s1_values, h2: float, s2_values,
                               g: float = G, plate_angle: float = PLATE_ANGLE) -> GroupsResult:
    """The study's pairing: s1 read at depth h1 over one group of throws, s2 at h2 over another
    (m); e = restitution_from_distances(h0, h1, h2, mean s1, mean s2, plate_angle=...). Needs
    >= 2 throws per group for an uncertainty; sem by first-order propagation (central differences)."""
    a = summarize(s1_values, field="s1")
    b = summarize(s2_values, field="s2")
    e = restitution_from_distances(h0, h1, h2, a.mean, b.mean, g=g, plate_angle=plate_angle)
    var = 0.0
    for which, summ in ((0, a), (1, b)):
        step = 1e-6 * summ.mean
        plus = [a.mean, b.mean]
        minus = [a.mean, b.mean]
        plus[which] += step
        minus[which] -= step
        de = (restitution_from_distances(h0, h1, h2, *plus, g=g, plate_angle=plate_angle)
              - restitution_from_distances(h0, h1, h2, *minus, g=g, plate_angle=plate_angle)) / (2 * step)
        var += (de * summ.sem) ** 2
    return GroupsResult(float(e), float(np.sqrt(var)), a, b, float(h0), float(h1), float(h2))
