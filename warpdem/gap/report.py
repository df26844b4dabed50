"""Readable reports: report.md with figures (gap map, ranking with evidence, before/after) for a
diagnosis, validation.md for a twin-experiment study. Files written atomically."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from warpdem.fileio import atomic_save_figure, atomic_write_text


def _save_fig(fig, path: Path):
    atomic_save_figure(fig, path, dpi=110, bbox_inches="tight")


def _write(path: Path, text: str):
    atomic_write_text(path, text)


def _fmt(v, spec=".3g"):
    if v is None:
        return "–"
    if isinstance(v, float):
        return format(v, spec)
    return str(v)


def profile_series(rows: list[dict]) -> dict[str, dict[str, np.ndarray]]:
    """The rows that are points of a profile, grouped by condition and observable: for each
    "condition:observable", coordinate (k,) ascending and the z columns (k,) in that order."""
    groups: dict[str, list[dict]] = {}
    for r in rows:
        if r["coordinate"] is not None:
            groups.setdefault(f"{r['label'].rsplit(':', 1)[0]}:{r['observable']}", []).append(r)
    series = {}
    for name, rs in groups.items():
        rs = sorted(rs, key=lambda r: r["coordinate"])
        series[name] = {"coordinate": np.array([r["coordinate"] for r in rs], float),
                        "heldout": np.array([bool(r["heldout"]) for r in rs])}
        for key in ("z_before", "z_base_recalibrated", "z_after"):
            series[name][key] = np.array([r[key] for r in rs], float)
    return series


def plot_residual_profiles(rows: list[dict], added_effect, path: Path) -> list[str]:
    """z along every profile record (base, base re-calibrated, with the added effect), one panel
    per condition and observable, written to path; returns the panels' names (none: no figure)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    series = profile_series(rows)
    if not series:
        return []
    fig, axes = plt.subplots(len(series), 1, figsize=(6, 2.6 * len(series)), squeeze=False)
    for ax, (name, s) in zip(axes[:, 0], series.items()):
        for key, lab, style in (("z_before", "base", "o-"), ("z_base_recalibrated", "base re-calibrated", "s--"),
                                ("z_after", f"with {added_effect}" if added_effect else "after", "^-")):
            ax.plot(s["coordinate"], s[key], style, ms=4, label=lab)
        ax.axhline(0, color="k", lw=0.8)
        ax.axhspan(-2, 2, color="k", alpha=0.06)
        ax.set_title(name + (" (held out)" if s["heldout"].all() else ""), fontsize=8)
        ax.set_xlabel("coordinate")
        ax.set_ylabel("z")
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    _save_fig(fig, path)
    plt.close(fig)
    return list(series)


