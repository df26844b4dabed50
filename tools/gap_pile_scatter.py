"""How far apart an effect puts two piles, in units of the scatter from pile to pile: the pile's
readings at several seeds, without the effect and with it, for each sample size.

    python tools/gap_pile_scatter.py [--cases warpdem/data/gap_cases_bench.yaml] [--scale bench]
        [--counts 150,400] [--seeds 1-6] [--effect rolling_type=1] [--jobs 2]

The piles are the cases file's (its simulator section: the bench file piles long stems); each
count is `particle_count` in the scale's tube. Prints, per count and observable, the mean and sd
over the seeds without and with the effect, the change of the mean, and that change over the
pooled sd: what one pile tells of the effect. It gives the pile-size figures of the bench twin
study (docs/gap-validation.md, rolling_full).
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np

OBSERVABLES = ("angle_of_repose", "pile_height", "base_radius", "pile_height_r50")


def seed_list(text: str) -> list[int]:
    if "-" in text:
        lo, hi = (int(x) for x in text.split("-", 1))
        return list(range(lo, hi + 1))
    return [int(x) for x in text.split(",")]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", default="warpdem/data/gap_cases_bench.yaml")
    ap.add_argument("--scale", default="bench")
    ap.add_argument("--counts", default="150,400")
    ap.add_argument("--seeds", default="1-6")
    ap.add_argument("--effect", default="rolling_type=1")
    ap.add_argument("--jobs", type=int, default=1)
    args = ap.parse_args(argv)

    from warpdem.gap.validate import load_cases, make_setup

    name, strength = args.effect.split("=", 1)
    counts = [int(x) for x in args.counts.split(",")]
    seeds = seed_list(args.seeds)
    sim = make_setup(load_cases(args.cases), scale=args.scale, jobs=args.jobs).simulator
    points = [({"particle_count": n}, st, s) for n in counts for st in ({}, {name: float(strength)}) for s in seeds]
    t0 = time.perf_counter()
    sim.prefetch([("cylinder_lift", c, {}, st, s) for c, st, s in points])
    out = {(c["particle_count"], bool(st), s): sim.simulate("cylinder_lift", c, {}, st, s) for c, st, s in points}
    print(f"{len(points)} piles, {time.perf_counter() - t0:.0f} s; {args.effect}, seeds {seeds[0]}..{seeds[-1]}")
    print(f"{'count':>6} {'observable':<16} {'without':>20} {'with':>20} {'change':>10} {'change/sd':>9}")
    for n in counts:
        for o in OBSERVABLES:
            a = np.array([out[(n, False, s)].get(o) for s in seeds], float)
            b = np.array([out[(n, True, s)].get(o) for s in seeds], float)
            pooled = math.sqrt((np.nanvar(a, ddof=1) + np.nanvar(b, ddof=1)) / 2)
            change = np.nanmean(b) - np.nanmean(a)
            print(f"{n:>6} {o:<16} {np.nanmean(a):>10.4g} +- {np.nanstd(a, ddof=1):<7.3g}"
                  f"{np.nanmean(b):>10.4g} +- {np.nanstd(b, ddof=1):<7.3g}{change:>10.3g} {change / pooled:>9.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
