"""Inclined-plate collision test: the study's coefficient of restitution.

Procedure (the study's, see sweet-potato-study.md): a stem falls from rest through h0 onto a
plate inclined at 45 deg (`plate_angle`: another angle in [20, 80] is read with the formula for
that angle) faced with the partner material (steel, stem or leaf), rebounds on a
parabola and lands on a horizontal receiving plate; the horizontal landing distance is read with
the receiving plate at two depths h1, h2 below the impact point (s1, s2), and e follows from the
study's formula (`warpdem.measure.restitution.restitution_from_distances`, the one function the
lab CLI uses too).

Simulation, and what it chooses:
* Throws are independent, so all of them run at once in one model: throw k is a clump with its
  own plate, the throws `scale.inclined_plate.spacing` apart across the flight line (y), far
  enough that they never meet. Each clump gets a seeded, uniformly random initial orientation.
* The free fall is not simulated: each clump starts 1 mm above its first
  contact, moving down at sqrt(2 g (h0 - gap)), i.e. exactly the speed it would have after
  falling from rest through h0 - gap, so it meets the plate at v0 = sqrt(2 g h0) (no air).
* Impact point = the clump's centre of mass at first contact, known exactly from the set-up
  geometry (the fixed mark the lab measures from). s and the depths h1, h2 are read from the
  centre-of-mass trajectory: s_k is the horizontal run from the impact point where the centre
  of mass first crosses depth h_k in free flight (linear interpolation between samples; the
  sample interval is `scale.inclined_plate.sample_interval`). One throw thus gives both s1 and
  s2; no receiving plate is modelled, so the stem's landing contact and its size do not enter.
* Pairing: `groups` (default, the study's method): the first half of the throws is read at h1
  only, the second half at h2 only, and e comes from the group means
  (`restitution_mean_of_groups`, with its standard error); its sd (and CV) is that of the e one
  reading per depth would give, the sds of s1 and s2 propagated to first order through the
  formula. With few throws per group e is ill-conditioned (it depends on the difference of the
  two parabola readings), so the group estimate is noisy at scale=ci. `per_throw`: both readings
  of every throw give one e per throw (`restitution_pairs`); mean, sd, CV over throws.
* Band: a reading whose landing point lies more than `band_half_width` off the flight line
  (|y - y_drop|) is discarded, as the study discarded throws landing outside its marked band;
  so is a throw that never reached the depth in free flight.

The e the method measures (`restitution_measured`) and the e the contact law was given
(`restitution_input`, the pair table's value) differ for a stem: the formula treats the body as a
point mass and ignores the rotation a stem picks up at impact (and the several sphere contacts of a
clump). `restitution_method_bias` = measured - input is that difference. For a sphere the
formula is exact (normal restitution of a point mass, independent of tangential loss).
"""

from __future__ import annotations

import math
import time

import numpy as np

from warpdem.engine.builder import ModelBuilder
from warpdem.engine.rotations import quat_multiply, quat_to_matrix, random_quaternions
from warpdem.engine.simulation import Simulation
from warpdem.engine.timestep import choose_dt
from warpdem.engine.walls import RectangleWall
from warpdem.errors import ConfigError, check_range
from warpdem.experiments.base import (DIVERGED_SPEED_FACTOR, Experiment, ExperimentResult, RunContext,
                                      check_particle_and_partner, check_step_budget, finite_or_none,
                                      material_table, shape_templates)
from warpdem.experiments.walls import check_wall_materials, walls_from_config
from warpdem.measure.restitution import (G, PLATE_ANGLE, band_mask, check_plate_angle,
                                         restitution_from_distances, restitution_mean_of_groups,
                                         restitution_pairs)

DEFAULT_SECTION = dict(throws=10, spacing=0.15, sample_interval=2.0e-4, frame_interval=0.01,
                       max_flight_time=None)
PAIRINGS = ("groups", "per_throw")
START_GAP = 1.0e-3  # [m] vertical gap between a clump and its first contact at the start


def plate_frame(plate_angle: float) -> tuple[np.ndarray, np.ndarray]:
    """(outward normal, downhill tangent) of a plate at plate_angle a [deg] from the horizontal:
    (sin a, 0, cos a), up and toward +x (the side the plate deflects to), and (cos a, 0, -sin a).
    On the 45 deg plate both components are exactly equal, (1, 0, +-1) / sqrt 2."""
    if plate_angle == 45.0:
        return np.array([1.0, 0.0, 1.0]) / math.sqrt(2.0), np.array([1.0, 0.0, -1.0]) / math.sqrt(2.0)
    a = math.radians(plate_angle)
    return np.array([math.sin(a), 0.0, math.cos(a)]), np.array([math.cos(a), 0.0, -math.sin(a)])