def write_diagnosis_report(out: Path, diag: dict, arrays: dict):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rows = diag["rows"]
    # gap map: conditions x observables, colour z
    conds = list(dict.fromkeys(r["label"].rsplit(":", 1)[0] for r in rows))
    obs = list(dict.fromkeys(r["observable"] + ("" if r["coordinate"] is None else f"@{r['coordinate']:g}")
                             for r in rows))
    grid = np.full((len(obs), len(conds)), np.nan)
    for r in rows:
        o = r["observable"] + ("" if r["coordinate"] is None else f"@{r['coordinate']:g}")
        grid[obs.index(o), conds.index(r["label"].rsplit(":", 1)[0])] = r["z_before"]
    fig, ax = plt.subplots(figsize=(1.2 + 1.1 * len(conds), 1.0 + 0.5 * len(obs)))
    lim = max(3.0, float(np.nanmax(np.abs(grid))) if np.isfinite(grid).any() else 3.0)
    im = ax.imshow(grid, cmap="RdBu_r", vmin=-lim, vmax=lim, aspect="auto")
    ax.set_xticks(range(len(conds)), [c.replace("[", "\n[") for c in conds], rotation=60, fontsize=7, ha="right")
    ax.set_yticks(range(len(obs)), obs, fontsize=8)
    held = {r["label"].rsplit(":", 1)[0] for r in rows if r["heldout"]}
    for j, c in enumerate(conds):
        if c in held:
            ax.text(j, -0.7, "held out", ha="center", fontsize=7)
    fig.colorbar(im, ax=ax, label="z = (sim - real) / sigma")
    ax.set_title("gap map, base model")
    _save_fig(fig, out / "gap_map.png")
    plt.close(fig)
    # ranking
    rk = diag["ranking"]
    fig, ax = plt.subplots(figsize=(6, 0.6 + 0.45 * len(rk)))
    ys = np.arange(len(rk))[::-1]
    ax.barh(ys, [r["score"] for r in rk], color=["tab:green" if r["identifiable"] else "tab:gray" for r in rk])
    ax.set_yticks(ys, [r["effect"] + ("" if r["identifiable"] else " (not identifiable)") for r in rk])
    ax.axvline(0, color="k", lw=0.8)
    ax.set_xlabel("score = delta chi2 - ln n  (> 0 supports adding it)")
    _save_fig(fig, out / "ranking.png")
    plt.close(fig)
    # before / after per row
    fig, ax = plt.subplots(figsize=(max(6, 0.35 * len(rows)), 3.5))
    x = np.arange(len(rows))
    for off, key, lab in ((-0.27, "z_before", "base"), (0.0, "z_base_recalibrated", "base re-calibrated"),
                          (0.27, "z_after", f"with {diag['added_effect']}" if diag["added_effect"] else "after")):
        ax.bar(x + off, [r[key] for r in rows], width=0.27, label=lab)
    for k, r in enumerate(rows):
        if r["heldout"]:
            ax.axvspan(k - 0.45, k + 0.45, color="k", alpha=0.07)
    ax.set_xticks(x, [r["label"] for r in rows], rotation=75, fontsize=6, ha="right")
    ax.axhline(0, color="k", lw=0.8)
    ax.set_ylabel("z")
    ax.legend(fontsize=7)
    ax.set_title("residuals before / after (shaded: held out)")
    _save_fig(fig, out / "before_after.png")
    plt.close(fig)

    profiles = plot_residual_profiles(rows, diag["added_effect"], out / "residual_profiles.png")
    prof = diag.get("added_strength_profile")
    if prof:
        plot_strength_profile(prof, diag["added_effect"], out / "strength_profile.png")

    lines = ["# Sim-to-real gap diagnosis", "",
             f"**Verdict: {diag['verdict']}** — {diag['verdict_reason']}", "",
             "Gaps are RMS standardised residuals (1 = the noise floor of a correct model).", "",
             "| | calibration | held out |", "|---|---|---|",
             f"| base model as given | {_fmt(diag['gap_before'])} | {_fmt(diag['gap_before_heldout'])} |",
             f"| structural gap (not removable by theta, linear) | {_fmt(diag['structural_gap'])} | |",
             f"| base re-calibrated by simulation | {_fmt(diag['gap_base_recalibrated'])} | "
             f"{_fmt(diag['gap_base_recalibrated_heldout'])} |",
             f"| with {diag['added_effect']}, re-calibrated (predicted {_fmt(diag['gap_after_predicted'])}) | "
             f"{_fmt(diag['gap_after'])} | {_fmt(diag['gap_after_heldout'])} |", ""]
    if diag.get("fit_objective") == "all seeds":
        n_all = len(diag["noise"]["replicate_seeds"]) + len(diag["noise"]["noise_seeds"])
        lines += [f"The re-calibrated rows are read at all {n_all} seeds (means without the control variate) and "
                  "re-fitted there; the base model as given is read with the control variate.", ""]
    if diag["added_effect"]:
        lines += [f"Strength of {diag['added_effect']} re-fitted by simulation: {_fmt(diag['added_strength'])}"
                  + (f" ± {_fmt(diag['added_strength_se'])} (standard error, linearised at the fit)"
                     if diag.get("added_strength_se") else "") + "."]
        st = diag.get("added_strength_settling")
        if st and st.get("needed"):
            lines += [f"Settling: the strength was not settled ({st['needed']}); by simulation "
                      f"{', '.join(st['stages']) or 'nothing'} ran ({st.get('simulations')} simulations"
                      + (f" of a budget of {st['budget']}" if st.get("budget") else "") + ")"
                      + (f"; {', '.join(st['skipped'])} left undone: the budget was spent" if st["skipped"] else "")
                      + (". Settled." if st.get("settled") else f". **Not settled:** {st.get('still') or 'see above'}.")]
        if (diag.get("added_strength_meaning") or {}).get("text"):
            lines += [f"As a lab states it: {diag['added_strength_meaning']['text']}."]
        corr = {k: v for k, v in (diag.get("added_strength_correlation") or {}).items() if v is not None}
        if corr:
            top = max(corr, key=lambda k: abs(corr[k]))
            lines += [f"It trades most with {top} (correlation {corr[top]:+.2f}); with each parameter: "
                      + ", ".join(f"{k} {v:+.2f}" for k, v in corr.items()) + "."]
        if diag.get("added_strength_warning"):
            lines += [f"**Warning:** {diag['added_strength_warning']}."]
        if prof:
            lo, hi = prof["interval"]
            lines += ["", f"Profiled by simulation (theta re-fitted with the strength held at "
                      f"{len(prof['points']) - 1} other strengths"
                      + (f", {sum(1 for p in prof['points'] if p.get('refined'))} of them at interpolated limits"
                         if any(p.get("refined") for p in prof["points"]) else "")
                      + f", {prof['simulations']} simulations): "
                      f"{prof['level']:.0%} likelihood interval [{'open' if lo is None else _fmt(lo)}, "
                      f"{'open' if hi is None else _fmt(hi)}] (chi2 within {prof['dchi2']:.2f} of its lowest, "
                      f"{_fmt(prof['minimum_chi2'])} at {_fmt(prof['minimum_strength'])}; an open side never rose "
                      "that far inside the strengths tried).", "", "![strength profile](strength_profile.png)"]
        lines += [""]
    lines += [f"Held-out structural gap (beyond the noise floor and the fit's own prediction uncertainty): base re-calibrated "
             f"{_fmt(diag['structural_gap_base_recalibrated_heldout'])}, after "
             f"{_fmt(diag['structural_gap_after_heldout'])}; shrinkage "
             f"{_fmt(diag['heldout_structural_shrinkage'])} (of the raw RMS: {_fmt(diag['heldout_gap_shrinkage'])}). "
             f"Structural gap p-value: {_fmt(diag['structural_p_value'])}.", "",
             "![gap map](gap_map.png)", "", "## Ranking of candidate effects", "",
             "| effect | score | explained | identifiable | strength | why | separating condition |",
             "|---|---|---|---|---|---|---|"]
    for r in rk:
        lines.append(f"| {r['effect']} | {_fmt(r['score'])} | {_fmt(r['explained_fraction'], '.2f')} | "
                     f"{r['identifiable']} | {_fmt(r['strength_estimate'])} ± {_fmt(r['strength_se'])} | "
                     f"{r['reason']} | {r['separating_condition']} |")
    lines += ["", "![ranking](ranking.png)", "", "## Before / after", "", "![before/after](before_after.png)", "",
              "## Residual profiles", ""]
    if profiles:
        lines += [f"z along each profile ({', '.join(profiles)}); a smooth trend that the re-fit leaves is "
                  "structural, scatter about zero is noise.", "", "![residual profiles](residual_profiles.png)", ""]
    else:
        lines += ["- no profile records: every measurement is a scalar", ""]
    lines += ["## Provenance check", ""]
    if diag["provenance"]:
        for p in diag["provenance"]:
            lines.append(f"- **{p['path']}** used {p['used']:g}, measured {p['measured']:g} "
                         f"({100 * p['relative_difference']:+.2f} %): {p['note']}")
    else:
        lines.append("- every checked parameter equals its own measurement")
    t = diag["tension"]
    lines += ["", "## Tension between experiments", "",
              f"groups {t['groups']}; statistic {_fmt(t['statistic'])} on {t['dof']} dof, "
              f"p = {_fmt(t['p_value'])}, tension: {t['tension']}", "",
              "## Theta", "", f"base {json.dumps(diag['theta_base'])}", "", f"after {json.dumps(diag['theta_after'])}",
              "", f"Simulations: {diag['simulations']}", ""]
    _write(out / "report.md", "\n".join(lines))


