"""Particle size distributions from measured coefficients of variation.

Sizes are per-particle scale factors (dimensionless, mean 1) on a template: ``length`` and
``diameter`` for rods, ``area`` for leaves, ``diameter`` for spheres.

Two ways to use them:
* continuous: ``sample_scale_factors`` draws each factor from a normal truncated at
  ±``truncation`` parent standard deviations, with the parent's spread widened so that the
  *truncated* distribution has exactly the requested mean and CV. Every particle is then its
  own template (its own mass properties), which is expensive on the engine side.
* quantised: ``size_classes`` gives K discrete factors with probabilities (a Gauss quadrature
  of the same truncated normal), which reproduces the mean and the CV exactly, and every moment
  up to order 2K - 1 of the truncated normal; a product over factors for rods. Each class is one
  template (``size_class_templates``), each particle draws its class (``sample_classes``).
"""

from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np
from scipy import special, stats

from warpdem.errors import ConfigError, check_range
from warpdem.shapes.builders import ClumpShape, leaf, rod, sphere

DEFAULT_TRUNCATION = 2.0   # parent standard deviations either side of the mean
DEFAULT_CLASSES = 5
MAX_CV = 0.3               # beyond this a truncated normal scale factor is a poor model
_QUADRATURE_NODES = 400    # Gauss-Legendre nodes discretising the truncated normal (exact to
                           # degree 799 on a smooth density: far beyond what K <= 15 needs)


def _truncated_std_ratio(truncation: float) -> float:
    """Std of a standard normal truncated to [-k, k] (less than 1)."""
    k = truncation
    mass = math.erf(k / math.sqrt(2.0))
    pdf = math.exp(-0.5 * k * k) / math.sqrt(2.0 * math.pi)
    return math.sqrt(1.0 - 2.0 * k * pdf / mass)


def _check_cv(field_name: str, cv: float, truncation: float) -> float:
    cv = check_range(field_name, cv, 0.0, MAX_CV)
    parent = cv / _truncated_std_ratio(truncation)
    if 1.0 - truncation * parent <= 0.0:
        raise ConfigError(f"{field_name} = {cv!r} with truncation = {truncation!r} allows factors <= 0; "
                          f"allowed: cv < {_truncated_std_ratio(truncation) / truncation:.4g}")
    return cv


def truncated_normal_factors(rng: np.random.Generator, n: int, cv: float, *, mean: float = 1.0,
                             truncation: float = DEFAULT_TRUNCATION) -> np.ndarray:
    """(n,) samples with the given ``mean`` and coefficient of variation ``cv`` (of the samples'
    distribution, after truncation), lying within mean (1 ± truncation x parent sigma)."""
    if not isinstance(rng, np.random.Generator):
        raise ConfigError(f"rng = {rng!r} must be a numpy.random.Generator (seeded)")
    if isinstance(n, bool) or int(n) != n or n < 0:
        raise ConfigError(f"n = {n!r} must be an integer >= 0")
    truncation = check_range("truncation", truncation, 0.5, 10.0)
    mean = check_range("mean", mean, 0.0, None, low_open=True)
    cv = _check_cv("cv", cv, truncation)
    if cv == 0.0:
        return np.full(int(n), mean)
    sigma = cv * mean / _truncated_std_ratio(truncation)
    return stats.truncnorm.rvs(-truncation, truncation, loc=mean, scale=sigma, size=int(n), random_state=rng)


def sample_scale_factors(rng: np.random.Generator, n: int, cvs: Mapping[str, float], *,
                         truncation: float = DEFAULT_TRUNCATION) -> dict[str, np.ndarray]:
    """Independent per-particle factors {name: (n,)} for each named CV (e.g. length, diameter)."""
    return {name: truncated_normal_factors(rng, n, cv, truncation=truncation) for name, cv in cvs.items()}


