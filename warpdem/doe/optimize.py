"""Optimise a fitted response model to a target value inside the coded design box, and
summarise verification replicates.

A target response inside the model's range over a k-factor box is met on a (k-1)-dimensional
level set, not at one point. We therefore (1) solve min (f(x) - target)^2 from many seeded
starts, (2) call the answer non-unique when the solutions spread out, and (3) return the
solution nearest the design centre (min |x| subject to f(x) = target), plus the spread.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
from scipy import optimize as sopt
from scipy.stats import qmc

from warpdem.errors import ConfigError


@dataclass
class TargetOptimum:
    """Result of optimise_to_target. Coded arrays: point (k,), solutions (m, k)."""

    factor_names: list[str]
    target: float
    point: np.ndarray
    predicted: float
    reachable: bool
    unique: bool
    solutions: np.ndarray
    spread_min: np.ndarray
    spread_max: np.ndarray
    tolerance: float

    @property
    def distance_from_centre(self) -> float:
        return float(np.linalg.norm(self.point))

    def summary(self, mid: Sequence[float] | None = None, half_range: Sequence[float] | None = None) -> dict:
        d = {
            "target": self.target,
            "predicted": self.predicted,
            "reachable": self.reachable,
            "unique": self.unique,
            "n_solutions": int(self.solutions.shape[0]),
            "coded": dict(zip(self.factor_names, map(float, self.point))),
            "distance_from_centre_coded": self.distance_from_centre,
            "spread_coded": {n: [float(a), float(b)] for n, a, b in
                             zip(self.factor_names, self.spread_min, self.spread_max)},
            "tolerance": self.tolerance,
        }
        if mid is not None and half_range is not None:
            c, h = np.asarray(mid, float), np.asarray(half_range, float)
            d["real"] = dict(zip(self.factor_names, map(float, c + h * self.point)))
            d["spread_real"] = {n: [float(ci + hi * a), float(ci + hi * b)] for n, ci, hi, a, b in
                                zip(self.factor_names, c, h, self.spread_min, self.spread_max)}
        if not self.reachable:
            d["note"] = "target outside the model's range in the box; point is the closest reachable"
        elif not self.unique:
            d["note"] = ("target is met on a level set (many solutions); point is the solution "
                         "nearest the design centre, spread_* gives the range of solutions found")
        return d


def optimise_to_target(predict: Callable[[np.ndarray], np.ndarray], factor_names: Sequence[str],
                       target: float, bound: float = 1.0, n_starts: int = 32, seed: int = 0,
                       tolerance: float | None = None, unique_radius: float = 1e-3) -> TargetOptimum:
    """Find x in [-bound, bound]^k with predict(x) = target.

    predict maps coded points (m, k) -> (m,). tolerance: |f - target| accepted as a solution
    (default 1e-6 * max(1, |target|)). unique_radius: solutions farther apart than this (coded
    units) make the answer non-unique."""
    names = list(factor_names)
    k = len(names)
    if k < 1:
        raise ConfigError("factor_names is empty; nothing to optimise")
    target = float(target)
    if not math.isfinite(target):
        raise ConfigError(f"target = {target!r} must be finite")
    if not bound > 0:
        raise ConfigError(f"bound = {bound!r} must be positive")
    tol = 1e-6 * max(1.0, abs(target)) if tolerance is None else float(tolerance)
    box = [(-bound, bound)] * k

    def f1(x):
        return float(predict(np.asarray(x, dtype=float)[None, :])[0])

    step = 1e-6 * max(1.0, bound)
    shifts = np.vstack([np.zeros(k), step * np.eye(k), -step * np.eye(k)])

    def f_and_grad(x):
        # one batched call: f(x) and central differences along every axis
        v = predict(np.asarray(x, dtype=float)[None, :] + shifts)
        return float(v[0]), (v[1 : k + 1] - v[k + 1 :]) / (2.0 * step)

    def sq(x):
        f, g = f_and_grad(x)
        return (f - target) ** 2, 2.0 * (f - target) * g

    # Sobol wants a power-of-two count; round up so the starts stay balanced
    n_sobol = 1 << max(0, int(n_starts) - 1).bit_length()
    starts = bound * (2.0 * qmc.Sobol(d=k, scramble=True, seed=seed).random(n_sobol) - 1.0)
    starts = np.vstack([np.zeros(k), starts])
    found = []
    for s in starts:
        r = sopt.minimize(sq, s, jac=True, method="L-BFGS-B", bounds=box,
                          options={"ftol": 1e-15, "gtol": 1e-12})
        x = np.clip(r.x, -bound, bound)
        found.append((abs(f1(x) - target), x))
    errs = np.array([e for e, _ in found])
    pts = np.array([x for _, x in found])
    ok = errs <= tol
    if not np.any(ok):
        best = int(np.argmin(errs))
        x = pts[best]
        return TargetOptimum(names, target, x, f1(x), False, True, pts[best : best + 1], x.copy(), x.copy(), tol)
    sols = pts[ok]
    # nearest the centre: min |x|^2 on the level set, started from the closest few solutions
    order = np.argsort(np.sum(sols**2, axis=1))
    best_x, best_norm = sols[order[0]], float(np.sum(sols[order[0]] ** 2))
    cons = {"type": "eq", "fun": lambda x: f1(x) - target, "jac": lambda x: f_and_grad(x)[1]}
    for i in order[: min(8, order.size)]:
        r = sopt.minimize(lambda x: (float(np.sum(x * x)), 2.0 * x), sols[i], jac=True,
                          method="SLSQP", bounds=box, constraints=[cons],
                          options={"ftol": 1e-14, "maxiter": 500})
        x = np.clip(r.x, -bound, bound)
        if abs(f1(x) - target) <= tol and float(np.sum(x * x)) < best_norm:
            best_x, best_norm = x, float(np.sum(x * x))
    spread_min, spread_max = sols.min(axis=0), sols.max(axis=0)
    unique = bool(np.max(spread_max - spread_min) <= unique_radius)
    return TargetOptimum(names, target, best_x, f1(best_x), True, unique, sols, spread_min, spread_max, tol)


def verification_stats(values: Sequence[float], target: float) -> dict:
    """Replicates at the optimum: mean, sample sd (ddof 1), CV %, relative error of the mean
    to the target (fraction and %), per-run relative errors."""
    v = np.asarray(values, dtype=float).ravel()
    if v.size == 0:
        raise ConfigError("verification values are empty; at least one replicate is needed")
    if not np.all(np.isfinite(v)):
        raise ConfigError(f"verification values contain non-finite entries: {v.tolist()}")
    target = float(target)
    if target == 0.0:
        raise ConfigError("target = 0.0: relative error to target is undefined")
    mean = float(v.mean())
    sd = float(v.std(ddof=1)) if v.size > 1 else math.nan
    rel = abs(mean - target) / abs(target)
    return {
        "n": int(v.size),
        "values": v.tolist(),
        "mean": mean,
        "sd": None if math.isnan(sd) else sd,
        "cv_percent": None if math.isnan(sd) else 100.0 * sd / mean,
        "target": target,
        "relative_error": rel,
        "relative_error_percent": 100.0 * rel,
        "run_relative_errors": (np.abs(v - target) / abs(target)).tolist(),
    }