def plot_strength_profile(prof: dict, effect: str, path: Path):
    """chi2 of the calibration rows against the held strength (theta re-fitted at each), with the
    likelihood interval's level and limits."""
    import matplotlib.pyplot as plt

    pts = prof["points"]
    s = np.array([p["strength"] for p in pts])
    c = np.array([p["chi2"] for p in pts])
    fig, ax = plt.subplots(figsize=(5.5, 3.5))
    ax.plot(s, c, "o-", color="tab:blue", label="theta re-fitted, strength held")
    fit = [p for p in pts if p.get("fit")]
    if fit:
        ax.plot([fit[0]["strength"]], [fit[0]["chi2"]], "s", color="tab:red", label="re-fit")
    refined = [p for p in pts if p.get("refined")]
    if refined:
        ax.plot([p["strength"] for p in refined], [p["chi2"] for p in refined], "D", mfc="none",
                color="tab:green", label="refined at an interpolated limit")
    ax.axhline(prof["minimum_chi2"] + prof["dchi2"], color="k", lw=0.8, ls="--",
               label=f"{prof['level']:.0%} level (min + {prof['dchi2']:.2f})")
    for lim in prof["interval"]:
        if lim is not None:
            ax.axvline(lim, color="tab:gray", lw=0.8)
    ax.set_xlabel(f"{effect} strength")
    ax.set_ylabel("chi2 (calibration rows)")
    ax.legend(fontsize=7)
    ax.set_title("strength profile by simulation")
    _save_fig(fig, path)
    plt.close(fig)


