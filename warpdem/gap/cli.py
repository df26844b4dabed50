"""`warpdem gap diagnose|validate|next ...`: the sim-to-real gap diagnosis, its twin-experiment
study and the next-experiment design.

    warpdem gap diagnose --measurements FILE [--base CASES_OR_BASE.yaml] [--effects a,b] --out DIR
        [--scale ci|bench] [--heldout key=value[,key=value]] ...
    warpdem gap validate --cases FILE.yaml --out DIR [--scale ci|bench] [--next-budget N]
    warpdem gap next --measurements FILE --base BASE.yaml [--effects a,b=lo:hi] [--conditions SET] --out DIR

Both take --jobs N: independent simulations (replicates, finite differences, the conditions of
one evaluation, a case's truth runs) then run in N worker processes; results do not depend on N.
Every simulation's observables are kept in DIR/simulations/: run the same command again (after
an interruption, say) and what was simulated is read back, not run again.

--base is a YAML with the `simulator`, `parameters`, `effects`, `seeds`, `gn_steps` sections of a
cases file (warpdem.gap.validate); a cases file itself works. Outputs are written atomically:
diagnosis.json + report.md + figures, or validation.json + validation.md + one folder per case.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import yaml

from warpdem.errors import ConfigError
from warpdem.experiments.conditions import check_identifier, plain_value
from warpdem.runlock import hold_until_exit


def _parse_heldout(items) -> list[dict]:
    out = []
    for item in items or []:
        pat = {}
        for kv in item.split(","):
            if "=" not in kv:
                raise ConfigError(f"--heldout {item!r}: expected key=value[,key=value]")
            k, v = kv.split("=", 1)
            try:
                value = yaml.safe_load(v)
            except yaml.YAMLError:
                value = v
            check_identifier(f"--heldout {item!r}: key", k.strip())
            pat[k.strip()] = plain_value(f"--heldout {item!r}: {k.strip()}", value)
        out.append(pat)
    return out


_progress = None   # the running command's progress line (warpdem.progress.Progress)
_log_stream = None  # --json: log lines go to stderr, stdout holds the JSON only


def _log(msg):
    if _progress is not None:
        _progress.print(msg, file=_log_stream)
    else:
        print(msg, flush=True, file=_log_stream)


def _print_json(doc: dict):
    import json

    from warpdem.experiments.base import finite_or_none, json_safe

    print(json.dumps(finite_or_none(json_safe(doc)), allow_nan=False), flush=True)


def _start_diagnosis(records, setup, heldout, out, what: str) -> float:
    """Before a diagnosis: the records' conditions checked (before anything is written or run),
    the folder locked, the simulations' cache opened there and the progress line started.
    Returns the start time."""
    from warpdem.gap.diagnose import check_conditions

    check_conditions(records, setup.simulator, heldout)
    hold_until_exit(out, what=what)
    setup.simulator.use_disk_cache(Path(out) / "simulations")
    _start_progress(setup.simulator).set_stage("diagnose")
    return time.perf_counter()


def _start_progress(simulator):
    """One progress line over the command's simulations, in place of a log line per simulation."""
    global _progress
    from warpdem.progress import Progress

    _progress = Progress(None, label="gap")
    simulator.attach_progress(_progress)
    return _progress


def _stop_progress():
    global _progress
    if _progress is not None:
        _progress.close()
    _progress = None


DEFAULT_SETTLE_BUDGET = 400
FIT_OPTIONS = ("profile_points", "profile_refine", "restart_steps", "all_seed_steps", "profile_all_seeds")


def _apply_fit_options(args, data: dict) -> None:
    """The post-verdict options given on the command line replace the cases file's. With
    `--profile-points 0` there is no profile to refine: the file's profile_refine goes too,
    unless `--profile-refine` is given (then the contradiction is the user's, and refused)."""
    for name in FIT_OPTIONS:
        if getattr(args, name) is not None:
            data[name] = getattr(args, name)
    if args.profile_points == 0 and args.profile_refine is None:
        data.pop("profile_refine", None)


