"""A "reality" made by another code: LIGGGHTS 3.8 (LIGGGHTS-PUBLIC) runs the cylinder lift of
spheres that warpdem's composed config describes, and warpdem measures the pile.

The twin study (warpdem.gap.validate) with `truth: {kind: liggghts}` in its cases file makes
each truth run here instead of in warpdem: the same Hydra overrides (base, condition, theta, the
case's effect) compose the same config, which is then written as a LIGGGHTS input deck:

* particles: one sphere type (`experiment.particles`, a `kind: sphere` shape); its size classes
  (the polydispersity effect) become per-particle radii drawn with the class probabilities;
* materials: density, Young's modulus after the scale's stiffness cap, Poisson's ratio; the
  tube and the base plate are the wall material (atom type 2);
* pair tables: restitution mapped to LIGGGHTS' damping (warpdem.calibrate.report
  .liggghts_restitution), friction, rolling friction (type A -> `cdt` with the particle-particle
  value doubled for cdt's lever R_eff = R/2, type C -> `epsd` with its viscous damping ratio),
  SJKR cohesion energy density (`cohesion sjkr`; LIGGGHTS caps friction and rolling on
  abs(F_n - k A) whatever the config's SJKRCohesion.cap_force says: warpdem's `net`);
* the test: LIGGGHTS' own random insertion (`fix insert/pack`, its seeds primes drawn from the
  run's seed) of the sample into the tube (a count, a weighed mass, or a fill to a level struck
  off after settling), at the insertion speed, settle, `fix move/mesh` lifts the tube at the
  lift speed, the pile comes to rest (a fixed time, scale.cylinder_lift.max_rest_time), and the
  final spheres are measured with warpdem.measure.pile, as the experiment measures its own.

What LIGGGHTS does not have is refused before anything runs, naming the effect or sub-model
(velocity-dependent restitution, a blend of rolling models, clumps). Everything else that
differs between the codes (the filling procedure, cdt's lever with unequal radii, the friction
cap on the spring only, the rolling torque on the elastic force) is part of the background the
null cases measure: the gap the codes leave with no effect at all.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np

from warpdem.errors import ConfigError
from warpdem.gap.simulator import HydraSimulator, extract_observables

#: the lower bound of a settled bed's solid fraction, for the tube lift's distance
MIN_SOLID_FRACTION = 0.5
#: the wall of a fill to a level is over-filled this much before it is struck off
OVERFILL = 1.6
SKIN_RADII = 0.4


def _sphere_type(ctx, particles: list[str]):
    from warpdem.experiments.base import size_classes

    if len(particles) != 1:
        raise ConfigError(f"experiment.particles = {particles!r}: a LIGGGHTS truth runs one sphere type; "
                          "allowed: one shape of kind sphere, e.g. [sphere]")
    name = particles[0]
    spec = ctx.shapes[name]
    if spec.kind != "sphere":
        raise ConfigError(f"experiment.particles = [{name!r}] is a {spec.kind}; a LIGGGHTS truth (LIGGGHTS-PUBLIC "
                          "has no multisphere clumps) runs spheres only; allowed: a shape of kind sphere")
    classes = size_classes(spec, ctx)
    radii = np.array([float(shape.radii[0]) for shape, _ in classes])
    probs = np.array([float(p) for _, p in classes])
    return name, spec, radii, probs / probs.sum()


def _contact_keywords(law) -> tuple[str, str, float | None]:
    """(rolling keyword, cohesion keyword, rolling damping ratio) of LIGGGHTS' pair_style gran."""
    from warpdem.engine.contact.models import (HertzNormal, NullCohesion, NullRolling, RollingTypeA,
                                               RollingTypeC, SJKRCohesion)
    from warpdem.engine.contact.models_effects import BlendedRolling

    if type(law.normal) is not HertzNormal:
        raise ConfigError(f"contact normal model {type(law.normal).__name__} (the velocity_restitution effect) "
                          "has no LIGGGHTS counterpart; allowed in a LIGGGHTS truth: HertzNormal")
    rolling = law.rolling
    if isinstance(rolling, BlendedRolling):
        if rolling.weight not in (0.0, 1.0):
            raise ConfigError(f"effect rolling_type strength = {rolling.weight!r}: LIGGGHTS has no blend of rolling "
                              "models; allowed in a LIGGGHTS truth: 0 (the base model) or 1 (type C, epsd)")
        rolling = rolling.target if rolling.weight == 1.0 else rolling.base
    if isinstance(rolling, RollingTypeA):
        roll, eta = "rolling_friction cdt", None
    elif isinstance(rolling, RollingTypeC):
        roll, eta = "rolling_friction epsd", float(rolling.damping_ratio)
    elif isinstance(rolling, NullRolling):
        roll, eta = "", None
    else:
        raise ConfigError(f"contact rolling model {type(rolling).__name__} has no LIGGGHTS counterpart; allowed: "
                          "RollingTypeA (cdt), RollingTypeC (epsd), NullRolling")
    if isinstance(law.cohesion, SJKRCohesion):
        coh = "cohesion sjkr"
    elif isinstance(law.cohesion, NullCohesion):
        coh = ""
    else:
        raise ConfigError(f"contact cohesion model {type(law.cohesion).__name__} has no LIGGGHTS counterpart; "
                          "allowed: SJKRCohesion, NullCohesion")
    return roll, coh, eta


