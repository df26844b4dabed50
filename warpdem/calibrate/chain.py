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
from warpdem.doe.designs import ascent_endpoints, equal_increment_path, steepest_path
from warpdem.doe.factors import FactorSpace
from warpdem.doe.optimize import optimise_to_target, verification_stats
from warpdem.doe.table import numeric_columns, read_csv_rows, write_text_atomic
from warpdem.errors import ConfigError, check_range

log = logging.getLogger(__name__)
REPO_CONF = Path(__file__).resolve().parents[2] / "conf"


class ChainError(RuntimeError):
    """A stage could not complete (failed points, no significant factor, ...)."""


BB_MIN_FACTORS = 3  # a Box-Behnken design needs at least three factors


def check_max_factors(max_factors) -> int | None:
    """max_factors from the config: null, or an integer >= BB_MIN_FACTORS."""
    if max_factors is None:
        return None
    if isinstance(max_factors, bool) or not isinstance(max_factors, int) or max_factors < BB_MIN_FACTORS:
        raise ConfigError(f"max_factors = {max_factors!r}; allowed: null or an integer >= {BB_MIN_FACTORS} "
                          f"(the Box-Behnken stage needs at least {BB_MIN_FACTORS} factors)")
    return max_factors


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
    def __init__(self, cfg: dict, out_dir: str | os.PathLike):
        self.cfg = cfg
        check_max_factors(cfg.get("max_factors"))  # fail before any run, not after screening
        check_range("alpha", cfg["alpha"], 0.0, 1.0, low_open=True, high_open=True)
        self.out = Path(out_dir)
        self.out.mkdir(parents=True, exist_ok=True)
        self.app = cfg["app"]
        self.target = float(cfg["target"])
        self.response = self.app["response"]
        self.timings: dict[str, float] = {}
        self._child: subprocess.Popen | None = None
        ff = Path(self.app["factors_file"])
        if not ff.is_absolute():
            ff = REPO_CONF / ff
        if not ff.is_file():
            raise ConfigError(f"app.factors_file = {self.app['factors_file']!r}: {ff} does not exist")
        self.space = FactorSpace.from_config(yaml.safe_load(ff.read_text())["factors"])

    # -- running one stage ------------------------------------------------------------------
    def _command(self, stage_dir: Path, spec_path: Path) -> list[str]:
        app = self.app
        cmd = list(app.get("command") or [sys.executable, "-m", app["module"]])
        launcher = self.cfg["launcher"]
        # --multirun first: argparse wants all overrides in one run of positionals
        return cmd + ["--multirun"] + [str(o) for o in app.get("overrides", [])] + [
            "hydra/sweeper=doe", f"hydra/launcher={launcher['name']}",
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
        if not done:
            write_text_atomic(spec_path, text)
            cmd = self._command(stage_dir, spec_path)
            log.info(f"stage {name}: {' '.join(cmd)}")
            with open(stage_dir / "sweep.log", "a") as logf:
                self._child = subprocess.Popen(cmd, stdout=logf, stderr=subprocess.STDOUT,
                                               cwd=self.cfg.get("app_cwd") or None)
                rc = self._child.wait()
                self._child = None
            launched = True
            if rc != 0:
                detail = ""
                if summary_path.is_file():
                    s = json.loads(summary_path.read_text())
                    detail = "; ".join(f"run {f['run']}: {f['error']}" for f in s.get("failed", []))
                raise ChainError(f"stage {name} failed (exit {rc}); {detail or 'see ' + str(stage_dir / 'sweep.log')}")
        rows = read_csv_rows(stage_dir / "doe_table.csv")
        rows.sort(key=lambda r: int(r["run"]))
        cols = numeric_columns(rows, factors.names + [self.response], path=f"{name}/doe_table.csv")
        seconds = time.perf_counter() - t0
        self.timings[name] = seconds
        (stage_dir / "digest").write_text(digest)
        return Stage(name, stage_dir, factors, np.column_stack([cols[n] for n in factors.names]),
                     cols[self.response], rows, seconds, launched)

    def terminate(self):
        if self._child is not None and self._child.poll() is None:
            self._child.terminate()

    # -- the chain ----------------------------------------------------------------------------
    def run(self) -> dict:
        c, sp = self.cfg, self.space
        seed = int(c.get("seed", 0))
        alpha = float(c["alpha"])
        t_start = time.perf_counter()
        mids = {f.path: float(v) for f, v in zip(sp, sp.mid)}

        # 1 screening
        pb = self.run_stage("01_screening", sp, {"type": "plackett-burman", "runs": c["screening"]["runs"],
                                                  "center": c["screening"]["center"]}, {}, seed * 10000)
        scr = screening_analysis(pb.coded, pb.y, sp.names, alpha=alpha)
        sig = select_factors(scr, sp.names, c.get("max_factors"))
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
        }


def install_sigterm(chain: Chain):
    """On SIGTERM stop the running stage's subprocess too, then exit (the rerun resumes)."""
    def handler(signum, frame):
        chain.terminate()
        raise SystemExit(128 + signum)
    signal.signal(signal.SIGTERM, handler)
