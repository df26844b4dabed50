"""Simulators the diagnosis calls: the real one (warpdem's experiments through the Hydra config,
conditions as config overrides) and a pure-NumPy toy with a known answer (for fast tests).

Interface: `simulate(experiment, condition, theta, strengths, seed) -> {observable: value}` where
condition is a measurement record's condition dict, theta {parameter name: value}, strengths
{effect name: strength}; value is a float or, for a profile, (coordinate (k,), value (k,)).
"""

from __future__ import annotations

import hashlib
import math
import os
import re
import time
from pathlib import Path

import numpy as np

from warpdem.diskcache import ignore_entry, read_sealed, seal
from warpdem.errors import ConfigError
from warpdem.experiments.conditions import check_identifier, condition_settings
from warpdem.measure.pile import PROFILE_OBSERVABLES
from warpdem.run_info import code_fingerprint
from warpdem.safeconfig import (build_experiment, canonical_override, check_config_path, check_targets,
                                format_value, parse_value)

#: the experiments the simulator can run; their condition keys, units, ranges and the config
#: values they set are declared once, in warpdem.experiments.conditions.SCHEMAS
SIMULATED_EXPERIMENTS = ("inclined_plate", "incline_sliding", "cylinder_lift")


def _nanmean(a) -> float:
    a = np.asarray(a, float)
    a = a[np.isfinite(a)]
    return float(a.mean()) if a.size else float("nan")


def extract_observables(experiment: str, observables: dict, details: dict) -> dict:
    """Map an experiment's result to the measurement-record observables (warpdem.measure.records)."""
    o, d = observables, details
    if experiment == "inclined_plate":
        th = d.get("throws", {})
        keep1 = np.asarray(th.get("in_band_1", []), bool)
        keep2 = np.asarray(th.get("in_band_2", []), bool)
        s1, s2 = np.asarray(th.get("s1", []), float), np.asarray(th.get("s2", []), float)
        # the signed reading equals the measured one where that is defined, and stays continuous
        # (negative) where the simulated rebound is too weak for the study's formula
        signed = o.get("restitution_signed")
        return {"restitution": o.get("restitution_measured") if signed is None else signed,
                "landing_distance_s1": _nanmean(s1[keep1]) if keep1.size else float("nan"),
                "landing_distance_s2": _nanmean(s2[keep2]) if keep2.size else float("nan")}
    if experiment == "incline_sliding":
        return {"friction": o.get("friction_measured"), "slide_onset_angle": o.get("friction_angle")}
    if experiment == "cylinder_lift":
        out = {k: o.get(k) for k in ("angle_of_repose", "pile_height", "base_radius", "bulk_density",
                                      "time_to_rest", *PROFILE_OBSERVABLES)}
        toe = [v for k, v in o.items() if k.startswith("toe_fraction_") and "leaf" in k]
        core = [v for k, v in o.items() if k.startswith("core_fraction_") and "leaf" in k]
        out["toe_leaf_fraction"] = float(np.nansum(toe)) if toe else float("nan")
        out["core_leaf_fraction"] = float(np.nansum(core)) if core else float("nan")
        prof = d.get("height_profile")
        if prof:
            out["height_profile"] = (np.asarray(prof["r"], float), np.asarray(prof["h"], float))
        return out
    raise ConfigError(f"experiment = {experiment!r} has no observable mapping; allowed: "
                      f"{sorted(SIMULATED_EXPERIMENTS)}")


_OBSERVABLE_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,127}$")


def _observables_from_doc(doc):
    """A cache file's observables {name: float | (coordinate (k,), value (k,))}, or a string
    saying why its content is not that shape."""
    scalars, profiles = doc["scalars"], doc["profiles"]
    if not isinstance(scalars, dict) or not isinstance(profiles, dict):
        return "scalars and profiles must be mappings"
    out = {}
    for k, v in scalars.items():
        if not isinstance(k, str) or not _OBSERVABLE_NAME.match(k):
            return f"observable name {k!r} is not a plain name"
        if v is None:
            out[k] = float("nan")
        elif isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            return f"scalars.{k} = {v!r} is not a finite number or null"
        else:
            out[k] = float(v)
    for k, v in profiles.items():
        if not isinstance(k, str) or not _OBSERVABLE_NAME.match(k) or k in out:
            return f"profile name {k!r} is not a plain name of its own"
        if not isinstance(v, list) or len(v) != 2 or not all(isinstance(a, list) for a in v):
            return f"profiles.{k} must be [coordinates, values]"
        c, y = v
        if len(c) != len(y) or not c:
            return f"profiles.{k} has {len(c)} coordinates and {len(y)} values"
        if not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in c + y):
            return f"profiles.{k} holds something other than numbers"
        c, y = np.asarray(c, float), np.asarray(y, float)
        if not np.all(np.isfinite(c)):
            return f"profiles.{k} has a non-finite coordinate"
        out[k] = (c, y)
    return out


