"""Simulation: drives SolverDEM through time with output, checks, checkpoints and progress.

    sim = Simulation(model, law, dt=..., output_dir=out, config_yaml=..., seed=...)
    sim.run(duration=0.5, frame_interval=0.01, stop_when=lambda s: s.kinetic_energy() < 1e-6)
"""

from __future__ import annotations

import json
import os
import time as _time
from dataclasses import asdict, is_dataclass
from pathlib import Path
from typing import Callable

import numpy as np
import warp as wp

from warpdem.engine import storage_order
from warpdem.engine.contact.models import ContactLaw
from warpdem.engine.motion import wall_pose_host
from warpdem.engine.solver import SolverDEM
from warpdem.errors import ConfigError, SimulationDiverged, check_range
from warpdem.fileio import atomic_open
from warpdem.run_info import run_metadata
from warpdem.types import Model, WallData

#: what Contacts.roll / wall_roll hold, recorded in checkpoints (type C's spring torque)
ROLL_HISTORY = "rolling spring torque [N m]"


def wall_records(wall_specs: list) -> list[dict]:
    """Walls as the results file describes them (warpdem.io.hdf5 layout)."""
    from warpdem.engine.walls import MeshWall

    out = []
    kinds = {0: "plane", 1: "rectangle", 2: "cylinder", 3: "disc", 4: "mesh"}
    for w in wall_specs:
        g = w.geometry()
        mf = w.motion.fields()
        rec = {"name": w.name, "kind": kinds[w.kind], "material": w.material,
               "motion": {"kind": type(w.motion).__name__.lower(), **mf}}
        if w.kind == 0:
            rec.update(origin=list(g["origin"]), normal=list(g["normal"]))
        elif w.kind == 1:
            rec.update(origin=list(g["origin"]), normal=list(g["normal"]), axis_u=list(g["axis_u"]),
                       half_extent=list(g["half_extent"]))
        elif w.kind == 2:
            rec.update(origin=list(g["origin"]), normal=list(g["normal"]), radius=g["radius"],
                       height=g["height"])
        elif w.kind == 3:
            rec.update(origin=list(g["origin"]), normal=list(g["normal"]), radius=g["radius"])
        if isinstance(w, MeshWall):
            v, t = w.load()
            rec.update(vertices=v, triangles=t)
        out.append(rec)
    return out


def _json_safe(o):
    if is_dataclass(o):
        return asdict(o)
    return o


class CheckpointFramesMismatch(ConfigError):
    """The frames a checkpoint's run had written are not intact in any results file beside it."""


#: steps between storage sorts (LIGGGHTS' atom_modify sort default) and the smallest model sorted
SORT_INTERVAL = 1000
SORT_MIN_SPHERES = 4096


