"""Figures for DOE analyses (matplotlib, Agg backend, PNG written atomically)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy import stats  # noqa: E402

from warpdem.doe.analysis import ModelFit  # noqa: E402
from warpdem.fileio import atomic_save_figure  # noqa: E402


def save_figure(fig, path: str | os.PathLike) -> Path:
    """Save as PNG atomically (warpdem.fileio: no half-written figures, the umask's mode)."""
    try:
        return atomic_save_figure(fig, path, format="png", dpi=110, bbox_inches="tight")
    finally:
        plt.close(fig)


def pareto_chart(fit: ModelFit, path, alpha: float = 0.05, title: str = "Pareto chart") -> Path:
    """|t| of every non-intercept term, sorted, with the two-sided t limit at alpha and the
    Bonferroni limit (alpha / number of terms)."""
    names = fit.names[1:]
    t = np.abs(fit.t[1:])
    order = np.argsort(-t)
    fig, ax = plt.subplots(figsize=(7, 0.35 * len(names) + 1.5))
    colours = ["tab:orange" if fit.coef[1:][i] > 0 else "tab:blue" for i in order]
    ax.barh(np.arange(len(names))[::-1], t[order], color=colours)
    ax.set_yticks(np.arange(len(names))[::-1], [names[i] for i in order])
    if fit.df_resid > 0:
        t_lim = stats.t.ppf(1 - alpha / 2, fit.df_resid)
        t_bon = stats.t.ppf(1 - alpha / (2 * len(names)), fit.df_resid)
        ax.axvline(t_lim, color="k", ls="--", lw=1, label=f"t limit {t_lim:.2f} (alpha {alpha})")
        ax.axvline(t_bon, color="r", ls=":", lw=1, label=f"Bonferroni {t_bon:.2f}")
        ax.legend(loc="lower right", fontsize=8)
    ax.set_xlabel("|t| of effect (orange: positive, blue: negative)")
    ax.set_title(title)
    return save_figure(fig, path)


def predicted_vs_actual(fit: ModelFit, path, response: str = "response") -> Path:
    fig, ax = plt.subplots(figsize=(4.5, 4.5))
    ax.scatter(fit.y, fit.fitted, s=18)
    lo, hi = float(min(fit.y.min(), fit.fitted.min())), float(max(fit.y.max(), fit.fitted.max()))
    ax.plot([lo, hi], [lo, hi], "k--", lw=1)
    ax.set_xlabel(f"actual {response}")
    ax.set_ylabel(f"predicted {response}")
    ax.set_title(f"Predicted vs actual (R² = {fit.r2:.4f})")
    return save_figure(fig, path)


def residual_plots(fit: ModelFit, path) -> Path:
    """Externally studentised residuals vs predicted, and a normal probability plot."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.8))
    if fit.df_resid > 1:
        s_i2 = ((fit.df_resid) * fit.mse - fit.residuals**2 / (1 - fit.leverage)) / (fit.df_resid - 1)
        with np.errstate(invalid="ignore", divide="ignore"):
            r = fit.residuals / np.sqrt(np.maximum(s_i2, 1e-300) * (1 - fit.leverage))
        label = "externally studentised residual"
    else:
        r, label = fit.residuals, "residual"
    a1.scatter(fit.fitted, r, s=18)
    a1.axhline(0, color="k", lw=1)
    a1.set_xlabel("predicted")
    a1.set_ylabel(label)
    a1.set_title("Residuals vs predicted")
    stats.probplot(r[np.isfinite(r)], dist="norm", plot=a2)
    a2.set_title("Normal probability of residuals")
    return save_figure(fig, path)


def contour_plot(fit: ModelFit, path, pair: Sequence[str], mid: Sequence[float] | None = None,
                 half_range: Sequence[float] | None = None, target: float | None = None,
                 point: Sequence[float] | None = None, n_grid: int = 61) -> Path:
    """Response surface over two factors (the others at their centre, or at `point` coded),
    in real units when mid/half_range are given; the target level drawn in red."""
    names = fit.factor_names
    i, j = names.index(pair[0]), names.index(pair[1])
    base = np.zeros(len(names)) if point is None else np.asarray(point, dtype=float).copy()
    g = np.linspace(-1, 1, n_grid)
    gi, gj = np.meshgrid(g, g)
    pts = np.repeat(base[None, :], gi.size, axis=0)
    pts[:, i], pts[:, j] = gi.ravel(), gj.ravel()
    z = fit.predict(pts).reshape(gi.shape)
    if mid is not None and half_range is not None:
        xi, xj = mid[i] + half_range[i] * gi, mid[j] + half_range[j] * gj
    else:
        xi, xj = gi, gj
    fig, ax = plt.subplots(figsize=(5, 4.2))
    cs = ax.contourf(xi, xj, z, levels=15, cmap="viridis")
    fig.colorbar(cs, ax=ax)
    if target is not None and z.min() <= target <= z.max():
        ax.contour(xi, xj, z, levels=[target], colors="r", linewidths=1.5)
    if point is not None:
        pi = base[i] if mid is None else mid[i] + half_range[i] * base[i]
        pj = base[j] if mid is None else mid[j] + half_range[j] * base[j]
        ax.plot([pi], [pj], "r*", ms=10)
    ax.set_xlabel(pair[0])
    ax.set_ylabel(pair[1])
    others = "others at the optimum" if point is not None else "others at centre"
    ax.set_title(f"{pair[0]} × {pair[1]} ({others})" + (f", red: {target:g}" if target is not None else ""))
    return save_figure(fig, path)
