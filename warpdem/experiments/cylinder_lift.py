"""Cylinder-lift angle of repose (the study's bulk test).

Procedure: a steel cylinder stands on a steel base plate; a particle factory fills it in
batches (random sequential addition in the free space above the bed, a settle interval
between batches) up to the fill height; the bed settles until its kinetic energy per unit
mass falls below the rest criterion; the bulk density is measured inside the cylinder; the
cylinder is lifted at the set speed until its rim clears the bed; the pile is left to come to
rest by the same kinetic-energy criterion (not a fixed time); then the pile is measured with
warpdem.measure.pile.measure_pile (sectors, outermost surface points, line fit between set
fractions of the height; see that module for the method and parameters).

Checkpoints (with an output directory): the settled bed, then every `checkpoint_interval` wall
seconds of the lift and the rest, go to checkpoint.npz (state, contact history, phase and its
remaining steps, the bed's measurements). A run started again in the same directory with the
same config, seed and code resumes from it, with bit for bit the result of an uninterrupted run
(the frames up to the checkpoint are kept, the later ones recomputed), and deletes it when done;
a checkpoint of another config is set aside as checkpoint.stale.npz.
"""

from __future__ import annotations

import json
import logging
import math
import os
import time
from pathlib import Path

import numpy as np

from warpdem.engine.builder import ModelBuilder
from warpdem.engine.factory import CylinderRegion, ParticleFactory
from warpdem.engine.motion import Translation
from warpdem.engine.simulation import CheckpointFramesMismatch, Simulation
from warpdem.engine.timestep import choose_dt
from warpdem.engine.walls import CylinderWall, PlaneWall
from warpdem.errors import ConfigError, bad_value, check_int, check_range
from warpdem.fileio import move_aside
from warpdem.measure.pile import PILE_OBSERVABLES, pile_observables
from warpdem.experiments.base import (DIVERGED_SPEED_FACTOR, Experiment, ExperimentResult, RunContext,
                                      check_shapes_and_material, check_step_budget, clump_counts, clump_span,
                                      finite_or_none, json_safe, material_table, run_fingerprint,
                                      shape_templates, size_classes)
from warpdem.experiments.walls import check_wall_materials, walls_from_config

log = logging.getLogger(__name__)

DEFAULT_SECTION = dict(diameter=0.16, height=0.48, fill_height=0.30, max_solid_fraction=0.6,
                       batch_interval=0.08, rest_velocity=0.01, max_fill_time=10.0,
                       max_rest_time=10.0, max_particles=200000, insert_speed=0.3,
                       frame_interval=0.02, mass_rate=None, fill_settle_velocity=0.05,
                       batch_settle_time=0.5, checkpoint_interval=120.0,
                       sample_mass=None, particle_count=None)