class InclinedPlate(Experiment):
    """Args:
        particle: the shape (a `shape/` option name) that is thrown, e.g. long_stem or sphere.
        partner: material the plate is faced with (steel, stem or leaf: any material of
            the material set); the pair table gives the contact with the particle.
        drop_height: h0 [m], fall from rest to the impact point (the study gives no value).
        plate_angle: [deg] the plate's inclination from the horizontal, in [20, 80] (the study's
            45); e is read with the formula for that angle.
        depths: (h1, h2) [m], depths of the receiving plane below the impact point (h1 != h2).
        pairing: "groups" (the study's: half the throws per depth, e from the group means) or
            "per_throw" (one e per throw from both of its readings).
        band_half_width: [m] half width of the landing band about the flight line.
    Counts and sampling come from the scale's `inclined_plate` section: throws, spacing [m]
    between throws, sample_interval [s], frame_interval [s], max_flight_time [s] (null: from
    the depths).
    """

    name = "inclined_plate"
    main_observable = "restitution_measured"

    def __init__(self, particle: str = "long_stem", partner: str = "steel", drop_height: float = 0.2,
                 depths=(0.1, 0.2), pairing: str = "groups", band_half_width: float = 0.02,
                 steps_per_contact: float = 50.0, walls: list | None = None,
                 plate_angle: float = PLATE_ANGLE):
        self.particle = str(particle)
        self.walls = walls_from_config(walls)
        self.partner = str(partner)
        self.drop_height = check_range("experiment.drop_height", drop_height, 2 * START_GAP, None)
        self.plate_angle = check_plate_angle(plate_angle, "experiment.plate_angle", test_range=True)
        depths = list(depths)
        if len(depths) != 2:
            raise ConfigError(f"experiment.depths = {depths!r} must hold two depths (h1, h2) in m")
        self.depths = tuple(check_range(f"experiment.depths[{k}]", h, 0.0, None, low_open=True)
                            for k, h in enumerate(depths))
        if self.depths[0] == self.depths[1]:
            raise ConfigError(f"experiment.depths = {depths!r}: h1 and h2 must differ")
        if pairing not in PAIRINGS:
            raise ConfigError(f"experiment.pairing = {pairing!r} is not one of {list(PAIRINGS)}")
        self.pairing = pairing
        self.band_half_width = check_range("experiment.band_half_width", band_half_width, 0.0, None,
                                           low_open=True)
        self.steps_per_contact = check_range("experiment.steps_per_contact", steps_per_contact, 1.0, None)

    # ------------------------------------------------------------------ set-up
    def _section(self, ctx: RunContext) -> dict:
        sec = {**DEFAULT_SECTION, **ctx.scale.section(self.name)}
        unknown = set(sec) - set(DEFAULT_SECTION)
        if unknown:
            raise ConfigError(f"scale.inclined_plate has unknown keys {sorted(unknown)}; "
                              f"allowed: {sorted(DEFAULT_SECTION)}")
        sec["throws"] = int(check_range("scale.inclined_plate.throws", sec["throws"], 2, None))
        for key in ("spacing", "sample_interval", "frame_interval"):
            sec[key] = check_range(f"scale.inclined_plate.{key}", sec[key], 0.0, None, low_open=True)
        if sec["max_flight_time"] is not None:
            sec["max_flight_time"] = check_range("scale.inclined_plate.max_flight_time",
                                                 sec["max_flight_time"], 0.0, None, low_open=True)
        return sec

    def _flight_time(self, sec: dict) -> float:
        return sec["max_flight_time"] or (2.0 * math.sqrt(2.0 * max(self.depths) / G) + 0.1)

    def check(self, ctx: RunContext) -> dict:
        """The scale section, the particle and partner, and the step budget, before anything
        is built; returns the section. ConfigError naming the key otherwise."""
        sec = self._section(ctx)
        check_particle_and_partner(ctx, self.particle, self.partner)
        check_step_budget(ctx, self.name, [self.particle], self._flight_time(sec), "the throws' flight time")
        check_wall_materials(ctx, self.walls)
        return sec

    def run(self, ctx: RunContext) -> ExperimentResult:
        wall0 = time.perf_counter()
        sec = self._section(ctx)
        check_particle_and_partner(ctx, self.particle, self.partner)
        rng = np.random.default_rng(ctx.seed)
        mt, reduced = material_table(ctx)
        mat = ctx.shapes[self.particle].material
        e_input = mt.pair(mat, self.partner).restitution  # raises naming the pair if undefined
        b = ModelBuilder(mt, device=ctx.device.resolve())
        tmpl = shape_templates(b, ctx, [self.particle])[self.particle]
        n = sec["throws"]
        probs = tmpl["probabilities"] / tmpl["probabilities"].sum()
        tids = rng.choice(tmpl["templates"], size=n, p=probs)
        quats = random_quaternions(rng, n)
        h0 = self.drop_height
        v0 = math.sqrt(2 * G * h0)
        extent = max(float(np.max(np.linalg.norm(t.offsets, axis=1) + t.radii))
                     for t in (b.templates[k] for k in tmpl["templates"]))
        # plate: catches anything dropped on its centre, short enough that a rebound clears it.
        # A body falling onto its centre touches it within extent / cos(a) of the centre along
        # the slope: the half length along the slope is 1.5 extent on the 45 deg plate, scaled by
        # cos 45 / cos a
        cos_a = math.cos(math.radians(self.plate_angle))
        half_a = 1.5 * extent * (math.cos(math.radians(PLATE_ANGLE)) / cos_a)
        half_b = 1.5 * extent
        if sec["spacing"] < 2 * half_b + 2 * extent + 2 * self.band_half_width:
            raise ConfigError(f"scale.inclined_plate.spacing = {sec['spacing']!r} m is too small for "
                              f"this particle and band; need >= "
                              f"{2 * half_b + 2 * extent + 2 * self.band_half_width:.4g} m")
        impact = np.zeros((n, 3))
        normal, downhill = plate_frame(self.plate_angle)
        for k in range(n):
            t = b.templates[tids[k]]
            # world pose of the principal frame: q_body = q_template * q_tp
            rot = quat_to_matrix(quat_multiply(quats[k], t.template_to_principal))
            offs = t.offsets @ rot.T
            plate_centre = np.array([0.0, k * sec["spacing"], 0.0])
            # vertical fall of the COM, above the plate centre, until sphere i touches the plate
            # (a vertical fall d brings a sphere d cos a nearer to the plate)
            fall_to_contact = (offs @ normal - t.radii) / cos_a
            gap = START_GAP
            z_start = gap - float(fall_to_contact.min())
            start = plate_centre + np.array([0.0, 0.0, z_start])
            impact[k] = start - np.array([0.0, 0.0, gap])
            b.add_clump(int(tids[k]), start, orientation=quats[k],
                        velocity=(0.0, 0.0, -math.sqrt(v0 * v0 - 2 * G * gap)))
            b.add_wall(RectangleWall(self.partner, origin=tuple(plate_centre), normal=tuple(normal),
                                     axis_u=tuple(downhill), half_extent=(half_a, half_b),
                                     name=f"plate_{k}"))
        for w in self.walls:
            b.add_wall(w)
        model = b.finalize(damping=ctx.contact.damping)
        ts = choose_dt(model, 1.5 * v0, fraction=ctx.scale.dt_fraction)
        t_contact = min(_impact_duration(b.templates[k], mt, mat, self.partner, v0 * cos_a)
                        for k in tmpl["templates"])
        if t_contact / self.steps_per_contact < ts.dt:
            ts = choose_dt(model, 1.5 * v0, dt=t_contact / self.steps_per_contact)
        sim = Simulation(model, ctx.contact.law(), dt=ts.dt, output_dir=ctx.output_dir,
                         config_yaml=ctx.config_yaml, seed=ctx.seed, progress=ctx.progress,
                         solver_options=ctx.device.solver_options(), viewer=ctx.viewer,
                         max_speed=DIVERGED_SPEED_FACTOR * (1.5 * v0), sort_interval=ctx.device.sort_interval)
        t_max = self._flight_time(sec)
        rec = _FlightRecorder(model, impact, self.depths)
        rec.sample(sim)
        sim.run(t_max, frame_interval=sec["frame_interval"], check_every=sec["sample_interval"],
                on_step_block=rec.sample, stop_when=lambda s: rec.done, desc="throws")
        sim.close()
        return self._analyse(ctx, sec, rec, sim, ts, reduced, e_input, quats, tids, wall0)

    # ---------------------------------------------------------------- analysis
    def _analyse(self, ctx, sec, rec, sim, ts, reduced, e_input, quats, tids, wall0) -> ExperimentResult:
        h0, (h1, h2) = self.drop_height, self.depths
        n = len(quats)
        s1, s2 = rec.distance[:, 0], rec.distance[:, 1]
        in1 = band_mask(rec.lateral[:, 0], self.band_half_width)
        in2 = band_mask(rec.lateral[:, 1], self.band_half_width)
        angle = self.plate_angle
        e_throw = restitution_from_distances(h0, h1, h2, np.where(in1 & in2, s1, np.nan),
                                             np.where(in1 & in2, s2, np.nan), on_invalid="nan",
                                             plate_angle=angle)
        details = {"pairing": self.pairing, "h0": h0, "h1": h1, "h2": h2, "plate_angle": angle,
                   "band_half_width": self.band_half_width,
                   "throws": {"s1": s1, "s2": s2, "lateral_offset_1": rec.lateral[:, 0],
                              "lateral_offset_2": rec.lateral[:, 1], "in_band_1": in1,
                              "in_band_2": in2, "e_per_throw": e_throw,
                              "initial_orientation": quats, "template": tids,
                              "contact_episodes": rec.episodes, "spin_after_impact": rec.spin,
                              "impact_point": rec.impact}}
        obs = {"restitution_input": e_input}
        nan = float("nan")
        obs.update(restitution_measured=nan, restitution_measured_sem=nan,
                   restitution_measured_sd=nan, restitution_measured_cv=nan, restitution_signed=nan)
        if self.pairing == "groups":
            # each throw gives one reading: the first half at h1, the rest at h2
            half = (n + 1) // 2
            g1, g2 = np.arange(half), np.arange(half, n)
            v1 = g1[in1[g1] & np.isfinite(s1[g1])]
            v2 = g2[in2[g2] & np.isfinite(s2[g2])]
            details["groups"] = {"h1_throws": g1, "h2_throws": g2, "h1_valid": v1, "h2_valid": v2}
            n_valid = len(v1) + len(v2)
            if len(v1) >= 2 and len(v2) >= 2:
                # the formula at the group means, negative where the mean rebound points into
                # the plate: a reading that stays continuous for a fit (warpdem.gap uses it)
                obs["restitution_signed"] = restitution_from_distances(
                    h0, h1, h2, float(np.mean(s1[v1])), float(np.mean(s2[v2])), on_invalid="signed",
                    plate_angle=angle)
                try:
                    grp = restitution_mean_of_groups(h0, h1, s1[v1], h2, s2[v2], plate_angle=angle)
                    sd = _single_pair_sd(h0, h1, h2, grp, angle)
                except ConfigError as exc:
                    # mean distances no rebound off the plate can produce (a body that barely rebounds
                    # normally): the study's e is undefined here, as it would be in the lab
                    details["groups"]["undefined"] = str(exc)
                else:
                    obs.update(restitution_measured=grp.e, restitution_measured_sem=grp.sem,
                               restitution_measured_sd=sd, restitution_measured_cv=100.0 * sd / grp.e)
                    details["groups"]["result"] = grp.to_dict()
        else:
            keep = in1 & in2
            n_valid = int(np.isfinite(e_throw).sum())
            if n_valid >= 1:
                res = restitution_pairs(h0, h1, h2, s1, s2, keep=keep, on_invalid="nan", plate_angle=angle)
                sm = res.summary
                obs.update(restitution_measured=sm.mean, restitution_measured_sem=sm.sem,
                           restitution_measured_sd=sm.sd, restitution_measured_cv=sm.cv_percent)
                details["per_throw"] = res.to_dict()
        obs["restitution_method_bias"] = obs["restitution_measured"] - e_input
        obs["throws_valid"] = float(n_valid)
        obs["throws_discarded"] = float(n - n_valid)
        valid_all = np.isfinite(e_throw)
        # the per-throw mean whatever the pairing, to compare the two estimates
        obs["restitution_per_throw_mean"] = float(np.mean(e_throw[valid_all])) if valid_all.any() else nan
        obs["spin_after_impact_mean"] = float(np.nanmean(rec.spin)) if np.isfinite(rec.spin).any() \
            else float("nan")
        n_spheres = int(sim.model.sphere_count)
        info = {"dt": ts.as_dict(), "reduced_stiffness": reduced, "throws": n, "particles": n,
                "spheres": n_spheres, "steps": sim.step_count, "sim_time": sim.state.time,
                "all_throws_finished": bool(rec.done), "wall_time_s": time.perf_counter() - wall0,
                "impact_speed": math.sqrt(2 * G * h0),
                "sphere_steps_per_s": n_spheres * sim.step_count / max(sim.wall_time, 1e-9)}
        return ExperimentResult(observables=finite_or_none(obs), details=finite_or_none(details),
                                info=finite_or_none(info))


