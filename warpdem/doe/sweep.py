"""The DOE sweep engine behind the Hydra sweeper `hydra/sweeper=doe`.

A stage = factor space + design (+ fixed overrides, seed handling). Each design point becomes one
job: a list of Hydra overrides `path=value`. Jobs are handed to a launch function (the Hydra
launcher in the plugin, anything in tests); each job's task writes `result.json`
(`{"observables": {name: value}, ...}`) into its output dir. The stage table (CSV, written
atomically after every batch) has one row per point: run, key, status, error, coded factors,
real factor values (column = config path), the response and every observable.

Resume: a point is keyed by its override values (sorted `path=value` strings, plus the count of
identical earlier points). A point whose key has a result, in the table or in its job folder,
is not run again; failed points are run again when `retry_failed`, and stay in the table with
their error otherwise.
"""

from __future__ import annotations

import json
import logging
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np
import yaml

from warpdem.doe.designs import make_design
from warpdem.doe.factors import FactorSpace, format_value
from warpdem.doe.table import read_csv_rows, write_csv_atomic, write_text_atomic
from warpdem.errors import ConfigError
from warpdem.fileio import move_aside
from warpdem.runlock import run_folder

log = logging.getLogger(__name__)

SPEC_KEYS = ("stage", "factors", "design", "response", "fixed", "seed_path", "base_seed",
             "result_file", "table", "job_subdir", "resume", "retry_failed", "max_batch_size",
             "fail_on_error")


@dataclass
class StageSpec:
    """What one DOE stage runs. `design` is a make_design mapping; `fixed` maps config paths to
    values set in every job; `seed_path` (if set) gets base_seed + run index in each job."""

    factors: FactorSpace
    design: dict
    stage: str = "sweep"
    response: str | None = None
    fixed: dict = field(default_factory=dict)
    seed_path: str | None = None
    base_seed: int = 0
    result_file: str = "result.json"
    table: str = "doe_table.csv"
    job_subdir: str = "point_{run:03d}"
    resume: bool = True
    retry_failed: bool = True
    max_batch_size: int | None = None
    fail_on_error: bool = False

    @classmethod
    def from_mapping(cls, cfg: Mapping[str, Any]) -> "StageSpec":
        cfg = dict(cfg)
        unknown = set(cfg) - set(SPEC_KEYS) - {"spec", "_target_"}
        if unknown:
            raise ConfigError(f"DOE sweeper: unknown keys {sorted(unknown)}; allowed: {list(SPEC_KEYS)}")
        if not cfg.get("factors"):
            raise ConfigError("hydra.sweeper.factors is empty; list the factors {name, path, low, high}")
        if not cfg.get("design") or not cfg["design"].get("type"):
            raise ConfigError("hydra.sweeper.design.type is not set")
        mbs = cfg.get("max_batch_size")
        if mbs is not None and (int(mbs) < 1):
            raise ConfigError(f"hydra.sweeper.max_batch_size = {mbs!r} must be >= 1 or null")
        kw = {k: cfg[k] for k in SPEC_KEYS if k in cfg and cfg[k] is not None}
        kw["factors"] = FactorSpace.from_config(cfg["factors"])
        kw["design"] = dict(cfg["design"])
        kw["fixed"] = dict(cfg.get("fixed") or {})
        _check_spec_data(kw)
        return cls(**kw)


_JOB_SUBDIR = re.compile(r"^[A-Za-z0-9_\-]*\{run(?::0?[1-9]d)?\}[A-Za-z0-9_.\-]*$")


