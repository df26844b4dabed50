"""Inclined-plane sliding test: the study's static friction, mu = tan(alpha) at slide onset.

Procedure (the study's): a plate faced with the partner material is tilted slowly until the body
on it slides; the tilt angle alpha at the onset gives mu = tan(alpha).

Simulation, and what it chooses:
* One trial per orientation of the body's long axis on the plate (yaw about the plate normal):
  `scale.incline_sliding.orientations` angles evenly spread over [0, 90] deg, 0 = along the slope
  (the fall line), 90 = across it (parallel to the hinge); 3 gives along, diagonal, across.
  Trials are independent, so they run at once in one model: each body has its own plate
  (RectangleWall with a TiltRamp motion about its own hinge through the body's position),
  `spacing` apart along the hinge direction so they never meet.
* The body is laid flat on the level plate (its lowest sphere 0.1 mm above it), allowed to settle
  for `settle_time`, then the plate tilts about the world -y axis (raising its +x side) at
  `scale.incline_sliding.tilt_rate` [deg/s] up to `max_angle`.
* The log (centre of mass, angular velocity, plate angle every `sample_interval`) goes to
  `warpdem.measure.friction.detect_slide_onset` (the function the lab data uses): the downslope
  coordinate from `along_plate_coordinate`, the rolling rotation about the hinge axis from
  `cumulative_rotation` less the plate's own turn (rolling is relative to the plate), with the
  clump's largest sphere radius as rolling radius. A rod across the slope
  may *roll* before it slides: such trials are reported with their rolling onset and left out
  of mu, as are trials that did not move up to max_angle.
* The run stops once every body has moved `stop_distance` in the plate's frame, or at max_angle.

`friction_measured` (mean over sliding trials) is what the method reads; `friction_input` is the
pair table's static friction. For a rigid body sliding on Coulomb contacts they agree up to the
detection lag of a finite tilt rate (the slip grows like t^3 after onset; the detector backtracks
to where it began); rolling, rocking on a clump's ripples or a slow creep are what make them differ.
"""

from __future__ import annotations

import math
import time

import numpy as np

from warpdem.engine.builder import ModelBuilder
from warpdem.engine.motion import TiltRamp
from warpdem.engine.rotations import quat_from_axis_angle, quat_multiply, quat_to_matrix
from warpdem.engine.simulation import Simulation
from warpdem.engine.timestep import choose_dt
from warpdem.engine.walls import RectangleWall
from warpdem.errors import ConfigError, check_range
from warpdem.experiments.base import (Experiment, ExperimentResult, RunContext,
                                      check_particle_and_partner, check_step_budget, finite_or_none, material_table,
                                      shape_templates)
from warpdem.experiments.walls import check_wall_materials, walls_from_config
from warpdem.measure.friction import (TILT_RATE_RANGE, along_plate_coordinate, cumulative_rotation,
                                      detect_slide_onset, friction_from_angles)

DEFAULT_SECTION = dict(orientations=3, tilt_rate=10.0, spacing=0.12, sample_interval=5.0e-3,
                       frame_interval=0.05)
DETECTION_KEYS = ("slide_threshold", "move_threshold", "slip_fraction", "min_consecutive",
                  "backtrack_fraction")
TILT_AXIS = (0.0, -1.0, 0.0)  # a positive tilt about -y raises the plate's +x side
START_GAP = 1.0e-4  # [m] lowest sphere above the level plate at the start


