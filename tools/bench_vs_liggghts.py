#!/usr/bin/env python
"""warpdem against LIGGGHTS 3.8 on the same problem: N spheres poured and settled in a box.

    python tools/bench_vs_liggghts.py [--n 2000 10000 50000] [--pour-steps 5000] [--bed-steps 1000]
                                      [--procs 1 2] [--rounds 3] [--json] [--no-install]
    python tools/bench_vs_liggghts.py --repose-seeds 1 2 3   # the cylinder-lift cross-check
    [--order random] [--sort-interval S] [--sphere-orientation off]   # variants, see --help
    [--plain-warp]   # also warpdem without its CPU native layer (the GPU's schedule), beside

The problem, identical in both codes: N monodisperse spheres (R = 2.5 mm, rho = 1000 kg/m^3,
E = 15 MPa, nu = 0.28; e = 0.5, mu_s = 0.5, constant-torque rolling friction mu_r = 0.1) start
at rest on a jittered lattice (the same positions, written to a LIGGGHTS data file) and fall
onto the floor of a box of five plane walls (same material); dt = 2e-5 s (0.18 of the Rayleigh
time), Verlet skin 1 mm (0.4 R) rebuilt when a particle has moved half the skin in both.
Contact law: Hertz normal with the EDEM/LIGGGHTS damping beta(e) = ln e / sqrt(ln^2 e + pi^2)
(warpdem `damping="edem"`), Mindlin tangential spring with history and Coulomb cap, rolling
friction type A / `cdt`; LIGGGHTS `limitForce on` because warpdem never lets damping pull
(no tensile normal force). Two definitional differences are mapped, not tuned:
  * LIGGGHTS cdt uses the lever R_eff = R_i R_j / (R_i + R_j) between particles (= R/2 here)
    and R_i at a wall; warpdem uses the contact-point lever |c - x_i| ~ R in both. So LIGGGHTS
    gets mu_r = 0.2 between particles and 0.1 at walls: the same torque mu_r |Fn| R.
  * Remaining model differences (documented, small for a packed bed): LIGGGHTS caps only the
    tangential spring and drops tangential damping while sliding, warpdem caps spring + damping;
    LIGGGHTS' rolling torque uses the elastic normal force and drops its twisting part, warpdem
    uses the repulsive force and limits the torque to what stops the relative rotation in a step.
Timed phases (wall clock of the stepping only, both codes): the pour (`--pour-steps` from the
lattice) and the settled bed (`--bed-steps` after it). LIGGGHTS reports its own loop time; for
warpdem the kinetic-energy samples between step blocks are outside the timed region.

Physics checks (same post-processing of both codes' final positions, named tolerances below):
packing fraction in the bed's core (Monte Carlo, away from walls and the free surface),
contacts per particle (pairs and walls with overlap > 0), free-fall kinetic energy before the
first contact, peak kinetic energy, the step at which kinetic energy first falls below 5 % of
its peak, and that both beds are at rest at the end.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# BLAS worker threads spin while idle and would take the second core from the timed runs
for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import numpy as np  # noqa: E402
from warpdem.io.liggghts_run import run_liggghts as _run_liggghts, write_cylinder_stl  # noqa: E402,F401

HERE = Path(__file__).resolve().parent
TEMPLATE = HERE / "liggghts" / "box_pour.in"

RADIUS = 2.5e-3
DENSITY = 1000.0
YOUNG = 15.0e6
POISSON = 0.28
RESTITUTION = 0.5
MU_S = 0.5
MU_R = 0.1
DT = 2.0e-5
SKIN = 1.0e-3
THERMO_EVERY = 250

# tolerances of the physics checks (absolute unless named relative)
TOL_PACKING = 0.02          # packing fraction, absolute
TOL_CONTACTS_REL = 0.10     # contacts per particle, relative
TOL_FREE_FALL_REL = 1e-3    # kinetic energy before any contact, relative (float32 warpdem)
TOL_PEAK_KE_REL = 0.05      # peak kinetic energy, relative
TOL_DECAY_REL = 0.15        # step where KE < 5 % of peak, relative
REST_FRACTION = 0.05        # "at rest": final KE below this fraction of the peak


# ------------------------------------------------------------------------------ LIGGGHTS

def add_box_walls(b, box):
    """Floor and four side planes of the open box (lx, ly, lz) [m], material "sphere"."""
    from warpdem.engine.walls import PlaneWall

    lx, ly, _ = box
    for name, origin, normal in (("floor", (0, 0, 0), (0, 0, 1)), ("x0", (0, 0, 0), (1, 0, 0)),
                                 ("x1", (lx, 0, 0), (-1, 0, 0)), ("y0", (0, 0, 0), (0, 1, 0)),
                                 ("y1", (0, ly, 0), (0, -1, 0))):
        b.add_wall(PlaneWall("sphere", origin=origin, normal=normal, name=name))

def liggghts_binary(install: bool = True) -> str | None:
    """Path of the liggghts binary; installs the Debian package (as root) when missing."""
    exe = shutil.which("liggghts") or shutil.which("lmp_auto")
    if exe or not install:
        return exe
    if os.geteuid() == 0 and shutil.which("apt-get"):
        env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
        subprocess.run(["apt-get", "update", "-qq"], env=env, capture_output=True)
        subprocess.run(["apt-get", "install", "-y", "-qq", "liggghts", "openmpi-bin"], env=env,
                       capture_output=True)
    return shutil.which("liggghts") or shutil.which("lmp_auto")


def write_data_file(path: Path, positions: np.ndarray, radius: float, density: float, box) -> None:
    """A LIGGGHTS `read_data` file (atom_style granular: id type diameter density x y z, two atom
    types declared as the input templates use), by warpdem.io.liggghts.write_data."""
    from warpdem.io.liggghts import write_data

    write_data(path, positions, 2 * radius, density, box=box, n_types=2, title="warpdem cross-check lattice")


_LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")


def parse_log(text: str) -> dict:
    """Loop times per `run` and the thermo rows (step, ke_t, ke_r) of a LIGGGHTS log."""
    loops = [dict(seconds=float(m.group(1)), procs=int(m.group(2)), steps=int(m.group(3)),
                  atoms=int(m.group(4))) for m in _LOOP.finditer(text)]
    thermo = {}
    lines = text.splitlines()
    for k, line in enumerate(lines):
        if line.split()[:2] == ["Step", "Atoms"]:
            for row in lines[k + 1:]:
                f = row.split()
                if len(f) != 4 or not f[0].isdigit():
                    break
                thermo[int(f[0])] = float(f[2]) + float(f[3])
    return {"loops": loops, "ke": sorted(thermo.items())}


def read_dump(path: Path) -> dict[str, np.ndarray]:
    """The last snapshot of a `write_dump ... custom id x y z vx vy vz omegax omegay omegaz`
    file, sorted by id (warpdem.io.liggghts.read_dump)."""
    from warpdem.io.liggghts import read_dump as read_dump_file

    snap = read_dump_file(path)[-1]
    return {"position": snap.vector("x", "y", "z"), "velocity": snap.vector("vx", "vy", "vz"),
            "angular_velocity": snap.vector("omegax", "omegay", "omegaz")}


def run_liggghts(exe: str, template: Path, variables: dict, procs: int, workdir: Path,
                 timeout: float = 3600.0) -> dict:
    """warpdem.io.liggghts_run.run_liggghts, its log parsed (parse_log) and kept under "log"."""
    log = _run_liggghts(exe, template, workdir, variables=variables, procs=procs, timeout_s=timeout)
    out = parse_log(log)
    out["log"] = log
    return out


# ----------------------------------------------------------------------- the problem
def initial_lattice(n: int, seed: int = 0, radius: float = RADIUS):
    """(positions (n,3) [m], box (lx, ly, lz) [m]): a jittered lattice about ten layers deep,
    horizontal pitch 2.4 R, vertical pitch 3 R, bottom layer 0.5 R above the floor."""
    rng = np.random.default_rng(seed)
    side = int(math.ceil(math.sqrt(n / 10.0)))
    pitch = 2.4 * radius
    k = np.arange(n)
    i, j, layer = k % side, (k // side) % side, k // (side * side)
    jitter = rng.uniform(-0.15, 0.15, (n, 2)) * radius
    x = 1.2 * radius + i * pitch + jitter[:, 0]
    y = 1.2 * radius + j * pitch + jitter[:, 1]
    z = 1.5 * radius + layer * 3.0 * radius
    lx = ly = 2.4 * radius + (side - 1) * pitch
    lz = float(z.max() + 10 * radius)
    return np.stack([x, y, z], axis=1), (lx, ly, lz)


def kinetic_energy_host(v: np.ndarray, w: np.ndarray, radius: float = RADIUS) -> float:
    m = DENSITY * 4.0 / 3.0 * math.pi * radius ** 3
    return float(0.5 * m * (v * v).sum() + 0.5 * 0.4 * m * radius ** 2 * (w * w).sum())


def run_warpdem(positions: np.ndarray, box, threads: int, pour_steps: int, bed_steps: int,
                device: str = "cpu", thermo_every: int = THERMO_EVERY, sphere_orientation: bool = True,
                sort_interval: int | None = None, cpu_native: bool = True) -> dict:
    """The same problem in warpdem: timings of both phases, the KE series, final state."""
    import warp as wp

    from warpdem.engine.builder import ModelBuilder
    from warpdem.engine.contact.models import ContactLaw, RollingTypeA
    from warpdem.engine.materials import Material, MaterialTable, PairProperties
    from warpdem.engine.simulation import Simulation

    wp.config.quiet = True
    mt = MaterialTable()
    mt.add_material(Material("sphere", density=DENSITY, youngs_modulus=YOUNG, poisson_ratio=POISSON))
    mt.set_pair("sphere", "sphere", PairProperties(restitution=RESTITUTION, static_friction=MU_S,
                                                   rolling_friction=MU_R))
    b = ModelBuilder(mt, device=device)
    tid = b.sphere_template(RADIUS, "sphere")
    for p in positions:
        b.add_clump(tid, p)
    add_box_walls(b, box)
    model = b.finalize(damping="edem")
    sim = Simulation(model, ContactLaw(rolling=RollingTypeA()), dt=DT,
                     solver_options={"threads": threads, "skin": SKIN, "sphere_orientation": sphere_orientation,
                                     "cpu_native": cpu_native},
                     sort_interval=sort_interval)
    ke = [(0, sim.kinetic_energy())]
    phase_s = []
    for steps in (pour_steps, bed_steps):
        el = 0.0
        done = 0
        while done < steps:
            n = min(thermo_every - (sim.step_count % thermo_every), steps - done)
            t0 = time.perf_counter()
            sim.step(n)
            wp.synchronize_device(device)
            el += time.perf_counter() - t0
            done += n
            if sim.step_count % thermo_every == 0:
                ke.append((sim.step_count, sim.kinetic_energy()))
        phase_s.append(el)
    s = sim.state.numpy()
    return {"pour_s": phase_s[0], "bed_s": phase_s[1], "ke": ke, "position": s["clump_position"].astype(np.float64),
            "rebuilds": sim.contacts.rebuilds}


# ------------------------------------------------------------------------ physics checks
def packing_fraction(positions: np.ndarray, box, radius: float = RADIUS, samples: int = 200_000,
                     seed: int = 1) -> float:
    """Solid fraction of the bed's core: the box 3 R in from the side walls, from z = 3 R up to
    4 R below the bed surface (mean top of the highest 2 % of spheres), by Monte Carlo."""
    from scipy.spatial import cKDTree

    lx, ly, _ = box
    top = float(np.mean(np.sort(positions[:, 2])[-max(1, len(positions) // 50):]) + radius)
    lo = np.array([3 * radius, 3 * radius, 3 * radius])
    hi = np.array([lx - 3 * radius, ly - 3 * radius, top - 4 * radius])
    if np.any(hi <= lo):
        raise ValueError(f"bed too small for a core region: {lo} .. {hi}")
    pts = np.random.default_rng(seed).uniform(lo, hi, (samples, 3))
    d, _ = cKDTree(positions).query(pts)
    return float(np.mean(d < radius))


def contacts_per_particle(positions: np.ndarray, box, radius: float = RADIUS) -> float:
    """Mean number of contacts (overlap > 0) per sphere, walls included."""
    from scipy.spatial import cKDTree

    lx, ly, _ = box
    pairs = len(cKDTree(positions).query_pairs(2 * radius))
    x, y, z = positions.T
    walls = int((z < radius).sum() + (x < radius).sum() + (x > lx - radius).sum()
                + (y < radius).sum() + (y > ly - radius).sum())
    return (2 * pairs + walls) / len(positions)


def ke_features(series) -> dict:
    """Free-fall KE (first sample after 0), peak KE, the step KE first falls below 5 % of the
    peak after it, and the final KE as a fraction of the peak."""
    steps = np.array([s for s, _ in series], float)
    ke = np.array([e for _, e in series], float)
    k_peak = int(np.argmax(ke))
    below = np.nonzero(ke[k_peak:] < 0.05 * ke[k_peak])[0]
    return {"free_fall_step": int(steps[1]), "free_fall_ke": float(ke[1]), "peak_ke": float(ke[k_peak]),
            "peak_step": int(steps[k_peak]),
            "decay_step": float(steps[k_peak + below[0]]) if len(below) else math.inf,
            "final_ke_fraction": float(ke[-1] / ke[k_peak])}


def physics_checks(w: dict, lg: dict, box) -> dict:
    """Compare the two codes' results; every entry holds both values, the tolerance and ok."""
    out = {}

    def add(name, a, b, tol, rel):
        diff = abs(a - b) / max(abs(b), 1e-300) if rel else abs(a - b)
        out[name] = {"warpdem": a, "liggghts": b, "diff": diff, "tolerance": tol,
                     "relative": rel, "ok": bool(diff <= tol)}

    add("packing_fraction", packing_fraction(w["position"], box), packing_fraction(lg["position"], box),
        TOL_PACKING, False)
    add("contacts_per_particle", contacts_per_particle(w["position"], box),
        contacts_per_particle(lg["position"], box), TOL_CONTACTS_REL, True)
    fw, fl = ke_features(w["ke"]), ke_features(lg["ke"])
    if fw["free_fall_step"] != fl["free_fall_step"]:
        raise RuntimeError("KE samples at different steps")
    add("free_fall_ke", fw["free_fall_ke"], fl["free_fall_ke"], TOL_FREE_FALL_REL, True)
    add("peak_ke", fw["peak_ke"], fl["peak_ke"], TOL_PEAK_KE_REL, True)
    add("ke_decay_step", fw["decay_step"], fl["decay_step"], TOL_DECAY_REL, True)
    out["at_rest"] = {"warpdem": fw["final_ke_fraction"], "liggghts": fl["final_ke_fraction"],
                      "tolerance": REST_FRACTION,
                      "ok": bool(max(fw["final_ke_fraction"], fl["final_ke_fraction"]) < REST_FRACTION)}
    return out


