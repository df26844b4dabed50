"""How a cylinder-lift pile answers an effect in warpdem and in LIGGGHTS 3.8, side by side.

For each seed, both codes run the same composed config (the cross-code twin study's spheres:
scale ci, one sphere type, a counted sample) without the effect and with it; the change of each
pile reading is taken seed by seed (common seeds within a code) and its mean and standard error
printed per code, with the ratio LIGGGHTS / warpdem. A ratio near 1 says the codes answer the
effect alike, so a strength the diagnosis reads off LIGGGHTS' piles is not biased by the codes'
responses (docs/gap-validation.md, "Cross-code twin study").

    python tools/pile_response_vs_liggghts.py --effect polydispersity --strength 0.3 \\
        --diameter 0.05 --seeds 11-26
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np

READINGS = ("angle_of_repose", "pile_height", "base_radius")


def parse_seeds(text: str) -> list[int]:
    """'11-26' or '1,2,5' -> seeds."""
    out = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        out += list(range(int(lo), int(hi) + 1)) if hi else [int(lo)]
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--effect", default="polydispersity")
    ap.add_argument("--strength", type=float, default=0.3)
    ap.add_argument("--diameter", type=float, default=0.05, help="tube diameter [m]")
    ap.add_argument("--particles", type=int, default=900, help="spheres in the counted sample")
    ap.add_argument("--seeds", default="11-18")
    args = ap.parse_args(argv)

    from warpdem.errors import ConfigError
    from warpdem.gap.liggghts_truth import LiggghtsTruthSimulator
    from warpdem.gap.simulator import HydraSimulator

    seeds = parse_seeds(args.seeds)
    cond = {"diameter": args.diameter, "particle_count": args.particles}
    # the cross-code study's settings (warpdem/data/gap_cases_liggghts_power.yaml)
    kwargs = dict(scale="ci", parameters={}, overrides=["experiment.particles=[sphere]"],
                  effect_settings={"cohesion": {"pairs": "[stem_stem,stem_steel]", "cap_force": "net"}})
    codes = {"warpdem": HydraSimulator(**kwargs), "liggghts": LiggghtsTruthSimulator(**kwargs)}
    change = {code: {r: [] for r in READINGS} for code in codes}
    try:
        for seed in seeds:
            for code, sim in codes.items():
                t0 = time.perf_counter()
                off = sim.compute("cylinder_lift", cond, {}, {}, seed)
                on = sim.compute("cylinder_lift", cond, {}, {args.effect: args.strength}, seed)
                for r in READINGS:
                    change[code][r].append(float(on[r]) - float(off[r]))
                print(f"seed {seed} {code}: " + ", ".join(f"{r} {change[code][r][-1]:+.4g}" for r in READINGS)
                      + f" ({time.perf_counter() - t0:.0f} s)", flush=True)
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(f"\n{args.effect} 0 -> {args.strength:g}, tube {args.diameter * 1000:g} mm, {len(seeds)} seeds "
          "(mean +- se of the change)")
    print(f"{'reading':18s} {'warpdem':>20s} {'liggghts':>20s} {'ratio':>7s}")
    for r in READINGS:
        cells, means = [], []
        for code in codes:
            d = np.asarray(change[code][r])
            se = d.std(ddof=1) / math.sqrt(len(d)) if len(d) > 1 else float("nan")
            cells.append(f"{d.mean():+.4g} +- {se:.2g}")
            means.append(d.mean())
        ratio = means[1] / means[0] if means[0] else float("nan")
        print(f"{r:18s} {cells[0]:>20s} {cells[1]:>20s} {ratio:7.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
