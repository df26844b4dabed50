"""Hydra sweeper plugin: design-of-experiments stages run through any configured launcher.

The statistics and bookkeeping live in warpdem.doe.sweep; this class adapts it to Hydra:
it builds the launcher from `hydra/launcher` (basic, joblib, submitit, ray, ...) and turns
JobReturns into outcomes (a raised exception is a failed point, recorded with its message).
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any, List, Optional, Sequence

from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.plugins import Plugins
from hydra.core.utils import JobStatus
from hydra.plugins.sweeper import Sweeper
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig, OmegaConf

from .config import DoeSweeperConf  # noqa: F401  (registers hydra/sweeper=doe)

log = logging.getLogger(__name__)


class DoeSweeper(Sweeper):
    def __init__(self, **cfg: Any) -> None:
        cfg.pop("_target_", None)
        self.cfg = {k: (OmegaConf.to_container(v, resolve=True) if isinstance(v, DictConfig) or
                        OmegaConf.is_config(v) else v) for k, v in cfg.items()}
        self.config: Optional[DictConfig] = None
        self.launcher = None
        self.hydra_context: Optional[HydraContext] = None

    def setup(self, *, hydra_context: HydraContext, task_function: TaskFunction,
              config: DictConfig) -> None:
        self.config = config
        self.hydra_context = hydra_context
        self.launcher = Plugins.instance().instantiate_launcher(
            hydra_context=hydra_context, task_function=task_function, config=config)

    def _outcomes(self, rets) -> list:
        from warpdem.doe.sweep import Outcome

        out = []
        for r in rets:
            if r.status == JobStatus.COMPLETED:
                rv = r._return_value
                obs = {}
                if isinstance(rv, dict):
                    obs = rv.get("observables", rv) if isinstance(rv.get("observables", rv), dict) else {}
                elif r.working_dir and (Path(r.working_dir) / "result.json").is_file():
                    # apps that return their main observable (a float, as Optuna wants) keep
                    # the full set in result.json (the job protocol)
                    from warpdem.doe.sweep import read_result_file

                    obs = read_result_file(Path(r.working_dir) / "result.json")
                out.append(Outcome("ok", dict(obs), "", str(r.working_dir or ""), "run"))
            else:
                err = r._return_value
                msg = f"{type(err).__name__}: {err}" if isinstance(err, BaseException) else str(err)
                out.append(Outcome("failed", {}, msg, str(r.working_dir or ""), "run"))
        return out

    def _check_cores(self, extra: Sequence[str]) -> None:
        """Local parallel jobs x host threads per job must fit the CPUs: the solver's threads
        spin while they wait for each other (warpdem.engine.native.team), and on shared cores
        they wait for whole time slices."""
        import os

        from warpdem.errors import ConfigError

        n_jobs = OmegaConf.select(self.config, "hydra.launcher.n_jobs", default=None)
        if n_jobs is None:
            return  # a cluster or the basic (one job at a time) launcher
        cpus = os.cpu_count() or 1
        n_jobs = cpus if int(n_jobs) < 0 else int(n_jobs)
        threads = OmegaConf.select(self.config, "device.threads", default=1) or 1
        for o in extra:
            if o.lstrip("+").startswith("device.threads="):
                threads = int(o.split("=", 1)[1])
        if int(threads) > 1 and min(n_jobs, cpus) * int(threads) > cpus:
            raise ConfigError(f"hydra.launcher.n_jobs = {n_jobs} parallel jobs x device.threads = {threads} "
                              f"host threads each need {min(n_jobs, cpus) * int(threads)} CPUs, this machine has "
                              f"{cpus}; allowed: n_jobs x threads <= {cpus} (e.g. device.threads=1)")

    def sweep(self, arguments: List[str]) -> Any:
        from warpdem.doe.sweep import StageSpec, load_spec_file, run_stage
        from warpdem.errors import ConfigError
        from warpdem.run_info import run_metadata
        from warpdem.runlock import run_folder

        assert self.config is not None and self.launcher is not None
        cfg = dict(self.cfg)
        if cfg.get("spec"):
            cfg.update(load_spec_file(cfg["spec"]))
        spec = StageSpec.from_mapping(cfg)
        parsed = OverridesParser.create().parse_overrides(arguments)
        for o in parsed:
            if o.is_sweep_override():
                raise ConfigError(f"override {o.input_line!r} is a sweep; the doe sweeper takes its "
                                  "points from the design (give plain overrides only)")
        extra = [o.input_line for o in parsed]
        self._check_cores(extra)
        sweep_dir = str(self.config.hydra.sweep.dir)

        def launch(jobs: Sequence[Sequence[str]], initial_job_idx: int):
            return self._outcomes(self.launcher.launch([list(j) for j in jobs], initial_job_idx=initial_job_idx))

        # one sweep per folder (run_stage holds the lock too; it is re-entrant in a process)
        with run_folder(sweep_dir, what=f"DOE sweep {spec.stage!r}", finished_marker=None):
            res = run_stage(spec, sweep_dir, launch, extra, metadata=run_metadata(spec.base_seed))
        log.info(f"DOE stage {spec.stage!r}: table {res.table_path} ({res.n_run_now} run now, "
                 f"{res.n_reused} reused, {len(res.failed)} failed)")
        if res.failed and spec.fail_on_error:
            raise RuntimeError(f"DOE stage {spec.stage!r}: {len(res.failed)} point(s) failed; see "
                               f"{res.table_path}: " + "; ".join(f"run {p.run}: {o.error}" for p, o in res.failed))
        return res
