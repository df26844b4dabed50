"""Least-squares models and ANOVA for designed experiments (NumPy/SciPy only).

Points are coded, shape (n_runs, n_factors); responses shape (n_runs,). A model is a list of
terms, each an exponent tuple over the factors: () -> '1', (1,0) -> 'x3', (1,1) -> 'x3*x5',
(2,0) -> 'x3^2' (factor names from the caller).

Per-term sums of squares are PARTIAL (Type III, "adjusted"): SS of a term = increase of the
residual SS when that single column is dropped from the full model. This is what Design-Expert
reports by default; for orthogonal designs (factorials, Plackett-Burman) it equals the sequential
SS, for Box-Behnken the squared terms are correlated and the two differ.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from math import comb
from typing import Sequence

import numpy as np
from scipy import stats

from warpdem.errors import ConfigError

Term = tuple[int, ...]
SS_TYPE = "partial (Type III)"


def term_name(term: Term, names: Sequence[str]) -> str:
    parts = []
    for name, power in zip(names, term):
        if power == 1:
            parts.append(name)
        elif power > 1:
            parts.append(f"{name}^{power}")
    return "*".join(parts) if parts else "1"


def linear_terms(k: int) -> list[Term]:
    """Intercept and main effects."""
    terms = [tuple([0] * k)]
    for i in range(k):
        t = [0] * k
        t[i] = 1
        terms.append(tuple(t))
    return terms


def quadratic_terms(k: int) -> list[Term]:
    """Full quadratic: intercept, main effects, two-factor interactions, pure quadratics
    (Design-Expert's order: A, B, ..., AB, AC, ..., A^2, B^2, ...)."""
    terms = linear_terms(k)
    for i, j in itertools.combinations(range(k), 2):
        t = [0] * k
        t[i] = t[j] = 1
        terms.append(tuple(t))
    for i in range(k):
        t = [0] * k
        t[i] = 2
        terms.append(tuple(t))
    return terms


def model_matrix(points: np.ndarray, terms: Sequence[Term]) -> np.ndarray:
    """Columns prod_i x_i^a_i for each term, shape (n_runs, n_terms)."""
    x = np.atleast_2d(np.asarray(points, dtype=float))
    cols = [np.prod(x ** np.asarray(t, dtype=float)[None, :], axis=1) for t in terms]
    return np.column_stack(cols)


def _none_if_nan(v):
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


@dataclass
class ModelFit:
    """An ordinary-least-squares fit with its ANOVA. Arrays: points (n, k) coded, y (n,),
    coef/se/t/p_coef (p,) in term order, fitted/residuals/leverage (n,)."""

    factor_names: list[str]
    terms: list[Term]
    points: np.ndarray
    y: np.ndarray
    coef: np.ndarray
    se: np.ndarray
    fitted: np.ndarray
    residuals: np.ndarray
    leverage: np.ndarray
    sse: float
    df_resid: int
    sst: float
    term_ss: np.ndarray          # partial SS per term (nan for the intercept)
    extra_names: list[str] = field(default_factory=list)  # non-polynomial columns (curvature)
    pure_error_ss: float = 0.0
    pure_error_df: int = 0

    @property
    def n(self) -> int:
        return self.y.size

    @property
    def p(self) -> int:
        return self.coef.size

    @property
    def names(self) -> list[str]:
        return [term_name(t, self.factor_names) for t in self.terms] + list(self.extra_names)

    @property
    def mse(self) -> float:
        return self.sse / self.df_resid if self.df_resid > 0 else math.nan

    @property
    def t(self) -> np.ndarray:
        with np.errstate(divide="ignore", invalid="ignore"):
            return self.coef / self.se

    @property
    def p_coef(self) -> np.ndarray:
        return 2.0 * stats.t.sf(np.abs(self.t), self.df_resid) if self.df_resid > 0 else \
            np.full(self.p, math.nan)

    @property
    def model_ss(self) -> float:
        return self.sst - self.sse

    @property
    def model_df(self) -> int:
        return self.p - 1

    @property
    def model_F(self) -> float:
        if self.df_resid <= 0 or self.model_df <= 0:
            return math.nan
        return (self.model_ss / self.model_df) / self.mse

    @property
    def model_pvalue(self) -> float:
        F = self.model_F
        return stats.f.sf(F, self.model_df, self.df_resid) if math.isfinite(F) else math.nan

    def term_F(self) -> np.ndarray:
        with np.errstate(divide="ignore", invalid="ignore"):
            return self.term_ss / self.mse

    def term_p(self) -> np.ndarray:
        F = self.term_F()
        out = np.full(F.shape, math.nan)
        ok = np.isfinite(F)
        if self.df_resid > 0:
            out[ok] = stats.f.sf(F[ok], 1, self.df_resid)
        return out

    @property
    def r2(self) -> float:
        return 1.0 - self.sse / self.sst if self.sst > 0 else math.nan

    @property
    def adj_r2(self) -> float:
        if self.df_resid <= 0 or self.sst <= 0:
            return math.nan
        return 1.0 - (self.sse / self.df_resid) / (self.sst / (self.n - 1))

    @property
    def press(self) -> float:
        if np.any(self.leverage > 1.0 - 1e-10):
            return math.nan  # a run with leverage 1 cannot be predicted from the others
        return float(np.sum((self.residuals / (1.0 - self.leverage)) ** 2))

    @property
    def pred_r2(self) -> float:
        pr = self.press
        return 1.0 - pr / self.sst if math.isfinite(pr) and self.sst > 0 else math.nan

    @property
    def std_dev(self) -> float:
        return math.sqrt(self.mse) if self.df_resid > 0 else math.nan

    @property
    def cv_percent(self) -> float:
        return 100.0 * self.std_dev / float(np.mean(self.y))

    @property
    def adeq_precision(self) -> float:
        """Design-Expert's signal-to-noise ratio: range of predictions at the design points over
        the root mean prediction variance p*MSE/n. Above 4 is 'adequate'."""
        if self.df_resid <= 0:
            return math.nan
        return float((self.fitted.max() - self.fitted.min()) / math.sqrt(self.p * self.mse / self.n))

    def lack_of_fit(self) -> dict | None:
        """Lack of fit against pure error from replicated points; None without replicates or
        without lack-of-fit degrees of freedom."""
        df_lof = self.df_resid - self.pure_error_df
        if self.pure_error_df <= 0 or df_lof <= 0:
            return None
        ss_lof = max(self.sse - self.pure_error_ss, 0.0)
        ms_pe = self.pure_error_ss / self.pure_error_df
        F = (ss_lof / df_lof) / ms_pe if ms_pe > 0 else math.inf
        return {"ss": ss_lof, "df": df_lof, "F": F, "p": float(stats.f.sf(F, df_lof, self.pure_error_df)),
                "pure_error_ss": self.pure_error_ss, "pure_error_df": self.pure_error_df}

    def predict(self, points) -> np.ndarray:
        """Model prediction at coded points (m, k) -> (m,); extra columns (curvature) are 0."""
        m = model_matrix(points, self.terms)
        return m @ self.coef[: len(self.terms)]

    def coefficients(self) -> dict[str, float]:
        return dict(zip(self.names, map(float, self.coef)))

    def real_coefficients(self, mid: Sequence[float], half_range: Sequence[float]) -> dict[str, float]:
        """The same polynomial in real units (x_coded = (X - mid) / half_range), expanded and
        collected into terms named like the coded ones."""
        poly = real_unit_polynomial(self.terms, self.coef[: len(self.terms)], mid, half_range)
        return {term_name(t, self.factor_names): poly.get(t, 0.0) for t in self.terms}

    def term_table(self) -> dict[str, dict]:
        F, p = self.term_F(), self.term_p()
        out = {}
        for i, name in enumerate(self.names):
            if i == 0:
                continue
            out[name] = {"ss": float(self.term_ss[i]), "df": 1, "F": _none_if_nan(F[i]),
                         "p": _none_if_nan(p[i])}
        return out

    def summary(self) -> dict:
        """ANOVA and fit statistics as JSON-ready values (nan -> None)."""
        lof = self.lack_of_fit()
        return {
            "sum_of_squares_type": SS_TYPE,
            "n_runs": self.n,
            "coefficients": self.coefficients(),
            "coefficient_se": dict(zip(self.names, map(_none_if_nan, self.se))),
            "coefficient_p": dict(zip(self.names, map(_none_if_nan, self.p_coef))),
            "terms": self.term_table(),
            "model": {"ss": self.model_ss, "df": self.model_df, "F": _none_if_nan(self.model_F),
                      "p": _none_if_nan(self.model_pvalue)},
            "residual": {"ss": self.sse, "df": self.df_resid, "ms": _none_if_nan(self.mse)},
            "lack_of_fit": None if lof is None else {
                k: (v if isinstance(v, int) else _none_if_nan(v)) for k, v in lof.items()},
            "total": {"ss": self.sst, "df": self.n - 1},
            "r2": _none_if_nan(self.r2),
            "adj_r2": _none_if_nan(self.adj_r2),
            "pred_r2": _none_if_nan(self.pred_r2),
            "press": _none_if_nan(self.press),
            "std_dev": _none_if_nan(self.std_dev),
            "mean": float(np.mean(self.y)),
            "cv_percent": _none_if_nan(self.cv_percent),
            "adeq_precision": _none_if_nan(self.adeq_precision),
        }


def _pure_error(points: np.ndarray, y: np.ndarray) -> tuple[float, int]:
    """SS and df of pure error: scatter of y within groups of identical design points."""
    keys = [tuple(np.round(r, 9)) for r in points]
    groups: dict[tuple, list[float]] = {}
    for key, v in zip(keys, y):
        groups.setdefault(key, []).append(float(v))
    ss, df = 0.0, 0
    for vals in groups.values():
        if len(vals) > 1:
            a = np.asarray(vals)
            ss += float(np.sum((a - a.mean()) ** 2))
            df += len(vals) - 1
    return ss, df


def _ols(m: np.ndarray, y: np.ndarray):
    q, r = np.linalg.qr(m)
    coef = np.linalg.solve(r, q.T @ y)
    fitted = m @ coef
    return coef, fitted, q, r


def fit_model(points, y, terms: Sequence[Term], factor_names: Sequence[str],
              extra_columns: dict[str, np.ndarray] | None = None) -> ModelFit:
    """OLS fit of y on the polynomial terms (plus optional extra columns, e.g. a centre-point
    indicator for the curvature test) with partial sums of squares per term."""
    x = np.atleast_2d(np.asarray(points, dtype=float))
    yv = np.asarray(y, dtype=float).ravel()
    names = list(factor_names)
    if x.shape[1] != len(names):
        raise ConfigError(f"points have {x.shape[1]} columns but factor_names has {len(names)}")
    if x.shape[0] != yv.size:
        raise ConfigError(f"points have {x.shape[0]} rows but the response has {yv.size} values")
    if not np.all(np.isfinite(yv)):
        bad = int(np.flatnonzero(~np.isfinite(yv))[0])
        raise ConfigError(f"response[{bad}] = {float(yv[bad])!r} is not finite")
    terms = [tuple(int(a) for a in t) for t in terms]
    extra = dict(extra_columns or {})
    m = model_matrix(x, terms)
    if extra:
        m = np.column_stack([m] + [np.asarray(v, dtype=float) for v in extra.values()])
    n, p = m.shape
    rank = np.linalg.matrix_rank(m)
    if rank < p:
        raise ConfigError(f"the model with {p} terms is not estimable from these {n} runs "
                          f"(model matrix rank {rank}); use fewer terms or more runs")
    coef, fitted, q, r = _ols(m, yv)
    resid = yv - fitted
    sse = float(resid @ resid)
    rinv = np.linalg.inv(r)
    xtx_inv = rinv @ rinv.T
    leverage = np.sum(q * q, axis=1)
    df_resid = n - p
    mse = sse / df_resid if df_resid > 0 else math.nan
    se = np.sqrt(np.maximum(np.diag(xtx_inv), 0.0) * mse)
    term_ss = np.full(p, math.nan)
    for j in range(1, p):
        reduced = np.delete(m, j, axis=1)
        _, f_red, _, _ = _ols(reduced, yv)
        term_ss[j] = float(np.sum((yv - f_red) ** 2)) - sse
    sst = float(np.sum((yv - yv.mean()) ** 2))
    pe_ss, pe_df = _pure_error(x, yv)
    return ModelFit(names, terms, x, yv, coef, se, fitted, resid, leverage, sse, df_resid, sst,
                    term_ss, list(extra), pe_ss, pe_df)


def real_unit_polynomial(terms: Sequence[Term], coef: Sequence[float], mid: Sequence[float],
                         half_range: Sequence[float]) -> dict[Term, float]:
    """Expand sum_t b_t prod_i ((X_i - c_i)/h_i)^a_i into monomials of X; returns {exponents: coef}."""
    c = np.asarray(mid, dtype=float)
    h = np.asarray(half_range, dtype=float)
    out: dict[Term, float] = {}
    for t, b in zip(terms, coef):
        # per factor: list of (power of X_i, multiplier) from the binomial expansion
        per_factor = []
        for i, a in enumerate(t):
            per_factor.append([(mpow, comb(a, mpow) * (-c[i]) ** (a - mpow) / h[i] ** a)
                               for mpow in range(a + 1)])
        for combo in itertools.product(*per_factor):
            key = tuple(pw for pw, _ in combo)
            out[key] = out.get(key, 0.0) + float(b) * float(np.prod([mult for _, mult in combo]))
    return out


def centre_mask(points) -> np.ndarray:
    return np.all(np.abs(np.asarray(points, dtype=float)) < 1e-12, axis=1)


@dataclass
class ScreeningResult:
    """Main-effects analysis of a two-level screening design (with centre runs, a curvature
    test). effect = mean(high) - mean(low) = 2 * coded coefficient."""

    fit: ModelFit
    alpha: float
    effects: dict[str, float]
    pvalues: dict[str, float]
    ranking: list[str]
    significant: list[str]
    curvature: dict | None

    def summary(self) -> dict:
        d = self.fit.summary()
        d.update({
            "design": "plackett-burman",
            "alpha": self.alpha,
            "effects": self.effects,
            "ranking": self.ranking,
            "significant": self.significant,
            "curvature": self.curvature,
        })
        return d


def screening_analysis(points, y, factor_names: Sequence[str], alpha: float = 0.05) -> ScreeningResult:
    """Main effects + (if centre runs exist) a 1-df curvature term = centre-run indicator.

    The curvature SS equals n_F n_C (ybar_F - ybar_C)^2 / (n_F + n_C); including it keeps the
    main-effect estimates at their factorial values and takes curvature out of the error."""
    if not 0.0 < alpha < 1.0:
        raise ConfigError(f"alpha = {alpha!r} is outside the allowed range (0, 1)")
    x = np.atleast_2d(np.asarray(points, dtype=float))
    names = list(factor_names)
    centre = centre_mask(x)
    factorial = ~centre
    if np.any(factorial):
        off = x[factorial]
        if not np.all(np.isin(off, (-1.0, 1.0))):
            bad = np.argwhere(~np.isin(x, (-1.0, 0.0, 1.0)))
            if bad.size:
                i, j = bad[0]
                raise ConfigError(f"{names[j]} in run {i} = {float(x[i, j])!r}; a two-level screening "
                                  "design allows -1, +1 (and all-zero centre runs)")
    extra = {"curvature": centre.astype(float)} if np.any(centre) and np.any(factorial) else None
    fit = fit_model(x, y, linear_terms(len(names)), names, extra)
    k = len(names)
    b = fit.coef[1 : k + 1]
    p = fit.term_p()[1 : k + 1]
    effects = {n: float(2.0 * v) for n, v in zip(names, b)}
    pvals = {n: _none_if_nan(v) for n, v in zip(names, p)}
    order = sorted(range(k), key=lambda i: (p[i] if math.isfinite(p[i]) else 2.0, -abs(b[i])))
    ranking = [names[i] for i in order]
    significant = [names[i] for i in order if math.isfinite(p[i]) and p[i] < alpha]
    curvature = None
    if extra:
        j = fit.p - 1
        Fc, pc = fit.term_F()[j], fit.term_p()[j]
        curvature = {"ss": float(fit.term_ss[j]), "df": 1, "F": _none_if_nan(Fc), "p": _none_if_nan(pc),
                     "significant": bool(math.isfinite(pc) and pc < alpha),
                     "centre_mean": float(np.mean(fit.y[centre])),
                     "factorial_mean": float(np.mean(fit.y[factorial])),
                     "n_centre": int(centre.sum())}
    return ScreeningResult(fit, alpha, effects, pvals, ranking, significant, curvature)


def quadratic_analysis(points, y, factor_names: Sequence[str]) -> ModelFit:
    """Full quadratic response-surface model with ANOVA (Box-Behnken, central composite)."""
    names = list(factor_names)
    return fit_model(points, y, quadratic_terms(len(names)), names)