# ------------------------------------------------------------------ cylinder-lift repose
CYL_TEMPLATE = HERE / "liggghts" / "cylinder_lift.in"
# E = 2 MPa (the `ci` scale's cap) and dt = 0.26 of the Rayleigh time keep three seeded repeats
# in both codes within a few minutes on two cores; the comparison needs only the same inputs
CYL = dict(radius=0.035, height=0.13, fill_top=0.12, young=2.0e6, dt=8.0e-5, lift_speed=0.5,
           settle_s=0.25, rest_s=0.35, segments=64, mu_r=0.2)


def cylinder_fill(seed: int, radius: float = RADIUS, cyl_radius: float = CYL["radius"],
                  top: float = CYL["fill_top"]) -> np.ndarray:
    """Sphere centres (n,3) [m]: a square lattice (pitch 2.15 R, layers 2.2 R apart) inside the
    cylinder, each layer shifted and every sphere jittered by the seed."""
    rng = np.random.default_rng(seed)
    pitch, out, z = 2.15 * radius, [], 1.1 * radius
    g = np.arange(-cyl_radius, cyl_radius + pitch, pitch)
    while z < top:
        sx, sy = rng.uniform(0, pitch, 2)
        xx, yy = np.meshgrid(g + sx - pitch / 2, g + sy - pitch / 2)
        pts = np.stack([xx.ravel(), yy.ravel()], 1)
        pts = pts[np.hypot(pts[:, 0], pts[:, 1]) < cyl_radius - 1.1 * radius]
        pts = pts + rng.uniform(-0.05, 0.05, pts.shape) * radius
        out.append(np.column_stack([pts, np.full(len(pts), z)]))
        z += 2.2 * radius
    return np.concatenate(out)