def _base_with_effects(args):
    """The base file (default: the CI cases file) with --effects' candidates in place of its own:
    `name` or `name=low:high` (a strength range, used by `gap next`)."""
    from warpdem.gap.validate import load_base

    base_path = Path(args.base) if args.base else Path(__file__).resolve().parent.parent / "data" / "gap_cases_ci.yaml"
    base = load_base(base_path)
    if args.effects:
        wanted = [e.split("=", 1)[0].strip() for e in args.effects.split(",") if e.strip()]
        known = {e["name"]: e for e in base["effects"]}
        from warpdem.effects import EFFECTS
        for name in wanted:
            check_identifier("--effects name", name)
            if name not in known and name not in EFFECTS:
                raise ConfigError(f"--effects: {name!r} is not an effect; allowed: {sorted(EFFECTS)}")
        base["effects"] = [known.get(n) or {"name": n, "typical": EFFECTS[n].typical} for n in wanted]
    return base_path, base


def cmd_next(args) -> int:
    from warpdem.gap.diagnose import diagnose
    from warpdem.gap.next import (design_next, given_ranges, load_condition_set, no_protocol_reason,
                                  opposite_ranges, parse_effect_ranges, shipped_condition_sets, write_design)
    from warpdem.gap.validate import make_setup
    from warpdem.measure.records import load_records
    from warpdem.run_info import run_metadata

    base_path, base = _base_with_effects(args)
    if args.conditions is not None:
        candidates = load_condition_set(args.conditions, where="--conditions", allow_path=True)
    elif (base.get("next") or {}).get("candidates") is not None:
        candidates = load_condition_set(base["next"]["candidates"], where=f"{base_path}: next.candidates")
    else:
        raise ConfigError(f"--conditions is missing and {base_path} has no next.candidates; give a condition "
                          f"set (shipped: {shipped_condition_sets()}) "
                          "or a file")
    records = load_records(args.measurements)
    heldout = _parse_heldout(args.heldout)
    setup = make_setup(base, scale=args.scale, log=_log, jobs=args.jobs)
    # the base file's next.ranges, then --effects' (each given range replaces that effect's default)
    given = given_ranges((base.get("next") or {}).get("ranges") or {}, setup.effects)
    given.update(given_ranges(args.effects, setup.effects) if args.effects and "=" in args.effects else {})
    ranges = {**parse_effect_ranges(None, setup.effects), **given}
    other_sign = opposite_ranges(setup.effects, given)
    if not 1 <= args.top <= 10:
        raise ConfigError(f"--top = {args.top!r}: conditions in the protocol; allowed: an integer in [1, 10]")
    check = getattr(setup.simulator, "check_condition", None)
    for c in candidates if check is not None else ():   # each one a condition the simulator can set
        check(c.experiment, dict(c.condition))
    t0 = _start_diagnosis(records, setup, heldout, args.out, "gap next")
    try:
        diag = diagnose(records, setup, heldout=heldout)
        if _progress is not None:
            _progress.set_stage("candidate conditions")
        doc = design_next(setup, diag, candidates, ranges, heldout=heldout, top=args.top, log=_log,
                          other_sign=other_sign)
    finally:
        setup.simulator.close()
        _stop_progress()
    doc["metadata"] = run_metadata(setup.seeds[0])
    doc["inputs"] = {"measurements": str(args.measurements), "base": str(base_path), "scale": args.scale,
                     "effects": args.effects, "conditions": args.conditions, "heldout": heldout, "jobs": args.jobs,
                     "wall_time_s": time.perf_counter() - t0,
                     "simulations": getattr(setup.simulator, "runs", None),
                     "simulations_reused": getattr(setup.simulator, "reused", None)}
    out = Path(args.out)
    paths = write_design(doc, out)
    if args.json:
        _print_json({"command": "gap next", "verdict": diag["verdict"], "protocol": doc["protocol"],
                     "out": str(out), "report": str(paths["report"]), "next": str(paths["json"]),
                     "figure": str(paths["figure"]) if "figure" in paths else None})
    else:
        top = doc["protocol"][0]["candidate"] if doc["protocol"] else f"none ({no_protocol_reason(doc['state'])})"
        print(f"[gap next] verdict: {diag['verdict']}; next condition: {top}; protocol in {out / 'next.md'}")
    return 0