def _exit_with_parent(parent_pid: int, every_s: float = 1.0):
    """Worker-process initializer: stop when the process that started the pool is gone (killed,
    so that it could not shut the pool down), rather than run its queue for no one."""
    import threading

    def watch():
        while os.getppid() == parent_pid:
            time.sleep(every_s)
        os._exit(1)

    threading.Thread(target=watch, daemon=True, name="exit-with-parent").start()


def _compute_timed(sim, request):
    """Worker-process entry: one uncached simulation and its wall time."""
    t0 = time.perf_counter()
    out = sim.compute(*request)
    return out, time.perf_counter() - t0


class CachedSimulator:
    """Caching and process-parallel prefetch shared by the simulators.

    A subclass defines `key(request)` (what makes two simulations the same) and
    `compute(experiment, condition, theta, strengths, seed)` (one simulation, deterministic for
    its arguments). `simulate` serves a repeated point from the cache; `prefetch(requests)` runs
    the points not yet cached in `jobs` worker processes (spawned, so each has its own Warp
    runtime) and caches them, so the sequential code that follows only reads the cache. Results
    do not depend on `jobs`: each simulation is the same deterministic run wherever it executes.
    """

    def __init__(self, jobs: int = 1, log=None):
        self.jobs = int(check_jobs(jobs))
        self.cache: dict = {}
        self.cache_dir: Path | None = None
        self.reused = 0          # simulations read back from cache_dir instead of run
        self.runs = 0
        self.wall_time = 0.0     # summed over simulations (with jobs > 1 more than the elapsed time)
        self.wall_by_experiment: dict[str, list] = {}   # {experiment: [runs, seconds]} of this process
        self.log = log or (lambda msg: None)
        self.progress = None     # a warpdem.progress.Progress counting the simulations (attach_progress)
        self._pool = None

    def __getstate__(self):
        # what a worker needs: the configuration, not the cache, the pool or the log callback
        state = dict(self.__dict__)
        state.update(cache={}, _pool=None, log=None, cache_dir=None, progress=None)
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self.log = lambda msg: None

    def key(self, experiment, condition, theta, strengths, seed):
        raise NotImplementedError

    def attach_progress(self, progress):
        """Count every simulation on `progress` (run, read back, failed); its line replaces the
        per-simulation log lines."""
        self.progress = progress

    def _count(self, failed: int = 0, reused: int = 0):
        if self.progress is not None:
            self.progress.advance(failed=failed, reused=reused)

    def _starting(self):
        if self.progress is not None:
            self.progress.started()

    def compute(self, experiment, condition, theta, strengths, seed) -> dict:
        raise NotImplementedError

    def use_disk_cache(self, directory):
        """Keep every simulation's observables in `directory` as well (one JSON file each,
        written atomically), so a diagnosis or validation run again into the same directory,
        after an interruption say, reuses them instead of simulating again: only results made
        by the same source and configs (code_fingerprint)."""
        self.cache_dir = Path(directory)
        self.cache_dir.mkdir(parents=True, exist_ok=True)
        self._code = code_fingerprint()   # a result is reused only by the code that made it

    def _disk_path(self, key) -> Path:
        return self.cache_dir / (hashlib.sha256(repr(key).encode()).hexdigest()[:24] + ".json")

    def _from_disk(self, key) -> bool:
        """Load key's observables from cache_dir into the cache; False when not there or not
        usable. A file whose checksum, fingerprint or shape is wrong is reported (a warning
        naming it) and ignored, so the point is simulated again and the file replaced."""
        if self.cache_dir is None:
            return False
        path = self._disk_path(key)
        if not path.exists():
            return False
        doc = read_sealed(path)
        if doc is None:
            return False
        if set(doc) != {"key", "code", "scalars", "profiles"}:
            ignore_entry(path, f"fields {sorted(doc)}; expected ['code', 'key', 'profiles', 'scalars']")
            return False
        if doc["key"] != repr(key):
            ignore_entry(path, "it holds another simulation (its key differs)")
            return False
        if doc["code"] != self._code:
            return False   # made by other code: not an error, just not reusable
        out = _observables_from_doc(doc)
        if isinstance(out, str):
            ignore_entry(path, out)
            return False
        self.cache[key] = out
        self.reused += 1
        self._count(reused=1)
        return True

    def _to_disk(self, key, out):
        if self.cache_dir is None:
            return
        from warpdem.fileio import atomic_write_json

        scalars, profiles = {}, {}
        for k, v in out.items():
            if isinstance(v, tuple):
                profiles[k] = [np.asarray(v[0], float).tolist(), np.asarray(v[1], float).tolist()]
            else:
                scalars[k] = None if v is None or not math.isfinite(float(v)) else float(v)
        atomic_write_json(self._disk_path(key), seal({"key": repr(key), "code": self._code, "scalars": scalars,
                                                      "profiles": profiles}))

    def _store(self, request, key, out, dt):
        self.runs += 1
        self.wall_time += dt
        tally = self.wall_by_experiment.setdefault(request[0], [0, 0.0])
        tally[0] += 1
        tally[1] += dt
        self.cache[key] = out
        self._to_disk(key, out)
        if self.progress is not None:
            self._count()
            return
        experiment, condition, theta, strengths, seed = request
        self.log(f"    sim {experiment} {condition} theta={theta} effects={strengths} seed={seed}: {dt:.1f} s")

    def simulate(self, experiment, condition, theta, strengths, seed) -> dict:
        request = (experiment, dict(condition), theta, strengths, seed)
        key = self.key(*request)
        if key not in self.cache and not self._from_disk(key):
            self._starting()
            try:
                out, dt = _compute_timed(self, request)
            except Exception:
                self._count(failed=1)
                raise
            self._store(request, key, out, dt)
        return self.cache[key]

    def pending(self, requests) -> dict:
        """{key: request} of the distinct requests neither cached nor on disk, in their order."""
        todo = {}
        for req in requests:
            req = (req[0], dict(req[1]), req[2], req[3], req[4])
            k = self.key(*req)
            if k not in self.cache and k not in todo and not self._from_disk(k):
                todo[k] = req
        return todo

    def time_to_run(self, requests) -> tuple[int, float | None]:
        """(how many of requests are still to simulate, the wall time they would take at this
        process' mean time per run of each experiment, shared among the jobs); the time is None
        while one of their experiments has not run here yet."""
        todo = self.pending(requests).values()
        total = 0.0
        for req in todo:
            runs, seconds = self.wall_by_experiment.get(req[0], (0, 0.0))
            if not runs:
                return len(todo), None
            total += seconds / runs
        return len(todo), total / self.jobs

    def prefetch(self, requests):
        """Simulate the distinct uncached requests (experiment, condition, theta, strengths, seed)
        in parallel when jobs > 1; with jobs = 1 nothing happens here (simulate does the work)."""
        if self.jobs <= 1:
            return
        todo = self.pending(requests)
        if len(todo) < 2:
            return
        if self._pool is None:
            import multiprocessing as mp
            from concurrent.futures import ProcessPoolExecutor

            self._pool = ProcessPoolExecutor(max_workers=self.jobs, mp_context=mp.get_context("spawn"),
                                             initializer=_exit_with_parent, initargs=(os.getpid(),))
        self._starting()
        futures = [(k, req, self._pool.submit(_compute_timed, self, req)) for k, req in todo.items()]
        for k, req, fut in futures:          # stored in request order, whatever finishes first
            try:
                out, dt = fut.result()
            except Exception:
                self._count(failed=1)
                raise
            self._store(req, k, out, dt)

    def close(self):
        """Stop the workers. Queued simulations are cancelled (after a failed one, the error
        reaches the user without waiting for the rest of the queue); running ones finish."""
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