def _single_pair_sd(h0: float, h1: float, h2: float, grp, plate_angle: float = PLATE_ANGLE) -> float:
    """sd of the e that one reading at each depth would give: the sds of s1 and s2 propagated to
    first order through the formula at the group means (central differences), the propagation
    restitution_mean_of_groups applies to the standard errors."""
    var = 0.0
    means = [grp.s1.mean, grp.s2.mean]
    for which, summ in ((0, grp.s1), (1, grp.s2)):
        step = 1e-6 * summ.mean
        plus, minus = list(means), list(means)
        plus[which] += step
        minus[which] -= step
        de = (restitution_from_distances(h0, h1, h2, *plus, plate_angle=plate_angle)
              - restitution_from_distances(h0, h1, h2, *minus, plate_angle=plate_angle)) / (2 * step)
        var += (de * summ.sd) ** 2
    return float(np.sqrt(var))


def _impact_duration(template, mt, particle_material: str, plate_material: str, v_normal: float) -> float:
    """Hertz duration [s] of the shortest plate impact a clump of this template can make at normal
    speed v_normal [m/s]: 2.87 (m*^2 / (R E*^2 v))^(1/5) with its smallest sphere radius R and,
    for a multi-sphere clump, the smallest effective mass an off-centre contact can see,
    1 / (1/m + rho^2 / I_min) (rho: farthest sphere surface from the centre of mass)."""
    from warpdem.engine.timestep import hertz_time

    a = mt.materials[mt.index(particle_material)]
    w = mt.materials[mt.index(plate_material)]
    e_star = 1.0 / ((1 - a.poisson_ratio ** 2) / a.youngs_modulus + (1 - w.poisson_ratio ** 2) / w.youngs_modulus)
    m = template.mass
    if len(template.radii) > 1:
        rho = float(np.max(np.linalg.norm(template.offsets, axis=1) + template.radii))
        m = 1.0 / (1.0 / m + rho ** 2 / float(np.min(template.inertia)))
    return hertz_time(m, float(template.radii.min()), e_star, v_normal)


