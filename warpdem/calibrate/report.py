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

from warpdem.calibrate.model import SUB_MODELS, describe_model, shear_modulus_of  # noqa: E402
from warpdem.doe import plots  # noqa: E402
from warpdem.errors import ConfigError  # noqa: E402
from warpdem.fileio import atomic_write_text  # noqa: E402
from warpdem.run_info import run_metadata  # noqa: E402
from warpdem.stiffness import CAP_EXEMPT  # noqa: E402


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


LIGGGHTS_SOFT_FLOOR = 5.0e6   # [Pa] LIGGGHTS refuses a youngsModulus below this in SI units ...
LIGGGHTS_HARD_CEILING = 1.0e9  # [Pa] ... and above this, unless told soft_/hard_particles yes
#: sub-models the fragment assumes when the app's config records none (a toy objective)
DEFAULT_CONTACT = {"rolling": {"model": "RollingTypeA"}, "cohesion": {"model": "NullCohesion"},
                   "tangential": {"model": "MindlinTangential"}, "normal": {"model": "HertzNormal"}}


def liggghts_restitution(e: float, damping: str | None) -> float:
    """The coefficientRestitution that gives LIGGGHTS (beta = ln e / sqrt(ln^2 e + pi^2)) the
    damping ratio warpdem simulated for e: e itself for `edem`; for `restitution_exact` the e'
    whose LIGGGHTS beta equals warpdem's exact beta, e' = exp(pi beta / sqrt(1 - beta^2))."""
    if damping != "restitution_exact" or e >= 1.0:
        return float(e)
    from warpdem.engine.damping import exact_beta  # SciPy only (no Warp); disk-cached per e

    beta = exact_beta(float(e))
    return math.exp(math.pi * beta / math.sqrt(1.0 - beta * beta))