class InclineSliding(Experiment):
    """Args:
        particle: the shape (a `shape/` option name) on the plate, e.g. long_stem or broken_leaf.
        partner: material the plate is faced with (steel, stem or leaf: a material of the set).
        max_angle: [deg] the tilt stops there (mu up to tan(max_angle) is measurable).
        settle_time: [s] on the level plate before the tilt starts.
        stop_distance: [m] a trial is over once its body moved this far in the plate's frame.
        detection: keyword arguments of detect_slide_onset (slide_threshold [m],
            move_threshold [m], slip_fraction, min_consecutive, backtrack_fraction).
        retire_finished: deactivate a body once its trial is over (its log is cut there): the
            other trials give the same bits, and the run no longer carries bodies that slid off.
    Counts and rates come from the scale's `incline_sliding` section: orientations, tilt_rate
    [deg/s], spacing [m], sample_interval [s], frame_interval [s].
    """

    name = "incline_sliding"
    main_observable = "friction_measured"

    def __init__(self, particle: str = "long_stem", partner: str = "steel", max_angle: float = 60.0,
                 settle_time: float = 0.1, stop_distance: float = 5.0e-3, detection: dict | None = None,
                 retire_finished: bool = True, walls: list | None = None):
        self.particle = str(particle)
        self.walls = walls_from_config(walls)
        if not isinstance(retire_finished, bool):
            raise ConfigError(f"experiment.retire_finished = {retire_finished!r}; allowed: true or false")
        self.retire_finished = retire_finished
        self.partner = str(partner)
        self.max_angle = check_range("experiment.max_angle", max_angle, 0.0, 85.0, low_open=True)
        self.settle_time = check_range("experiment.settle_time", settle_time, 0.0, None)
        self.stop_distance = check_range("experiment.stop_distance", stop_distance, 0.0, None,
                                         low_open=True)
        self.detection = dict(detection or {})
        unknown = set(self.detection) - set(DETECTION_KEYS)
        if unknown:
            raise ConfigError(f"experiment.detection has unknown keys {sorted(unknown)}; "
                              f"allowed: {list(DETECTION_KEYS)}")
        for key in ("slide_threshold", "move_threshold"):
            if key in self.detection:
                check_range(f"experiment.detection.{key}", self.detection[key], 0.0, self.stop_distance,
                            low_open=True)
        for key in ("slip_fraction", "backtrack_fraction"):
            if key in self.detection:
                check_range(f"experiment.detection.{key}", self.detection[key], 0.0, 1.0)
        if "min_consecutive" in self.detection:
            self.detection["min_consecutive"] = int(check_range(
                "experiment.detection.min_consecutive", self.detection["min_consecutive"], 1, None))

    def _section(self, ctx: RunContext) -> dict:
        sec = {**DEFAULT_SECTION, **ctx.scale.section(self.name)}
        unknown = set(sec) - set(DEFAULT_SECTION)
        if unknown:
            raise ConfigError(f"scale.incline_sliding has unknown keys {sorted(unknown)}; "
                              f"allowed: {sorted(DEFAULT_SECTION)}")
        sec["orientations"] = int(check_range("scale.incline_sliding.orientations",
                                              sec["orientations"], 1, None))
        sec["tilt_rate"] = check_range("scale.incline_sliding.tilt_rate", sec["tilt_rate"], *TILT_RATE_RANGE,
                                       low_open=True)
        for key in ("spacing", "sample_interval", "frame_interval"):
            sec[key] = check_range(f"scale.incline_sliding.{key}", sec[key], 0.0, None, low_open=True)
        return sec

    def check(self, ctx: RunContext) -> dict:
        """The scale section, the particle and partner, and the step budget, before anything
        is built; returns the section. ConfigError naming the key otherwise."""
        sec = self._section(ctx)
        check_particle_and_partner(ctx, self.particle, self.partner)
        check_step_budget(ctx, self.name, [self.particle], self.settle_time + self.max_angle / sec["tilt_rate"],
                          "settle_time + max_angle / tilt_rate")
        check_wall_materials(ctx, self.walls)
        return sec

    def run(self, ctx: RunContext) -> ExperimentResult:
        wall0 = time.perf_counter()
        sec = self._section(ctx)
        check_particle_and_partner(ctx, self.particle, self.partner)
        mt, reduced = material_table(ctx)
        mat = ctx.shapes[self.particle].material
        mu_input = mt.pair(mat, self.partner).static_friction  # raises naming the pair if undefined
        b = ModelBuilder(mt, device=ctx.device.resolve())
        tmpl = shape_templates(b, ctx, [self.particle])[self.particle]
        # the mean-size template: every orientation sees the same body
        tid = int(tmpl["templates"][int(np.argmax(tmpl["probabilities"]))])
        t = b.templates[tid]
        extent = float(np.max(np.linalg.norm(t.offsets, axis=1) + t.radii))
        half = 2.0 * extent + 2.0 * self.stop_distance
        if sec["spacing"] < 2.0 * half + 0.01:
            raise ConfigError(f"scale.incline_sliding.spacing = {sec['spacing']!r} m is too small for "
                              f"this particle; need >= {2.0 * half + 0.01:.4g} m")
        yaws = np.linspace(0.0, 90.0, sec["orientations"]) if sec["orientations"] > 1 else np.zeros(1)
        rate = math.radians(sec["tilt_rate"])
        max_angle = math.radians(self.max_angle)
        pivots = np.zeros((len(yaws), 3))
        for k, yaw in enumerate(yaws):
            q = quat_from_axis_angle((0, 0, 1), math.radians(yaw))
            rot = quat_to_matrix(quat_multiply(q, t.template_to_principal))
            z_low = float(np.min((t.offsets @ rot.T)[:, 2] - t.radii))
            pivots[k] = (0.0, k * sec["spacing"], 0.0)
            b.add_clump(tid, pivots[k] + (0.0, 0.0, START_GAP - z_low), orientation=q)
            b.add_wall(RectangleWall(self.partner, origin=tuple(pivots[k]), normal=(0, 0, 1), axis_u=(1, 0, 0),
                                     half_extent=(half, half), name=f"plate_{k}",
                                     motion=TiltRamp(axis=TILT_AXIS, pivot=tuple(pivots[k]), rate=rate,
                                                     max_angle=max_angle, t_start=self.settle_time)))
        for w in self.walls:
            b.add_wall(w)
        model = b.finalize(damping=ctx.contact.damping)
        # quasi-static: the settling drop and the plate's speed stay far below 0.5 m/s
        ts = choose_dt(model, 0.5, fraction=ctx.scale.dt_fraction)
        sim = Simulation(model, ctx.contact.law(), dt=ts.dt, output_dir=ctx.output_dir,
                         config_yaml=ctx.config_yaml, seed=ctx.seed, progress=ctx.progress,
                         solver_options=ctx.device.solver_options(), viewer=ctx.viewer,
                         sort_interval=ctx.device.sort_interval)
        sim.run(self.settle_time, frame_interval=sec["frame_interval"], desc="settle")
        margin = int(self.detection.get("min_consecutive", 3))
        log = _TiltLog(pivots, self.settle_time, rate, max_angle, self.stop_distance,
                       retire_after=margin if self.retire_finished else None)
        log.sample(sim)
        duration = max_angle / rate + 2.0 * sec["sample_interval"]
        sim.run(duration, frame_interval=sec["frame_interval"], check_every=sec["sample_interval"],
                on_step_block=log.sample, stop_when=lambda s: log.done, desc="tilt")
        sim.close()

        radius = float(t.radii.max())
        trials = []
        for k, yaw in enumerate(yaws):
            tt, ang, pos, omega = log.series(k, margin)
            along = along_plate_coordinate(pos, ang, hinge=pivots[k])
            # rolling is rotation relative to the plate, which itself turns by the tilt angle
            phi = cumulative_rotation(tt, omega, axis=TILT_AXIS) - (ang - ang[0])
            onset = detect_slide_onset(tt, ang, along, rotation=phi, radius=radius, **self.detection)
            trials.append({"yaw_deg": float(yaw), **onset.to_dict(),
                           "max_displacement": float(np.max(np.abs(along - along[0])))})
        sliding = [tr for tr in trials if tr["mode"] == "sliding"]
        nan = float("nan")
        obs = {"friction_input": mu_input, "friction_input_angle": math.degrees(math.atan(mu_input)),
               "friction_measured": nan, "friction_measured_sd": nan, "friction_measured_cv": nan,
               "friction_angle": nan, "friction_method_bias": nan,
               "trials_sliding": float(len(sliding)),
               "trials_rolling": float(sum(tr["mode"] == "rolling" for tr in trials)),
               "trials_static": float(sum(tr["mode"] == "none" for tr in trials))}
        details = {"trials": trials, "tilt_rate_deg_s": sec["tilt_rate"], "rolling_radius": radius,
                   "detection": self.detection}
        if sliding:
            fr = friction_from_angles([tr["angle_deg"] for tr in sliding], field="slide onset angle")
            obs.update(friction_measured=fr.mu_summary.mean, friction_measured_sd=fr.mu_summary.sd,
                       friction_measured_cv=fr.mu_summary.cv_percent, friction_angle=fr.angle_summary.mean,
                       friction_method_bias=fr.mu_summary.mean - mu_input)
            details["friction"] = fr.to_dict()
        n_spheres = int(model.sphere_count)
        info = {"dt": ts.as_dict(), "reduced_stiffness": reduced, "particles": len(yaws),
                "spheres": n_spheres, "steps": sim.step_count, "sim_time": sim.state.time,
                "final_tilt_deg": math.degrees(log.angle(sim.state.time)), "all_trials_moved": bool(log.done),
                "trials_retired_early": int(log.retired.sum()), "list_rebuilds": int(sim.contacts.rebuilds),
                "wall_time_s": time.perf_counter() - wall0,
                "sphere_steps_per_s": n_spheres * sim.step_count / max(sim.wall_time, 1e-9)}
        return ExperimentResult(observables=finite_or_none(obs), details=finite_or_none(details),
                                info=finite_or_none(info))