def _cyl_steps():
    lift_h = CYL["height"] + 0.01
    return (int(round(CYL["settle_s"] / CYL["dt"])), int(round(lift_h / CYL["lift_speed"] / CYL["dt"])),
            int(round(CYL["rest_s"] / CYL["dt"])))


def cylinder_lift_liggghts(exe: str, positions: np.ndarray) -> np.ndarray:
    """Final sphere centres (n,3) after the LIGGGHTS cylinder lift (cylinder as a moving mesh)."""
    settle, lift, rest = _cyl_steps()
    with tempfile.TemporaryDirectory(prefix="warpdem_liggghts_cyl_") as tmp:
        wd = Path(tmp)
        box = (0.5, 0.5, CYL["height"] * 3)
        # LIGGGHTS boxes start at the origin here: shift x, y by half the box
        shift = np.array([box[0] / 2, box[1] / 2, 0.0])
        write_data_file(wd / "spheres.data", positions + shift, RADIUS, DENSITY, box)
        write_cylinder_stl(wd / "cyl.stl", CYL["radius"], CYL["height"], CYL["segments"],
                           centre=shift[:2])
        variables = dict(data="spheres.data", stl="cyl.stl", dt=CYL["dt"], young=CYL["young"],
                         poisson=POISSON, rest=RESTITUTION, mu=MU_S, mur_pp=2 * CYL["mu_r"],
                         mur_pw=CYL["mu_r"], skin=SKIN, settle_steps=settle, vlift=CYL["lift_speed"], lift_steps=lift,
                         rest_steps=rest, dump="final.dump")
        run_liggghts(exe, CYL_TEMPLATE, variables, 1, wd)
        return read_dump(wd / "final.dump")["position"] - shift