def check_jobs(jobs) -> int:
    cpus = os.cpu_count() or 1
    if not isinstance(jobs, int) or isinstance(jobs, bool) or not 1 <= jobs <= 4 * cpus:
        raise ConfigError(f"jobs = {jobs!r}: worker processes for the simulations; allowed: an integer "
                          f"in [1, {4 * cpus}] (this machine has {cpus} CPUs)")
    return jobs


class HydraSimulator(CachedSimulator):
    """Runs warpdem experiments (warpdem.app) at a scale.

    parameters: {name: config path} of the base parameters theta; overrides: extra Hydra overrides
    for every run (a shared `experiment.KEY=...` only where the experiment's config has KEY: see
    shared_overrides); experiment_overrides: {experiment: [overrides]}, after the shared ones;
    effect_settings: {effect:
    {key: value}} extra settings of an effect when it is switched on; jobs: worker processes for
    prefetched points. Results are cached in memory by their full override list, so a repeated
    point is never re-simulated.

    Everything here may come from a data file (a cases or base file, a measurements file), so it
    is data, never code: each override is parsed by warpdem.safeconfig's grammar and written out
    again from checked numbers and names; a record's condition is checked against the
    experiment's schema (warpdem.experiments.conditions) and only its checked numbers and names
    reach the config; the composed config may name only warpdem's own classes; the experiment
    is built from plain values, not by a recursive instantiate.
    """

    def __init__(self, scale: str = "ci", parameters: dict | None = None, overrides=(),
                 experiment_overrides: dict | None = None, effect_settings: dict | None = None,
                 log=None, jobs: int = 1):
        super().__init__(jobs=jobs, log=log)
        self.scale = check_identifier("simulator.scale", scale)
        params = parameters or {}
        if not isinstance(params, dict):
            raise ConfigError(f"parameters = {params!r}: expected {{name: config path}}")
        self.parameters = {check_identifier("parameters[].name", name): check_config_path(f"parameters.{name}.path", path)
                           for name, path in params.items()}
        if isinstance(overrides, str) or not isinstance(overrides, (list, tuple)):
            raise ConfigError(f"simulator.overrides = {overrides!r}: expected a list of key=value")
        self.overrides = [canonical_override(f"simulator.overrides[{j}]", o) for j, o in enumerate(overrides)]
        self._experiment_keys: dict[str, set] = {}
        exp_ov = experiment_overrides or {}
        if not isinstance(exp_ov, dict):
            raise ConfigError(f"simulator.experiment_overrides = {exp_ov!r}: expected {{experiment: [key=value]}}")
        self.experiment_overrides = {}
        for exp, ovs in exp_ov.items():
            if exp not in SIMULATED_EXPERIMENTS:
                raise ConfigError(f"simulator.experiment_overrides.{exp}: allowed experiments: "
                                  f"{list(SIMULATED_EXPERIMENTS)}")
            if isinstance(ovs, str) or not isinstance(ovs, (list, tuple)):
                raise ConfigError(f"simulator.experiment_overrides.{exp} = {ovs!r}: expected a list of key=value")
            self.experiment_overrides[exp] = [canonical_override(f"simulator.experiment_overrides.{exp}[{j}]", o)
                                              for j, o in enumerate(ovs)]
        settings = effect_settings or {}
        if not isinstance(settings, dict):
            raise ConfigError(f"simulator.effect_settings = {settings!r}: expected {{effect: {{key: value}}}}")
        self.effect_settings = {}
        for name, kv in settings.items():
            check_identifier("simulator.effect_settings key", name)
            if not isinstance(kv, dict):
                raise ConfigError(f"simulator.effect_settings.{name} = {kv!r}: expected {{key: value}}")
            self.effect_settings[name] = {
                check_identifier(f"simulator.effect_settings.{name} key", k):
                    format_value(parse_value(f"simulator.effect_settings.{name}.{k}", v)) for k, v in kv.items()}

    def condition_overrides(self, experiment: str, condition: dict) -> list[str]:
        """The overrides a record's condition makes: `path=value` from its checked values only."""
        if experiment not in SIMULATED_EXPERIMENTS:
            raise ConfigError(f"record experiment = {experiment!r} cannot be simulated; allowed: "
                              f"{list(SIMULATED_EXPERIMENTS)}")
        return [f"{path}={'null' if value is None else format_value(value)}"
                for path, value in condition_settings(experiment, condition)]

    def check_condition(self, experiment: str, condition: dict) -> None:
        """ConfigError unless the condition can be simulated (called for every record before
        the first simulation)."""
        self.condition_overrides(experiment, condition)

    def shared_overrides(self, experiment: str) -> list[str]:
        """The shared overrides that apply to an experiment, in their order. A shared
        `experiment.KEY=...` goes only to the experiments whose config has KEY (a throw or a slide
        has one `experiment.particle`, a pile a list, `experiment.particles`), so one file can
        throw and slide stems and pile them; `+experiment.KEY`, which adds a key, goes to all."""
        keys = self._experiment_keys.get(experiment)
        if keys is None:
            from warpdem.paths import conf_dir
            from warpdem.yamlfile import load_yaml_file

            keys = set(load_yaml_file(conf_dir() / "experiment" / f"{experiment}.yaml", what="experiment config") or {})
            self._experiment_keys[experiment] = keys
        out = []
        for o in self.overrides:
            key = o.split("=", 1)[0].lstrip("+~")
            if key.startswith("experiment.") and not o.startswith("+") and key.split(".")[1] not in keys:
                continue
            out.append(o)
        return out

    def overrides_for(self, experiment, condition, theta, strengths, seed) -> list[str]:
        if experiment not in SIMULATED_EXPERIMENTS:
            raise ConfigError(f"record experiment = {experiment!r} cannot be simulated; allowed: "
                              f"{list(SIMULATED_EXPERIMENTS)}")
        ov = [f"experiment={experiment}", f"scale={self.scale}", "progress=false", f"seed={int(seed)}"]
        ov += self.shared_overrides(experiment) + self.experiment_overrides.get(experiment, [])
        ov += self.condition_overrides(experiment, condition)
        for name, value in (theta or {}).items():
            if name not in self.parameters:
                raise ConfigError(f"parameter {name!r} is not one of {sorted(self.parameters)}")
            ov.append(f"{self.parameters[name]}={format_value(float(value))}")
        for name, s in sorted((strengths or {}).items()):
            if s == 0.0:
                continue  # strength 0 is the base model: leave the effect out entirely
            check_identifier("effect name", name)
            ov += [f"+effect@effects.{name}={name}", f"effects.{name}.strength={format_value(float(s))}"]
            for key, value in self.effect_settings.get(name, {}).items():
                ov.append(f"effects.{name}.{key}={value}")
        return ov

    def compose(self, overrides):
        from hydra import compose, initialize_config_dir

        from warpdem.app import CONF_DIR

        with initialize_config_dir(CONF_DIR, version_base="1.3"):
            cfg = compose("config", overrides=list(overrides))
        check_targets(cfg, where="gap simulation config")
        return cfg

    def key(self, experiment, condition, theta, strengths, seed):
        return tuple(self.overrides_for(experiment, condition, theta, strengths, seed))

    def compute(self, experiment, condition, theta, strengths, seed) -> dict:
        from warpdem.app import build_context
        from warpdem.progress import quiet_warp

        quiet_warp()
        cfg = self.compose(self.overrides_for(experiment, condition, theta, strengths, seed))
        ctx = build_context(cfg, None)
        result = build_experiment(cfg.experiment).run(ctx)
        return extract_observables(experiment, result.observables, result.details)

    def used_value(self, path: str, experiment: str = "cylinder_lift"):
        """The value a config path takes in the base configuration (for provenance checks)."""
        from omegaconf import OmegaConf

        check_config_path("parameter path", path)
        # experiment-specific overrides do not apply to another experiment's config
        common = [o for o in self.overrides if not o.lstrip("+~").startswith("experiment.")]
        cfg = self.compose([f"experiment={experiment}", f"scale={self.scale}"] + common)
        return OmegaConf.select(cfg, path)


