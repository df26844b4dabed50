"""Experimental designs as coded matrices of shape (n_runs, n_factors).

Coded levels: -1 = low, +1 = high, 0 = centre (axial points of a rotatable central composite
design lie outside [-1, 1]). Matrices come from pyDOE3 and scipy.stats.qmc; this module adds the
choices the reference study made (20-run Plackett-Burman for 14 factors, centre runs, the
equal-increment steepest-ascent path) and a dispatcher `make_design(spec)` for configs.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np
import pyDOE3
from scipy.stats import qmc

from warpdem.errors import ConfigError

# Run counts pyDOE3.pbdesign can build (Sylvester 2^m and Paley 12, 20 constructions).
PB_RUNS = (8, 12, 16, 20, 24)


def _check_int(field: str, value, low: int, high: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low or (
            high is not None and value > high):
        rng = f"[{low}, {high}]" if high is not None else f">= {low}"
        raise ConfigError(f"{field} = {value!r} must be an integer {rng}")
    return int(value)


def centre_points(n_factors: int, n_center: int) -> np.ndarray:
    return np.zeros((_check_int("center", n_center, 0), n_factors))


def plackett_burman(n_factors: int, runs: int | None = None, center: int = 0,
                    min_error_df: int = 4) -> np.ndarray:
    """Two-level Plackett-Burman screening design, shape (runs + center, n_factors).

    The first `n_factors` columns of pyDOE3.pbdesign(runs - 1); for 14 factors and 20 runs that
    is the study's design. With `runs=None` the smallest run count in PB_RUNS leaves at least
    `min_error_df` unused columns for the error estimate (14 factors -> 20 runs).
    `center` centre runs (all zeros) are appended for the curvature check.
    """
    k = _check_int("n_factors", n_factors, 1, PB_RUNS[-1] - 1)
    if runs is None:
        ok = [n for n in PB_RUNS if n >= k + 1 + min_error_df] or [n for n in PB_RUNS if n >= k + 1]
        runs = ok[0]
    runs = _check_int("runs", runs, 4)
    if runs not in PB_RUNS:
        raise ConfigError(f"runs = {runs} is not a Plackett-Burman run count; allowed: {PB_RUNS}")
    if runs < k + 1:
        raise ConfigError(f"runs = {runs} is too few for {k} factors; need at least {k + 1}")
    m = np.asarray(pyDOE3.pbdesign(runs - 1), dtype=float)
    assert m.shape == (runs, runs - 1), m.shape
    return np.vstack([m[:, :k], centre_points(k, center)])


def box_behnken(n_factors: int, center: int | None = None) -> np.ndarray:
    """Box-Behnken design with `center` centre points (pyDOE3 default count when None).
    Four factors with 5 centre points give the study's 29 runs."""
    k = _check_int("n_factors", n_factors, 3, 16)
    if center is None:
        return np.asarray(pyDOE3.bbdesign(k), dtype=float)
    c = _check_int("center", center, 0)
    if c == 0:
        # pyDOE3 treats center=0 as "use the default"; build the design without centre rows.
        m = np.asarray(pyDOE3.bbdesign(k, center=1), dtype=float)
        return m[np.any(m != 0.0, axis=1)]
    return np.asarray(pyDOE3.bbdesign(k, center=c), dtype=float)


def central_composite(n_factors: int, center: Sequence[int] = (4, 4), alpha: str = "orthogonal",
                      face: str = "ccc") -> np.ndarray:
    """Central composite design. `center` = (centre runs in the factorial block, in the star
    block); alpha 'orthogonal'|'rotatable'; face 'ccc' (circumscribed: axial points beyond +-1),
    'cci' (inscribed) or 'ccf' (face centred, axial points at +-1)."""
    k = _check_int("n_factors", n_factors, 2, 16)
    if alpha not in ("orthogonal", "rotatable", "o", "r"):
        raise ConfigError(f"alpha = {alpha!r}; allowed: orthogonal, rotatable")
    if face not in ("ccc", "cci", "ccf"):
        raise ConfigError(f"face = {face!r}; allowed: ccc, cci, ccf")
    c = tuple(_check_int("center", int(x), 0) for x in center)
    if len(c) != 2:
        raise ConfigError(f"center = {center!r} must be two counts (factorial block, star block)")
    return np.asarray(pyDOE3.ccdesign(k, center=c, alpha=alpha, face=face), dtype=float)


def full_factorial(levels: Sequence[int]) -> np.ndarray:
    """Full factorial with levels[i] equally spaced levels of factor i over [-1, 1]."""
    lv = [_check_int(f"levels[{i}]", int(x), 2) for i, x in enumerate(levels)]
    m = np.asarray(pyDOE3.fullfact(lv), dtype=float)
    return 2.0 * m / (np.asarray(lv, dtype=float) - 1.0) - 1.0


def two_level_factorial(n_factors: int) -> np.ndarray:
    """2^k full factorial in -1/+1."""
    return np.asarray(pyDOE3.ff2n(_check_int("n_factors", n_factors, 1, 16)), dtype=float)


def fractional_factorial(generators: str) -> np.ndarray:
    """2^(k-p) fractional factorial from a generator string, e.g. 'a b c abc'."""
    if not isinstance(generators, str) or not generators.strip():
        raise ConfigError(f"generators = {generators!r} must be a string like 'a b c abc'")
    return np.asarray(pyDOE3.fracfact(generators), dtype=float)