def cylinder_lift_warpdem(positions: np.ndarray, threads: int = 1) -> np.ndarray:
    """Final sphere centres (n,3) after the same cylinder lift in warpdem (CylinderWall)."""
    import warp as wp

    from warpdem.engine.builder import ModelBuilder
    from warpdem.engine.contact.models import ContactLaw, RollingTypeA
    from warpdem.engine.materials import Material, MaterialTable, PairProperties
    from warpdem.engine.motion import Translation
    from warpdem.engine.simulation import Simulation
    from warpdem.engine.walls import CylinderWall, PlaneWall

    wp.config.quiet = True
    mt = MaterialTable()
    mt.add_material(Material("sphere", density=DENSITY, youngs_modulus=CYL["young"], poisson_ratio=POISSON))
    mt.set_pair("sphere", "sphere", PairProperties(restitution=RESTITUTION, static_friction=MU_S,
                                                   rolling_friction=CYL["mu_r"]))
    b = ModelBuilder(mt)
    tid = b.sphere_template(RADIUS, "sphere")
    for p in positions:
        b.add_clump(tid, p)
    b.add_wall(PlaneWall("sphere", origin=(0, 0, 0), normal=(0, 0, 1), name="floor"))
    b.add_wall(CylinderWall("sphere", origin=(0, 0, 0), axis=(0, 0, 1), radius=CYL["radius"],
                            height=CYL["height"], name="cylinder"))
    model = b.finalize(damping="edem")
    sim = Simulation(model, ContactLaw(rolling=RollingTypeA()), dt=CYL["dt"],
                     solver_options={"threads": threads, "skin": SKIN})
    settle, lift, rest = _cyl_steps()
    sim.step(settle)
    t0 = sim.state.time
    sim.set_wall_motion(1, Translation(velocity=(0, 0, CYL["lift_speed"]), t_start=t0,
                                       t_end=t0 + lift * CYL["dt"]))
    sim.step(lift + rest)
    return sim.state.numpy()["clump_position"].astype(np.float64)