def liggghts_fragment(card: dict) -> str:
    """A LIGGGHTS 3.x input fragment (units si, atom_style granular) for the model the card
    states: `fix property/global` lines for the simulated moduli (after the stiffness cap), the
    pair table, `pair_style gran` with the sub-models, `pair_coeff * *` and `fix wall/gran`
    templates. Atom types follow the order of `material`; pairs missing from the config are
    flagged, never invented silently (a wall-wall pair, which LIGGGHTS never evaluates, gets
    neutral placeholders and a comment)."""
    cal, model = card.get("calibration", {}), card.get("model") or {}
    mats = [k for k, v in card.get("material", {}).items() if isinstance(v, dict)]
    inter = {k: v for k, v in card.get("interaction", {}).items() if isinstance(v, dict)}
    prov = cal.get("provenance", {})
    lines = ["# LIGGGHTS input fragment: the contact model warpdem calibrated",
             f"# {cal.get('response')} -> {cal.get('target')} with app {cal.get('app')}, "
             + (f"scale={model['scale']}; " if model.get("scale") else "no scale recorded; ")
             + f"warpdem {prov.get('warpdem_version')}, git {prov.get('git_revision')}, {prov.get('created_utc')}",
             f"# calibrated: {', '.join(cal.get('calibrated', {}))}",
             "# Use in a script with `units si`, `atom_style granular`, `newton off`, `communicate single vel yes`,",
             "# after the box and atom types exist (create_box / read_data) and before `run`."]
    if not mats:
        return "\n".join(lines + ["# (the app config has no `material` section; nothing to write)"]) + "\n"
    walls = [m for m in mats if m in CAP_EXEMPT]
    lines.append("# atom types: " + ", ".join(f"{i + 1}={m}" for i, m in enumerate(mats))
                 + (f"; wall material: {', '.join(walls)} (the type of fix wall/gran and mesh/surface)" if walls else ""))
    moduli = model.get("simulated_moduli") or {}
    if not moduli:
        moduli = {m: {"youngs_modulus": 2 * shear_modulus_of(m, card["material"][m])
                      * (1 + float(card["material"][m]["poisson_ratio"])),
                      "poisson_ratio": float(card["material"][m]["poisson_ratio"]), "capped": False} for m in mats}
    capped = [m for m in mats if moduli[m].get("capped")]
    if capped:
        cap = model.get("stiffness_cap")
        lines.append(f"# MODULI CAPPED: at scale={model.get('scale')} particle shear moduli are capped at {cap:g} Pa "
                     "(stiffness_cap). These are the moduli the calibration simulated, so the fitted frictions")
        lines.append("# belong to them. Uncapped (measured) values, not simulated: "
                     + "; ".join(f"{m} E = {moduli[m]['configured_youngs_modulus']:.6g} Pa "
                                 f"(G = {moduli[m]['configured_shear_modulus']:.6g})" for m in capped)
                     + ". Recalibrate at scale=paper before using them.")
    elif model.get("scale") is not None:
        lines.append(f"# moduli as simulated at scale={model.get('scale')}: no stiffness cap applied")
    contact = model.get("contact")
    sub = contact or DEFAULT_CONTACT
    rolling, cohesion = sub["rolling"]["model"], sub["cohesion"]["model"]
    damping = (model.get("damping") or {}).get("model")
    if contact is None:
        lines.append("# the app records no contact model: written for warpdem's default, Hertz-Mindlin with "
                     "rolling type A (cdt), no cohesion")
    else:
        lines.append(f"# contact {contact.get('name')}: normal {sub['normal']['model']}, tangential "
                     f"{sub['tangential']['model']}, rolling {rolling}, cohesion {cohesion}; damping {damping}")
    if model.get("effects"):
        lines.append(f"# WARNING: warpdem effects {model['effects']} were on; they have no LIGGGHTS counterpart here")
    unsupported = [f"{part} {sub[part]['model']}" for part in ("normal", "tangential", "rolling", "cohesion")
                   if sub[part]["model"] not in SUB_MODELS]
    if unsupported:
        lines.append(f"# WARNING: {', '.join(unsupported)} have no LIGGGHTS keyword here; the pair_style line "
                     "leaves them out")
    if any(moduli[m]["youngs_modulus"] < LIGGGHTS_SOFT_FLOOR for m in mats):
        lines.append(f"soft_particles yes   # a youngsModulus below LIGGGHTS' SI floor of {LIGGGHTS_SOFT_FLOOR:g} Pa")
    if any(moduli[m]["youngs_modulus"] > LIGGGHTS_HARD_CEILING for m in mats):
        lines.append(f"hard_particles yes   # a youngsModulus above LIGGGHTS' SI ceiling of {LIGGGHTS_HARD_CEILING:g} Pa "
                     "(the walls' steel)")
    n = len(mats)
    lines.append("fix m1 all property/global youngsModulus peratomtype "
                 + " ".join(f"{moduli[m]['youngs_modulus']:.6g}" for m in mats))
    lines.append("fix m2 all property/global poissonsRatio peratomtype "
                 + " ".join(f"{moduli[m]['poisson_ratio']:.6g}" for m in mats))

    missing, placeholders = set(), set()

    def table(key, convert=float, placeholder=0.0):
        vals = []
        for a in mats:
            for b in mats:
                d = inter.get(f"{a}_{b}") or inter.get(f"{b}_{a}")
                if d is None or d.get(key) is None:
                    if a in walls and b in walls:
                        placeholders.add(f"{min(a, b)}-{max(a, b)}")
                        vals.append(f"{placeholder:.6g}")
                    else:
                        missing.add(f"{min(a, b)}-{max(a, b)}")
                        vals.append("NaN")
                else:
                    vals.append(f"{convert(float(d[key]), a, b):.6g}")
        return f"peratomtypepair {n} " + " ".join(vals)

    if damping == "restitution_exact":
        lines.append("# coefficientRestitution: warpdem's damping restitution_exact gives a binary Hertz collision "
                     "exactly e; LIGGGHTS' beta(e) formula rebounds higher, so each value is the e' with LIGGGHTS' "
                     "beta(e') = warpdem's beta(e). Configured e: "
                     + ", ".join(f"{k} {float(v['restitution']):g}" for k, v in inter.items() if "restitution" in v))
    lines.append("fix m3 all property/global coefficientRestitution "
                 + table("restitution", lambda e, a, b: liggghts_restitution(e, damping), 0.5))
    lines.append("fix m4 all property/global coefficientFriction " + table("static_friction", lambda v, a, b: v))
    fix_id = 5
    roll_kw = SUB_MODELS.get(rolling, ("", ""))[1]
    if rolling == "RollingTypeA":
        lines.append("# coefficientRollingFriction: cdt's lever is R_eff = R_i R_j / (R_i + R_j) between particles "
                     "and R_i at a wall; warpdem's is the contact point's distance to the centre, ~R_i, so particle-"
                     "particle values are doubled (exact for equal radii), particle-wall values kept")
        lines.append(f"fix m{fix_id} all property/global coefficientRollingFriction "
                     + table("rolling_friction", lambda v, a, b: v if (a in walls or b in walls) else 2.0 * v))
        fix_id += 1
    elif rolling == "RollingTypeC":
        eta = (sub["rolling"].get("parameters") or {}).get("damping_ratio", 0.3)
        lines.append("# epsd: k_r = 2.25 k_n mu_r^2 R*^2 and the limit mu_r R* F_n use R_eff in both codes: values kept")
        lines.append(f"fix m{fix_id} all property/global coefficientRollingFriction "
                     + table("rolling_friction", lambda v, a, b: v))
        lines.append(f"fix m{fix_id + 1} all property/global coefficientRollingViscousDamping peratomtypepair {n} "
                     + " ".join([f"{float(eta):.6g}"] * (n * n)) + "   # eta_r, warpdem contact.rolling.damping_ratio")
        fix_id += 2
    coh_kw = SUB_MODELS.get(cohesion, ("", ""))[1]
    if cohesion == "SJKRCohesion":
        if (sub["cohesion"].get("parameters") or {}).get("cap_force", "repulsive") != "net":
            lines.append("# cohesion: warpdem capped friction and rolling on the repulsive normal force "
                         "(cap_force repulsive); LIGGGHTS caps them on abs(F_n - k A), so a cohesive contact "
                         "carries less friction here: calibrate with cap_force net for the same model")
        lines.append(f"fix m{fix_id} all property/global cohesionEnergyDensity "
                     + table("cohesion_energy_density", lambda v, a, b: v) + "   # [J/m^3], F = k A as warpdem")
    # LIGGGHTS parses the sub-models in this order only (model, tangential, cohesion, rolling_friction)
    models = " ".join(kw for kw in (SUB_MODELS.get(sub["normal"]["model"], ("", ""))[1],
                                     SUB_MODELS.get(sub["tangential"]["model"], ("", ""))[1], coh_kw, roll_kw) if kw)
    lines += ["# limitForce on: no tensile normal force from damping, as warpdem clamps it",
              f"pair_style gran {models} limitForce on", "pair_coeff * *",
              "# walls (templates; one fix per wall, the same model string, the wall material's type):"]
    wall_type = mats.index(walls[0]) + 1 if walls else n
    lines.append(f"# fix wall_floor all wall/gran {models} primitive type {wall_type} zplane 0.0 limitForce on")
    lines.append(f"# fix cyl all mesh/surface file cylinder.stl type {wall_type}")
    lines.append(f"# fix wall_mesh all wall/gran {models} mesh n_meshes 1 meshes cyl limitForce on")
    at = next(i for i, line in enumerate(lines) if line.startswith("# atom types:")) + 1
    if placeholders:
        lines.insert(at, "# pairs " + ", ".join(sorted(placeholders)) + " are not in the config: wall-wall pairs, "
                     "which LIGGGHTS never evaluates; written as neutral placeholders")
    if missing:
        lines.insert(at, "# WARNING: pairs " + ", ".join(sorted(missing)) + " are not in the config (written as NaN): "
                     "set them before use")
    return "\n".join(lines) + "\n"


