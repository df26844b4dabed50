#!/usr/bin/env python
"""Engine benchmark: settle N spheres and N clumps in a box and print sphere-steps per second,
contacts per particle and the time split (broadphase, contact, integrate) per device.

    python tools/bench_engine.py [--n 2000 10000 50000] [--steps 500] [--threads 1 2] [--json]

Spheres: radius 2.5 mm, E = 15 MPa (stem-like), Hertz-Mindlin + rolling type A, rained into a
box as a loose lattice and let fall onto the floor; timed after a warm-up so the bed is in
contact. Clumps: 4-sphere rods of the same sphere radius (N clumps = 4N spheres).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np
import warp as wp

from warpdem.engine.builder import ModelBuilder
from warpdem.engine.contact.models import ContactLaw, RollingTypeA
from warpdem.engine.materials import Material, MaterialTable, PairProperties
from warpdem.engine.simulation import Simulation
from warpdem.engine.timestep import choose_dt
from warpdem.engine.walls import PlaneWall

RADIUS = 2.5e-3


def build(n: int, kind: str, device: str):
    mt = MaterialTable()
    mt.add_material(Material("stem", density=988.0, youngs_modulus=15.0e6, poisson_ratio=0.28))
    mt.set_pair("stem", "stem", PairProperties(restitution=0.5, static_friction=0.5, rolling_friction=0.1))
    b = ModelBuilder(mt, device=device)
    if kind == "clump":
        tid = b.add_template("rod4", [[-1.5 * RADIUS, 0, 0], [-0.5 * RADIUS, 0, 0], [0.5 * RADIUS, 0, 0],
                                      [1.5 * RADIUS, 0, 0]], [RADIUS] * 4, "stem")
        pitch = np.array([8.1, 2.02, 2.02]) * RADIUS
    else:
        tid = b.sphere_template(RADIUS, "stem")
        pitch = np.array([2.02, 2.02, 2.02]) * RADIUS
    side = int(math.ceil(math.sqrt(n / 8)))  # an 8-layer-deep-ish column footprint
    nx = max(1, int(side * 2.02 * RADIUS / pitch[0]))
    ny = side
    rng = np.random.default_rng(0)
    k = 0
    lo = np.array([0.6 * pitch[0], 0.6 * pitch[1], 1.2 * RADIUS])
    while k < n:
        i, rem = k % nx, k // nx
        j, layer = rem % ny, rem // ny
        p = lo + np.array([i, j, layer]) * pitch + rng.uniform(-0.004, 0.004, 3) * RADIUS
        b.add_clump(tid, p)
        k += 1
    b.add_wall(PlaneWall("stem", origin=(0, 0, 0), normal=(0, 0, 1), name="floor"))
    b.add_wall(PlaneWall("stem", origin=(0, 0, 0), normal=(1, 0, 0), name="x0"))
    b.add_wall(PlaneWall("stem", origin=((nx + 0.2) * pitch[0], 0, 0), normal=(-1, 0, 0), name="x1"))
    b.add_wall(PlaneWall("stem", origin=(0, 0, 0), normal=(0, 1, 0), name="y0"))
    b.add_wall(PlaneWall("stem", origin=(0, (ny + 0.2) * pitch[1], 0), normal=(0, -1, 0), name="y1"))
    return b.finalize()


def bench(n: int, kind: str, device: str, steps: int, threads: int, warmup: int) -> dict:
    model = build(n, kind, device)
    ts = choose_dt(model, 1.0, fraction=0.2)
    sim = Simulation(model, ContactLaw(rolling=RollingTypeA()), dt=ts.dt,
                     solver_options={"threads": threads})
    sim.step(warmup)
    wp.synchronize_device(device)
    sim.solver.profile = True
    sim.solver.timings = {k: 0.0 for k in sim.solver.timings}
    t0 = time.perf_counter()
    sim.step(steps)
    wp.synchronize_device(device)
    el = time.perf_counter() - t0
    ns = model.sphere_count
    contacts = sim.state.sphere_contact_count.numpy()
    return {"kind": kind, "n": n, "spheres": ns, "device": device, "threads": threads,
            "dt": ts.dt, "steps": steps, "seconds": el, "sphere_steps_per_s": ns * steps / el,
            "contacts_per_sphere": float(contacts.mean()), "rebuilds": sim.contacts.rebuilds,
            "split_s": dict(sim.solver.timings)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, nargs="+", default=[2000, 10000, 50000])
    ap.add_argument("--kinds", nargs="+", default=["sphere", "clump"])
    ap.add_argument("--steps", type=int, default=500)
    ap.add_argument("--warmup", type=int, default=3000)
    ap.add_argument("--threads", type=int, nargs="+", default=[1])
    ap.add_argument("--devices", nargs="+", default=None)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    wp.config.quiet = True
    wp.init()
    devices = a.devices or ["cpu"] + (["cuda:0"] if wp.is_cuda_available() else [])
    rows = []
    for dev in devices:
        for kind in a.kinds:
            for n in a.n:
                for th in (a.threads if dev == "cpu" else [1]):
                    r = bench(n, kind, dev, a.steps, th, a.warmup)
                    rows.append(r)
                    if not a.json:
                        s = r["split_s"]
                        tot = sum(s.values()) or 1.0
                        print(f"{dev:7s} {kind:6s} N={n:6d} spheres={r['spheres']:6d} threads={th} "
                              f"{r['sphere_steps_per_s'] / 1e6:6.2f} M sphere-steps/s  "
                              f"contacts/sphere {r['contacts_per_sphere']:.2f}  split "
                              f"broadphase {100 * s['broadphase'] / tot:4.1f}% contact "
                              f"{100 * s['contact'] / tot:4.1f}% integrate {100 * s['integrate'] / tot:4.1f}%",
                              flush=True)
    if a.json:
        print(json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
