"""Time two source trees of warpdem against each other on the same machine, alternating.

    python tools/ab_trees.py TREE_A TREE_B [--cycles 4] [-- PROFILE_CONTACT_ARGS...]

Runs each tree's own `tools/profile_contact.py` (by default `--paths scatter --rounds 1`) with
that tree first on the import path, A, B, A, B, ... for `--cycles` pairs, so that drifting load on
the machine hits both alike (a shared virtual machine's speed can wander up to 2x over minutes). Prints each run's
rate (million particle-steps per second, CPU time) and, per tree, the median, and the median of
the per-cycle ratios B / A, which is less sensitive to drift than the ratio of medians. Compare
the physics separately: a variant meant to be bit-identical must pass the engine tests.

    python tools/ab_trees.py TREE_A TREE_B --paired [--blocks 30] [--n 10000] [--phase bed|pour]

runs the two trees at the same time instead, one process pinned to each core, each timing the
same settled bed (poured alike: both trees give the same bits) in blocks of 200 steps; the
ratio of blocks run side by side cancels the drift both cores see at once. It then swaps the
cores and repeats, so a faster core favours neither. Prints the median block ratio B / A of
each half and of both. `--phase pour` times the pour from the lattice instead, in blocks of 250
steps (20 blocks a pour, repeated as needed), so block k of each tree is the same part of it.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
from pathlib import Path

RATE = re.compile(r"^(?P<path>scatter|pair\+gather|gather-only)\s+(?P<best>[\d.]+)\s+(?P<median>[\d.]+)",
                  re.MULTILINE)


def run_tree(tree: Path, extra: list[str]) -> float:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    out = subprocess.run([sys.executable, str(tree / "tools" / "profile_contact.py"), *extra],
                         cwd=tree, env=env, capture_output=True, text=True, check=True).stdout
    match = RATE.search(out)
    if match is None:
        raise RuntimeError(f"no rate line in the output of {tree}:\n{out}")
    return float(match["median"])


BLOCK_WORKER = r"""
import sys, time, tempfile
from pathlib import Path
sys.path.insert(0, sys.argv[1] + "/tools")
import bench_vs_liggghts as bench
from profile_contact import make_sim
n, blocks, steps, phase = int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
positions, box = bench.initial_lattice(n)
def poured():
    sim = make_sim(positions, box, {"threads": 1})
    sim.step(20)
    return sim
sim = poured()
if phase == "bed":
    sim.step(5000)             # the pour (the same bits in both trees)
    sim.solver.request_rebuild()
    sim.step(20)
print("ready", flush=True)
sys.stdin.readline()           # start together
done = 0
for _ in range(blocks):
    if phase == "pour" and done + steps > 5000:   # the pour again, from the lattice
        sim, done = poured(), 0
    t0 = time.process_time()
    sim.step(steps)
    done += steps
    print("rate", n * steps / (time.process_time() - t0) / 1e6, flush=True)
"""


def paired(tree_a: Path, tree_b: Path, n: int, blocks: int, steps: int = 200, phase: str = "bed") -> list[list[float]]:
    """Per half (A on core 0, then on core 1): the block ratios B / A of the two trees run side
    by side."""
    halves = []
    for cores in ((0, 1), (1, 0)):
        procs = []
        for tree, core in zip((tree_a, tree_b), cores):
            env = {**os.environ, "PYTHONPATH": str(tree)}
            procs.append(subprocess.Popen(
                ["taskset", "-c", str(core), sys.executable, "-c", BLOCK_WORKER, str(tree), str(n),
                 str(blocks), str(steps), phase], cwd=tree, env=env, stdin=subprocess.PIPE,
                stdout=subprocess.PIPE, text=True))
        for p in procs:   # (Warp's module-load messages come first)
            while (line := p.stdout.readline()) and line.strip() != "ready":
                pass
            if not line:
                raise RuntimeError("a block worker failed before timing")
        for p in procs:
            p.stdin.write("go\n")
            p.stdin.flush()
        rates = [[float(line.split()[1]) for line in p.stdout if line.startswith("rate ")]
                 for p in procs]
        for p in procs:
            if p.wait() != 0:
                raise RuntimeError("a block worker failed")
        halves.append([b / a for a, b in zip(*rates)])
        print(f"A on core {cores[0]}: A median {statistics.median(rates[0]):.3f}, B median "
              f"{statistics.median(rates[1]):.3f} M particle-steps/s; block ratio B / A median "
              f"{statistics.median(halves[-1]):.3f}", flush=True)
    return halves


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("tree_a", type=Path)
    ap.add_argument("tree_b", type=Path)
    ap.add_argument("--cycles", type=int, default=4, help="A/B pairs (1 to 100)")
    ap.add_argument("--paired", action="store_true", help="run the trees side by side, one per core")
    ap.add_argument("--blocks", type=int, default=30, help="timed blocks of 200 steps per half (--paired)")
    ap.add_argument("--n", type=int, default=10_000, help="spheres (--paired)")
    ap.add_argument("--phase", choices=["bed", "pour"], default="bed",
                    help="--paired: time the settled bed, or the pour from the lattice (blocks of 250 steps, "
                         "the pour repeated as blocks need; block k of one tree beside block k of the other)")
    ap.add_argument("extra", nargs="*", help="arguments for profile_contact.py (after --)")
    args = ap.parse_args(argv)
    if not 1 <= args.cycles <= 100:
        ap.error(f"--cycles: {args.cycles} is outside 1..100")
    if not 1 <= args.blocks <= 10_000:
        ap.error(f"--blocks: {args.blocks} is outside 1..10000")
    for tree in (args.tree_a, args.tree_b):
        if not (tree / "tools" / "profile_contact.py").is_file():
            ap.error(f"{tree}: no tools/profile_contact.py there (not a warpdem tree)")
    if args.paired:
        if (os.cpu_count() or 1) < 2:
            ap.error("--paired needs two CPU cores")
        halves = paired(args.tree_a.resolve(), args.tree_b.resolve(), args.n, args.blocks,
                        250 if args.phase == "pour" else 200, args.phase)
        print(f"B / A, both halves: median {statistics.median(halves[0] + halves[1]):.3f} "
              f"over {len(halves[0]) + len(halves[1])} block pairs")
        return 0
    extra = args.extra or ["--paths", "scatter", "--rounds", "1"]
    rates = {"A": [], "B": []}
    for c in range(args.cycles):
        for key, tree in (("A", args.tree_a), ("B", args.tree_b)):
            rates[key].append(run_tree(tree.resolve(), extra))
            print(f"cycle {c + 1} {key} {rates[key][-1]:.3f} M particle-steps/s", flush=True)
    ratios = [b / a for a, b in zip(rates["A"], rates["B"])]
    print(f"A {args.tree_a}: median {statistics.median(rates['A']):.3f}")
    print(f"B {args.tree_b}: median {statistics.median(rates['B']):.3f}")
    print(f"B / A per cycle: {', '.join(f'{r:.3f}' for r in ratios)}; median {statistics.median(ratios):.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