def repose_angle(positions: np.ndarray) -> float:
    """Angle of repose [deg] by warpdem.measure.pile.measure_pile (the experiments' method)."""
    from warpdem.measure.pile import measure_pile

    return float(measure_pile(positions, RADIUS, z0=0.0).angle_deg)


# -------------------------------------------------------------------------------- driver
def liggghts_case(exe: str, positions, box, procs: int, pour_steps: int, bed_steps: int) -> dict:
    with tempfile.TemporaryDirectory(prefix="warpdem_liggghts_") as tmp:
        wd = Path(tmp)
        write_data_file(wd / "spheres.data", positions, RADIUS, DENSITY, box)
        variables = dict(data="spheres.data", dt=DT, lx=box[0], ly=box[1], young=YOUNG,
                         poisson=POISSON, rest=RESTITUTION, mu=MU_S, mur_pp=2 * MU_R, mur_pw=MU_R,
                         skin=SKIN, pour_steps=pour_steps, bed_steps=bed_steps,
                         thermo_every=THERMO_EVERY, dump="final.dump")
        r = run_liggghts(exe, TEMPLATE, variables, procs, wd)
        d = read_dump(wd / "final.dump")
    loops = r["loops"]
    if len(loops) != 2:
        raise RuntimeError(f"expected 2 LIGGGHTS runs in the log, found {len(loops)}")
    return {"pour_s": loops[0]["seconds"], "bed_s": loops[1]["seconds"], "ke": r["ke"],
            "position": d["position"], "atoms_left": loops[1]["atoms"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, nargs="+", default=[2000, 10000, 50000])
    ap.add_argument("--pour-steps", type=int, default=5000)
    ap.add_argument("--bed-steps", type=int, default=1000)
    ap.add_argument("--procs", type=int, nargs="+", default=[1, 2],
                    help="LIGGGHTS MPI ranks / warpdem threads to compare")
    ap.add_argument("--rounds", type=int, default=1,
                    help="run every case this many times, the codes alternating, and report the "
                         "median (each run's figure is kept in the JSON): for a noisy machine")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--sphere-orientation", choices=["on", "off"], default="on",
                    help="off: warpdem leaves the spheres' orientation unintegrated, as LIGGGHTS' "
                         "atom_style sphere has none (nothing else changes: SolverDEM's sphere_orientation)")
    ap.add_argument("--sort-interval", type=int, default=None,
                    help="warpdem's storage sort by cell every this many steps (0: never; default: the "
                         "engine's, every 1,000 steps from 4,096 spheres, as LIGGGHTS' atom_modify sort)")
    ap.add_argument("--order", choices=["lattice", "random"], default="lattice",
                    help="the order the spheres are created in, the same in both codes: layer by layer "
                         "(memory order follows space) or a random permutation of it (seeded)")
    ap.add_argument("--plain-warp", action="store_true",
                    help="also run warpdem without its CPU native layer (cpu_native off: the GPU's schedule)")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--no-install", action="store_true", help="do not apt-get install liggghts")
    ap.add_argument("--repose-seeds", type=int, nargs="*", default=None,
                    help="instead of the box: the cylinder-lift angle of repose for these seeds")
    a = ap.parse_args(argv)
    if a.rounds < 1:
        ap.error(f"--rounds = {a.rounds} must be >= 1")
    from warpdem.run_info import run_metadata

    exe = liggghts_binary(install=not a.no_install)
    if exe is None:
        print("liggghts is not installed and could not be installed (apt-get install liggghts)",
              file=sys.stderr)
        return 2
    if a.repose_seeds is not None:
        return repose_comparison(exe, a.repose_seeds or [1, 2, 3], a.json)
    results = []
    for n in a.n:
        pos, box = initial_lattice(n, a.seed)
        if a.order == "random":
            pos = pos[np.random.default_rng(a.seed).permutation(n)]
        row = {"n": n, "dt": DT, "pour_steps": a.pour_steps, "bed_steps": a.bed_steps,
               "rounds": a.rounds, "load_average": os.getloadavg()[0], "cores": os.cpu_count(),
               "sphere_orientation": a.sphere_orientation, "sort_interval": a.sort_interval,
               "order": a.order, "timings_s": {}}
        runs, rates = {}, {}
        for _ in range(a.rounds):
            for p in a.procs:
                lg = liggghts_case(exe, pos, box, p, a.pour_steps, a.bed_steps)
                # Warp reports module loads on stdout; keep stdout for the JSON
                with contextlib.redirect_stdout(sys.stderr):
                    w = run_warpdem(pos, box, p, a.pour_steps, a.bed_steps,
                                    sphere_orientation=a.sphere_orientation == "on",
                                    sort_interval=a.sort_interval)
                runs.setdefault(p, (w, lg))   # (the physics checks: the first round's runs)
                if a.plain_warp:
                    with contextlib.redirect_stdout(sys.stderr):
                        pw = run_warpdem(pos, box, p, a.pour_steps, a.bed_steps,
                                         sphere_orientation=a.sphere_orientation == "on",
                                         sort_interval=a.sort_interval, cpu_native=False)
                    rates.setdefault(f"plain_{p}", []).append(n * a.bed_steps / pw["bed_s"])
                    rates.setdefault(f"plain_{p}_pour", []).append(n * a.pour_steps / pw["pour_s"])
                if lg["atoms_left"] != n:
                    raise RuntimeError(f"LIGGGHTS lost particles: {lg['atoms_left']} of {n} left")
                for code, r in (("warpdem", w), ("liggghts", lg)):
                    key = f"{code}_{p}"
                    rates.setdefault(key, []).append(n * a.bed_steps / r["bed_s"])
                    rates.setdefault(f"{key}_pour", []).append(n * a.pour_steps / r["pour_s"])
                    row["timings_s"].setdefault(key, []).append({"pour": r["pour_s"], "bed": r["bed_s"]})
        for key, values in rates.items():
            row[key] = float(np.median(values))
            row[f"{key}_runs"] = values
        w1, l1 = runs[a.procs[0]]
        row["physics"] = physics_checks(w1, l1, box)
        row["provenance"] = run_metadata(a.seed)
        results.append(row)
        if not a.json:
            print_row(row, a.procs)
    if a.json:
        print(json.dumps(results, indent=1, default=float))
    return 0


