"""Outputs of the chain: report.md (every table + figures), calibration.json, the calibrated
parameter set as a material card (YAML) and as LIGGGHTS `fix property/global` lines."""

from __future__ import annotations

import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402

from warpdem.doe import plots  # noqa: E402
from warpdem.doe.table import write_text_atomic  # noqa: E402
from warpdem.run_info import run_metadata  # noqa: E402


def _f(v, fmt=".4g"):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "n/a"
    return format(v, fmt) if isinstance(v, (int, float, np.floating)) else str(v)


def _md_table(header, rows) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(_f(v) for v in r) + " |" for r in rows]
    return "\n".join(out)


def _anova_md(fit, extra_rows=()) -> str:
    s = fit.summary()
    rows = [["model", s["model"]["ss"], s["model"]["df"], s["model"]["F"], s["model"]["p"]]]
    rows += [[n, d["ss"], d["df"], d["F"], d["p"]] for n, d in s["terms"].items()]
    rows += list(extra_rows)
    rows.append(["residual", s["residual"]["ss"], s["residual"]["df"], None, None])
    if s["lack_of_fit"]:
        lof = s["lack_of_fit"]
        rows.append(["lack of fit", lof["ss"], lof["df"], lof["F"], lof["p"]])
        rows.append(["pure error", lof["pure_error_ss"], lof["pure_error_df"], None, None])
    rows.append(["total (corrected)", s["total"]["ss"], s["total"]["df"], None, None])
    stats_line = (f"R² {_f(s['r2'])}, adjusted R² {_f(s['adj_r2'])}, predicted R² {_f(s['pred_r2'])}, "
                  f"CV {_f(s['cv_percent'])} %, adequate precision {_f(s['adeq_precision'])}, "
                  f"std dev {_f(s['std_dev'])}, mean {_f(s['mean'])} (sums of squares {s['sum_of_squares_type']})")
    return _md_table(["source", "SS", "df", "F", "p"], rows) + "\n\n" + stats_line


def _stage_table(stage, response) -> str:
    names = stage.factors.names
    header = ["run"] + names + [f.path for f in stage.factors] + [response, "seed"]
    rows = [[int(r["run"])] + [float(r[n]) for n in names] + [float(r[f.path]) for f in stage.factors]
            + [float(r[response]), r.get("seed", "")] for r in stage.rows]
    return _md_table(header, rows)


def _ascent_figure(res, path):
    fig, ax = plt.subplots(figsize=(5, 3.5))
    steps = np.arange(1, len(res["stages"]["ascent"].y) + 1)
    ax.plot(steps, res["stages"]["ascent"].y, "o-")
    ax.axhline(res["target"], color="r", ls="--", label=f"target {res['target']:g}")
    ax.set_xlabel("step")
    ax.set_ylabel(res["response"])
    ax.legend()
    ax.set_title("Steepest ascent")
    return plots.save_figure(fig, path)


def liggghts_snippet(card: dict, calibrated_paths: list[str]) -> str:
    """`fix property/global` lines from the card's material/interaction sections (atom types in
    the order of `material`). Pairs missing from the config are flagged, never invented silently."""
    # config groups carry `_target_` and `name` beside the materials / pairs: keep the mappings
    mats = [k for k, v in card.get("material", {}).items() if isinstance(v, dict)]
    inter = {k: v for k, v in card.get("interaction", {}).items() if isinstance(v, dict)}
    lines = ["# LIGGGHTS material parameters from warpdem calibration",
             "# atom types: " + ", ".join(f"{i + 1}={m}" for i, m in enumerate(mats)),
             f"# calibrated: {', '.join(calibrated_paths)}"]
    if not mats:
        return "\n".join(lines + ["# (the app config has no `material` section; nothing to write)"]) + "\n"

    def e_mod(m):
        d = card["material"][m]
        if d.get("youngs_modulus") is not None:
            return float(d["youngs_modulus"])
        return 2.0 * float(d["shear_modulus"]) * (1.0 + float(d["poisson_ratio"]))

    n = len(mats)
    lines.append("fix m1 all property/global youngsModulus peratomtype " + " ".join(f"{e_mod(m):.6g}" for m in mats))
    lines.append("fix m2 all property/global poissonsRatio peratomtype " +
                 " ".join(f"{float(card['material'][m]['poisson_ratio']):.6g}" for m in mats))
    missing = set()
    for fix_id, (prop, key) in enumerate([("coefficientRestitution", "restitution"),
                                          ("coefficientFriction", "static_friction"),
                                          ("coefficientRollingFriction", "rolling_friction")], start=3):
        vals = []
        for a in mats:
            for b in mats:
                d = inter.get(f"{a}_{b}") or inter.get(f"{b}_{a}")
                if d is None or d.get(key) is None:
                    missing.add(f"{min(a, b)}-{max(a, b)}")
                    vals.append("NaN")
                else:
                    vals.append(f"{float(d[key]):.6g}")
        lines.append(f"fix m{fix_id} all property/global {prop} peratomtypepair {n} " + " ".join(vals))
    if missing:
        lines.insert(3, "# WARNING: pairs " + ", ".join(sorted(missing)) + " are not in the config "
                     "(written as NaN): set them before use (e.g. wall-wall pairs that never touch)")
    return "\n".join(lines) + "\n"