def cmd_diagnose(args) -> int:
    from warpdem.experiments.base import finite_or_none, write_json_atomic
    from warpdem.gap.diagnose import diagnose
    from warpdem.gap.report import write_diagnosis_report
    from warpdem.gap.validate import make_setup
    from warpdem.measure.records import load_records
    from warpdem.run_info import run_metadata

    if args.effects and "=" in args.effects:
        raise ConfigError(f"--effects {args.effects!r}: strength ranges (name=low:high) are for `gap next`; "
                          "diagnose takes effect names")
    base_path, base = _base_with_effects(args)
    records = load_records(args.measurements)
    _apply_fit_options(args, base)
    heldout = _parse_heldout(args.heldout)
    setup = make_setup(base, scale=args.scale, log=_log, jobs=args.jobs)
    if args.budget is not None and (isinstance(args.budget, bool) or args.budget < 1):
        raise ConfigError(f"--budget = {args.budget!r}: simulations for settling the strength; allowed: an "
                          "integer >= 1 (or --no-settle)")
    setup.settle, setup.settle_budget = bool(args.settle), args.budget
    t0 = _start_diagnosis(records, setup, heldout, args.out, "gap diagnose")
    try:
        diag = diagnose(records, setup, heldout=heldout)
    finally:
        setup.simulator.close()
        _stop_progress()
    arrays = diag.pop("arrays")
    diag["metadata"] = run_metadata(setup.seeds[0])
    diag["inputs"] = {"measurements": str(args.measurements), "base": str(base_path), "scale": args.scale,
                      "jobs": args.jobs, "settle": setup.settle, "settle_budget": setup.settle_budget,
                      "wall_time_s": time.perf_counter() - t0}
    out = Path(args.out)
    write_json_atomic(out / "diagnosis.json", finite_or_none(diag))
    write_diagnosis_report(out, diag, arrays)
    if args.json:
        _print_json({"command": "gap diagnose", "verdict": diag["verdict"], "out": str(out),
                     "report": str(out / "report.md"), "diagnosis": str(out / "diagnosis.json")})
    else:
        print(f"[gap] verdict: {diag['verdict']}; report in {out / 'report.md'}")
    return 0


def _validate_cases(setup, data, out: Path, results: list, after_case=lambda: None):
    from warpdem.experiments.base import finite_or_none, write_json_atomic
    from warpdem.gap.report import write_diagnosis_report
    from warpdem.fileio import path_inside
    from warpdem.gap.validate import case_expect, run_case

    n_cases = len(data["cases"])
    for k, case in enumerate(data["cases"], 1):
        if _progress is not None:
            _progress.set_stage(f"case {k}/{n_cases} {case['name']}")
        _log(f"[gap validate] case {case['name']} ({k} of {len(data['cases'])}): {case['effect']} "
             f"{case.get('strength', '')}")
        tc = time.perf_counter()
        case_dir = path_inside(out, case["name"], field=f"cases[{k - 1}].name")
        try:
            rec, diag = run_case(setup, data, case, case_dir)
        except ConfigError as exc:
            # a case the simulator cannot run (a strength whose particles no longer fit the
            # experiment, say): recorded with its error, reported, and the study goes on
            results.append({"name": case["name"], "effect": case["effect"], "strength": case.get("strength", 0.0),
                            "seed": case["seed"], "expect": case_expect(case),
                            "error": str(exc), "wall_time_s": time.perf_counter() - tc})
            _log(f"[gap validate]   FAILED: {exc}")
            _estimate_total(k, n_cases)
            after_case()
            continue
        arrays = diag.pop("arrays")
        write_json_atomic(case_dir / "diagnosis.json", finite_or_none(diag))
        write_diagnosis_report(case_dir, diag, arrays)
        rec["wall_time_s"] = time.perf_counter() - tc
        results.append(rec)
        _log(f"[gap validate]   verdict {rec['verdict']}, rank {rec['rank_of_true_effect']}, "
             f"{rec['wall_time_s']:.0f} s")
        _estimate_total(k, n_cases)
        after_case()


def _estimate_total(cases_done: int, n_cases: int):
    """The study's size, estimated from the cases done (each case runs its own fits)."""
    if _progress is not None and cases_done < n_cases:
        _progress.set_total(round(_progress.done * n_cases / cases_done), estimated=True)
    elif _progress is not None:
        _progress.set_total(_progress.done)