def repose_comparison(exe: str, seeds, as_json: bool) -> int:
    """Cylinder-lift angle of repose in both codes from the same seeded fills (the test's case)."""
    from warpdem.run_info import run_metadata

    rows = []
    for seed in seeds:
        start = cylinder_fill(seed)
        with contextlib.redirect_stdout(sys.stderr):
            w = repose_angle(cylinder_lift_warpdem(start))
        lg = repose_angle(cylinder_lift_liggghts(exe, start))
        rows.append({"seed": seed, "spheres": len(start), "warpdem_deg": w, "liggghts_deg": lg})
        if not as_json:
            print(f"seed {seed}: {len(start)} spheres, angle of repose warpdem {w:.2f} deg, "
                  f"LIGGGHTS {lg:.2f} deg", flush=True)
    mw = float(np.mean([r["warpdem_deg"] for r in rows]))
    ml = float(np.mean([r["liggghts_deg"] for r in rows]))
    if as_json:
        print(json.dumps({"case": CYL, "runs": rows, "mean_warpdem_deg": mw, "mean_liggghts_deg": ml,
                          "provenance": run_metadata(seeds[0])}, indent=1))
    else:
        print(f"mean warpdem {mw:.2f} deg, LIGGGHTS {ml:.2f} deg, difference {abs(mw - ml):.2f} deg")
    return 0