def write_outputs(res: dict, out_dir, app_cfg: dict, seed: int) -> dict:
    out = Path(out_dir)
    fig_dir = out / "figures"
    resp = res["response"]
    scr, model, opt = res["screening"], res["model"], res["optimum"]
    st = res["stages"]
    bb_space = res["bb_space"]
    figs = {
        "pareto_screening": plots.pareto_chart(scr.fit, fig_dir / "pareto_screening.png", res["alpha"],
                                               "Screening (Plackett-Burman)"),
        "ascent": _ascent_figure(res, fig_dir / "ascent.png"),
        "pareto_bb": plots.pareto_chart(model, fig_dir / "pareto_box_behnken.png", 0.05, "Quadratic model"),
        "predicted_vs_actual": plots.predicted_vs_actual(model, fig_dir / "predicted_vs_actual.png", resp),
        "residuals": plots.residual_plots(model, fig_dir / "residuals.png"),
    }
    sig = res["significant"]
    for a, b in list(zip(sig, sig[1:]))[:3] if len(sig) >= 2 else []:
        figs[f"contour_{a}_{b}"] = plots.contour_plot(model, fig_dir / f"contour_{a}_{b}.png", (a, b),
                                                      bb_space.mid, bb_space.half_range, res["target"], opt.point)
    opt_summary = opt.summary(bb_space.mid, bb_space.half_range)
    ver = res["verification"]
    prov = run_metadata(seed)

    # material card: the app's resolved config at the optimum (first verification job)
    job_cfg_path = Path(st["verification"].rows[0]["job_dir"]) / ".hydra" / "config.yaml"
    job_cfg = yaml.safe_load(job_cfg_path.read_text()) if job_cfg_path.is_file() else {}
    card = {"calibration": {"target": res["target"], "response": resp, "app": app_cfg.get("name"),
                            "verification_mean": ver["mean"], "verification_sd": ver["sd"],
                            "relative_error_percent": ver["relative_error_percent"],
                            "calibrated": res["optimum_real"], "held_at_mid_level": res["held"],
                            "provenance": prov}}
    for section in ("material", "interaction"):
        if section in job_cfg:
            card[section] = job_cfg[section]
    write_text_atomic(out / "material_card.yaml", yaml.safe_dump(card, sort_keys=False))
    write_text_atomic(out / "liggghts_materials.in", liggghts_snippet(card, list(res["optimum_real"])))

    calib = {"target": res["target"], "response": resp, "significant": sig,
             "screening": scr.summary(), "ascent": {"path": res["ascent_path"].tolist(),
                                                     "response": st["ascent"].y.tolist(),
                                                     "relative_error": res["ascent_rel_error"].tolist(),
                                                     "best_step": res["ascent_best_step"]},
             "box_behnken": {"factors": bb_space.as_list(), **model.summary(),
                             "coefficients_real": model.real_coefficients(bb_space.mid, bb_space.half_range)},
             "optimum": opt_summary, "verification": ver, "timings_s": res["timings"], "provenance": prov}
    write_text_atomic(out / "calibration.json", json.dumps(calib, indent=2, default=float))

    rel = lambda p: p.relative_to(out).as_posix()  # noqa: E731
    sp = res["space"]
    md = [f"# Calibration report: {resp} → {res['target']:g}", "",
          f"App: `{app_cfg.get('name')}` ({app_cfg.get('module') or app_cfg.get('command')}); "
          f"warpdem {prov['warpdem_version']}, git {prov['git_revision']}, seed {seed}, {prov['created_utc']}.", "",
          "| stage | runs | wall time of this invocation [s] | jobs launched now |", "|---|---|---|---|"]
    for key, name in [("screening", "Plackett-Burman screening"), ("ascent", "steepest ascent"),
                      ("box_behnken", "Box-Behnken"), ("verification", "verification")]:
        md.append(f"| {name} | {len(st[key].y)} | {res['timings'][st[key].name]:.1f} | {st[key].launched} |")
    md += [f"\nTotal chain wall time of this invocation: {res['timings']['total']:.1f} s (a resumed "
           "chain only counts what it ran now).", "",
           "## 1. Plackett-Burman screening", "",
           _md_table(["code", "config path", "low", "high"], [[f.name, f.path, f.low, f.high] for f in sp]), "",
           _stage_table(st["screening"], resp), "",
           _anova_md(scr.fit, [["curvature", scr.curvature["ss"], 1, scr.curvature["F"], scr.curvature["p"]]]
                     if scr.curvature and "curvature" not in scr.fit.summary()["terms"] else []), "",
           _md_table(["factor", "effect", "p", "significant"],
                     [[n, scr.effects[n], scr.pvalues[n], n in scr.significant] for n in scr.ranking]), "",
           f"Significant at alpha = {res['alpha']}: **{', '.join(sig)}**; the others are held at their mid levels: "
           + ", ".join(f"`{k}` = {_f(v)}" for k, v in res["held"].items()) + ".", "",
           f"![Pareto chart]({rel(figs['pareto_screening'])})", "",
           "## 2. Steepest ascent", "",
           _md_table(["step"] + [f"{n} ({p})" for n, p in zip(sig, bb_space.paths)] + [resp, "relative error %"],
                     [[i + 1] + list(r) + [y, 100 * e] for i, (r, y, e) in
                      enumerate(zip(res["ascent_path"], st["ascent"].y, res["ascent_rel_error"]))]), "",
           f"Smallest relative error at step {res['ascent_best_step']}.", "",
           f"![ascent]({rel(figs['ascent'])})", "",
           "## 3. Box-Behnken design", "",
           _md_table(["code", "config path", "low", "centre", "high"],
                     [[f.name, f.path, f.low, f.mid, f.high] for f in bb_space]), "",
           _stage_table(st["box_behnken"], resp), "",
           "### Quadratic model and ANOVA", "", _anova_md(model), "",
           _md_table(["term", "coefficient (coded)", "SE", "p", "coefficient (real units)"],
                     [[n, model.coef[i], model.se[i], model.p_coef[i],
                       model.real_coefficients(bb_space.mid, bb_space.half_range)[n]]
                      for i, n in enumerate(model.names)]), "",
           f"![predicted vs actual]({rel(figs['predicted_vs_actual'])}) ![residuals]({rel(figs['residuals'])})", "",
           f"![Pareto]({rel(figs['pareto_bb'])})", ""]
    md += [f"![{k}]({rel(v)})" for k, v in figs.items() if k.startswith("contour")]
    md += ["", "## 4. Optimisation to the target", "",
           _md_table(["factor", "config path", "coded", "real", "spread of solutions (real)"],
                     [[n, p, opt_summary["coded"][n], opt_summary["real"][n],
                       f"{_f(opt_summary['spread_real'][n][0])} … {_f(opt_summary['spread_real'][n][1])}"]
                      for n, p in zip(sig, bb_space.paths)]), "",
           f"Predicted {resp}: {_f(opt_summary['predicted'])}; unique: {opt_summary['unique']} "
           f"({opt_summary['n_solutions']} solutions from multistart). {opt_summary.get('note', '')}", "",
           "## 5. Verification", "",
           _md_table(["replicate", resp, "relative error %"],
                     [[i + 1, v, 100 * e] for i, (v, e) in enumerate(zip(ver["values"], ver["run_relative_errors"]))]),
           "", f"Mean {_f(ver['mean'])}, sd {_f(ver['sd'])}, relative error of the mean "
           f"{_f(ver['relative_error_percent'])} % to the target {res['target']:g}.", "",
           "## Outputs", "", "- `material_card.yaml`: calibrated parameter set (full material/interaction config at the optimum)",
           "- `liggghts_materials.in`: the same as LIGGGHTS `fix property/global` lines",
           "- `calibration.json`: every number in this report", "- `NN_stage/doe_table.csv`: each stage's jobs and results"]
    write_text_atomic(out / "report.md", "\n".join(md) + "\n")
    return {"report": out / "report.md", "card": out / "material_card.yaml",
            "liggghts": out / "liggghts_materials.in", "json": out / "calibration.json"}