def primes_after(start: int, n: int) -> list[int]:
    """The n primes above `start` (LIGGGHTS' random seeds must be primes > 10000)."""
    out, k = [], max(int(start), 10000) + 1
    while len(out) < n:
        if k > 1 and all(k % d for d in range(2, int(k ** 0.5) + 1)):
            out.append(k)
        k += 1
    return out


def cylinder_lift_deck(ctx, experiment, sec: dict, seed: int) -> dict:
    """The LIGGGHTS run of a cylinder lift as an input deck: {'deck', 'tube_radius',
    'tube_height', 'lift_height', 'sphere_type', 'expected' (spheres a counted sample must have,
    else None), 'dt', 'steps'}. The sample is inserted by LIGGGHTS' own random packing
    (`fix insert/pack`, the seeds primes drawn from `seed`) into the tube in batches at the
    experiment's insertion speed, and settles, as warpdem's factory fills its tube."""
    from warpdem.calibrate.report import LIGGGHTS_HARD_CEILING, LIGGGHTS_SOFT_FLOOR, liggghts_restitution
    from warpdem.engine.timestep import rayleigh_time
    from warpdem.experiments.base import material_table

    name, spec, class_radii, class_probs = _sphere_type(ctx, experiment.particles)
    mt, _ = material_table(ctx)
    mat = mt.materials[mt.index(spec.material)]
    wall = mt.materials[mt.index(experiment.wall_material)]
    pp, pw = mt.pair(mat.name, mat.name), mt.pair(mat.name, wall.name)
    roll, coh, eta = _contact_keywords(ctx.contact.law())
    radius, height = 0.5 * sec["diameter"], sec["height"]
    r_max = float(class_radii.max())
    volumes = 4.0 / 3.0 * math.pi * class_radii ** 3
    if sec["particle_count"] is not None:
        n = int(sec["particle_count"])
        amount, strike, expected, volume = f"particles_in_region {n}", None, n, n * float(class_probs @ volumes)
    elif sec["sample_mass"] is not None:
        m = float(sec["sample_mass"])
        amount, strike, expected, volume = f"mass_in_region {m!r}", None, None, m / mat.density
    else:   # a fill to a level: over-filled, settled, struck off at the fill height
        strike = sec["fill_height"]
        amount, expected = f"volumefraction_region {0.35 * OVERFILL!r}", None
        volume = math.pi * radius ** 2 * strike * 0.6
    fill_top = height - r_max if strike is None else min(height - r_max, OVERFILL * strike + 2 * r_max)
    packed = volume / (math.pi * radius ** 2 * height)
    if packed > sec["max_solid_fraction"]:
        raise ConfigError(f"scale.cylinder_lift: the sample ({volume:.4g} m^3 of spheres) fills the tube "
                          f"(radius {radius:.4g} m, height {height:.4g} m) at solid fraction {packed:.2f}, above "
                          f"max_solid_fraction = {sec['max_solid_fraction']:g}; allowed: a smaller sample or a "
                          "taller tube (scale.cylinder_lift.height)")
    bed = volume / (math.pi * radius ** 2 * MIN_SOLID_FRACTION) if strike is None else strike
    lift_h = min(height, bed + 4 * r_max) + 2 * r_max
    dt = ctx.scale.dt_fraction * rayleigh_time(float(class_radii.min()), mat.density, mat.shear_modulus,
                                               mat.poisson_ratio)
    settle_steps = int(round(sec["max_rest_time"] / dt))
    # the insertion in batches, as warpdem's factory fills: every batch_interval LIGGGHTS tops the
    # tube up to the sample (what has fallen has left room above), for at most max_fill_time
    batch_steps = max(1, int(round(sec["batch_interval"] / dt)))
    fill_steps = int(round(sec["max_fill_time"] / dt))
    lift_steps = int(round(lift_h / experiment.lift_speed / dt))
    half = max(12.0 * radius, 0.15)
    damping = ctx.contact.damping
    e_pp, e_pw = (liggghts_restitution(p.restitution, damping) for p in (pp, pw))
    lever = 2.0 if roll.endswith("cdt") else 1.0   # cdt's lever between particles is R_eff = R/2
    models = " ".join(k for k in ("model hertz tangential history", coh, roll) if k)
    primes = primes_after(10000 + 1000 * int(seed), len(class_radii) + 2)

    def table(v_pp, v_pw):
        return f"peratomtypepair 2 {v_pp!r} {v_pw!r} {v_pw!r} {v_pw!r}"

    moduli = (mat.youngs_modulus, wall.youngs_modulus)
    lines = ["# warpdem cylinder lift, written by warpdem.gap.liggghts_truth", "atom_style granular",
             "atom_modify map array", "boundary f f f", "newton off", "communicate single vel yes", "units si"]
    if min(moduli) < LIGGGHTS_SOFT_FLOOR:
        lines.append("soft_particles yes")
    if max(moduli) > LIGGGHTS_HARD_CEILING:
        lines.append("hard_particles yes")
    lines += [f"region domain block {-half!r} {half!r} {-half!r} {half!r} -0.01 {height + lift_h + 0.05!r} units box",
              "create_box 2 domain", f"neighbor {SKIN_RADII * r_max!r} bin", "neigh_modify delay 0",
              f"fix m1 all property/global youngsModulus peratomtype {moduli[0]!r} {moduli[1]!r}",
              f"fix m2 all property/global poissonsRatio peratomtype {mat.poisson_ratio!r} {wall.poisson_ratio!r}",
              f"fix m3 all property/global coefficientRestitution {table(e_pp, e_pw)}",
              f"fix m4 all property/global coefficientFriction {table(pp.static_friction, pw.static_friction)}"]
    if roll:
        lines.append("fix m5 all property/global coefficientRollingFriction "
                     + table(lever * pp.rolling_friction, pw.rolling_friction))
    if eta is not None:
        lines.append(f"fix m6 all property/global coefficientRollingViscousDamping {table(eta, eta)}")
    if coh:
        lines.append("fix m7 all property/global cohesionEnergyDensity "
                     + table(pp.cohesion_energy_density, pw.cohesion_energy_density))
    lines += [f"pair_style gran {models} limitForce on", "pair_coeff * *", f"timestep {dt!r}",
              "fix gravi all gravity 9.81 vector 0.0 0.0 -1.0",
              "fix cyl all mesh/surface file cylinder.stl type 2",
              f"fix walls all wall/gran {models} mesh n_meshes 1 meshes cyl limitForce on",
              f"fix floor all wall/gran {models} primitive type 2 zplane 0.0 limitForce on"]
    for k, r in enumerate(class_radii):
        lines.append(f"fix pts{k + 1} all particletemplate/sphere {primes[k]} atom_type 1 density constant "
                     f"{mat.density!r} radius constant {float(r)!r}")
    lines.append(f"fix pdd all particledistribution/discrete/numberbased {primes[-2]} {len(class_radii)} "
                 + " ".join(f"pts{k + 1} {float(p)!r}" for k, p in enumerate(class_probs)))
    # the region is the whole tube (a settled sphere's centre lies inside it), so LIGGGHTS' count of
    # the sample in it is the count of the sample
    lines += [f"region tube cylinder z 0.0 0.0 {radius - 0.02 * r_max!r} 0.0 {fill_top!r} units box",
              "fix integr all nve/sphere",
              f"fix ins all insert/pack seed {primes[-1]} distributiontemplate pdd insert_every {batch_steps} "
              f"overlapcheck yes all_in yes vel constant 0.0 0.0 {-float(sec['insert_speed'])!r} region tube {amount} "
              "ntry_mc 100000",
              "thermo 2000", "thermo_modify lost ignore norm no", f"run {fill_steps}", "unfix ins",
              f"run {settle_steps}"]
    if strike is not None:
        lines += [f"region above block INF INF INF INF {strike!r} INF units box", "delete_atoms region above",
                  f"run {settle_steps}"]
    lines += ["write_dump all custom settled.dump id type x y z radius mass",
              f"fix lift all move/mesh mesh cyl linear 0.0 0.0 {experiment.lift_speed!r}",
              f"run {lift_steps}", "unfix lift", f"run {settle_steps}",
              "write_dump all custom final.dump id type x y z vx vy vz radius mass"]
    return {"deck": "\n".join(lines) + "\n", "tube_radius": radius, "tube_height": height, "lift_height": lift_h,
            "sphere_type": name, "expected": expected, "dt": dt, "class_radii": class_radii,
            "class_probabilities": class_probs,
            "steps": fill_steps + 2 * settle_steps + lift_steps + (settle_steps if strike is not None else 0)}