def model_paragraph(model: dict) -> str:
    """The report's statement of the simulated model (the card's `model` section in words)."""
    if model.get("scale") is None and not model.get("contact"):
        text = "Model: the app's config records no scale or contact model."
    else:
        cap = model.get("stiffness_cap")
        moduli = model.get("simulated_moduli") or {}
        if cap is None:
            stiff = "no stiffness cap"
        else:
            stiff = (f"particle shear moduli capped at {cap:g} Pa ("
                     + ", ".join(f"{m} {d['configured_shear_modulus']:g} → {d['shear_modulus']:g} Pa"
                                 for m, d in moduli.items() if d.get("capped")) + "); the calibrated values "
                     "belong to the capped moduli")
        c = model.get("contact") or {}
        contact = (f"contact `{c.get('name')}` (normal {c['normal']['model']}, tangential {c['tangential']['model']}, "
                   f"rolling {c['rolling']['model']}, cohesion {c['cohesion']['model']})" if c else "no contact model recorded")
        damping = (model.get("damping") or {}).get("model")
        text = f"Model simulated: scale `{model.get('scale')}`, {stiff}; {contact}; damping `{damping}`."
    if model.get("omitted_factors"):
        text += f" Not screened (app.omit_factors): {', '.join(model['omitted_factors'])}."
    return text