def latin_hypercube(n_factors: int, samples: int, seed: int = 0) -> np.ndarray:
    """Latin hypercube sample in [-1, 1]^k (scipy.stats.qmc, seeded)."""
    k = _check_int("n_factors", n_factors, 1)
    n = _check_int("samples", samples, 2)
    return 2.0 * qmc.LatinHypercube(d=k, seed=int(seed)).random(n) - 1.0


def steepest_path(coefficients: Sequence[float], n_steps: int, step: float = 1.0,
                  direction: int = +1, include_origin: bool = False) -> np.ndarray:
    """Path of steepest ascent (direction=+1) or descent (-1) from the design centre, in coded
    units, shape (n_steps, k): step i moves the factor with the largest |b| by i*step coded units
    and every other factor j by i*step*b_j/|b_max| (the textbook construction, Montgomery 11.2)."""
    b = np.asarray(coefficients, dtype=float).ravel()
    n = _check_int("n_steps", n_steps, 1)
    if direction not in (1, -1):
        raise ConfigError(f"direction = {direction!r}; allowed: +1 (ascent), -1 (descent)")
    bmax = np.max(np.abs(b)) if b.size else 0.0
    if not bmax > 0.0:
        raise ConfigError("coefficients are all zero; a steepest-ascent path has no direction")
    unit = direction * b / bmax
    first = 0 if include_origin else 1
    i = np.arange(first, first + n, dtype=float)[:, None]
    return i * float(step) * unit[None, :]


def equal_increment_path(start: Sequence[float], end: Sequence[float], n_steps: int) -> np.ndarray:
    """The study's path: n_steps points from start to end (both included) in equal increments,
    shape (n_steps, k), in whatever units start and end are given."""
    a = np.asarray(start, dtype=float).ravel()
    e = np.asarray(end, dtype=float).ravel()
    if a.shape != e.shape:
        raise ConfigError(f"start has {a.size} values and end has {e.size}; they must match")
    n = _check_int("n_steps", n_steps, 2)
    t = np.linspace(0.0, 1.0, n)[:, None]
    return a[None, :] + t * (e - a)[None, :]


def ascent_endpoints(effects: Sequence[float], low: Sequence[float], high: Sequence[float],
                     direction: int = +1) -> tuple[np.ndarray, np.ndarray]:
    """Start and end of the study's path over the screening box: each factor starts at the level
    that gives the lower response (low for a positive effect) and ends at the other one, so the
    response rises along the path (direction=+1) or falls (-1)."""
    eff = np.asarray(effects, dtype=float).ravel()
    lo = np.asarray(low, dtype=float).ravel()
    hi = np.asarray(high, dtype=float).ravel()
    up = (direction * eff) >= 0.0
    return np.where(up, lo, hi), np.where(up, hi, lo)


DESIGN_TYPES = ("plackett-burman", "box-behnken", "central-composite", "full-factorial",
                "two-level-factorial", "fractional-factorial", "latin-hypercube", "points")


def make_design(spec: Mapping[str, Any], n_factors: int) -> np.ndarray:
    """Coded design matrix from a config mapping {type: ..., options...}.

    types: plackett-burman (runs, center), box-behnken (center), central-composite (center,
    alpha, face), full-factorial (levels: int or list), two-level-factorial, fractional-factorial
    (generators), latin-hypercube (samples, seed), points (coded: list of coded rows).
    Every type accepts `replicates` (whole design repeated, default 1).
    """
    spec = dict(spec)
    kind = spec.pop("type", None)
    reps = _check_int("design.replicates", spec.pop("replicates", 1) or 1, 1)
    allowed = {
        "plackett-burman": {"runs", "center", "min_error_df"},
        "box-behnken": {"center"},
        "central-composite": {"center", "alpha", "face"},
        "full-factorial": {"levels"},
        "two-level-factorial": set(),
        "fractional-factorial": {"generators"},
        "latin-hypercube": {"samples", "seed"},
        "points": {"coded"},
    }
    if kind not in allowed:
        raise ConfigError(f"design.type = {kind!r}; allowed: {', '.join(DESIGN_TYPES)}")
    spec = {k: v for k, v in spec.items() if v is not None}
    unknown = set(spec) - allowed[kind]
    if unknown:
        raise ConfigError(f"design options {sorted(unknown)} do not apply to {kind}; allowed: "
                          f"{sorted(allowed[kind])}")
    if kind == "plackett-burman":
        m = plackett_burman(n_factors, spec.get("runs"), spec.get("center", 0),
                            spec.get("min_error_df", 4))
    elif kind == "box-behnken":
        m = box_behnken(n_factors, spec.get("center"))
    elif kind == "central-composite":
        m = central_composite(n_factors, spec.get("center", (4, 4)), spec.get("alpha", "orthogonal"),
                              spec.get("face", "ccc"))
    elif kind == "full-factorial":
        lv = spec.get("levels", 2)
        m = full_factorial([lv] * n_factors if np.isscalar(lv) else list(lv))
    elif kind == "two-level-factorial":
        m = two_level_factorial(n_factors)
    elif kind == "fractional-factorial":
        m = fractional_factorial(spec.get("generators", ""))
    elif kind == "latin-hypercube":
        if "samples" not in spec:
            raise ConfigError("design.samples is required for latin-hypercube")
        m = latin_hypercube(n_factors, spec["samples"], spec.get("seed", 0))
    else:
        if "coded" not in spec:
            raise ConfigError("design.coded (list of coded points) is required for type points")
        m = np.atleast_2d(np.asarray(spec["coded"], dtype=float))
    if m.shape[1] != n_factors:
        raise ConfigError(f"design {kind} has {m.shape[1]} columns but there are {n_factors} factors")
    return np.vstack([m] * reps)