class Simulation:
    """A model, a contact law and a time step, advanced with output and safety checks.

    Args:
        model: the Model; law: the ContactLaw; dt: [s] time step (see timestep.choose_dt).
        output_dir: where results.h5 (and checkpoint.npz) go; None writes nothing.
        config_yaml: the full resolved config recorded in the results file.
        seed: recorded in the results file.
        solver_options: passed to SolverDEM (skin, slots, threads).
        check_interval: steps between NaN checks (the state is never written unchecked).
        max_speed: [m/s] a clump faster than this at a check stops the run as diverged (None:
            only non-finite states are caught).
        checkpoint_interval_s: wall seconds between checkpoints (None: never).
        progress: show a tqdm progress bar on runs.
        sort_interval: steps between sorts of the clumps' storage by cell (storage_order; 0
            never). None: every SORT_INTERVAL steps for models of SORT_MIN_SPHERES spheres or
            more on the CPU, never for smaller ones (their arrays fit in cache whatever the
            order) nor on a GPU (the sort is host NumPy). Outputs
            (frames, static data, checkpoints, error messages) use the order the model was built
            in; the state's arrays are in storage order (clump_order maps them back). Code that
            follows particular clumps through the state's arrays across steps passes 0.
    """

    def __init__(self, model: Model, law: ContactLaw | None = None, *, dt: float,
                 output_dir: str | os.PathLike | None = None, config_yaml: str = "",
                 seed: int | None = None, solver_options: dict | None = None,
                 check_interval: int = 200, checkpoint_interval_s: float | None = None,
                 progress: bool = False, viewer=None, max_speed: float | None = None,
                 sort_interval: int | None = None):
        if not dt > 0:
            raise ConfigError(f"dt = {dt!r} must be > 0")
        self.model = model
        self.law = law or ContactLaw()
        self.dt = float(dt)
        self.solver = SolverDEM(model, self.law, **(solver_options or {}))
        self.state = model.state()
        self._next = model.state()
        # which clumps take part is not stepped: one array for both states (no copy per step)
        self._next.clump_active = self.state.clump_active
        self.contacts = self.solver.make_contacts()
        self.solver.update_spheres(self.state)
        if sort_interval is None:
            # (CPU only: the sort runs in NumPy on the host, seconds for millions of spheres, where
            # a GPU would want it on the device)
            cpu = wp.get_device(model.device).is_cpu
            sort_interval = SORT_INTERVAL if cpu and model.sphere_count >= SORT_MIN_SPHERES else 0
        self.sort_interval = int(check_range("simulation.sort_interval", sort_interval, 0, None))
        #: storage slot -> the clump's index in the built model (and the same for spheres)
        self.clump_order = np.arange(model.clump_capacity)
        self.sphere_order = np.arange(model.sphere_count)
        self._sorted_at = None
        self.storage_sorts = 0   # reorders done (by sort_storage or a checkpoint's order)
        self.step_count = 0
        self.check_interval = int(check_interval)
        self.max_speed = None if max_speed is None else check_range("simulation.max_speed", max_speed, 0.0,
                                                                    None, low_open=True)
        self.progress = progress
        self.viewer = viewer
        self.output_dir = Path(output_dir) if output_dir is not None else None
        self.checkpoint_interval_s = checkpoint_interval_s
        self._last_checkpoint = _time.monotonic()
        self._last_good = None
        self._writer = None
        self._config_yaml = config_yaml
        self._seed = seed
        self.observables: dict[str, float] = {}
        self.wall_time = 0.0
        #: JSON-able dict saved with each checkpoint (what an experiment needs to resume: its
        #: phase, the results of earlier phases); load_checkpoint returns it
        self.checkpoint_meta: dict = {}
        self._frames_before: tuple[Path, int, dict | None] | None = None

    # ------------------------------------------------------------------ output
    def static_data(self):
        from warpdem.io.hdf5 import StaticData

        h = self.host
        uc, us = self._user_clumps(), self._user_spheres()
        return StaticData(sphere_radius=h["sphere_radius"][us],
                          sphere_clump=self.clump_order[h["sphere_clump"][us]].astype(np.int32),
                          sphere_offset=h["sphere_offset"][us], clump_type=h["clump_type"][uc],
                          clump_mass=h["clump_mass"][uc], type_names=self.model.type_names,
                          walls=wall_records(self.solver.wall_specs))

    @property
    def host(self) -> dict:
        """NumPy copies of the model's per-clump and per-sphere arrays in storage order, the
        order of the state's arrays (the Model's own stay in the order it was built)."""
        return self.solver.host

    def clump_array(self, name: str) -> np.ndarray:
        """The state's clump array `name` (e.g. "clump_position") in the order the model was
        built, whatever the storage order (a copy)."""
        return getattr(self.state, name).numpy()[self._user_clumps()]

    def clump_contacts(self) -> np.ndarray:
        """Each clump's contacts (its spheres' overlaps with particles and walls) in the order the
        model was built."""
        counts = np.bincount(self.host["sphere_clump"], weights=self.state.sphere_contact_count.numpy(),
                             minlength=self.model.clump_capacity)
        return counts[self._user_clumps()]

    def _user_clumps(self) -> np.ndarray:
        """Storage slot of each clump of the built model (storage[u] is clump u's value)."""
        return storage_order.inverse(self.clump_order)

    def _user_spheres(self) -> np.ndarray:
        return storage_order.inverse(self.sphere_order)

    def sort_storage(self) -> bool:
        """Lay the clumps out in memory by the cell of their centre now (storage_order). The
        dynamics are unchanged (the force sums' order is: rounding level); the state's arrays
        are then in the new storage order, clump_order maps them back. False if the order
        already was that."""
        s = self.state
        order = storage_order.cell_order(s.clump_position.numpy(), s.clump_active.numpy(), self.solver.cell,
                                         slabs=self.solver.storage_slabs)
        self._sorted_at = self.step_count
        if np.array_equal(order, np.arange(len(order))):
            return False
        self.reorder_storage(order)
        return True

    def reorder_storage(self, order: np.ndarray):
        """Move the clump in storage slot order[s] to slot s (and its spheres with it), for any
        permutation `order` (sort_storage passes the cell order)."""
        order = np.asarray(order, np.int64)
        perm = self.solver.reorder(order, [self.state, self._next], self.contacts)
        self.storage_sorts += 1
        self.clump_order = self.clump_order[order]
        self.sphere_order = self.sphere_order[perm]
        if self._last_good is not None:
            for k, v in self._last_good.items():
                if isinstance(v, np.ndarray):
                    self._last_good[k] = v[order]

    def open_output(self, observable_names=()):
        if self.output_dir is None or self._writer is not None:
            return
        from warpdem.io.hdf5 import ResultsWriter

        self.output_dir.mkdir(parents=True, exist_ok=True)
        old = None
        if self._frames_before is not None:
            old, upto, record = self._frames_before
            self._frames_before = None
            from warpdem.io.hdf5 import ResultsReader

            old_reader = ResultsReader(old)
            observable_names = tuple(dict.fromkeys([*old_reader.observable_names, *observable_names]))
        self._writer = ResultsWriter(self.output_dir / "results.h5", config_yaml=self._config_yaml,
                                     metadata=run_metadata(self._seed), static=self.static_data(),
                                     observable_names=observable_names)
        if old is not None:
            from warpdem.io.hdf5 import _fault_point

            # the frames the interrupted run wrote up to its checkpoint (each checked against
            # the checksum it was written with), then the resumed ones
            with old_reader:
                for i in range(len(old_reader)):
                    if int(old_reader.steps[i]) > upto:
                        break
                    if not old_reader.frame_intact(i):
                        raise CheckpointFramesMismatch(
                            f"{old}: frame {i} does not read back as written (checksum); the run "
                            f"cannot be resumed from it: remove {self.output_dir / 'checkpoint.npz'} "
                            f"to start it afresh")
                    self._writer.write_frame(old_reader.frame(i), time=float(old_reader.times[i]),
                                             step=int(old_reader.steps[i]),
                                             observables=old_reader.observables_at(i) or None)
                    _fault_point("resume_copy", i)
            got = self._writer.frames_record()
            if record is not None and (got["n_frames"], got["last_time"]) != (record["n_frames"], record["last_time"]):
                raise CheckpointFramesMismatch(
                    f"{old}: copied {got['n_frames']} frames up to t = {got['last_time']} s, the "
                    f"checkpoint's run had written {record['n_frames']} up to t = {record['last_time']} s")
            # only now: a kill during the copy leaves this file for the next run to copy from
            old.unlink()

    def frame(self) -> dict[str, np.ndarray]:
        s = self.state.numpy()
        h = self.host
        poses = []
        for w in self.solver.wall_specs:
            d, q = wall_pose_host(w.motion.fields(), self.state.time)
            poses.append(np.concatenate([d, q]))
        counts = np.bincount(h["sphere_clump"], weights=s["sphere_contact_count"],
                             minlength=self.model.clump_capacity).astype(np.int32)
        uc, us = self._user_clumps(), self._user_spheres()   # in the order the model was built
        f = {"clump_position": s["clump_position"][uc], "clump_orientation": s["clump_orientation"][uc],
             "clump_velocity": s["clump_velocity"][uc], "clump_angular_velocity": s["clump_angular_velocity"][uc],
             "sphere_position": s["sphere_position"][us], "active": s["clump_active"][uc].astype(np.uint8),
             "clump_contacts": counts[uc]}
        if poses:
            f["wall_pose"] = np.array(poses)
        return f

    def write_frame(self, observables: dict | None = None):
        if self.output_dir is None:
            return
        self.open_output(tuple((observables or {}).keys()))
        self.check()
        self._writer.write_frame(self.frame(), time=self.state.time, step=self.step_count,
                                 observables=observables)

    def set_pile_lines(self, lines, frame: int = -1):
        """Store fitted pile-surface lines (L, 2, 3) [m] in the results file (before close)."""
        if self._frames_before is not None:
            self.open_output()   # resumed with nothing left to step: the earlier frames first
        if self._writer is not None:
            self._writer.set_pile_lines(lines, frame=frame)

    def close(self):
        """Finish the results file and stop the solver's host threads (stepping again restarts
        them)."""
        if self._frames_before is not None:
            # resumed with nothing left to step (killed while closing): the earlier run's
            # frames are still set aside and make the whole file
            self.open_output()
        if self._writer is not None:
            self._writer.close()
            self._writer = None
        self.solver.close()

    def set_wall_motion(self, index: int, motion):
        """Give wall `index` a new prescribed motion from now on (e.g. start the cylinder lift
        once the fill has settled). The motion's times are absolute simulation times."""
        from warpdem.engine.builder import wall_data

        import copy

        m = self.model
        if not 0 <= index < m.wall_count:
            raise ConfigError(f"wall index {index} out of range [0, {m.wall_count - 1}]")
        specs = list(self.solver.wall_specs)
        specs[index] = copy.copy(specs[index])   # (the model's wall keeps its motion)
        specs[index].motion = motion
        meshes = iter(m.meshes)
        records = [wall_data(w, m.materials, next(meshes).id if w.kind == 4 else 0) for w in specs]
        self.solver.set_walls(wp.array(records, dtype=WallData, device=m.device), specs)

    # ------------------------------------------------------------------ checks
    def check(self):
        """Raise SimulationDiverged (step, clump, last finite values) if the state is not finite
        or, with max_speed set, if an active clump moves faster than max_speed (an unstable
        explicit step blows energy up long before it overflows to inf)."""
        self.solver.check_finite(self.state, self.step_count, self._last_good, self.clump_order)
        s = self.state
        if self.max_speed is not None:
            act = s.clump_active.numpy() == 1
            speed = np.linalg.norm(s.clump_velocity.numpy(), axis=1)
            speed = np.where(act, speed, 0.0)
            worst = int(np.argmax(speed)) if len(speed) else 0
            if len(speed) and speed[worst] > self.max_speed:
                last = ""
                if self._last_good is not None:
                    last = (f"; {self._last_good['time']:.6g} s earlier it moved at "
                            f"{float(np.linalg.norm(self._last_good['clump_velocity'][worst])):.3g} m/s")
                raise SimulationDiverged(
                    f"clump {self.clump_order[worst]} moves at {speed[worst]:.3g} m/s at step {self.step_count} "
                    f"(t = {s.time:.6g} s), above max_speed = {self.max_speed:.3g} m/s{last}: the "
                    f"explicit step is unstable (dt = {self.dt:.3g} s); lower the time-step "
                    f"fraction (scale.dt_fraction), e.g. multi-sphere clumps pressed face to "
                    f"face act as several springs in parallel")
        # copies: on the CPU .numpy() is a view of a ping-pong buffer the next steps overwrite
        self._last_good = {"clump_position": s.clump_position.numpy().copy(),
                           "clump_velocity": s.clump_velocity.numpy().copy(),
                           "clump_angular_velocity": s.clump_angular_velocity.numpy().copy(),
                           "time": s.time}

    def kinetic_energy(self) -> float:
        """Translational + rotational kinetic energy of the active clumps [J] (float64 on host)."""
        h = self.host
        s = self.state
        act = s.clump_active.numpy() == 1
        v = s.clump_velocity.numpy().astype(np.float64)[act]
        w = s.clump_angular_velocity.numpy().astype(np.float64)[act]
        q = s.clump_orientation.numpy().astype(np.float64)[act]
        from warpdem.engine.rotations import quat_to_matrix

        r = quat_to_matrix(q)
        wb = np.einsum("nji,nj->ni", r, w)  # body-frame angular velocity
        m = h["clump_mass"][act]
        inertia = h["clump_inertia"][act]
        return float(0.5 * (m * (v * v).sum(1)).sum() + 0.5 * (inertia * wb * wb).sum())

    # ------------------------------------------------------------- checkpoints
    def save_checkpoint(self, path: str | os.PathLike | None = None) -> Path:
        """Write state and contact history atomically (npz) so a killed run can resume."""
        path = Path(path) if path else self.output_dir / "checkpoint.npz"
        c = self.contacts
        arrays = {k: v for k, v in self.state.numpy().items()}
        arrays.update(time=np.array(self.state.time), step=np.array(self.step_count),
                      nb_count=c.neighbour_count.numpy(), nb_index=c.neighbour_index.numpy(),
                      shear=c.shear.numpy(), roll=c.roll.numpy(), wall_shear=c.wall_shear.numpy(),
                      wall_roll=c.wall_roll.numpy(), ref=c.reference_position.numpy(),
                      clump_contacts=c.clump_contact_count.numpy(), clump_order=self.clump_order,
                      sorted_at=np.array(-1 if self._sorted_at is None else self._sorted_at),
                      roll_history=np.array(ROLL_HISTORY),
                      meta=np.array(json.dumps({**self.checkpoint_meta, "wall_time_s": self.wall_time})),
                      frames=np.array(json.dumps(self._frames_record())))
        with atomic_open(path, "wb") as fh:
            np.savez(fh, **arrays)
        return path

    def _frames_record(self) -> dict:
        if self._writer is not None:
            return self._writer.frames_record()
        if self._frames_before is not None and self._frames_before[2] is not None:
            return dict(self._frames_before[2])   # resumed, not yet copied: the same frames
        return {"n_frames": 0, "last_time": None, "digest": 0}

    def _frames_source(self, results: Path, upto: int, record: dict | None) -> Path | None:
        """The results file holding the checkpoint's frames (count, last time and checksum
        digest as recorded), set aside as results.interrupted.h5; None when there are none to
        keep. Raises CheckpointFramesMismatch if no file beside the checkpoint holds them."""
        from warpdem.io.hdf5 import ResultsReader, frames_digest

        aside = results.with_name("results.interrupted.h5")
        # an earlier resume killed while copying left its source aside: that one first
        candidates = [p for p in (aside, results) if p.exists()]
        if record is not None and record["n_frames"] == 0:
            return None
        reasons = []
        for cand in candidates:
            try:
                with ResultsReader(cand) as r:
                    k = int(np.searchsorted(r.steps, upto, side="right"))
                    if k and not np.all(np.diff(r.steps[:k]) > 0):
                        reasons.append(f"{cand.name}: steps not increasing")
                        continue
                    if record is not None:
                        last = float(r.times[k - 1]) if k else None
                        digest = frames_digest(r.stored_checksums()[:k]) if r.has_checksums else None
                        if k != record["n_frames"] or last != record["last_time"] or (
                                digest is not None and digest != record["digest"]):
                            reasons.append(f"{cand.name}: {k} frames up to step {upto} ending at t = {last} s, "
                                           f"checksum digest {digest}; the checkpoint records "
                                           f"{record['n_frames']} ending at t = {record['last_time']} s, "
                                           f"digest {record['digest']}")
                            continue
            except (ConfigError, OSError) as e:
                reasons.append(f"{cand.name}: {e}")
                continue
            if cand != aside:
                os.replace(cand, aside)
            return aside
        if record is None and not candidates:
            return None
        raise CheckpointFramesMismatch(
            f"the checkpoint's run had written {record['n_frames'] if record else 'some'} frames up to "
            f"step {upto}; no results file beside it holds them intact ("
            + ("; ".join(reasons) or "none there") + ")")

    def load_checkpoint(self, path: str | os.PathLike, keep_frames: bool = True) -> dict:
        """Restore state and contact history saved by save_checkpoint; returns its
        checkpoint_meta. With keep_frames (and output on), the frames an earlier run left in
        results.h5 up to the checkpoint's step are carried into the new results file (the file
        is set aside as results.interrupted.h5 until then, and verified against what the
        checkpoint recorded of them first: count, last time, checksums; if no file holds them
        intact, CheckpointFramesMismatch is raised before anything is restored); the later ones
        are recomputed."""
        z = np.load(path)
        saved_roll = str(z["roll_history"]) if "roll_history" in z else None
        if saved_roll != ROLL_HISTORY and (np.any(z["roll"]) or np.any(z["wall_roll"])):
            # a type C history saved as an accumulated rotation (earlier warpdem) read as a torque
            # would set every rolling spring to a wrong torque
            raise ConfigError(f"checkpoint {path}: its rolling contact history is "
                              f"{saved_roll or 'an accumulated rotation [rad]'}, this warpdem keeps "
                              f"{ROLL_HISTORY}: it cannot resume this run (start it again)")
        results = self.output_dir / "results.h5" if self.output_dir is not None else None
        source = None
        if keep_frames and results is not None and self._writer is None:
            record = json.loads(str(z["frames"])) if "frames" in z else None
            source = self._frames_source(results, int(z["step"]), record)
            if source is not None:
                self._frames_before = (source, int(z["step"]), record)
        s = self.state
        if "clump_order" in z:   # bring the storage to the saved order first (then the arrays fit)
            saved = z["clump_order"].astype(np.int64)
            order = self._user_clumps()[saved]
            if not np.array_equal(order, np.arange(len(order))):
                self.reorder_storage(order)
            sorted_at = int(z["sorted_at"])
            self._sorted_at = None if sorted_at < 0 else sorted_at
        for name in ("clump_position", "clump_orientation", "clump_velocity", "clump_angular_velocity",
                     "clump_active", "sphere_position"):
            getattr(s, name).assign(z[name])
        s.time = float(z["time"])
        self.step_count = int(z["step"])
        c = self.contacts
        c.neighbour_count.assign(z["nb_count"])
        c.neighbour_index.assign(z["nb_index"])
        c.shear.assign(z["shear"])
        c.roll.assign(z["roll"])
        c.wall_shear.assign(z["wall_shear"])
        c.wall_roll.assign(z["wall_roll"])
        c.reference_position.assign(z["ref"])
        if "clump_contacts" in z:  # the rolling guard's contact counts of the last step
            c.clump_contact_count.assign(z["clump_contacts"])
        self.solver.contacts_restored(c)
        meta = json.loads(str(z["meta"])) if "meta" in z else {}
        self.wall_time = float(meta.pop("wall_time_s", 0.0))
        self.checkpoint_meta = dict(meta)
        return dict(meta)

    # --------------------------------------------------------------------- run
    def step(self, n: int = 1):
        done = 0
        while done < n:
            si = self.sort_interval
            if si and self.step_count % si == 0 and self._sorted_at != self.step_count:
                self.sort_storage()
            # up to the next health check, in as few launches as the solver can (step_many)
            k = min(n - done, self.check_interval - self.step_count % self.check_interval)
            if si:
                k = min(k, si - self.step_count % si)
            k = self.solver.step_many(self.state, self._next, None, self.contacts, self.dt, k)
            if k % 2 == 1:
                self.state, self._next = self._next, self.state
            self.step_count += k
            done += k
            if self.step_count % self.check_interval == 0:
                self.check()

    def run(self, duration: float, *, frame_interval: float | None = None,
            stop_when: Callable[["Simulation"], bool] | None = None, check_every: float | None = None,
            observables: Callable[["Simulation"], dict] | None = None, desc: str = "run",
            on_step_block: Callable[["Simulation"], None] | None = None,
            steps: int | None = None) -> float:
        """Advance by up to `duration` [s] (or exactly `steps` steps, e.g. what is left of a
        phase resumed from a checkpoint). Frames every `frame_interval` [s] (if output is on);
        `stop_when(sim)` is evaluated every `check_every` [s] (default: frame interval or 1 % of the
        duration) and ends the run early when true. Returns the simulated time advanced."""
        if duration < 0:
            raise ConfigError(f"duration = {duration!r} must be >= 0")
        n_total = int(round(duration / self.dt)) if steps is None else int(steps)
        block_t = check_every or frame_interval or max(duration / 100.0, self.dt)
        block = max(1, int(round(block_t / self.dt)))
        frame_every = max(1, int(round(frame_interval / self.dt))) if frame_interval else None
        bar = None
        if self.progress:
            from tqdm import tqdm

            # simulated time on the bar (the ETA follows it), solver steps per second beside it
            bar = tqdm(total=round(n_total * self.dt, 9), desc=desc, unit="sim-s", leave=False,
                       mininterval=1.0, bar_format="{desc}: {percentage:3.0f}%|{bar}| "
                       "{n:.4f}/{total:.4f} s simulated [{elapsed}<{remaining}{postfix}]")
        t_start = self.state.time
        done = 0
        wall0 = bar_t0 = _time.perf_counter()
        try:
            if frame_every and self.step_count == 0:
                self.write_frame(observables(self) if observables else None)
            while done < n_total:
                n = min(block, n_total - done)
                if frame_every:
                    n = min(n, frame_every - (self.step_count % frame_every))
                if self.viewer is not None:
                    n = self.viewer.steps_allowed(n)
                self.step(n)
                done += n
                if bar is not None:
                    bar.update(n * self.dt)
                    el = _time.perf_counter() - bar_t0
                    bar.set_postfix_str(f"{done / max(el, 1e-9):.0f} steps/s", refresh=False)
                if frame_every and self.step_count % frame_every == 0:
                    self.write_frame(observables(self) if observables else None)
                if self.viewer is not None:
                    self.viewer.update(self)
                if on_step_block is not None:
                    on_step_block(self)
                if (self.checkpoint_interval_s is not None and self.output_dir is not None
                        and _time.monotonic() - self._last_checkpoint > self.checkpoint_interval_s):
                    self.wall_time += _time.perf_counter() - wall0  # saved with the checkpoint
                    wall0 = _time.perf_counter()
                    self.save_checkpoint()
                    self._last_checkpoint = _time.monotonic()
                if stop_when is not None and stop_when(self):
                    break
        finally:
            if bar is not None:
                bar.close()
            self.wall_time += _time.perf_counter() - wall0
        self.check()
        return self.state.time - t_start