CARD_HEADER = """\
# warpdem material card: the calibrated parameter set and the model it belongs to.
# calibration: target, fit and provenance; model: the scale, the stiffness cap and the moduli
# actually simulated (after the cap), the contact sub-models and the damping; material and
# interaction: the app's configuration at the optimum (moduli as configured, before any cap).
"""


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
    # the model of the verification runs themselves; the chain's pre-run reading otherwise
    sim_model = dict(res.get("simulated_model") or {})
    if job_cfg.get("material"):
        try:
            sim_model = describe_model(job_cfg)
        except ConfigError as exc:   # a finished chain still writes its card, with the pre-run reading
            sim_model["note"] = f"the verification job's config could not be read ({exc}); model as read before the runs"
    sim_model["omitted_factors"] = list(res.get("omitted_factors", []))
    card["model"] = sim_model
    for section in ("material", "interaction"):
        if section in job_cfg:
            card[section] = job_cfg[section]
    atomic_write_text(out / "material_card.yaml", CARD_HEADER + yaml.safe_dump(card, sort_keys=False))
    atomic_write_text(out / "liggghts_materials.in", liggghts_fragment(card))

    calib = {"target": res["target"], "response": resp, "significant": sig,
             "screening": scr.summary(), "ascent": {"path": res["ascent_path"].tolist(),
                                                     "response": st["ascent"].y.tolist(),
                                                     "relative_error": res["ascent_rel_error"].tolist(),
                                                     "best_step": res["ascent_best_step"]},
             "box_behnken": {"factors": bb_space.as_list(), **model.summary(),
                             "coefficients_real": model.real_coefficients(bb_space.mid, bb_space.half_range)},
             "optimum": opt_summary, "verification": ver, "timings_s": res["timings"], "provenance": prov}
    atomic_write_text(out / "calibration.json", json.dumps(calib, indent=2, default=float))

    rel = lambda p: p.relative_to(out).as_posix()  # noqa: E731
    sp = res["space"]
    md = [f"# Calibration report: {resp} → {res['target']:g}", "",
          f"App: `{app_cfg.get('name')}` ({app_cfg.get('module') or app_cfg.get('command')}); "
          f"warpdem {prov['warpdem_version']}, git {prov['git_revision']}, seed {seed}, {prov['created_utc']}.", "",
          model_paragraph(sim_model), "",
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
           "- `liggghts_materials.in`: the same as a LIGGGHTS input fragment (properties, `pair_style gran`, wall templates)",
           "- `calibration.json`: every number in this report", "- `NN_stage/doe_table.csv`: each stage's jobs and results"]
    atomic_write_text(out / "report.md", "\n".join(md) + "\n")
    return {"report": out / "report.md", "card": out / "material_card.yaml",
            "liggghts": out / "liggghts_materials.in", "json": out / "calibration.json"}


def _model_in_brief(model: dict) -> str:
    """' (scale ci, particle shear moduli at the 2e+06 Pa cap)': what the card's values belong to."""
    if model.get("scale") is None:
        return ""
    capped = sorted(m for m, d in (model.get("simulated_moduli") or {}).items() if d.get("capped"))
    cap = model.get("stiffness_cap")
    return (f" (scale {model['scale']}; " + (f"{', '.join(capped)} shear moduli simulated at the {cap:g} Pa cap)"
                                             if capped else "moduli as measured)"))


def closing_lines(res: dict, paths: dict) -> list[str]:
    """What a finished chain prints last: where the report, card and runs are, and the commands
    that open them."""
    out = Path(paths["report"]).parent
    lines = [f"[calibrate] report: {paths['report']} (Markdown, figures in {out / 'figures'}; "
             "open it in a Markdown viewer, e.g. an editor's preview)",
             f"[calibrate] material card: {paths['card']}; LIGGGHTS input fragment: {paths['liggghts']}"
             + _model_in_brief(res.get("simulated_model") or {}),
             f"[calibrate] every run: {out}/NN_stage/doe_table.csv and {out}/NN_stage/point_NNN/"]
    ver_rows = res["stages"]["verification"].rows
    h5 = Path(ver_rows[0]["job_dir"]) / "results.h5" if ver_rows and ver_rows[0].get("job_dir") else None
    if h5 is not None and h5.is_file():
        lines.append(f"[calibrate] view the verification run: warpdem view {h5}")
    else:
        lines.append("[calibrate] the app writes no results.h5 (nothing to replay); a warpdem experiment's "
                     "run is viewed with: warpdem view <run folder>/results.h5")
    return lines