def _check_spec_data(kw: dict) -> None:
    """A spec may come from a file: its overrides must be config paths and plain values (no
    mapping or interpolation Hydra would read as config, so nothing it names is instantiated),
    and the names that become paths must stay inside the sweep folder."""
    from warpdem.fileio import check_path_name
    from warpdem.safeconfig import canonical_override, check_config_path

    for k, v in kw["fixed"].items():
        field_name = f"hydra.sweeper.fixed.{k}"
        if not isinstance(k, str):
            raise ConfigError(f"{field_name}: the key must be a config path")
        canonical_override(field_name, f"{k}=0" if v is None else f"{k}={_fmt(v)}")
    if kw.get("seed_path") is not None:
        check_config_path("hydra.sweeper.seed_path", kw["seed_path"])
    for key in ("table", "result_file"):
        if key in kw:
            check_path_name(f"hydra.sweeper.{key}", kw[key])
    if "job_subdir" in kw and (not isinstance(kw["job_subdir"], str) or not _JOB_SUBDIR.match(kw["job_subdir"])):
        raise ConfigError(f"hydra.sweeper.job_subdir = {kw['job_subdir']!r}; allowed: a folder name of letters, "
                          "digits, '_', '-', '.' holding {run} once (e.g. point_{run:03d})")


def load_spec_file(path) -> dict:
    """A YAML stage spec (any of SPEC_KEYS)."""
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"hydra.sweeper.spec = {str(path)!r} does not exist")
    from warpdem.yamlfile import load_yaml_file

    data = load_yaml_file(p, what="sweep spec") or {}   # file, line and column of a YAML error
    if not isinstance(data, dict):
        raise ConfigError(f"hydra.sweeper.spec = {str(path)!r} must hold a mapping, got {type(data).__name__}")
    return data


@dataclass
class Point:
    run: int
    coded: np.ndarray
    real: np.ndarray
    overrides: list[str]       # task overrides (factor values, fixed values, seed, CLI extras)
    key: str
    seed: int | None


def plan_points(spec: StageSpec, extra_overrides: Sequence[str] = ()) -> list[Point]:
    coded = make_design(spec.design, len(spec.factors))
    # the values jobs actually get are the override strings; keep the table equal to them
    real = np.vectorize(lambda v: float(format_value(v)))(spec.factors.to_real(coded))
    fixed = [f"{k}={_fmt(v)}" for k, v in spec.fixed.items()]
    points, seen = [], {}
    for i in range(coded.shape[0]):
        ov = list(extra_overrides) + fixed + spec.factors.overrides(real[i])
        seed = None
        if spec.seed_path:
            seed = int(spec.base_seed) + i
            ov.append(f"{spec.seed_path}={seed}")
        base = "|".join(sorted(ov))
        n_same = seen.get(base, 0)
        seen[base] = n_same + 1
        points.append(Point(i, coded[i], real[i], ov, f"{base}#{n_same}", seed))
    return points


def _fmt(v) -> str:
    if isinstance(v, bool) or v is None:
        return "null" if v is None else str(v).lower()
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return format_value(v)
    return str(v)