@functools.lru_cache(maxsize=64)
def _truncated_normal_gauss(k_nodes: int, truncation: float):
    """Gauss quadrature nodes/weights of the standard normal truncated to [-t, t], rescaled to
    unit variance. Golub-Welsch on recurrence coefficients from a Stieltjes procedure over a
    fine Gauss-Legendre discretisation of the density."""
    t = truncation
    x, w = special.roots_legendre(_QUADRATURE_NODES)
    x = x * t
    w = w * t * np.exp(-0.5 * x * x)
    w /= w.sum()
    alpha = np.zeros(k_nodes)
    beta = np.zeros(k_nodes)
    p_prev = np.zeros_like(x)
    p = np.ones_like(x)
    norm_prev = 1.0
    for j in range(k_nodes):
        norm = float(w @ (p * p))
        alpha[j] = float(w @ (x * p * p)) / norm
        beta[j] = norm / norm_prev if j > 0 else 1.0
        p_next = (x - alpha[j]) * p - (beta[j] * p_prev if j > 0 else 0.0)
        p_prev, p, norm_prev = p, p_next, norm
    jacobi = np.diag(alpha) + np.diag(np.sqrt(beta[1:]), 1) + np.diag(np.sqrt(beta[1:]), -1)
    nodes, vecs = np.linalg.eigh(jacobi)
    weights = vecs[0] ** 2
    weights /= weights.sum()
    nodes = 0.5 * (nodes - nodes[::-1])  # the measure is symmetric: remove round-off asymmetry
    weights = 0.5 * (weights + weights[::-1])
    std = math.sqrt(float(weights @ nodes**2))
    return nodes / std, weights


def size_classes(cv: float, k: int = DEFAULT_CLASSES, *,
                 truncation: float = DEFAULT_TRUNCATION) -> tuple[np.ndarray, np.ndarray]:
    """K discrete scale factors (k,) ascending and their probabilities (k,) with mean exactly 1
    and CV exactly ``cv``; the factors lie inside the truncation interval. cv = 0 gives one
    class (factor 1); k >= 2 is needed otherwise."""
    truncation = check_range("truncation", truncation, 0.5, 10.0)
    cv = _check_cv("cv", cv, truncation)
    if isinstance(k, bool) or int(k) != k:
        raise ConfigError(f"k = {k!r} must be an integer in [1, 15]")
    k = int(check_range("k", k, 1, 15))
    if cv == 0.0:
        return np.ones(1), np.ones(1)
    if k < 2:
        raise ConfigError(f"k = {k} cannot reproduce cv = {cv!r} > 0; allowed: k >= 2")
    z, p = _truncated_normal_gauss(k, truncation)
    return 1.0 + cv * z, p.copy()


@dataclass(frozen=True, eq=False)
class SizeClasses:
    """Discrete size classes over several factors: names (d,), factors (m, d), probabilities (m,)."""

    names: tuple
    factors: np.ndarray
    probabilities: np.ndarray

    def factor(self, name: str) -> np.ndarray:
        return self.factors[:, self.names.index(name)]

    def __len__(self) -> int:
        return len(self.probabilities)


def size_classes_for(cvs: Mapping[str, float], k: int | Mapping[str, int] = DEFAULT_CLASSES, *,
                     truncation: float = DEFAULT_TRUNCATION) -> SizeClasses:
    """Product of per-factor classes, factors independent (the study gives no correlation).
    k: classes per factor (an int for all, or {name: k}). A rod at K = 5 has 25 classes."""
    names = tuple(cvs)
    per = []
    for name in names:
        kn = k[name] if isinstance(k, Mapping) else k
        per.append(size_classes(cvs[name], kn, truncation=truncation))
    factors = np.array(list(itertools.product(*[f for f, _ in per]))).reshape(-1, len(names))
    probs = np.array([math.prod(c) for c in itertools.product(*[p for _, p in per])])
    return SizeClasses(names=names, factors=factors, probabilities=probs)


def sample_classes(rng: np.random.Generator, n: int, classes: SizeClasses) -> np.ndarray:
    """(n,) class indices drawn with the class probabilities."""
    if not isinstance(rng, np.random.Generator):
        raise ConfigError(f"rng = {rng!r} must be a numpy.random.Generator (seeded)")
    return rng.choice(len(classes), size=int(n), p=classes.probabilities)