def run_cylinder_lift(ctx, experiment, sec: dict, seed: int, exe: str, timeout_s: float = 1800.0) -> dict:
    """Run the LIGGGHTS cylinder lift; the experiment's observables and details from the final
    spheres (measured by warpdem.measure.pile as warpdem measures its own piles)."""
    from warpdem.io.liggghts import dump_spheres, read_dump
    from warpdem.io.liggghts_run import run_liggghts, write_cylinder_stl
    from warpdem.measure.density import bulk_density_in_cylinder
    from warpdem.measure.pile import carried_clumps, measure_pile_robust, pile_observables

    run = cylinder_lift_deck(ctx, experiment, sec, seed)
    with tempfile.TemporaryDirectory(prefix="warpdem_liggghts_truth_") as tmp:
        wd = Path(tmp)
        write_cylinder_stl(wd / "cylinder.stl", run["tube_radius"], run["tube_height"], segments=64)
        (wd / "in.cylinder_lift").write_text(run["deck"])
        run_liggghts(exe, wd / "in.cylinder_lift", wd, timeout_s=timeout_s)
        settled_snap, final_snap = (read_dump(wd / name)[-1] for name in ("settled.dump", "final.dump"))
    settled = dump_spheres(settled_snap, source="settled.dump")
    final = dump_spheres(final_snap, source="final.dump")
    settled_mass, final_mass = settled_snap.vector("mass")[:, 0], final_snap.vector("mass")[:, 0]
    if run["expected"] is not None and len(settled["radii"]) != run["expected"]:
        raise ConfigError(f"scale.cylinder_lift.particle_count = {run['expected']}: LIGGGHTS placed "
                          f"{len(settled['radii'])} spheres in the tube; allowed: a sample the tube holds "
                          "loosely (fewer spheres or a taller tube)")
    z = settled["centres"][:, 2] + settled["radii"]
    bed_h = float(np.percentile(z, 98)) if len(z) else 0.0
    bulk = bulk_density_in_cylinder(settled["centres"], settled_mass, (0.0, 0.0), run["tube_radius"], 0.0, bed_h)
    carried = carried_clumps(final["centres"], np.ones(len(final["radii"]), int), run["tube_radius"],
                             run["lift_height"])
    keep = ~carried
    types = np.array([run["sphere_type"]] * int(keep.sum()))
    pile, _fallback = measure_pile_robust(final["centres"][keep], final["radii"][keep], final_mass[keep], types,
                                          z0=0.0, measure=experiment.measure)
    obs = {**pile_observables(pile, [run["sphere_type"]]), "bulk_density": bulk.bulk_density,
           "time_to_rest": float("nan")}
    details = {"height_profile": {"r": pile.profile_r, "h": pile.profile_h}}
    return {"observables": obs, "details": details,
            "info": {"particles": int(len(settled["radii"])), "final_particles": int(len(final["radii"])),
                     "bed_height": bed_h, "dt": run["dt"], "steps": run["steps"]}}