def print_row(row: dict, procs) -> None:
    n = row["n"]
    rounds = f", median of {row['rounds']} rounds" if row.get("rounds", 1) > 1 else ""
    print(f"\nN = {n}  (load average {row['load_average']:.2f} at start; million particle-steps/s{rounds})")
    if row.get("order") == "random":
        print("  (spheres created in a random order in both codes)")
    if row.get("sort_interval") is not None:
        print(f"  (warpdem's storage sort by cell every {row['sort_interval']} steps; 0: never)")
    if row.get("sphere_orientation") == "off":
        print("  (warpdem with the spheres' orientation unintegrated, as LIGGGHTS' atom_style sphere)")
    print(f"  {'phase':6s} {'procs':>5s} {'warpdem':>9s} {'LIGGGHTS':>9s} {'ratio':>6s}")
    for phase, suf in (("bed", ""), ("pour", "_pour")):
        for p in procs:
            w, lg = row[f"warpdem_{p}{suf}"], row[f"liggghts_{p}{suf}"]
            plain = row.get(f"plain_{p}{suf}")
            extra = f"   plain Warp {plain / 1e6:6.2f} ({plain / lg:.2f})" if plain else ""
            print(f"  {phase:6s} {p:5d} {w / 1e6:9.2f} {lg / 1e6:9.2f} {w / lg:6.2f}{extra}")
    if len(procs) > 1:
        p2, p1 = procs[-1], procs[0]
        print(f"  bed: warpdem {p2} threads / LIGGGHTS {p1} process = "
              f"{row[f'warpdem_{p2}'] / row[f'liggghts_{p1}']:.2f}")
    for name, c in row["physics"].items():
        extra = f" diff {c['diff']:.3g}" if "diff" in c else ""
        print(f"  check {name:22s} warpdem {c['warpdem']:.5g}  LIGGGHTS {c['liggghts']:.5g}"
              f"{extra} (tol {c['tolerance']:g}{' rel' if c.get('relative') else ''}) "
              f"{'ok' if c['ok'] else 'FAIL'}")


if __name__ == "__main__":
    sys.exit(main())
