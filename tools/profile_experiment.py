"""Where a virtual experiment's time goes: the solver's phases over a whole run.

    python tools/profile_experiment.py [--skin F] experiment=cylinder_lift scale=ci [more Hydra overrides]

Runs the experiment as `python -m warpdem` would (same composed config, no output files) with
every solver's `profile` switched on, then prints, per solver the run made (an experiment may
make several, e.g. one per throw batch): steps, neighbour-list rebuilds (and steps per rebuild),
spheres, and the seconds and share of the run in the neighbour list (rebuild check and build),
in the steps (contact loads and integration), and what the run spent outside the solver's step
(filling, measuring, checks, output). Profiling synchronises after each phase, which costs a few
microseconds per call on the CPU; the rates it prints are wall-clock sphere-steps per second.
`--skin F` sets every solver's Verlet skin to F x its smallest sphere radius (default 0.4): a
pure cost knob, since a listed pair that is apart adds nothing (the observables print the same).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def main(argv: list[str]) -> int:
    import argparse

    import warp as wp

    wp.config.quiet = True   # the report, not Warp's start-up and module-load lines
    from hydra import compose, initialize_config_dir

    from warpdem.app import CONF_DIR, run
    from warpdem.engine.solver.solver_dem import SolverDEM

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--skin", type=float, default=None, help="skin / smallest sphere radius")
    args, overrides = parser.parse_known_args(argv)
    solvers: list[dict] = []
    original_init, original_steps = SolverDEM.__init__, SolverDEM.step_many

    def init(self, model, *a, **kwargs):
        if args.skin is not None:
            kwargs["skin"] = args.skin * model.min_radius
        original_init(self, model, *a, **kwargs)
        self.profile = True
        solvers.append({"solver": self, "steps": 0, "contacts": None})

    def step_many(self, state_a, state_b, control, contacts, dt, n):
        entry = next(e for e in solvers if e["solver"] is self)
        k = original_steps(self, state_a, state_b, control, contacts, dt, n)
        entry["steps"] += k
        entry["contacts"] = contacts
        return k

    SolverDEM.__init__, SolverDEM.step_many = init, step_many
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose(config_name="config", overrides=overrides)
    t0, c0 = time.perf_counter(), time.process_time()
    observables = run(cfg, None)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0

    print(f"{cfg.experiment._target_.rsplit('.', 1)[-1]} at scale={cfg.scale.name}, seed={cfg.seed}: "
          f"{wall:.2f} s wall, {cpu:.2f} s CPU (skin {solvers[0]['solver'].skin * 1e3:.3g} mm = {solvers[0]['solver'].skin / solvers[0]['solver'].model.min_radius:.3g} x the smallest radius); observables {', '.join(f'{k}={v:.4g}' for k, v in observables.items() if v is not None)}")
    print(f"{'solver':>6} {'spheres':>8} {'steps':>9} {'rebuilds':>8} {'steps/rb':>8} "
          f"{'list s':>8} {'steps s':>9} {'M sph-steps/s':>13}")
    in_steps = 0.0
    for k, e in enumerate(solvers):
        t = e["solver"].timings
        total = sum(t.values())
        in_steps += total
        rebuilds = getattr(e["contacts"], "rebuilds", 0) if e["contacts"] is not None else 0
        n = e["solver"].model.sphere_count
        rate = n * e["steps"] / total / 1e6 if total > 0 else float("nan")
        per = e["steps"] / rebuilds if rebuilds else float("nan")
        print(f"{k:>6} {n:>8} {e['steps']:>9} {rebuilds:>8} {per:>8.1f} {t['broadphase']:>8.2f} "
              f"{t['steps']:>9.2f} {rate:>13.2f}")
    if in_steps > 0:
        parts = {name: sum(e["solver"].timings[name] for e in solvers) for name in ("broadphase", "steps")}
        shares = ", ".join(f"{'list' if k == 'broadphase' else k} {100 * v / wall:.1f} %" for k, v in parts.items())
        print(f"share of the run: {shares}, outside the step {100 * (wall - in_steps) / wall:.1f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
