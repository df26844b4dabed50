"""The study's calibration chain, stage after stage, each stage a multirun of the chosen Hydra
app through the `doe` sweeper (any app that follows warpdem.calibrate.protocol).

1 screening    Plackett-Burman (20 runs + centre) on all factors; significant factors from p < alpha
2 ascent       equal increments along the significant factors (others at mid level); pick the step
               with the smallest relative error to the target
3 box-behnken  around that step, neighbouring steps as low/high, `center` centre points
4 model        full quadratic + ANOVA; optimise to the target (nearest the centre, with spread)
5 verification replicates at the optimum: mean, sd, relative error

Each stage runs in its own subprocess `python -m APP --multirun hydra/sweeper=doe ...`; rerunning
the chain in the same out_dir resumes: complete stages are skipped, an interrupted one runs only
its missing points.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import re
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from warpdem.doe.analysis import quadratic_analysis, screening_analysis
from warpdem.doe.designs import ascent_endpoints, equal_increment_path, make_design, steepest_path
from warpdem.doe.factors import FactorSpace
from warpdem.doe.optimize import optimise_to_target, verification_stats
from warpdem.doe.table import numeric_columns, read_csv_rows, write_text_atomic
from warpdem.errors import ConfigError, bad_value, check_int, check_range
from warpdem.paths import conf_dir
from warpdem.progress import Progress
from warpdem.runlock import run_folder

log = logging.getLogger(__name__)
REPO_CONF = conf_dir()


class ChainError(RuntimeError):
    """A stage could not complete (failed points, no significant factor, ...)."""


BB_MIN_FACTORS = 3  # a Box-Behnken design needs at least three factors
POLL_S = 0.25       # how often the chain counts a running stage's finished points


def check_max_factors(max_factors) -> int | None:
    """max_factors from the config: null, or an integer >= BB_MIN_FACTORS."""
    if max_factors is None:
        return None
    if isinstance(max_factors, bool) or not isinstance(max_factors, int) or max_factors < BB_MIN_FACTORS:
        raise ConfigError(f"max_factors = {max_factors!r}; allowed: null or an integer >= {BB_MIN_FACTORS} "
                          f"(the Box-Behnken stage needs at least {BB_MIN_FACTORS} factors)")
    return max_factors


ASCENT_PATHS = ("study", "steepest")
# hydra/launcher option -> (the module its warpdem launcher plugin needs, the extra that installs it)
LAUNCHER_PLUGINS = {"slurm": ("submitit", "slurm"), "submitit_local": ("submitit", "slurm"),
                    "submitit_debug": ("submitit", "slurm"), "ray_cluster": ("ray", "ray")}
LAUNCHERS = ("local", "basic", "slurm", "submitit_local", "submitit_debug", "ray_cluster")


def check_launcher(launcher) -> dict:
    """The `launcher` section: a known hydra/launcher option whose plugin is installed."""
    import importlib.util

    if not isinstance(launcher, dict):
        raise bad_value("launcher", launcher, "not a launcher choice",
                        "launcher=local|basic|slurm|ray|submitit_local|submitit_debug (conf/calibrate/launcher/)")
    name = launcher.get("name")
    if name not in LAUNCHERS:
        raise bad_value("launcher.name", name, "not a hydra/launcher option", ", ".join(LAUNCHERS))
    if name in LAUNCHER_PLUGINS:
        module, extra = LAUNCHER_PLUGINS[name]
        try:
            found = importlib.util.find_spec(module) is not None
        except (ImportError, ValueError):
            found = False
        if not found:
            raise bad_value("launcher", "ray" if name == "ray_cluster" else name,
                            f"its launcher needs {module}, which is not installed",
                            f"pip install 'warpdem[{extra}]', or launcher=local")
    settings = launcher.get("settings", {})
    if not isinstance(settings, dict):
        raise bad_value("launcher.settings", settings, "not a mapping of hydra.launcher keys",
                        "e.g. {ray: {init: {address: HEAD:6379}}}")
    overrides = launcher.get("overrides", [])
    if not isinstance(overrides, list) or not all(isinstance(o, str) for o in overrides):
        raise bad_value("launcher.overrides", overrides, "not a list of override strings",
                        "e.g. ['hydra.launcher.n_jobs=2']")
    return launcher


def validate_chain_config(c: dict):
    """Every value the chain reads, before any stage is launched (ConfigError naming the key)."""
    check_max_factors(c.get("max_factors"))
    check_range("alpha", c.get("alpha"), 0.0, 1.0, low_open=True, high_open=True)
    target = check_range("target", c.get("target"))
    if target == 0.0:
        raise bad_value("target", c.get("target"), "relative errors to the target divide by it",
                        "a finite non-zero number")
    check_int("seed", c.get("seed", 0), 0, 2 ** 32 // 10000 - 1)
    for section in ("screening", "ascent", "box_behnken", "verification", "app"):
        if not isinstance(c.get(section), dict):
            raise bad_value(section, c.get(section), "not a section", f"the keys of {section} (see conf/calibrate/config.yaml)")
    check_int("screening.runs", c["screening"].get("runs"), 4, None)
    check_int("screening.center", c["screening"].get("center", 0), 0, None)
    check_int("ascent.steps", c["ascent"].get("steps"), 1, None)
    if c["ascent"].get("path") not in ASCENT_PATHS:
        raise bad_value("ascent.path", c["ascent"].get("path"), "not an ascent path", ", ".join(ASCENT_PATHS))
    check_range("ascent.step", c["ascent"].get("step", 0.5), 0.0, None, low_open=True)
    check_int("box_behnken.center", c["box_behnken"].get("center"), 0, None)
    check_int("verification.replicates", c["verification"].get("replicates"), 1, None)
    if c.get("max_batch_size") is not None:
        check_int("max_batch_size", c["max_batch_size"], 1, None)
    check_launcher(c.get("launcher"))
    app_overrides = c["app"].get("overrides", [])
    if not isinstance(app_overrides, list) or not all(isinstance(o, str) for o in app_overrides):
        raise bad_value("app.overrides", app_overrides, "not a list of override strings",
                        "e.g. ['scale=bench', 'device=cuda']")
    for key in ("response", "factors_file"):
        if not isinstance(c["app"].get(key), str) or not c["app"][key]:
            raise bad_value(f"app.{key}", c["app"].get(key), "missing", "a name (see conf/calibrate/app/)")
    ff = Path(c["app"]["factors_file"])
    if not (ff if ff.is_absolute() else REPO_CONF / ff).is_file():
        raise bad_value("app.factors_file", c["app"]["factors_file"], "no such file",
                        "a factors YAML, absolute or relative to conf/ (e.g. doe/sweet_potato_14.yaml)")


def select_factors(scr, names, max_factors=None) -> list[str]:
    """The significant factors of a screening, in factor order, capped at max_factors.
    Raises ChainError right after screening, before any ascent run is spent, when fewer than
    BB_MIN_FACTORS are significant; the message names the p-values and the alpha that would
    keep BB_MIN_FACTORS factors, so the user can decide whether that is defensible."""
    cap = check_max_factors(max_factors)
    sig = list(scr.significant)[:cap] if cap else list(scr.significant)
    if len(sig) < BB_MIN_FACTORS:
        ranked = ", ".join(f"{n} p={scr.pvalues[n]:.3g}" for n in scr.ranking[:6])
        third = sorted(scr.pvalues.values())[BB_MIN_FACTORS - 1] if len(scr.pvalues) >= BB_MIN_FACTORS else None
        hint = (f"; alpha > {third:.3g} would keep {BB_MIN_FACTORS} (rerun with the same out_dir and "
                f"alpha=<value> to reuse the screening runs)") if third is not None and third < 1 else ""
        raise ChainError(f"screening found {len(sig)} factor(s) with p < {scr.alpha} ({', '.join(sig) or 'none'}); "
                         f"the Box-Behnken stage needs at least {BB_MIN_FACTORS}. Ranking: {ranked}{hint}")
    return [n for n in names if n in sig]  # keep the factor order


def _quote(v: str) -> str:
    return v if re.fullmatch(r"[A-Za-z0-9_/.\-+:]+", v) else "'" + v.replace("'", "\\'") + "'"


def _override_value(v) -> str:
    """A config value as a Hydra override value (strings always quoted: "123" stays a string)."""
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, (list, tuple)):
        return "[" + ",".join(_override_value(x) for x in v) + "]"
    return "'" + str(v).replace("\\", "\\\\").replace("'", "\\'") + "'"


def launcher_settings(settings: dict | None, prefix: str = "hydra.launcher") -> list[str]:
    """conf/calibrate/launcher/*.yaml `settings` ({ray: {init: {address: X}}}) as overrides
    (hydra.launcher.ray.init.address='X')."""
    out = []
    for k, v in (settings or {}).items():
        out += launcher_settings(v, f"{prefix}.{k}") if isinstance(v, dict) else [f"{prefix}.{k}={_override_value(v)}"]
    return out


@dataclass
class Stage:
    name: str
    dir: Path
    factors: FactorSpace
    coded: np.ndarray     # (n, k) coded points in `factors`
    y: np.ndarray         # (n,) response
    rows: list[dict]
    seconds: float
    launched: bool


class Chain:
    def __init__(self, cfg: dict, out_dir: str | os.PathLike, progress: Progress | None = None):
        self.cfg = cfg
        validate_chain_config(cfg)  # fail before any run, not after screening
        self.out = Path(out_dir)
        self.out.mkdir(parents=True, exist_ok=True)
        self.app = cfg["app"]
        self.target = float(cfg["target"])
        self.response = self.app["response"]
        self.timings: dict[str, float] = {}
        self._child: subprocess.Popen | None = None
        self.space = FactorSpace.from_config(self._factor_items())
        self.omitted = self._omitted_factors()
        if self.omitted:
            self.space = FactorSpace(tuple(f for f in self.space if f.name not in self.omitted))
        self.simulated_model: dict | None = None
        self.progress = progress or Progress(0, label="calibrate")
        self._done_before = 0    # points of the stages before the running one

    def _factor_items(self) -> list:
        """The factors file's `factors` list (read strictly: a YAML error or a wrong shape names
        the file, line and column)."""
        from warpdem.yamlfile import load_yaml_file

        path = self._factors_path()
        doc = load_yaml_file(path, what="factors file")
        if not isinstance(doc, dict) or not isinstance(doc.get("factors"), list) or not doc["factors"]:
            raise ConfigError(f"app.factors_file = {str(path)!r}: expected a mapping with a non-empty list "
                              "`factors: [{name, path, low, high}, ...]`")
        return doc["factors"]

    def _factors_path(self) -> Path:
        ff = Path(self.app["factors_file"])
        if not ff.is_absolute():
            ff = REPO_CONF / ff
        if not ff.is_file():
            raise ConfigError(f"app.factors_file = {self.app['factors_file']!r}: {ff} does not exist")
        return ff

    def _omitted_factors(self) -> list[str]:
        """app.omit_factors: names of factors_file's factors this app does not vary."""
        omit = self.app.get("omit_factors") or []
        names = self.space.names
        if not isinstance(omit, list) or not all(isinstance(n, str) for n in omit):
            raise ConfigError(f"app.omit_factors = {omit!r}; allowed: a list of factor names of "
                              f"{self.app['factors_file']} ({', '.join(names)})")
        unknown = [n for n in omit if n not in names]
        if unknown:
            raise ConfigError(f"app.omit_factors = {omit!r}: {unknown} are not factors of "
                              f"{self.app['factors_file']}; allowed: {', '.join(names)}")
        if len(omit) >= len(names):
            raise ConfigError(f"app.omit_factors = {omit!r} leaves no factor to screen")
        return list(omit)

    def note(self, text: str):
        self.progress.stream.write(f"[calibrate] note: {text}\n")
        self.progress.stream.flush()

    def check_model(self, app_cfg: dict | None = None):
        """Before any run: the model the app simulates, and the refusal of a factor that cannot
        act in it (warpdem.calibrate.model.check_factors). app_cfg: the app's resolved config
        (default: composed by the app)."""
        from warpdem.calibrate.model import check_factors, compose_app_config

        if app_cfg is None:
            app_cfg = compose_app_config(self.app, self.cfg.get("app_cwd"))
        full = FactorSpace.from_config(self._factor_items())
        model, notes = check_factors(full, self.omitted, app_cfg, REPO_CONF)
        for text in notes:
            self.note(text)
        self.simulated_model = model
        return model

    def planned_points(self, n_significant: int | None = None) -> tuple[int, bool]:
        """Simulations of the whole chain and whether that is an estimate: the Box-Behnken
        stage's size depends on how many factors the screening keeps (estimated with the
        fewest it continues with, BB_MIN_FACTORS, until it is known)."""
        c = self.cfg
        k = len(self.space)
        n_pb = make_design({"type": "plackett-burman", "runs": c["screening"]["runs"],
                            "center": c["screening"]["center"]}, k).shape[0]
        k_bb = n_significant if n_significant is not None else min(k, BB_MIN_FACTORS)
        n_bb = make_design({"type": "box-behnken", "center": c["box_behnken"]["center"]},
                           max(k_bb, BB_MIN_FACTORS)).shape[0]
        estimated = n_significant is None and k > BB_MIN_FACTORS
        return (n_pb + int(c["ascent"]["steps"]) + n_bb + int(c["verification"]["replicates"]),
                estimated)

    # -- running one stage ------------------------------------------------------------------
    def _command(self, stage_dir: Path, spec_path: Path) -> list[str]:
        app = self.app
        cmd = list(app.get("command") or [sys.executable, "-m", app["module"]])
        launcher = self.cfg["launcher"]
        # --multirun first: argparse wants all overrides in one run of positionals
        return cmd + ["--multirun"] + [str(o) for o in app.get("overrides", [])] + [
            "hydra/sweeper=doe", f"hydra/launcher={launcher['name']}", *launcher_settings(launcher.get("settings")),
            *[str(o) for o in launcher.get("overrides", [])],
            f"hydra.sweep.dir={_quote(str(stage_dir))}", f"hydra.sweeper.spec={_quote(str(spec_path))}"]

    def run_stage(self, name: str, factors: FactorSpace, design: dict, fixed: dict, base_seed: int) -> Stage:
        stage_dir = self.out / name
        stage_dir.mkdir(parents=True, exist_ok=True)
        spec = {"stage": name, "factors": factors.as_list(), "design": design, "fixed": fixed,
                "response": self.response, "seed_path": self.app.get("seed_path"),
                "base_seed": int(base_seed), "fail_on_error": True,
                "max_batch_size": self.cfg.get("max_batch_size")}
        text = yaml.safe_dump(spec, sort_keys=False)
        digest = hashlib.sha256(text.encode()).hexdigest()[:16]
        spec_path = stage_dir / "stage_spec.yaml"
        summary_path = stage_dir / "stage_summary.json"
        t0 = time.perf_counter()
        launched = False
        done = False
        if summary_path.is_file() and spec_path.is_file() and spec_path.read_text() == text:
            s = json.loads(summary_path.read_text())
            done = s.get("n_failed", 1) == 0 and s.get("n_ok") == s.get("n_points")
        n_points = make_design(design, len(factors)).shape[0]
        self.progress.set_stage(name)
        if not done:
            write_text_atomic(spec_path, text)
            cmd = self._command(stage_dir, spec_path)
            with open(stage_dir / "sweep.log", "a") as logf:
                # the full command line goes to the stage's log, not the console
                logf.write(f"$ {' '.join(cmd)}\n")
                logf.flush()
                t_launch = time.time()
                base = (self.progress.failed, self.progress.reused)
                self.progress.started()
                self._child = subprocess.Popen(cmd, stdout=logf, stderr=subprocess.STDOUT,
                                               cwd=self.cfg.get("app_cwd") or None)
                while True:
                    try:
                        rc = self._child.wait(timeout=POLL_S)
                        break
                    except subprocess.TimeoutExpired:
                        self._show_stage(stage_dir, n_points, t_launch, base)
                self._child = None
            launched = True
            if rc != 0:
                detail = ""
                if summary_path.is_file():
                    s = json.loads(summary_path.read_text())
                    detail = "; ".join(f"run {f['run']}: {f['error']}" for f in s.get("failed", []))
                if not detail:  # failed before any point ran: the stage's own last words
                    lines = [ln for ln in (stage_dir / "sweep.log").read_text(errors="replace").splitlines() if ln.strip()]
                    detail = (lines[-1].strip() + "; ") if lines else ""
                    detail += "see " + str(stage_dir / "sweep.log")
                self._show_stage(stage_dir, n_points, t_launch, base)
                raise ChainError(f"stage {name} failed (exit {rc}); {detail}")
            self._show_stage(stage_dir, n_points, t_launch, base)
        else:
            self.progress.update(done=self._done_before + n_points, reused=self.progress.reused + n_points)
        self._done_before += n_points
        rows = read_csv_rows(stage_dir / "doe_table.csv")
        rows.sort(key=lambda r: int(r["run"]))
        cols = numeric_columns(rows, factors.names + [self.response], path=f"{name}/doe_table.csv")
        seconds = time.perf_counter() - t0
        self.timings[name] = seconds
        write_text_atomic(stage_dir / "digest", digest)
        return Stage(name, stage_dir, factors, np.column_stack([cols[n] for n in factors.names]),
                     cols[self.response], rows, seconds, launched)

    def _show_stage(self, stage_dir: Path, n_points: int, t_launch: float, base: tuple[int, int]):
        """Count the running stage's points from its folder: a point is done when its job wrote
        result.json (reused when that file predates this launch) or the stage table lists it as
        failed (the table is rewritten after every launcher batch). base: the failed and reused
        counts of the stages before."""
        reused = 0
        finished = set()
        for run in range(n_points):
            rf = stage_dir / f"point_{run:03d}" / "result.json"
            try:
                mtime = rf.stat().st_mtime
            except OSError:
                continue
            finished.add(run)
            reused += mtime < t_launch
        failed = 0
        table = stage_dir / "doe_table.csv"
        try:
            if table.stat().st_mtime >= t_launch:
                failed = sum(1 for r in read_csv_rows(table)
                             if r.get("status") != "ok" and r.get("run", "").isdigit() and int(r["run"]) not in finished)
        except (OSError, ValueError):
            failed = 0  # the table is being replaced: the next poll reads it
        done = min(len(finished) + failed, n_points)
        self.progress.update(done=self._done_before + done, failed=base[0] + failed, reused=base[1] + reused)

    def terminate(self):
        if self._child is not None and self._child.poll() is None:
            self._child.terminate()

    # -- the chain ----------------------------------------------------------------------------
    def run(self) -> dict:
        """All stages, one chain at a time in out_dir (its stages resume, see the module); the
        progress line is closed however the chain ends."""
        with run_folder(self.out, what="calibration chain", finished_marker=None):
            try:
                return self._run()
            finally:
                self.progress.close()

    def _run(self) -> dict:
        c, sp = self.cfg, self.space
        seed = int(c.get("seed", 0))
        alpha = float(c["alpha"])
        t_start = time.perf_counter()
        mids = {f.path: float(v) for f, v in zip(sp, sp.mid)}
        if self.simulated_model is None:
            self.check_model()
        self.progress.set_total(*self.planned_points())

        # 1 screening
        pb = self.run_stage("01_screening", sp, {"type": "plackett-burman", "runs": c["screening"]["runs"],
                                                  "center": c["screening"]["center"]}, {}, seed * 10000)
        scr = screening_analysis(pb.coded, pb.y, sp.names, alpha=alpha)
        sig = select_factors(scr, sp.names, c.get("max_factors"))
        self.progress.set_total(*self.planned_points(len(sig)))
        sub = sp.subset(sig)
        held = {f.path: mids[f.path] for f in sp if f.name not in sig}

        # 2 ascent
        n_steps = int(c["ascent"]["steps"])
        effects = np.array([scr.effects[n] for n in sig])
        direction = 1 if self.target >= scr.fit.coef[0] else -1
        if c["ascent"]["path"] == "study":
            start, end = ascent_endpoints(effects, sub.low, sub.high, direction)
            path_real = equal_increment_path(start, end, n_steps)
        elif c["ascent"]["path"] == "steepest":
            path_real = sub.to_real(steepest_path(effects / 2, n_steps, float(c["ascent"]["step"]), direction,
                                                  include_origin=True))
        else:
            raise ConfigError(f"ascent.path = {c['ascent']['path']!r}; allowed: study, steepest")
        asc = self.run_stage("02_ascent", sub, {"type": "points", "coded": sub.to_coded(path_real).tolist()},
                             held, seed * 10000 + 1000)
        rel = np.abs(asc.y - self.target) / abs(self.target)
        best = int(np.argmin(rel))
        inc = (path_real[-1] - path_real[0]) / (n_steps - 1)
        lo_step = path_real[best - 1] if best > 0 else path_real[best] - inc
        hi_step = path_real[best + 1] if best < n_steps - 1 else path_real[best] + inc
        bb_low, bb_high = np.minimum(lo_step, hi_step), np.maximum(lo_step, hi_step)
        bb_space = FactorSpace(tuple(f.with_levels(a, b) for f, a, b in zip(sub, bb_low, bb_high)))

        # 3 Box-Behnken
        bb = self.run_stage("03_box_behnken", bb_space, {"type": "box-behnken", "center": c["box_behnken"]["center"]},
                            held, seed * 10000 + 2000)
        model = quadratic_analysis(bb.coded, bb.y, sig)
        opt = optimise_to_target(model.predict, sig, self.target, seed=seed)
        opt_real = bb_space.to_real(opt.point)[0]

        # 4 verification
        ver = self.run_stage("04_verification", bb_space,
                             {"type": "points", "coded": [opt.point.tolist()],
                              "replicates": int(c["verification"]["replicates"])}, held, seed * 10000 + 3000)
        vstats = verification_stats(ver.y, self.target)
        self.progress.set_stage("done")
        total = time.perf_counter() - t_start
        self.timings["total"] = total
        return {
            "target": self.target, "response": self.response, "alpha": alpha,
            "stages": {"screening": pb, "ascent": asc, "box_behnken": bb, "verification": ver},
            "screening": scr, "significant": sig, "held": held, "ascent_path": path_real,
            "ascent_rel_error": rel, "ascent_best_step": best + 1, "bb_space": bb_space, "model": model,
            "optimum": opt, "optimum_real": dict(zip(sub.paths, map(float, opt_real))),
            "optimum_by_name": dict(zip(sig, map(float, opt_real))),
            "verification": vstats, "timings": dict(self.timings), "space": sp,
            "simulated_model": self.simulated_model, "omitted_factors": list(self.omitted),
        }


def install_sigterm(chain: Chain):
    """On SIGTERM stop the running stage's subprocess too, then exit (the rerun resumes)."""
    def handler(signum, frame):
        chain.terminate()
        raise SystemExit(128 + signum)
    signal.signal(signal.SIGTERM, handler)
