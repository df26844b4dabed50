"""How far an effect moves an experiment's readings, in units of the scatter from run to run: the
readings at several seeds, without the effect and with it, at each value of one condition.

    python tools/gap_effect_scatter.py [--cases warpdem/data/gap_cases_bench.yaml] [--scale bench]
        [--experiment cylinder_lift] [--condition KEY=VALUE,...] [--vary particle_count=150,400]
        [--observables angle_of_repose,pile_height,...] [--seeds 1-6] [--effect rolling_type=1]
        [--cv PERCENT --repeats N] [--jobs 2]

The runs are the cases file's simulator (the bench file piles, throws and slides long stems and
leaf pieces); each value of `--vary` is set on top of `--condition`. Prints, per value and
observable, the mean and sd over the seeds without and with the effect, the change of the mean,
that change over the pooled sd (what one run tells of the effect) and, with `--cv` and
`--repeats`, over a lab record's reading error (|mean| cv / sqrt(repeats)). It gives the pile-size
and drop-height figures of the bench twin study (docs/gap-validation.md):

    python tools/gap_effect_scatter.py --vary particle_count=150,400 --effect rolling_type=1
    python tools/gap_effect_scatter.py --experiment inclined_plate --condition partner=steel \\
        --vary drop_height=0.02,0.05,0.1,0.2,0.65 --observables landing_distance_s1,landing_distance_s2 \\
        --effect velocity_restitution=4e-5 --seeds 1-4 --cv 9.03 --repeats 25
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np

PILE_OBSERVABLES = "angle_of_repose,pile_height,base_radius,pile_height_r50"


def seed_list(text: str) -> list[int]:
    if "-" in text:
        lo, hi = (int(x) for x in text.split("-", 1))
        return list(range(lo, hi + 1))
    return [int(x) for x in text.split(",")]


def _value(text: str):
    try:
        return int(text)
    except ValueError:
        try:
            return float(text)
        except ValueError:
            return text


def parse_condition(text: str) -> dict:
    """KEY=VALUE,... as a condition (numbers as numbers)."""
    out = {}
    for item in filter(None, text.split(",")):
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise SystemExit(f"--condition {item!r}: expected KEY=VALUE")
        out[key.strip()] = _value(value.strip())
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", default="warpdem/data/gap_cases_bench.yaml")
    ap.add_argument("--scale", default="bench")
    ap.add_argument("--experiment", default="cylinder_lift")
    ap.add_argument("--condition", default="", help="KEY=VALUE,... held at every run")
    ap.add_argument("--vary", default="particle_count=150,400", help="KEY=V1,V2,...")
    ap.add_argument("--observables", default=PILE_OBSERVABLES)
    ap.add_argument("--seeds", default="1-6")
    ap.add_argument("--effect", default="rolling_type=1")
    ap.add_argument("--cv", type=float, default=None, help="a lab reading's cv [%%]")
    ap.add_argument("--repeats", type=int, default=None, help="a lab record's repeats")
    ap.add_argument("--jobs", type=int, default=1)
    args = ap.parse_args(argv)
    if (args.cv is None) != (args.repeats is None):
        raise SystemExit("--cv and --repeats go together")

    from warpdem.gap.validate import load_cases, make_setup

    name, _, strength = args.effect.partition("=")
    key, _, values = args.vary.partition("=")
    values = [_value(v) for v in values.split(",") if v]
    if not key or not values:
        raise SystemExit(f"--vary {args.vary!r}: expected KEY=V1,V2,...")
    observables = [o for o in args.observables.split(",") if o]
    seeds = seed_list(args.seeds)
    fixed = parse_condition(args.condition)
    sim = make_setup(load_cases(args.cases), scale=args.scale, jobs=args.jobs).simulator
    conds = [{**fixed, key: v} for v in values]
    check = getattr(sim, "check_condition", None)
    for c in conds if check is not None else ():
        check(args.experiment, c)
    effect = {name: float(strength)}
    points = [(c, st, s) for c in conds for st in ({}, effect) for s in seeds]
    t0 = time.perf_counter()
    sim.prefetch([(args.experiment, c, {}, st, s) for c, st, s in points])
    out = {(c[key], bool(st), s): sim.simulate(args.experiment, c, {}, st, s) for c, st, s in points}
    print(f"{len(points)} runs of {args.experiment}, {time.perf_counter() - t0:.0f} s; {args.effect}, "
          f"seeds {seeds[0]}..{seeds[-1]}" + (f"; {fixed}" if fixed else ""))
    lab_head = f" {'change/lab':>10}" if args.cv is not None else ""
    print(f"{key:>14} {'observable':<20} {'without':>20} {'with':>20} {'change':>10} {'change/sd':>9}{lab_head}")
    for v in values:
        for o in observables:
            a = np.array([out[(v, False, s)].get(o) for s in seeds], float)
            b = np.array([out[(v, True, s)].get(o) for s in seeds], float)
            pooled = math.sqrt((np.nanvar(a, ddof=1) + np.nanvar(b, ddof=1)) / 2)
            change = np.nanmean(b) - np.nanmean(a)
            line = (f"{v!s:>14} {o:<20} {np.nanmean(a):>10.4g} +- {np.nanstd(a, ddof=1):<7.3g}"
                    f"{np.nanmean(b):>10.4g} +- {np.nanstd(b, ddof=1):<7.3g}{change:>10.3g} {change / pooled:>9.2f}")
            if args.cv is not None:
                lab = abs(np.nanmean(a)) * args.cv / 100.0 / math.sqrt(args.repeats)
                line += f" {change / lab:>10.2f}"
            print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