class _FlightRecorder:
    """Samples the clumps during the run: contact episodes with the plate, and the first crossing
    of each depth below the impact point in free flight (position linearly interpolated between
    samples). distance (n, 2) [m] horizontal run along +x, lateral (n, 2) [m] offset in y from
    the drop line; NaN until crossed. spin (n,) [rad/s] |angular velocity| at the deeper crossing."""

    def __init__(self, model, impact: np.ndarray, depths):
        self.model = model
        self.impact = impact
        self.depths = np.asarray(depths, float)
        n = len(impact)
        self.distance = np.full((n, 2), np.nan)
        self.lateral = np.full((n, 2), np.nan)
        self.spin = np.full(n, np.nan)
        self.episodes = np.zeros(n, int)
        self._in_contact = np.zeros(n, bool)
        self._prev = None

    @property
    def done(self) -> bool:
        return bool(np.isfinite(self.distance).all())

    def sample(self, sim):
        # (the clumps in the order they were built, whatever the storage order)
        pos = sim.clump_array("clump_position").astype(np.float64)
        contact = sim.clump_contacts() > 0
        self.episodes += contact & ~self._in_contact
        self._in_contact = contact
        depth = self.impact[:, 2] - pos[:, 2]  # > 0 below the impact point
        if self._prev is not None:
            p_prev, depth_prev = self._prev
            for j, h in enumerate(self.depths):
                cross = (~np.isfinite(self.distance[:, j])) & (depth >= h) & (depth_prev < h)
                # a crossing while touching the plate is no free flight: never read
                cross &= ~contact
                for k in np.flatnonzero(cross):
                    f = (h - depth_prev[k]) / (depth[k] - depth_prev[k])
                    p = p_prev[k] + f * (pos[k] - p_prev[k])
                    self.distance[k, j] = p[0] - self.impact[k, 0]
                    self.lateral[k, j] = p[1] - self.impact[k, 1]
                    if h == self.depths.max():
                        self.spin[k] = float(np.linalg.norm(sim.clump_array("clump_angular_velocity")[k]))
        self._prev = (pos, depth)