class LiggghtsTruthSimulator(HydraSimulator):
    """The truth of a twin study run by LIGGGHTS: the HydraSimulator's composed config (same
    overrides, conditions, theta and effects) run as a LIGGGHTS deck. Cylinder lift of spheres
    only. Cached like the other simulators, under keys of its own."""

    def __init__(self, *args, executable: str | None = None, timeout_s: float = 1800.0, **kwargs):
        super().__init__(*args, **kwargs)
        from warpdem.io.liggghts_run import find_liggghts

        self.executable = executable or find_liggghts()
        self.timeout_s = float(timeout_s)

    def key(self, experiment, condition, theta, strengths, seed):
        return ("liggghts",) + super().key(experiment, condition, theta, strengths, seed)

    def check_condition(self, experiment: str, condition: dict) -> None:
        if experiment != "cylinder_lift":
            raise ConfigError(f"record experiment = {experiment!r}: a LIGGGHTS truth runs the cylinder lift only; "
                              "allowed: cylinder_lift")
        super().check_condition(experiment, condition)

    def check_runnable(self, experiment: str, condition: dict, strengths: dict) -> None:
        """ConfigError, before any run, for what LIGGGHTS cannot run (a clump, an effect it lacks)."""
        self.check_condition(experiment, condition)
        cfg = self.compose(self.overrides_for(experiment, condition, {}, strengths, 0))
        from warpdem.app import build_context
        from warpdem.safeconfig import build_experiment

        ctx = build_context(cfg, None, with_viewer=False)
        exp = build_experiment(cfg.experiment)
        _sphere_type(ctx, exp.particles)
        _contact_keywords(ctx.contact.law())

    def compute(self, experiment, condition, theta, strengths, seed) -> dict:
        from warpdem.app import build_context
        from warpdem.safeconfig import build_experiment

        self.check_condition(experiment, condition)
        cfg = self.compose(self.overrides_for(experiment, condition, theta, strengths, seed))
        ctx = build_context(cfg, None, with_viewer=False)
        exp = build_experiment(cfg.experiment)
        sec = exp.check(ctx)
        res = run_cylinder_lift(ctx, exp, sec, seed, self.executable, self.timeout_s)
        return extract_observables(experiment, res["observables"], res["details"])