class _TiltLog:
    """Samples time, plate angle [rad], centre of mass [m] and angular velocity [rad/s] of every
    body; `done` once each body has moved `stop_distance` in its plate's frame since the start.

    With `retire_after` = m, a body whose trial is over (m samples after it first moved
    stop_distance: `series` reads nothing later) is deactivated. Each body has a plate of its own,
    so the others' bits do not change; a body that slid off would otherwise fall, and force a
    neighbour-list rebuild every few steps, until the slowest trial ends."""

    def __init__(self, pivots: np.ndarray, t_start: float, rate: float, max_angle: float,
                 stop_distance: float, retire_after: int | None = None):
        self.pivots = pivots
        self.t_start, self.rate, self.max_angle = t_start, rate, max_angle
        self.stop_distance = stop_distance
        self.retire_after = retire_after
        self.t, self.pos, self.omega, self.moved = [], [], [], []
        self._ref0 = None
        self._first_far = np.full(len(pivots), -1)
        self.retired = np.zeros(len(pivots), bool)
        self.done = False

    def angle(self, t: float) -> float:
        return min(self.rate * max(t - self.t_start, 0.0), self.max_angle)

    def sample(self, sim):
        s = sim.state
        n = len(self.pivots)
        pos = sim.clump_array("clump_position")[:n].astype(np.float64)   # (in the order they were built)
        self.t.append(s.time)
        self.pos.append(pos)
        self.omega.append(sim.clump_array("clump_angular_velocity")[:n].astype(np.float64))
        a = self.angle(s.time)
        # position in the plate's reference frame: rotate back by the tilt about -y
        c, sn = math.cos(a), math.sin(a)
        rel = pos - self.pivots
        ref = np.stack([c * rel[:, 0] + sn * rel[:, 2], rel[:, 1], -sn * rel[:, 0] + c * rel[:, 2]], axis=1)
        if self._ref0 is None:
            self._ref0 = ref
        moved = np.linalg.norm(ref - self._ref0, axis=1)
        self.moved.append(moved)
        self.done = bool((np.max(self.moved, axis=0) >= self.stop_distance).all())
        i = len(self.t) - 1
        self._first_far[(self._first_far < 0) & (moved >= self.stop_distance)] = i
        if self.retire_after is not None and not self.done:
            over = (self._first_far >= 0) & (i >= self._first_far + self.retire_after) & ~self.retired
            if over.any():
                act = s.clump_active.numpy().copy()
                act[:n][over] = 0
                s.clump_active.assign(act)
                sim.solver.request_rebuild()
                self.retired |= over

    def series(self, k: int, margin: int):
        """Trial k's log (t, angle, COM, omega) up to `margin` samples after its body first moved
        stop_distance: its trial is over there (a body rolling on for long would leave its plate)."""
        t = np.asarray(self.t)
        keep = np.concatenate([[True], np.diff(t) > 0])  # a repeated sample adds nothing
        far = np.flatnonzero(np.asarray(self.moved)[:, k] >= self.stop_distance)
        if far.size:
            keep[far[0] + margin + 1:] = False
        ang = np.array([self.angle(x) for x in t])
        return t[keep], ang[keep], np.asarray(self.pos)[keep, k], np.asarray(self.omega)[keep, k]