class CylinderLift(Experiment):
    """Args:
        particles: shape names (the `shape/` options) to mix by their mass shares.
        lift_speed: [m/s] cylinder lift speed (study: 0.05).
        wall_material: material of cylinder and base plate.
        measure: keyword arguments for measure_pile (n_sectors, fit_range, ...).
    Sizes and limits come from the scale's `cylinder_lift` section (diameter, height,
    the sample: fill_height [m], or sample_mass [kg] or particle_count (at most one of the two;
    either replaces the fill to a level by a weighed or counted sample, all of it poured in,
    as labs state their tests), rest_velocity [m/s rms], batch_interval [s], max_* times [s], mass_rate
    [kg/s] of the factory (None: each batch fills the free space above the bed and is let come
    down until its rms speed is below fill_settle_velocity [m/s], at most batch_settle_time [s]),
    checkpoint_interval [s of wall time] (null: no checkpoints).
    """

    name = "cylinder_lift"
    main_observable = "angle_of_repose"

    def __init__(self, particles=("long_stem", "short_stem", "broken_leaf", "fine_leaf"),
                 lift_speed: float = 0.05, wall_material: str = "steel", measure: dict | None = None,
                 walls: list | None = None):
        self.particles = list(particles)
        self.walls = walls_from_config(walls)
        self.lift_speed = check_range("experiment.lift_speed", lift_speed, 0.0, None, low_open=True)
        self.wall_material = wall_material
        self.measure = dict(measure or {})

    def check(self, ctx: RunContext) -> dict:
        """The scale section, the geometry and the step budget, before anything is built;
        returns the section with defaults filled in. ConfigError naming the key otherwise."""
        sec = {**DEFAULT_SECTION, **ctx.scale.section(self.name)}
        unknown = set(sec) - set(DEFAULT_SECTION)
        if unknown:
            raise ConfigError(f"scale.cylinder_lift has unknown keys {sorted(unknown)}; "
                              f"allowed: {sorted(DEFAULT_SECTION)}")
        f = "scale.cylinder_lift."
        for key in ("diameter", "height", "batch_interval", "rest_velocity", "max_fill_time",
                    "max_rest_time", "frame_interval", "fill_settle_velocity"):
            sec[key] = check_range(f + key, sec[key], 0.0, None, low_open=True)
        sec["fill_height"] = check_range(f + "fill_height", sec["fill_height"], 0.0, sec["height"], low_open=True)
        sec["max_solid_fraction"] = check_range(f + "max_solid_fraction", sec["max_solid_fraction"], 0.0, 1.0,
                                                low_open=True)
        sec["insert_speed"] = check_range(f + "insert_speed", sec["insert_speed"], 0.0, None)
        sec["batch_settle_time"] = check_range(f + "batch_settle_time", sec["batch_settle_time"], 0.0, None)
        sec["max_particles"] = check_int(f + "max_particles", sec["max_particles"], 1, None)
        if sec["mass_rate"] is not None:  # null: each batch fills the free space
            sec["mass_rate"] = check_range(f + "mass_rate", sec["mass_rate"], 0.0, None, low_open=True)
        if sec["checkpoint_interval"] is not None:  # wall seconds; 0: at every block, null: never
            sec["checkpoint_interval"] = check_range(f + "checkpoint_interval", sec["checkpoint_interval"], 0.0, None)
        if sec["sample_mass"] is not None and sec["particle_count"] is not None:
            raise bad_value(f + "sample_mass", sec["sample_mass"],
                            f"given together with {f}particle_count = {sec['particle_count']!r}",
                            "one of sample_mass, particle_count (or neither: fill to fill_height)")
        if sec["sample_mass"] is not None:
            sec["sample_mass"] = check_range(f + "sample_mass", sec["sample_mass"], 0.0, None, low_open=True)
        if sec["particle_count"] is not None:
            sec["particle_count"] = check_int(f + "particle_count", sec["particle_count"], 1, sec["max_particles"])
        if not self.particles:
            raise ConfigError("experiment.particles = []: no particles; allowed: shape names, e.g. [long_stem]")
        check_shapes_and_material(ctx, self.particles, "experiment.particles", self.wall_material,
                                  "experiment.wall_material")
        # the factory places each clump at a random orientation inside the tube: a clump wider
        # than the tube (or taller than it) is never placed and the bed stays empty
        span, widest = max((clump_span(shape), name) for name in self.particles
                           for shape, _p in size_classes(ctx.shapes[name], ctx))
        if span >= sec["diameter"] - 2e-4:
            raise bad_value(f + "diameter", sec["diameter"], f"the tube is narrower than the particle {widest} "
                            f"({span:.4g} m across): the factory cannot place it",
                            f"a diameter > {span + 2e-4:.4g} m (or smaller particles)")
        if span >= sec["height"]:
            raise bad_value(f + "height", sec["height"], f"the tube is lower than the particle {widest} "
                            f"({span:.4g} m across)", f"a height > {span:.4g} m")
        self._check_measure()
        # the lift alone is at least fill_height / lift_speed of simulated time
        check_step_budget(ctx, self.name, self.particles, sec["fill_height"] / self.lift_speed,
                          "the lift, fill_height / lift_speed")
        check_wall_materials(ctx, self.walls)
        return sec

    def _check_measure(self):
        """experiment.measure (read only once the pile has come to rest): its keys are parameters
        of measure_pile and its values pass measure_pile's checks on a small cone of spheres."""
        import inspect

        from warpdem.measure.pile import measure_pile, synthetic_cone_pile

        allowed = [n for n in inspect.signature(measure_pile).parameters
                   if n not in ("centres", "radii", "masses", "types", "z0")]
        for key in self.measure:
            if key not in allowed:
                raise ConfigError(f"experiment.measure.{key} = {self.measure[key]!r}: not a parameter of the pile "
                                  f"measurement; allowed: {', '.join(allowed)}")
        centres, radii = synthetic_cone_pile(40.0, 0.03, 0.002, seed=0)
        try:
            measure_pile(centres, radii, **self.measure)
        except ConfigError as err:
            text = str(err)
            if text.split(" ", 1)[0].split("[", 1)[0] in allowed:  # a value check naming its parameter
                raise ConfigError(f"experiment.measure.{text}") from None
            # anything else is about this test cone (too few points for these bins), not the value

    def run(self, ctx: RunContext) -> ExperimentResult:
        wall0 = time.perf_counter()
        sec = self.check(ctx)
        radius, height, fill_h = 0.5 * sec["diameter"], sec["height"], sec["fill_height"]
        rng = np.random.default_rng(ctx.seed)
        mt, reduced = material_table(ctx)
        b = ModelBuilder(mt, device=ctx.device.resolve())
        templates = shape_templates(b, ctx, self.particles)
        # capacity: the bed volume at the densest packing any of our shapes reaches, +30 % margin
        dens = {name: mt.materials[mt.index(ctx.shapes[name].material)].density for name in self.particles}
        mean_density = sum(dens[n] * ctx.shapes[n].mass_share for n in self.particles) / max(
            sum(ctx.shapes[n].mass_share for n in self.particles), 1e-12)
        if sec["sample_mass"] is None and sec["particle_count"] is None:
            target_mass = 1.3 * math.pi * radius ** 2 * fill_h * sec["max_solid_fraction"] * mean_density
            ids = clump_counts(templates, target_mass, rng)
        else:
            ids = self._sample_ids(templates, sec, rng)
            fill_h = self._check_sample_fits(mt, ctx, templates, ids, radius, height, sec)
        if len(ids) > sec["max_particles"]:
            raise ConfigError(f"cylinder_lift would need {len(ids)} particles, above "
                              f"scale.cylinder_lift.max_particles = {sec['max_particles']}")
        for k, tid in enumerate(ids):
            b.add_clump(tid, (0.0, 0.0, -1.0 - k), active=False)  # parked below, inactive
        b.add_wall(PlaneWall(self.wall_material, origin=(0, 0, 0), normal=(0, 0, 1), name="base_plate"))
        b.add_wall(CylinderWall(self.wall_material, origin=(0, 0, 0), axis=(0, 0, 1), radius=radius,
                                height=height, name="cylinder"))
        for w in self.walls:
            b.add_wall(w)
        model = b.finalize(damping=ctx.contact.damping)
        v_max = max(2.0 * math.sqrt(2 * 9.81 * height), self.lift_speed)
        ts = choose_dt(model, v_max, fraction=ctx.scale.dt_fraction)
        sim = Simulation(model, ctx.contact.law(), dt=ts.dt, output_dir=ctx.output_dir,
                         config_yaml=ctx.config_yaml, seed=ctx.seed, progress=ctx.progress,
                         solver_options=ctx.device.solver_options(), viewer=ctx.viewer,
                         checkpoint_interval_s=None, sort_interval=ctx.device.sort_interval,
                         max_speed=DIVERGED_SPEED_FACTOR * v_max)
        r_max = float(model.host["sphere_radius"].max())
        clump_extent = float(max(np.linalg.norm(model.host["sphere_offset"], axis=1).max() + r_max, r_max))
        rest_v = float(sec["rest_velocity"])

        def v_rms(s):
            act = s.state.clump_active.numpy() == 1
            m = s.host["clump_mass"][act].sum()   # (the storage order, as the state's)
            return math.sqrt(2 * s.kinetic_energy() / m) if m > 0 else 0.0

        def bed_top(s):
            act = s.state.clump_active.numpy()[s.host["sphere_clump"]] == 1
            z = s.state.sphere_position.numpy()[act, 2] + s.host["sphere_radius"][act]
            return float(np.percentile(z, 98)) if len(z) else 0.0

        frame_dt = float(sec["frame_interval"])
        interval = sec["checkpoint_interval"]
        ckpt = None if (ctx.output_dir is None or interval is None) else Path(ctx.output_dir) / "checkpoint.npz"
        fingerprint = run_fingerprint(ctx)
        resumed = None
        if ckpt is not None and ckpt.exists():
            resumed = self._resume(sim, ckpt, fingerprint)
        meta = sim.checkpoint_meta
        if resumed is None:
            t_settled, bed_h, bulk = self._fill_and_settle(sim, factory_args=(radius, height, fill_h, sec, rng),
                                                          whole_sample=sec["sample_mass"] is not None
                                                          or sec["particle_count"] is not None,
                                                          bed_top=bed_top, v_rms=v_rms, r_max=r_max,
                                                          clump_extent=clump_extent, frame_dt=frame_dt)
            meta.update(fingerprint=fingerprint, phase="lift", phase_start_step=sim.step_count,
                        t_settled=t_settled, bed_height=bed_h, bulk=bulk)
            if ckpt is not None:
                # the settled bed: an interrupted run never redoes the fill
                sim.save_checkpoint(ckpt)
        else:
            t_settled, bed_h, bulk = meta["t_settled"], meta["bed_height"], meta["bulk"]
        if ckpt is not None:
            sim.checkpoint_interval_s = interval  # from the lift on (the fill takes minutes at most)
        act = sim.state.clump_active.numpy() == 1  # the settled bed's clumps (copy: a view otherwise)
        # ---- lift
        lift_h = bed_h + 2 * clump_extent
        t_lift = t_settled
        sim.set_wall_motion(1, Translation(velocity=(0, 0, self.lift_speed), t_start=t_lift,
                                           t_end=t_lift + lift_h / self.lift_speed))
        lift_steps = int(round(lift_h / self.lift_speed / sim.dt))
        if meta["phase"] == "lift":
            sim.run(0.0, steps=lift_steps - (sim.step_count - meta["phase_start_step"]),
                    frame_interval=frame_dt, desc="lift")
            meta.update(phase="rest", phase_start_step=sim.step_count)
        rest_steps = int(round(sec["max_rest_time"] / sim.dt))
        # (a checkpoint is saved before the rest test of its block: a pile found at rest there
        # stops at once, as the uninterrupted run did)
        if not (resumed is not None and resumed["phase"] == "rest" and v_rms(sim) < rest_v):
            sim.run(0.0, steps=rest_steps - (sim.step_count - meta["phase_start_step"]),
                    frame_interval=frame_dt, check_every=0.01, stop_when=lambda s: v_rms(s) < rest_v,
                    desc="rest")
        rested = v_rms(sim) < rest_v
        t_rest = sim.state.time - (t_lift + lift_h / self.lift_speed)
        self.measure_fallback = None
        # clumps still inside the raised cylinder (jammed: long stems arch across a narrow
        # tube) left with it in the real test, which removes the cylinder: not part of the pile
        carried = self._carried(sim, radius, lift_h)
        pile = self._measure(sim, exclude=carried)
        masses = sim.host["clump_mass"]
        carried_fraction = float(masses[carried].sum() / masses[act].sum()) if act.any() else 0.0
        if sim.output_dir is not None:
            self._write_pile_lines(sim, pile)   # into the results file before it is closed
        sim.close()
        if ckpt is not None and ckpt.exists():
            ckpt.unlink()  # the run is complete: results.h5 and the result hold everything
        n_spheres = int(sim.host["clump_sphere_count"][act].sum())
        pile_obs = pile_observables(pile, self.particles)
        obs = {
            **{k: pile_obs[k] for k in PILE_OBSERVABLES},
            "bulk_density": bulk["bulk_density"], "time_to_rest": t_rest,
            "carried_fraction": carried_fraction,
            **{k: v for k, v in pile_obs.items() if k not in PILE_OBSERVABLES},
        }
        details = {"pile": pile.to_dict(arrays=True), "bulk_density": bulk,
                   "height_profile": {"r": pile.profile_r, "h": pile.profile_h, "h_sd": pile.profile_h_sd}}
        info = {"dt": ts.as_dict(), "reduced_stiffness": reduced, "particles": int(act.sum()),
                "spheres": n_spheres, "steps": sim.step_count, "sim_time": sim.state.time,
                "settled_at": t_settled, "bed_height": bed_h,
                "fill_height": fill_h if sec["sample_mass"] is None and sec["particle_count"] is None else None,
                "sample_mass": float(masses[act].sum()), "sample_particles": int(act.sum()),
                "lift_started_at": t_lift, "rested": bool(rested),
                "carried_clumps": int(carried.sum()),
                "storage_sorts": sim.storage_sorts,
                "wall_time_s": time.perf_counter() - wall0 + (resumed or {}).get("wall_before_s", 0.0),
                "resumed_from": resumed, "measure_fallback": self.measure_fallback,
                "sphere_steps_per_s": n_spheres * sim.step_count / max(sim.wall_time, 1e-9),
                "templates": {k: {"spheres": v["spheres"], "masses": v["masses"]} for k, v in templates.items()}}
        return ExperimentResult(observables=finite_or_none(obs), details=finite_or_none(details),
                                info=finite_or_none(info))

    @staticmethod
    def _sample_ids(templates: dict[str, dict], sec: dict, rng: np.random.Generator) -> list[int]:
        """The template ids of a weighed (sample_mass) or counted (particle_count) sample, the
        types in their mass shares."""
        if sec["sample_mass"] is not None:
            return clump_counts(templates, float(sec["sample_mass"]), rng)
        shares = np.array([t["mass_share"] for t in templates.values()], float)
        mean_mass = np.array([float((t["probabilities"] * t["masses"]).sum() / t["probabilities"].sum())
                              for t in templates.values()])
        per_number = shares / shares.sum() / mean_mass
        exact = sec["particle_count"] * per_number / per_number.sum()
        counts = np.floor(exact).astype(int)
        counts[np.argsort(counts - exact)[:sec["particle_count"] - counts.sum()]] += 1  # largest remainders
        ids = []
        for n, t in zip(counts, templates.values()):
            ids.extend(rng.choice(t["templates"], size=int(n), p=t["probabilities"] / t["probabilities"].sum()).tolist())
        rng.shuffle(ids)
        return ids

    @staticmethod
    def _check_sample_fits(mt, ctx: RunContext, templates: dict[str, dict], ids: list[int], radius: float,
                           height: float, sec: dict) -> float:
        """The least bed height [m] the sample can make (its solid volume at the densest packing,
        scale.cylinder_lift.max_solid_fraction); ConfigError before any step if that is above the
        tube, or if the lift of that bed exceeds the step budget."""
        density = {}
        for name, t in templates.items():
            rho = mt.materials[mt.index(ctx.shapes[name].material)].density
            density.update({tid: (m, rho) for tid, m in zip(t["templates"], t["masses"])})
        volume = sum(density[i][0] / density[i][1] for i in ids)
        mass = sum(density[i][0] for i in ids)
        h_min = volume / (math.pi * radius ** 2 * sec["max_solid_fraction"])
        key = "sample_mass" if sec["sample_mass"] is not None else "particle_count"
        if h_min >= height:
            cap = mass * height / h_min
            raise bad_value(f"scale.cylinder_lift.{key}", sec[key],
                            f"the sample ({mass:.4g} kg, {len(ids)} particles, {volume:.4g} m^3 solid) fills "
                            f"at least {h_min:.4g} m of the tube even at solid fraction "
                            f"{sec['max_solid_fraction']:g}, above its height {height:.4g} m",
                            f"a sample below {cap:.4g} kg (or scale.cylinder_lift.height > {h_min:.4g} m)")
        return h_min

    def _fill_and_settle(self, sim: Simulation, factory_args, bed_top, v_rms, r_max: float,
                         clump_extent: float, frame_dt: float, whole_sample: bool = False):
        """Fill in batches, trim to the fill height (a whole weighed or counted sample: pour all
        of it, trim nothing), settle; returns (settled time [s], bed height [m], bulk density
        result as a dict)."""
        from warpdem.measure.density import bulk_density_in_cylinder

        radius, height, fill_h, sec, rng = factory_args
        factory = ParticleFactory(sim, CylinderRegion(radius - 1e-4, 0.0, height), rng,
                                  velocity=(0, 0, -float(sec["insert_speed"])))
        t_fill0 = sim.state.time
        while factory.pending and sim.state.time - t_fill0 < sec["max_fill_time"]:
            top = bed_top(sim) if sim.state.clump_active.numpy().any() else 0.0
            if top >= fill_h and not whole_sample:
                break
            factory.region = CylinderRegion(radius - 1e-4, max(top + r_max, 0.0), height)
            rate = sec["mass_rate"]  # [kg/s] as the study's factory; None: fill what fits
            n_in = factory.insert(max_mass=None if rate is None else float(rate) * sec["batch_interval"])
            sim.run(sec["batch_interval"], frame_interval=frame_dt, desc="fill")
            if rate is None:
                # a batch fills the whole free space: let it come down before the bed top is
                # judged (a falling batch is far above its resting height)
                sim.run(sec["batch_settle_time"], frame_interval=frame_dt, check_every=0.01,
                        stop_when=lambda s: v_rms(s) < sec["fill_settle_velocity"], desc="fill settle")
            if n_in == 0 and bed_top(sim) >= (height if whole_sample else fill_h) - 2 * clump_extent:
                break
        if whole_sample and factory.pending:
            placed = len(factory.pending)
            raise ConfigError(f"scale.cylinder_lift: {placed} particles of the sample could not be poured into "
                              f"the tube (height {height:.4g} m) within max_fill_time = {sec['max_fill_time']:g} s; "
                              "allowed: a smaller sample, a taller tube (scale.cylinder_lift.height) or a "
                              "longer scale.cylinder_lift.max_fill_time")
        if not whole_sample:
            # drop what lies above the fill height (the study filled to a level)
            self._trim_above(sim, fill_h)
        sim.run(sec["max_rest_time"], frame_interval=frame_dt, check_every=0.01,
                stop_when=lambda s: v_rms(s) < float(sec["rest_velocity"]), desc="settle")
        s = sim.state
        act = s.clump_active.numpy() == 1
        bed_h = bed_top(sim)
        bulk = bulk_density_in_cylinder(s.clump_position.numpy()[act], sim.host["clump_mass"][act],
                                        (0, 0), radius, 0.0, bed_h)
        return float(sim.state.time), float(bed_h), json_safe(bulk.to_dict())

    @staticmethod
    def _resume(sim: Simulation, ckpt: Path, fingerprint: str) -> dict | None:
        """Restore the checkpoint of an interrupted run of this same config (seed, code) and
        return what it recorded; a checkpoint of another config or revision is set aside
        (checkpoint.stale.npz) and the run starts afresh."""
        with np.load(ckpt) as z:
            meta = json.loads(str(z["meta"])) if "meta" in z else {}
        if meta.get("fingerprint") != fingerprint or meta.get("phase") not in ("lift", "rest"):
            log.warning("cylinder_lift: %s is from another config, seed or code revision; set aside "
                        "as checkpoint.stale.npz, starting afresh", ckpt)
            os.replace(ckpt, ckpt.with_name("checkpoint.stale.npz"))
            return None
        try:
            meta = sim.load_checkpoint(ckpt)
        except CheckpointFramesMismatch as err:
            # the frames up to the checkpoint are gone or damaged: the run is replaced, whole
            log.warning("cylinder_lift: %s cannot be resumed (%s); set aside as checkpoint.stale.npz, "
                        "starting afresh", ckpt, err)
            move_aside(ckpt, ckpt.with_name("checkpoint.stale.npz"))
            aside = ckpt.with_name("results.interrupted.h5")
            if aside.exists():
                move_aside(aside, ckpt.with_name("results.stale.h5"))
            return None
        wall_before = sim.wall_time  # the simulation loops of the earlier runs, up to the checkpoint
        log.info("cylinder_lift: resumed from %s in phase %s at t = %.4f s (step %d)", ckpt,
                 meta["phase"], sim.state.time, sim.step_count)
        return {"phase": meta["phase"], "time": sim.state.time, "step": sim.step_count,
                "wall_before_s": wall_before}

    @staticmethod
    def _trim_above(sim: Simulation, z_max: float):
        s = sim.state
        act = s.clump_active.numpy().copy()
        z = s.clump_position.numpy()[:, 2]
        drop = (act == 1) & (z > z_max)
        if drop.any():
            act[drop] = 0
            s.clump_active.assign(act)
            sim.solver.request_rebuild()

    @staticmethod
    def _carried(sim: Simulation, radius: float, rim_z: float) -> np.ndarray:
        """(nc,) bool: active clumps whose centre is inside the raised cylinder, above its rim."""
        from warpdem.measure.pile import carried_clumps

        s = sim.state
        return carried_clumps(s.clump_position.numpy(), s.clump_active.numpy(), radius, rim_z)

    def _measure(self, sim: Simulation, exclude: np.ndarray | None = None):
        from warpdem.measure.pile import measure_pile_robust

        h = sim.host
        s = sim.state
        on_plate = s.clump_active.numpy() == 1
        if exclude is not None:
            on_plate = on_plate & ~exclude
        sph_act = on_plate[h["sphere_clump"]]
        centres = s.sphere_position.numpy()[sph_act]
        radii = h["sphere_radius"][sph_act]
        counts = h["clump_sphere_count"][h["sphere_clump"]][sph_act]
        masses = h["clump_mass"][h["sphere_clump"]][sph_act] / counts
        types = np.array(sim.model.type_names)[h["clump_type"][h["sphere_clump"]][sph_act]]
        pile, self.measure_fallback = measure_pile_robust(centres, radii, masses, types, z0=0.0,
                                                          measure=self.measure)
        return pile

    @staticmethod
    def _write_pile_lines(sim: Simulation, pile):
        lines = pile.sector_lines[np.isfinite(pile.sector_lines).all(axis=(1, 2))]
        if len(lines):
            sim.set_pile_lines(lines, frame=-1)
