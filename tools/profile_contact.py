"""Profile warpdem's two schedules side by side on the settled bed of tools/bench_vs_liggghts.py.

    python tools/profile_contact.py [--n 10000] [--steps 1000] [--rounds 3] [--two-threads]

Pours the benchmark's box once (5,000 steps), checkpoints it, then, alternating the schedules
round after round so that other load on the machine hits them alike, runs each from the same
checkpoint: native (the CPU's fused steps with its native layer) and gpu-schedule (cpu_native
off: a launch per phase, pairs once into slots, then gathered), optionally on two threads too.
Prints, per schedule, the best and median CPU-time rate in million particle-steps per second,
the share of the step in the neighbour list and in the steps (from SolverDEM.profile, one extra
run), and the ratio to the first. CPU time (time.process_time) of the whole process is used for
one thread, wall time for two (their CPU time adds up).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import bench_vs_liggghts as bench  # noqa: E402

PATHS = {
    "native": {"cpu_native": True},
    "gpu-schedule": {"cpu_native": False},
}


def make_sim(positions, box, solver_options):
    import warp as wp

    from warpdem.engine.builder import ModelBuilder
    from warpdem.engine.contact.models import ContactLaw, RollingTypeA
    from warpdem.engine.materials import Material, MaterialTable, PairProperties
    from warpdem.engine.simulation import Simulation

    wp.config.quiet = True
    mt = MaterialTable()
    mt.add_material(Material("sphere", density=bench.DENSITY, youngs_modulus=bench.YOUNG,
                             poisson_ratio=bench.POISSON))
    mt.set_pair("sphere", "sphere", PairProperties(restitution=bench.RESTITUTION,
                                                   static_friction=bench.MU_S,
                                                   rolling_friction=bench.MU_R))
    b = ModelBuilder(mt)
    tid = b.sphere_template(bench.RADIUS, "sphere")
    for p in positions:
        b.add_clump(tid, p)
    bench.add_box_walls(b, box)
    model = b.finalize(damping="edem")
    return Simulation(model, ContactLaw(rolling=RollingTypeA()), dt=bench.DT,
                      solver_options={"skin": bench.SKIN, **solver_options})


def timed(positions, box, checkpoint, options, steps, threads):
    sim = make_sim(positions, box, {**options, "threads": threads})
    sim.load_checkpoint(checkpoint)
    # a rebuild first, so that the timing starts from lists a run would have built (a restored
    # list's near-wall lists are a superset for moving walls: tools/PERFORMANCE.md entries 40, 42)
    sim.solver.request_rebuild()
    sim.step(20)  # compile / load the kernels, record the launches
    clock = time.process_time if threads == 1 else time.perf_counter
    t0 = clock()
    sim.step(steps)
    el = clock() - t0
    return len(positions) * steps / el / 1e6, sim


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=10_000, help="spheres")
    ap.add_argument("--steps", type=int, default=1000, help="timed bed steps per run")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--two-threads", action="store_true",
                    help="also each schedule on 2 threads")
    ap.add_argument("--paths", nargs="+", choices=list(PATHS), default=list(PATHS))
    args = ap.parse_args(argv)

    positions, box = bench.initial_lattice(args.n)
    runs = [(name, PATHS[name], 1) for name in args.paths]
    if args.two_threads:
        runs += [(f"{name}, 2 threads", PATHS[name], 2) for name in args.paths]
    with tempfile.TemporaryDirectory() as tmp:
        pour = make_sim(positions, box, {})
        t0 = time.perf_counter()
        pour.step(5000)
        print(f"poured {args.n} spheres in {time.perf_counter() - t0:.1f} s "
              f"({pour.contacts.rebuilds} rebuilds); timing {args.steps} bed steps per run")
        ckpt = pour.save_checkpoint(Path(tmp) / "bed.npz")
        rates = {name: [] for name, _, _ in runs}
        for r in range(args.rounds):
            for name, opts, threads in runs:
                rate, _ = timed(positions, box, ckpt, opts, args.steps, threads)
                rates[name].append(rate)
                print(f"  round {r + 1} {name:24s} {rate:6.2f} M particle-steps/s", flush=True)
        shares = {}
        for name, opts, threads in runs:
            sim = make_sim(positions, box, {**opts, "threads": threads})
            sim.load_checkpoint(ckpt)
            sim.solver.request_rebuild()   # (as in timed())
            sim.step(20)
            sim.solver.profile = True
            sim.solver.timings = {k: 0.0 for k in sim.solver.timings}
            n_prof = min(args.steps, 300)
            sim.step(n_prof)
            total = sum(sim.solver.timings.values())
            shares[name] = {k: v / total for k, v in sim.solver.timings.items()}
            shares[name]["ms"] = {k: 1e3 * v / n_prof for k, v in sim.solver.timings.items()}
    ref = statistics.median(rates[runs[0][0]])
    print(f"\n{'schedule':26s} {'best':>6s} {'median':>7s} {'ratio':>6s}  list / steps (share; ms per step)")
    for name, _, _ in runs:
        med = statistics.median(rates[name])
        sh = shares[name]
        print(f"{name:26s} {max(rates[name]):6.2f} {med:7.2f} {med / ref:6.2f}  "
              f"{sh['broadphase']:.0%} / {sh['steps']:.0%}; {sh['ms']['broadphase']:.3f} / {sh['ms']['steps']:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
