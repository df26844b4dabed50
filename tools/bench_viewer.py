#!/usr/bin/env python
"""Cost of the live viser viewer: solver steps per second with and without it.

    python tools/bench_viewer.py [--n 10000] [--seconds 20] [--hz 10]

A settled bed of N spheres (the bench_engine set-up, bench-scale size) is advanced through
Simulation.run, once without a viewer and once with viewer=viser streaming at --hz; both runs
take the same number of steps. Prints steps/s of each and the slowdown in percent. No browser
is connected (the server still builds and pushes every scene update).
"""

from __future__ import annotations

import argparse
import sys
import time

import warp as wp

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from bench_engine import build  # noqa: E402

from warpdem.engine.contact.models import ContactLaw, RollingTypeA  # noqa: E402
from warpdem.engine.simulation import Simulation  # noqa: E402
from warpdem.engine.timestep import choose_dt  # noqa: E402


def steps_per_second(n: int, steps: int, viewer) -> float:
    model = build(n, "sphere", "cpu")
    ts = choose_dt(model, 1.0, fraction=0.2)
    sim = Simulation(model, ContactLaw(rolling=RollingTypeA()), dt=ts.dt, viewer=viewer)
    sim.step(200)  # compile and warm up outside the timing
    t0 = time.perf_counter()
    sim.run(steps * ts.dt, check_every=50 * ts.dt)
    return steps / (time.perf_counter() - t0)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=10000)
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--hz", type=float, default=10.0)
    ap.add_argument("--port", type=int, default=8765)
    a = ap.parse_args(argv)
    wp.config.quiet = True
    from warpdem.viewer.simulation_viewer import SimulationViewer

    base = steps_per_second(a.n, a.steps, None)
    viewer = SimulationViewer(port=a.port, update_hz=a.hz, verbose=False)
    try:
        live = steps_per_second(a.n, a.steps, viewer)
    finally:
        viewer.close()
    print(f"N = {a.n} spheres, {a.steps} steps: without viewer {base:.1f} steps/s, with live viewer "
          f"at {a.hz:g} Hz {live:.1f} steps/s, slowdown {100 * (1 - live / base):.1f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