def scale_shape(shape: ClumpShape, *, length: float = 1.0, diameter: float = 1.0, area: float = 1.0,
                name: str | None = None) -> ClumpShape:
    """A rebuilt copy of ``shape`` scaled by dimensionless factors.

    rod: length x ``length``, diameter x ``diameter``, same sphere count (spacing follows);
    leaf: planform area x ``area`` at the same thickness, aspect and relative spacing (the
    sphere count follows the area); sphere: diameter x ``diameter``. A factor that does not
    apply to the kind must stay 1.
    """
    length = check_range("length factor", length, 0.0, None, low_open=True)
    diameter = check_range("diameter factor", diameter, 0.0, None, low_open=True)
    area = check_range("area factor", area, 0.0, None, low_open=True)
    b = shape.build
    new_name = name or shape.name
    if shape.kind == "rod":
        if area != 1.0:
            raise ConfigError(f"area factor = {area!r} does not apply to rod {shape.name!r}; allowed: 1")
        return rod(b["length"] * length, b["diameter"] * diameter, spheres=b["spheres"], name=new_name)
    if shape.kind == "leaf":
        if length != 1.0 or diameter != 1.0:
            raise ConfigError(f"length/diameter factors = {length!r}/{diameter!r} do not apply to leaf "
                              f"{shape.name!r}; allowed: 1 (use the area factor)")
        return leaf(b["area"] * area, b["thickness"], aspect=b["aspect"], spacing_ratio=b["spacing_ratio"],
                    planform=b["planform"], name=new_name)
    if shape.kind == "sphere":
        if length != 1.0 or area != 1.0:
            raise ConfigError(f"only the diameter factor applies to sphere {shape.name!r}")
        return sphere(b["diameter"] * diameter, name=new_name)
    raise ConfigError(f"shape kind = {shape.kind!r} cannot be scaled; allowed: rod, leaf, sphere")


def size_class_templates(shape: ClumpShape, classes: SizeClasses) -> list[ClumpShape]:
    """One template per class, named ``<name>[length=1.052,diameter=0.981]``."""
    out = []
    for row in classes.factors:
        factors = dict(zip(classes.names, (float(v) for v in row)))
        label = ",".join(f"{k}={v:.4f}" for k, v in factors.items())
        out.append(scale_shape(shape, name=f"{shape.name}[{label}]", **factors))
    return out


# ------------------------------------------------------------------ size distributions as labs state them
#: how a polydisperse sample's sizes can be stated (warpdem.effects.SizePolydispersity)
SIZE_DISTRIBUTIONS = ("three_point", "normal", "lognormal", "classes")
SIZE_MEASURES = ("number", "mass")


def size_statistics(factors, probabilities) -> dict:
    """Mean and CV of isotropic size factors (k,) with number probabilities (k,), by number and
    by mass (a particle's mass goes with factor^3)."""
    f = np.asarray(factors, dtype=np.float64)
    p = np.asarray(probabilities, dtype=np.float64)
    p = p / p.sum()
    q = p * f**3
    q = q / q.sum()
    out = {}
    for measure, w in (("number", p), ("mass", q)):
        mean = float(w @ f)
        out[f"mean_by_{measure}"] = mean
        out[f"cv_by_{measure}"] = math.sqrt(max(float(w @ (f - mean) ** 2), 0.0)) / mean
    return out


def _to_number(factors: np.ndarray, weights: np.ndarray, by: str) -> tuple[np.ndarray, np.ndarray]:
    """Weights in the measure `by` as number probabilities (mass fraction / factor^3)."""
    p = weights / factors**3 if by == "mass" else weights
    return factors, p / p.sum()


def _positive(field: str, factors: np.ndarray, cv: float, limit: str):
    if factors.min() <= 0.0:
        raise ConfigError(f"{field} = {cv!r} makes the smallest size class {factors.min():.4g} of the mean, not "
                          f"a size; allowed: {limit}")