def read_result_file(path: Path) -> dict:
    """Observables from a job's result.json; raises ConfigError naming the file if malformed."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as e:   # ValueError: bad JSON or not UTF-8 text
        raise ConfigError(f"{path}: unreadable result file ({e})") from None
    obs = data.get("observables") if isinstance(data, dict) else None
    if not isinstance(obs, dict):
        raise ConfigError(f"{path}: no 'observables' mapping (job protocol: "
                          "{{\"observables\": {{name: value}}}})")
    return obs


def _task_overrides_of(job_dir: Path) -> list[str] | None:
    f = job_dir / ".hydra" / "overrides.yaml"
    if not f.is_file():
        return None
    try:
        data = yaml.safe_load(f.read_text(encoding="utf-8"))
    except (OSError, ValueError, yaml.YAMLError):   # unreadable: the point is run again
        return None
    return [str(x) for x in data] if isinstance(data, list) else None


@dataclass
class Outcome:
    status: str                 # "ok" or "failed"
    observables: dict = field(default_factory=dict)
    error: str = ""
    job_dir: str = ""
    source: str = ""            # "run", "table" (earlier result) or "job_dir" (harvested)


def _row(spec: StageSpec, p: Point, o: Outcome) -> dict:
    row: dict[str, Any] = {"run": p.run, "status": o.status}
    for f, c, r in zip(spec.factors, p.coded, p.real):
        row[f.name] = float(c)
    for f, r in zip(spec.factors, p.real):
        row[f.path] = float(r)
    if spec.response:
        v = o.observables.get(spec.response)
        row[spec.response] = v if o.status == "ok" else None
    for k, v in sorted(o.observables.items()):
        if k != spec.response and isinstance(v, (int, float, str, bool)):
            row[f"obs.{k}"] = v
    row.update({"seed": p.seed, "error": o.error, "job_dir": o.job_dir, "source": o.source,
                "overrides": " ".join(p.overrides), "key": p.key})
    return row


def _outcome_from_row(r: dict, response: str | None) -> Outcome:
    obs = {}
    if response and r.get(response) not in (None, ""):
        obs[response] = float(r[response])
    for k, v in r.items():
        if k.startswith("obs.") and v not in (None, ""):
            try:
                obs[k[4:]] = float(v)
            except ValueError:
                obs[k[4:]] = v
    return Outcome(r.get("status", "failed"), obs, r.get("error", ""), r.get("job_dir", ""), "table")


def check_response(spec: StageSpec, o: Outcome) -> Outcome:
    """A completed job without a finite response value counts as failed, with the reason."""
    if o.status != "ok" or not spec.response:
        return o
    if spec.response not in o.observables:
        return Outcome("failed", o.observables, f"observable {spec.response!r} missing; job returned "
                       f"{sorted(o.observables)}", o.job_dir, o.source)
    try:
        v = float(o.observables[spec.response])
    except (TypeError, ValueError):
        v = math.nan
    if not math.isfinite(v):
        return Outcome("failed", o.observables, f"observable {spec.response!r} = "
                       f"{o.observables[spec.response]!r} is not a finite number", o.job_dir, o.source)
    return o


LaunchFn = Callable[[list[list[str]], int], list[Outcome]]


@dataclass
class StageResult:
    spec: StageSpec
    points: list[Point]
    outcomes: list[Outcome]
    table_path: Path
    n_run_now: int
    n_reused: int

    @property
    def failed(self) -> list[tuple[Point, Outcome]]:
        return [(p, o) for p, o in zip(self.points, self.outcomes) if o.status != "ok"]

    def response_values(self) -> np.ndarray:
        return np.array([float(o.observables[self.spec.response]) if o.status == "ok" else math.nan
                         for o in self.outcomes])


def run_stage(spec: StageSpec, sweep_dir, launch: LaunchFn, extra_overrides: Sequence[str] = (),
              metadata: dict | None = None) -> StageResult:
    """Plan the points, reuse earlier results, launch the rest in batches, write the table.
    One sweep per folder: a second one into ``sweep_dir`` while this runs is refused
    (warpdem.runlock.FolderLocked) before it writes anything."""
    with run_folder(sweep_dir, what=f"DOE sweep {spec.stage!r}", finished_marker=None):
        return _run_stage(spec, Path(sweep_dir), launch, extra_overrides, metadata)


def _set_aside(job_dir: Path) -> Path:
    """Move a finished job folder that is to be run again out of the way (nothing is lost)."""
    for k in range(1, 1000):
        aside = job_dir.with_name(f"{job_dir.name}.replaced_{k}")
        if not aside.exists():
            move_aside(job_dir, aside)
            return aside
    raise ConfigError(f"{job_dir}: too many earlier copies ({job_dir.name}.replaced_*); remove some")


def _run_stage(spec: StageSpec, sweep_dir: Path, launch: LaunchFn, extra_overrides: Sequence[str],
               metadata: dict | None) -> StageResult:
    points = plan_points(spec, extra_overrides)
    table_path = sweep_dir / spec.table
    outcomes: dict[int, Outcome] = {}
    if spec.resume:
        by_key = {p.key: p for p in points}
        if table_path.is_file():
            for r in read_csv_rows(table_path):
                p = by_key.get(r.get("key", ""))
                if p is not None:
                    o = check_response(spec, _outcome_from_row(r, spec.response))
                    if o.status == "ok" or not spec.retry_failed:
                        outcomes[p.run] = o
        for p in points:  # jobs that finished after the table was last written (e.g. killed sweep)
            if p.run in outcomes and outcomes[p.run].status == "ok":
                continue
            jd = sweep_dir / spec.job_subdir.format(run=p.run)
            rf = jd / spec.result_file
            if rf.is_file() and sorted(_task_overrides_of(jd) or []) == sorted(p.overrides):
                try:
                    o = Outcome("ok", read_result_file(rf), "", str(jd), "job_dir")
                except ConfigError as e:
                    o = Outcome("failed", {}, str(e), str(jd), "job_dir")
                o = check_response(spec, o)
                if o.status == "ok" or not spec.retry_failed:
                    outcomes[p.run] = o
    todo = [p for p in points if p.run not in outcomes]
    n_reused = len(points) - len(todo)
    log.info(f"DOE stage {spec.stage!r}: {len(points)} points, {n_reused} with earlier results, "
             f"{len(todo)} to run")

    def write_table():
        rows = [_row(spec, p, outcomes[p.run]) for p in points if p.run in outcomes]
        write_csv_atomic(table_path, rows)

    batch = spec.max_batch_size or max(len(todo), 1)
    for start in range(0, len(todo), batch):
        chunk = todo[start : start + batch]
        for p in chunk:   # a point run again (a failed response, retry_failed) gets a fresh folder
            jd = sweep_dir / spec.job_subdir.format(run=p.run)
            if (jd / spec.result_file).exists():
                log.info(f"DOE stage {spec.stage!r}: point {p.run} runs again; its earlier folder is "
                         f"kept as {_set_aside(jd)}")
        jobs = [p.overrides + [f"hydra.sweep.subdir={spec.job_subdir.format(run=p.run)}"] for p in chunk]
        results = launch(jobs, chunk[0].run)
        if len(results) != len(chunk):
            raise RuntimeError(f"launcher returned {len(results)} results for {len(chunk)} jobs")
        for p, o in zip(chunk, results):
            jd = sweep_dir / spec.job_subdir.format(run=p.run)
            if o.status == "ok":
                # the result file is the protocol (same for every launcher); the in-process
                # return value is the fallback
                rf = jd / spec.result_file
                if rf.is_file():
                    try:
                        o = Outcome("ok", read_result_file(rf), "", str(jd), "run")
                    except ConfigError as e:
                        o = Outcome("failed", {}, str(e), str(jd), "run")
                elif not o.observables:
                    o = Outcome("failed", {}, f"job wrote no {spec.result_file} and returned no observables",
                                str(jd), "run")
            o.job_dir = str(jd)
            outcomes[p.run] = check_response(spec, o)
        write_table()
    write_table()
    ordered = [outcomes[p.run] for p in points]
    res = StageResult(spec, points, ordered, table_path, len(todo), n_reused)
    summary = {"stage": spec.stage, "n_points": len(points), "n_ok": len(points) - len(res.failed),
               "n_failed": len(res.failed), "n_run_now": len(todo), "n_reused": n_reused,
               "table": str(table_path),
               "failed": [{"run": p.run, "error": o.error, "job_dir": o.job_dir} for p, o in res.failed],
               "provenance": metadata or {}}
    write_text_atomic(sweep_dir / "stage_summary.json", json.dumps(summary, indent=2, default=str))
    for p, o in res.failed:
        log.error(f"DOE stage {spec.stage!r}: point {p.run} failed: {o.error}")
    return res
