"""`warpdem doe analyze FILE.csv --design plackett-burman|box-behnken --response COLUMN [--json]`

FILE.csv holds one column per coded factor (default: every column named x<number>, or the list
given by --factors) and the response column. Prints the ANOVA as text, or as JSON with --json.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from pathlib import Path

import numpy as np

from warpdem.doe.analysis import quadratic_analysis, screening_analysis
from warpdem.doe.optimize import optimise_to_target
from warpdem.doe.table import numeric_columns, read_csv_rows
from warpdem.errors import ConfigError

DESIGNS = ("plackett-burman", "box-behnken", "central-composite")
_FACTOR_RE = re.compile(r"^x\d+$")


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="warpdem doe", description="Design-of-experiments analysis")
    sub = p.add_subparsers(dest="command", required=True)
    a = sub.add_parser("analyze", help="ANOVA of an existing results table (coded factors)")
    a.add_argument("file", help="CSV with coded factor columns and a response column")
    a.add_argument("--design", required=True, choices=DESIGNS,
                   help="plackett-burman: main effects (+ curvature); box-behnken/central-composite: full quadratic")
    a.add_argument("--response", required=True, help="name of the response column")
    a.add_argument("--factors", default=None, help="comma-separated factor columns (default: columns named x<N>)")
    a.add_argument("--alpha", type=float, default=0.05, help="significance level (default 0.05)")
    a.add_argument("--target", type=float, default=None, help="optimise the model to this response")
    a.add_argument("--plots", default=None, help="folder for Pareto/diagnostic/contour PNGs")
    a.add_argument("--json", action="store_true", help="print JSON instead of text")
    return p


def _jsonable(obj):
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def analyze_table(path, design: str, response: str, factors: list[str] | None = None,
                  alpha: float = 0.05, target: float | None = None, plots: str | None = None) -> dict:
    rows = read_csv_rows(path)
    if not rows:
        raise ConfigError(f"{path}: the table has a header but no rows")
    columns = list(rows[0])
    if response not in columns:
        raise ConfigError(f"--response = {response!r} is not a column of {path}; columns are {columns}")
    if factors is None:
        factors = [c for c in columns if _FACTOR_RE.match(c) and c != response]
        if not factors:
            raise ConfigError(f"{path}: no factor columns named x<N>; pass --factors (columns: {columns})")
    cols = numeric_columns(rows, factors + [response], path=str(path), finite=True)
    x = np.column_stack([cols[f] for f in factors])
    y = cols[response]
    if design in ("plackett-burman", "box-behnken"):
        bad = np.argwhere(~np.isin(x, (-1.0, 0.0, 1.0)))
        if bad.size:
            i, j = bad[0]
            raise ConfigError(f"{path}: line {rows[i].line}: {factors[j]} in row {i + 1} = {float(x[i, j])!r}; "
                              f"coded levels of a "
                              f"{design} design are -1, 0, +1")
    if design == "plackett-burman":
        res = screening_analysis(x, y, factors, alpha=alpha)
        out = res.summary()
        fit = res.fit
    else:
        fit = quadratic_analysis(x, y, factors)
        out = fit.summary()
        out["design"] = design
        out["alpha"] = alpha
    out["response"] = response
    out["factors"] = factors
    out["file"] = str(path)
    if target is not None:
        out["optimum"] = optimise_to_target(fit.predict, factors, target).summary()
    if plots:
        from warpdem.doe import plots as pl

        d = Path(plots)
        figs = {"pareto": pl.pareto_chart(fit, d / "pareto.png", alpha),
                "predicted_vs_actual": pl.predicted_vs_actual(fit, d / "predicted_vs_actual.png", response),
                "residuals": pl.residual_plots(fit, d / "residuals.png")}
        if design != "plackett-burman" and len(factors) >= 2:
            figs["contour"] = pl.contour_plot(fit, d / "contour.png", factors[:2], target=target)
        out["figures"] = {k: str(v) for k, v in figs.items()}
    return _jsonable(out)


def format_text(res: dict) -> str:
    lines = [f"{res['design']} analysis of {res['response']} ({res['n_runs']} runs), "
             f"sums of squares {res['sum_of_squares_type']}", "",
             f"{'source':<14}{'SS':>12}{'df':>5}{'F':>11}{'p':>11}"]

    def row(name, d):
        f = "" if d.get("F") is None else f"{d['F']:.4g}"
        p = "" if d.get("p") is None else f"{d['p']:.4g}"
        return f"{name:<14}{d['ss']:>12.5g}{d['df']:>5}{f:>11}{p:>11}"

    lines.append(row("model", res["model"]))
    for name, d in res["terms"].items():
        lines.append(row("  " + name, d))
    if res.get("curvature"):
        lines.append(row("curvature", res["curvature"]))
    lines.append(row("residual", {**res["residual"], "F": None, "p": None}))
    if res["lack_of_fit"]:
        lines.append(row("  lack of fit", res["lack_of_fit"]))
    lines.append("")
    for k in ("r2", "adj_r2", "pred_r2", "cv_percent", "adeq_precision"):
        v = res.get(k)
        lines.append(f"{k:<16}{'n/a' if v is None else f'{v:.4f}'}")
    lines.append("coefficients (coded): " + ", ".join(f"{k} {v:+.5g}" for k, v in res["coefficients"].items()))
    if "significant" in res:
        lines.append(f"significant at alpha {res['alpha']}: {', '.join(res['significant']) or 'none'}")
    if "optimum" in res:
        o = res["optimum"]
        lines.append(f"optimum for target {o['target']}: " + ", ".join(f"{k} {v:+.4f}" for k, v in o["coded"].items())
                     + f" (predicted {o['predicted']:.4f}; unique: {o['unique']})")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(sys.argv[1:] if argv is None else argv)
    try:
        factors = [f.strip() for f in args.factors.split(",") if f.strip()] if args.factors else None
        res = analyze_table(args.file, args.design, args.response, factors, args.alpha, args.target, args.plots)
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(json.dumps(res, indent=2, allow_nan=False) if args.json else format_text(res))
    return 0


if __name__ == "__main__":
    sys.exit(main())