def distribution_classes(distribution: str, cv: float, *, by: str = "number", k: int = DEFAULT_CLASSES,
                         truncation: float = DEFAULT_TRUNCATION, sizes=None, fractions=None,
                         field: str = "cv", where: str = "") -> tuple[np.ndarray, np.ndarray]:
    """Isotropic size factors (k,) and their number probabilities (k,) whose CV in the measure
    `by` (number or mass) is exactly `cv` and whose mean in that measure is 1:

    * three_point: 1 - a, 1, 1 + a at equal shares, a = sqrt(3/2) cv;
    * normal: a Gauss quadrature of the normal truncated at +-truncation sd (k classes);
    * lognormal: the same quadrature through exp(s x), s solved so the classes have CV cv;
    * classes: a table (a sieve analysis, another code's radii): `sizes` (any size measure,
      proportional to the particle size: radius, diameter, sieve aperture) with `fractions` in
      the measure `by`; its spread about the mean is scaled to CV cv (cv = the table's own CV,
      size_statistics, reproduces the table exactly).
    cv = 0 is one class at factor 1. Errors name `field` (the cv) and `where` + each option."""
    if distribution not in SIZE_DISTRIBUTIONS:
        raise ConfigError(f"{where}distribution = {distribution!r}; allowed: {list(SIZE_DISTRIBUTIONS)}")
    if by not in SIZE_MEASURES:
        raise ConfigError(f"{where}by = {by!r}; allowed: {list(SIZE_MEASURES)}")
    if distribution != "classes" and (sizes is not None or fractions is not None):
        raise ConfigError(f"{where}sizes/fractions are for distribution = 'classes', not {distribution!r}")
    cv = check_range(field, cv, 0.0, None)
    if distribution == "classes":
        sizes, fractions = _class_table(sizes, fractions, where)
    if cv == 0.0:
        return np.ones(1), np.ones(1)
    if distribution == "three_point":
        a = math.sqrt(1.5) * cv
        f, w = np.array([1.0 - a, 1.0, 1.0 + a]), np.full(3, 1.0 / 3.0)
        _positive(field, f, cv, f"< {1.0 / math.sqrt(1.5):.4g} (three_point)")
        return _to_number(f, w, by)
    if distribution == "classes":
        w = fractions / fractions.sum()
        mean = float(w @ sizes)
        f0 = sizes / mean
        cv0 = math.sqrt(float(w @ (f0 - 1.0) ** 2))
        if cv0 == 0.0:
            raise ConfigError(f"{where}sizes = {sizes.tolist()!r}: the table has one size only; allowed: two or more "
                              "sizes")
        f = 1.0 + (cv / cv0) * (f0 - 1.0)
        _positive(field, f, cv, f"<= {cv0 / (1.0 - f0.min()):.4g} for this table (its own CV is {cv0:.4g})")
        return _to_number(f, w, by)
    truncation = check_range(f"{where}truncation", truncation, 0.5, 10.0)
    if isinstance(k, bool) or int(k) != k or not 2 <= int(k) <= 15:
        raise ConfigError(f"{where}k = {k!r}: the number of size classes; allowed: a whole number in [2, 15]")
    z, w = _truncated_normal_gauss(int(k), truncation)
    w = w.copy()
    if distribution == "normal":
        f = 1.0 + cv * z
        _positive(field, f, cv, f"< {1.0 / -z.min():.4g} (normal, {int(k)} classes, truncated at "
                                f"{truncation:g} sd)")
        return _to_number(f, w, by)
    x = z * _truncated_std_ratio(truncation)  # the nodes in the parent normal's sd

    def cv_of(s):
        f = np.exp(s * x)
        f = f / (w @ f)
        return math.sqrt(float(w @ (f - 1.0) ** 2))

    hi = 1.0
    while cv_of(hi) < cv:
        hi *= 2.0
        if hi > 64.0:
            raise ConfigError(f"{field} = {cv!r} is beyond what {int(k)} lognormal classes truncated at "
                              f"{truncation:g} sd reach; allowed: < {cv_of(64.0):.4g}")
    from scipy.optimize import brentq

    s = brentq(lambda s: cv_of(s) - cv, 0.0, hi, xtol=1e-15, rtol=1e-15)
    f = np.exp(s * x)
    return _to_number(f / (w @ f), w, by)


def _class_table(sizes, fractions, where: str = "") -> tuple[np.ndarray, np.ndarray]:
    if sizes is None or fractions is None:
        raise ConfigError(f"{where}distribution = 'classes' needs sizes (a list of sizes) and fractions (their "
                          f"shares); given sizes = {sizes!r}, fractions = {fractions!r}")
    out = []
    for field, values in ((f"{where}sizes", sizes), (f"{where}fractions", fractions)):
        if isinstance(values, (str, bytes)) or not hasattr(values, "__len__") or len(values) < 1:
            raise ConfigError(f"{field} = {values!r}: allowed: a list of positive numbers")
        out.append(np.array([check_range(f"{field}[{j}]", v, 0.0, None, low_open=True)
                             for j, v in enumerate(values)], dtype=np.float64))
    if len(out[0]) != len(out[1]):
        raise ConfigError(f"{where}sizes has {len(out[0])} entries and fractions {len(out[1])}; allowed: one "
                          "fraction per size")
    if len(out[0]) > 25:
        raise ConfigError(f"{where}sizes has {len(out[0])} classes; allowed: at most 25 (each is a particle "
                          "template)")
    return out[0], out[1]