def _recovered(case: dict) -> str:
    """The strength read, with its standard error and the truth's distance in them."""
    if case.get("recovered_strength") is None:
        return ""
    se = case.get("recovered_strength_se")
    if not se:
        return _fmt(case["recovered_strength"])
    text = (f"{_fmt(case['recovered_strength'])} ± {_fmt(se)} (error "
            f"{_fmt(case.get('strength_error_in_se'))} se)")
    iv = case.get("strength_interval")
    if iv is not None:
        text += (f"; profile [{'open' if iv[0] is None else _fmt(iv[0])}, {'open' if iv[1] is None else _fmt(iv[1])}]"
                 f"{' holds' if case.get('truth_in_strength_interval') else ' misses'} the truth")
    return text


def write_validation_report(out: Path, doc: dict):
    out = Path(out)
    s = doc["summary"]
    lines = ["# Twin-experiment validation of the gap diagnosis", "",
             f"{s['cases']} cases; scale {doc['inputs']['scale']}; wall time {doc['inputs']['wall_time_s']:.0f} s; "
             f"{doc['inputs']['simulations']} simulations."
             + ("" if doc.get("complete", True) else
                f" **Partial: {doc.get('cases_done')} of {doc.get('cases_total')} cases so far.**"), "",
             "| figure | value | bar | met |", "|---|---|---|---|",
             f"| identification rate ({s['identifiable_cases']} identifiable cases: the effect detectable at its strength) | {_fmt(s['identification_rate'])} | >= 0.9 | {s['bars']['identification_rate>=0.9']} |",
             f"| (identification rate over every case with an effect, {len(s['below_detection_limit'])} below the detection limit) | {_fmt(s['identification_rate_all_cases'])} | | |",
             f"| false-alarm rate ({s['null_cases']} null cases) | {_fmt(s['false_alarm_rate'])} | <= 0.1 | {s['bars']['false_alarm_rate<=0.1']} |",
             f"| median abs strength error | {_fmt(s['median_abs_strength_error'])} | <= 0.3 | {s['bars']['median_abs_strength_error<=0.3']} |",
             f"| share of identifiable cases with the strength within +-30 % | {_fmt(s.get('strength_within_0.3_rate'))} | >= 0.9 | {s['bars'].get('strength_within_0.3_rate>=0.9')} |",
             f"| (share with the truth within 2 standard errors of the strength read) | {_fmt(s.get('strength_within_2se_rate'))} | | |",
             f"| (share whose 95 % profile-likelihood interval holds the truth, {s.get('strength_interval_cases', 0)} profiled) | {_fmt(s.get('strength_interval_coverage'))} | | |",
             f"| (identifiable cases whose re-fit with the true effect ended above the truth's own chi2: the fit stopped short) | {', '.join(s.get('refit_above_truth') or []) or 'none'} | | |",
             f"| median held-out structural shrinkage | {_fmt(s['median_heldout_shrinkage'])} | >= 0.7 | {s['bars']['median_heldout_shrinkage>=0.7']} |",
             f"| (oracle: re-calibrated with the true effect) | {_fmt(s['median_oracle_heldout_shrinkage'])} | | |",
             f"| (median held-out shrinkage of the raw RMS gap, noise floor included) | {_fmt(s['median_heldout_gap_shrinkage'])} | | |",
             f"| mimicable effect reported not identifiable ({s['mimic_cases']} cases) | {_fmt(s['mimic_reported_not_identifiable_rate'])} | 1 | {s['bars']['mimic_reported_not_identifiable']} |",
             "", "Detectable: the part of the effect's signature the base parameters cannot mimic, at the "
             "case's strength, reaches the detection limit (the unmimicable whitened norm at which the "
             "verdict's likelihood-ratio test passes with 90 % power). By the linear screen (the "
             "signature projected off the Jacobian at the base point), or, marked \"sim\", by simulation "
             "(the base parameters re-fitted to the signature: the cases file's detectable_steps); the "
             "linear screen's figure then follows in brackets.", "",
             "Held-out structural gap: the RMS standardised residual beyond the noise floor, "
             "sqrt(max(mean q^2 - 1, 0)), on the conditions no fit saw; q are the normal scores of "
             "z / sqrt(1 + v), v the variance the fitted parameters' own uncertainty adds to the "
             "prediction (a residual whose sigma has few degrees of freedom is Student t, its mean "
             "square above 1 from noise alone).", "",
             "| case | effect | strength | detectable (sigma / limit) | verdict | rank | recovered | gap before "
             "| held-out RMS: base recal / after / oracle | held-out structural: base recal / after | shrinkage |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in doc["cases"]:
        if "error" in c:
            lines.append(f"| {c['name']} | {c['effect']} | {_fmt(c['strength'])} | could not run: {c['error']} "
                         "| | | | | | | |")
            continue
        det = "" if "detectable" not in c else \
            f"{c['detectable']} ({_fmt(c['unmimicable_sigma_at_strength'])} / {_fmt(c['detection_limit_sigma'])})"
        if c.get("detectable_by") == "simulation":
            det += f" sim [{_fmt(c.get('unmimicable_sigma_linear'))}]"
        lines.append(f"| {c['name']} | {c['effect']} | {_fmt(c['strength'])} | {det} | {c['verdict']} | "
                     f"{c['rank_of_true_effect']} | {_recovered(c)} | {_fmt(c['gap_before'])} | "
                     f"{_fmt(c['gap_base_recalibrated_heldout'])} / {_fmt(c['gap_after_heldout'])} / "
                     f"{_fmt(c.get('oracle_gap_heldout'))} | {_fmt(c.get('structural_gap_base_recalibrated_heldout'))} / "
                     f"{_fmt(c.get('structural_gap_after_heldout'))} | {_fmt(c.get('heldout_structural_shrinkage'))} |")
    bg = s.get("background")
    if bg:
        lines += ["", "## Background: the null cases' truth against the model with no effect", "",
                  f"{bg['null_cases']} null cases"
                  + (f" (truth by {doc['inputs']['truth']})" if doc["inputs"].get("truth", "warpdem") != "warpdem" else "")
                  + f": the base re-fit leaves an RMS gap of {_fmt(bg['median_gap_base_recalibrated'])} and a structural "
                  f"gap of {_fmt(bg['median_structural_gap'])} (medians); ranked first: "
                  + ", ".join(f"{k} {v}x" for k, v in bg["first_ranked"].items())
                  + (f". The background looks like {bg['resembles']} at strength {_fmt(bg['resembles_strength'])}."
                     if bg.get("resembles") else "."), ""]
        if bg["cases_against_background"]:
            lines += ["| case | effect | strength read | background's strength of it | z | stands out |",
                      "|---|---|---|---|---|---|"]
            lines += [f"| {r['name']} | {r['effect']} | {_fmt(r['recovered_strength'])} | "
                      f"{_fmt(r['background_strength'])} | {_fmt(r['z'])} | {r['stands_out']} |"
                      for r in bg["cases_against_background"]]
    nxt = s.get("next_design")
    if nxt:
        b = nxt["bars"]
        lines += ["", "## The next experiment, measured on the truth", "",
                  "For a case whose verdict is none (or ambiguous), or whose claimed strength is not yet "
                  "pinned within +-30 %, the design (`warpdem gap next`) ranks the candidate conditions; the "
                  "truth is measured at the first, the record added and the diagnosis run again, until an "
                  "effect is claimed with its strength settled, every candidate is ruled out, nothing helps "
                  "or the budget of added conditions is spent.", "",
                  "| figure | value | bar | met |", "|---|---|---|---|",
                  f"| cases below the detection limit with the file's design, identified (right effect, strength "
                  f"within +-30 %) with at most two added conditions | {nxt['below_limit_identified']} of "
                  f"{nxt['below_limit_cases']} | >= half | {b['below_limit_identified_rate>=0.5']} |",
                  f"| null cases with a false alarm added ({nxt['null_cases']} cases) | "
                  f"{', '.join(nxt['null_false_alarms_added']) or 'none'} | none | {b['no_false_alarm_added']} |",
                  f"| cases found with the file's design that the loop changed ({nxt['found_cases']} found) | "
                  f"{', '.join(nxt['found_cases_changed']) or 'none'} | none | {b['found_cases_unchanged']} |",
                  f"| mimic cases resolved by the recommended conditions ({nxt['mimic_cases']} cases) | "
                  f"{', '.join(nxt['mimic_resolved']) or 'none'} | all | {b['mimic_resolved_by_recommendation']} |",
                  "", "| case | truth | verdict before | conditions added | verdict after each | strength after each "
                  "| final strength error | stopped |", "|---|---|---|---|---|---|---|---|"]
        for r in nxt["cases"]:
            lines.append(f"| {r['name']} | {r['effect']} {_fmt(r['strength']) if r['effect'] != 'none' else ''} | "
                         f"{r['verdict_before']} | {'; '.join(r['conditions_added']) or 'none'} | "
                         f"{'; '.join(str(v) for v in r['verdicts'])} | "
                         f"{'; '.join(_fmt(v) for v in r['strengths'])} | {_fmt(r['strength_error'])} | {r['stopped']} |")
    _write(out / "validation.md", "\n".join(lines) + "\n")


def plot_next_design(doc: dict, path: Path, top: int = 10) -> dict:
    """The next-experiment design at a glance: one panel per effect designed for, a bar per
    candidate (the `top` with the most gain per lab hour, in the protocol's order) at the sigma it
    would take the effect to at the low end of its range, a tick at the sigma now, and the level
    that counts (the detection limit; for a claim, the sigma that settles its strength). Returns
    what is drawn: {'candidates', 'repeats', 'effects', 'sigma_after' (effect -> list), 'sigma_now',
    'level'}."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from warpdem.gap.next import candidates_by_gain, weakest_sigma

    st = doc["state"]
    rows = candidates_by_gain(doc)[:top]
    effects = list(st["undecided"]) + list(st.get("unsettled", []))
    level = {n: st["detection_limit_sigma"] if n in st["undecided"] else st["settled_sigma"] for n in effects}
    drawn = {"candidates": [r["key"] for r in rows], "repeats": [r["repeats"] for r in rows],
             "effects": effects, "level": level,
             "sigma_now": {n: weakest_sigma(st, st["sigma_now"][n], n) for n in effects},
             "sigma_after": {n: [weakest_sigma(st, r["sigma"][n], n) for r in rows] for n in effects}}
    ncols = min(3, len(effects))
    nrows = -(-len(effects) // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(3.2 * ncols + 2.8, nrows * (1.1 + 0.32 * len(rows)) + 0.6),
                             squeeze=False, sharey=True, layout="constrained")
    ys = np.arange(len(rows))[::-1]
    labels = [f"{c}, {k} repeats" for c, k in zip(drawn["candidates"], drawn["repeats"])]
    for k, ax in enumerate(axes.flat):
        if k >= len(effects):
            ax.set_visible(False)
            continue
        n = effects[k]
        after = np.array(drawn["sigma_after"][n])
        ax.barh(ys, after, height=0.6, color=np.where(after >= level[n], "tab:green", "tab:gray"))
        ax.axvline(drawn["sigma_now"][n], color="k", lw=1.0, ls=":", label="now")
        ax.axvline(level[n], color="tab:red", lw=1.0, ls="--",
                   label="detection limit" if n in st["undecided"] else "settles the strength")
        ax.set_xlim(0, max(level[n], float(np.max(after, initial=0.0)), drawn["sigma_now"][n]) * 1.08)
        ax.set_title(f"{n} at {st['strength_ranges'][n][0]:.3g}", fontsize=9)
        ax.set_xlabel("unmimicable sigma", fontsize=8)
        ax.set_yticks(ys, labels, fontsize=7)
        ax.set_ylim(-0.6, len(rows) - 0.4)
    handles, names = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, names, loc="outside lower center", ncols=3, fontsize=7, frameon=False)
    fig.suptitle(f"The next condition: the {len(rows)} of {len(doc['candidates'])} candidates with the most "
                 "gain per lab hour, best first (green: at or past the level)", fontsize=9)
    _save_fig(fig, path)
    plt.close(fig)
    return drawn