def cmd_validate(args) -> int:
    from warpdem.experiments.base import finite_or_none, write_json_atomic
    from warpdem.gap.report import write_validation_report
    from warpdem.gap.validate import check_bars, load_cases, make_setup, summarize
    from warpdem.run_info import run_metadata

    data = load_cases(args.cases)
    if args.only:
        wanted = [n.strip() for n in args.only.split(",") if n.strip()]
        names = [c["name"] for c in data["cases"]]
        unknown = [n for n in wanted if n not in names]
        if unknown:
            raise ConfigError(f"--only: {unknown} are not cases of {args.cases}; allowed: {names}")
        data["cases"] = [c for c in data["cases"] if c["name"] in wanted]
    _apply_fit_options(args, data)
    from warpdem.gap.next import condition_set_entries, shipped_condition_sets

    if args.next_conditions is not None:
        # the loop on any cases file: its `next` section's candidates replaced (or given)
        entries = condition_set_entries(args.next_conditions, where="--next-conditions", allow_path=True)
        data["next"] = dict(data.get("next") or {}, candidates=entries)
    if args.next_budget is not None:
        from warpdem.gap.validate import MAX_ADDED

        if not 0 <= args.next_budget <= MAX_ADDED:
            raise ConfigError(f"--next-budget = {args.next_budget!r}: conditions the next-experiment loop may add "
                              f"to a case; allowed: an integer in [0, {MAX_ADDED}]")
        if args.next_budget and not data.get("next"):
            raise ConfigError(f"--next-budget = {args.next_budget}: {args.cases} has no `next` section (the "
                              "condition set the design picks from); allowed: name a set with --next-conditions "
                              f"SET (shipped: {shipped_condition_sets()})")
        if data.get("next"):
            data["next"] = dict(data["next"], max_added=args.next_budget)
    setup = make_setup(data, scale=args.scale, log=_log, jobs=args.jobs)
    truth = setup.truth_simulator
    if truth is not None:   # what the other code cannot run: refused before any case runs
        for case in data["cases"]:
            strengths = {} if case["effect"] == "none" else {case["effect"]: float(case["strength"])}
            for d in data["design"]:
                truth.check_runnable(d["experiment"], dict(d["condition"]), strengths)
    out = Path(args.out)
    hold_until_exit(out, what="gap validate")
    setup.simulator.use_disk_cache(out / "simulations")
    if truth is not None:
        truth.use_disk_cache(out / "simulations")
    t0 = time.perf_counter()
    results = []

    def write(complete: bool) -> dict:
        # after every case as well: a study stopped half way keeps what its cases found
        summary = check_bars(summarize(results))
        doc = {"summary": summary, "complete": complete, "cases_done": len(results),
               "cases_total": len(data["cases"]), "cases": results, "metadata": run_metadata(setup.seeds[0]),
               "inputs": {"cases": str(args.cases), "scale": args.scale or data["simulator"].get("scale"),
                          "jobs": args.jobs, "only": args.only, "profile_points": setup.profile_points,
                          "profile_refine": setup.profile_refine,
                          "restart_steps": setup.restart_steps, "all_seed_steps": setup.all_seed_steps,
                          "profile_all_seeds": setup.profile_all_seeds,
                          "wall_time_s": time.perf_counter() - t0,
                          "simulations": getattr(setup.simulator, "runs", None),
                          "simulations_reused": getattr(setup.simulator, "reused", None),
                          "simulation_time_s": getattr(setup.simulator, "wall_time", None),
                          "truth": (data.get("truth") or {}).get("kind", "warpdem"),
                          "truth_simulations": getattr(truth, "runs", None),
                          "truth_simulation_time_s": getattr(truth, "wall_time", None)}}
        write_json_atomic(out / "validation.json", finite_or_none(doc))
        write_validation_report(out, doc)
        return doc

    progress = _start_progress(setup.simulator)
    if truth is not None:
        truth.attach_progress(progress)
    try:
        _validate_cases(setup, data, out, results, after_case=lambda: write(False))
    finally:
        setup.simulator.close()
        if truth is not None:
            truth.close()
        _stop_progress()
    doc = write(True)
    if args.json:
        _print_json({"command": "gap validate", "summary": doc["summary"], "out": str(out),
                     "report": str(out / "validation.md"), "validation": str(out / "validation.json")})
    else:
        print(f"[gap validate] {doc['summary']}")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="warpdem gap", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    d = sub.add_parser("diagnose", help="diagnose the gap between a base model and measurements")
    d.add_argument("--measurements", required=True)
    d.add_argument("--base", default=None)
    d.add_argument("--effects", default=None, help="comma-separated candidate effects")
    d.add_argument("--out", required=True)
    d.add_argument("--scale", default=None, choices=["ci", "bench", "paper"])
    d.add_argument("--heldout", action="append", help="key=value[,key=value]: hold out matching records")
    d.add_argument("--jobs", type=int, default=1, help="worker processes for the simulations (default 1)")
    d.add_argument("--settle", action=argparse.BooleanOptionalAction, default=True,
                   help="settle an unsettled strength by simulation: a second start, polishing, the "
                        "strength profiled (default on; --no-settle: report it as the verdict's fit left it)")
    d.add_argument("--budget", type=int, default=DEFAULT_SETTLE_BUDGET, metavar="N",
                   help=f"at most about N simulations for settling (default {DEFAULT_SETTLE_BUDGET}; a stage "
                        "started runs to its end)")
    v = sub.add_parser("validate", help="twin-experiment study on a cases file")
    v.add_argument("--cases", required=True)
    v.add_argument("--out", required=True)
    v.add_argument("--scale", default=None, choices=["ci", "bench", "paper"])
    v.add_argument("--jobs", type=int, default=1, help="worker processes for the simulations (default 1)")
    v.add_argument("--only", default=None, help="comma-separated case names: run these cases only")
    v.add_argument("--next-conditions", default=None, metavar="SET",
                   help="run the next-experiment loop with this condition set (a shipped set's name or a "
                        "file; several comma-separated: their union) in place of the cases file's next.candidates")
    v.add_argument("--next-budget", type=int, default=None, metavar="N",
                   help="conditions the next-experiment loop may add to a case whose verdict is none (0-5; "
                        "default: the cases file's next.max_added, 2 where it has a next section; 0: off)")
    n = sub.add_parser("next", help="design the next lab test: the condition that best tells the undecided "
                                    "effects apart, per lab hour")
    n.add_argument("--measurements", required=True)
    n.add_argument("--base", default=None)
    n.add_argument("--effects", default=None,
                   help="comma-separated candidate effects, each optionally with its strength range name=low:high "
                        "(default range: 0.5-1 x its typical strength)")
    n.add_argument("--conditions", default=None,
                   help="the condition set to pick from: a shipped set's name or a file, several comma-separated "
                        "for their union (default: the base file's next.candidates)")
    n.add_argument("--out", required=True)
    n.add_argument("--scale", default=None, choices=["ci", "bench", "paper"])
    n.add_argument("--heldout", action="append", help="key=value[,key=value]: hold out matching records")
    n.add_argument("--jobs", type=int, default=1, help="worker processes for the simulations (default 1)")
    n.add_argument("--top", type=int, default=3, help="conditions in the protocol (default 3)")
    n.add_argument("--json", action="store_true", help="print the result as JSON on stdout (log lines go to stderr)")
    for command in (d, v):
        command.add_argument("--json", action="store_true",
                             help="print the result as JSON on stdout (log lines go to stderr)")
        command.add_argument("--profile-points", type=int, default=None,
                         help="profile the added strength by simulation, up to N strengths each side "
                              "(0-6; default: the cases file's profile_points, else 0)")
        command.add_argument("--profile-refine", type=int, default=None,
                             help="then up to N rounds of a point at each interval limit that the grid "
                                  "interpolates across a steep rise (0-6; default: the file's profile_refine, else 0)")
        command.add_argument("--restart-steps", type=int, default=None,
                             help="re-fit the added effect a second time from the base parameters as given, "
                                  "N GN steps, and keep the lower deviance (default: the file's restart_steps, else 0)")
        command.add_argument("--all-seed-steps", type=int, default=None,
                             help="read the reported fits (and the base re-fit) at every seed, noise seeds too, "
                                  "without the control variate, and re-fit there by up to N GN steps "
                                  "(needs noise_seeds; default: the file's all_seed_steps, else 0)")
        command.add_argument("--profile-all-seeds", action=argparse.BooleanOptionalAction, default=None,
                             help="with --all-seed-steps: profile the strength after the all-seed re-fit, "
                                  "at all seeds too (default: the file's profile_all_seeds, else before it, "
                                  "with the control variate)")
    args = ap.parse_args(argv)
    global _log_stream
    _log_stream = sys.stderr if args.json else None
    try:
        return {"diagnose": cmd_diagnose, "validate": cmd_validate, "next": cmd_next}[args.command](args)
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return getattr(exc, "exit_code", 2)   # 1: the output folder is in use by another run


if __name__ == "__main__":
    sys.exit(main())