class ToySimulator(CachedSimulator):
    """A closed-form stand-in with the real simulator's interface, for fast pipeline tests.

    One experiment `inclined_plate`, condition drop_height h [m]; theta: restitution e0 and
    friction mu (the latter inert, like a sphere's sticking impact); effects: velocity_restitution
    (e = e0 - s v^0.4), cohesion (e = e0 - s / v, s in m/s) and rolling_type (no signature).
    Observables: restitution and the landing distance s2 = 2 e sqrt(h0 h2) (h2 = 0.2 m), plus
    seeded noise of sd `noise` on each.
    """

    parameters = {"e": None, "mu": None}

    def __init__(self, theta0=None, noise: float = 0.0, jobs: int = 1):
        super().__init__(jobs=jobs)
        self.theta0 = {"e": 0.44, "mu": 0.55, **(theta0 or {})}
        self.noise = noise

    def used_value(self, path, experiment=None):
        return None

    def key(self, experiment, condition, theta, strengths, seed):
        return (experiment, tuple(sorted(condition.items())), tuple(sorted((theta or {}).items())),
                tuple(sorted((strengths or {}).items())), int(seed))

    def compute(self, experiment, condition, theta, strengths, seed) -> dict:
        if experiment != "inclined_plate":
            raise ConfigError(f"ToySimulator: experiment = {experiment!r}; allowed: inclined_plate")
        th = {**self.theta0, **(theta or {})}
        h = float(condition["drop_height"])
        v = math.sqrt(2 * 9.81 * h)
        e = th["e"]
        for name, s in (strengths or {}).items():
            if name == "velocity_restitution":
                e -= s * v ** 0.4
            elif name == "cohesion":
                e -= s / v
            elif name != "rolling_type":
                raise ConfigError(f"ToySimulator: effect {name!r} unknown")
        rng = np.random.default_rng(int(seed) * 7919 + int(round(h * 1e4)))
        eps = rng.normal(0.0, self.noise, 2)
        return {"restitution": e + eps[0], "landing_distance_s2": 2 * e * math.sqrt(h * 0.2) * (1 + eps[1]),
                "landing_distance_s1": 2 * e * math.sqrt(h * 0.1) * (1 + eps[1])}
