"""Hydra launchers on submitit: Slurm (sbatch job arrays) and local processes (the same pickled
jobs as on Slurm, run on this machine: what the tests use where no Slurm is installed). Each job
runs Hydra's run_job with the config composed here (warpdem.doe.remote_job).
"""

from __future__ import annotations

import logging
import shutil
import time
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence

from hydra.core.singleton import Singleton
from hydra.core.utils import JobReturn, configure_log, setup_globals
from hydra.plugins.launcher import Launcher
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig, OmegaConf

from .config import BaseQueueConf, DebugQueueConf, LocalQueueConf, SlurmQueueConf  # noqa: F401  (registers the configs)

log = logging.getLogger(__name__)

# parameters every submitit executor takes unprefixed; the rest go as <cluster>_<name>
_GENERIC = {"timeout_min", "cpus_per_task", "gpus_per_node", "tasks_per_node", "mem_gb", "nodes", "name",
            "stderr_to_stdout"}
_POLL_S = 0.2


class _SubmititLauncher(Launcher):
    cluster = ""
    conf_class: type = BaseQueueConf

    def __init__(self, **params: Any) -> None:
        from warpdem.errors import ConfigError

        params.pop("_target_", None)
        allowed = set(self.conf_class.__dataclass_fields__) - {"_target_"}
        unknown = sorted(set(params) - allowed)
        if unknown:
            raise ConfigError(f"hydra.launcher: unknown key(s) {unknown}; allowed: {', '.join(sorted(allowed))}")
        self.params = {k: (OmegaConf.to_container(v, resolve=True) if OmegaConf.is_config(v) else v)
                       for k, v in params.items()}
        n = self.params.get("array_parallelism")
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise ConfigError(f"hydra.launcher.array_parallelism = {n!r}; allowed: an integer >= 1")
        self.config: Optional[DictConfig] = None
        self.task_function: Optional[TaskFunction] = None
        self.hydra_context: Optional[HydraContext] = None

    def setup(self, *, hydra_context: HydraContext, task_function: TaskFunction, config: DictConfig) -> None:
        self.config = config
        self.task_function = task_function
        self.hydra_context = hydra_context

    def _executor(self):
        from warpdem.errors import ConfigError

        try:
            import submitit
        except ImportError:
            raise ConfigError(f"hydra/launcher=warpdem_submitit_{self.cluster} needs submitit: "
                              "pip install 'warpdem[slurm]'") from None
        p = dict(self.params)
        folder = str(Path(p.pop("submitit_folder")).absolute())
        init = {}
        if "max_num_timeout" in p:
            init[f"{self.cluster}_max_num_timeout"] = p.pop("max_num_timeout")
        ex = submitit.AutoExecutor(folder=folder, cluster=self.cluster, **init)
        ex.update_parameters(**{(k if k in _GENERIC else f"{self.cluster}_{k}"): v
                                for k, v in p.items() if v is not None and k != "array_parallelism"
                                and not (k == "additional_parameters" and not v)})
        return ex

    def _check_host(self) -> None:
        """Refuse, before any job is composed, a machine this executor cannot submit from."""

    def _run(self, executor, fn, calls: List[tuple]) -> list:
        raise NotImplementedError

    def launch(self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int) -> Sequence[JobReturn]:
        from warpdem.doe.remote_job import compose_jobs, execute_job, failed_return

        assert self.config is not None and self.hydra_context is not None and self.task_function is not None
        setup_globals()
        configure_log(self.config.hydra.hydra_logging, self.config.hydra.verbose)
        self._check_host()
        executor = self._executor()
        log.info(f"submitit ({self.cluster}) is launching {len(job_overrides)} jobs, "
                 f"at most {self.params['array_parallelism']} at a time; folder {executor.folder}")
        configs = compose_jobs(self.hydra_context, self.config, job_overrides, initial_job_idx)
        state = Singleton.get_state()
        jobs = self._run(executor, execute_job,
                         [(self.hydra_context, self.task_function, cfg, state) for cfg in configs])
        out: List[JobReturn] = []
        for job, cfg in zip(jobs, configs):
            try:
                out.append(job.results()[0])
            except Exception as err:  # noqa: BLE001 - timeout, node failure, killed job: a failed point
                log.error(f"job {cfg.hydra.job.num} ({job.job_id}) did not complete: {err}")
                out.append(failed_return(cfg, err))
        return out


class SlurmLauncher(_SubmititLauncher):
    cluster = "slurm"
    conf_class = SlurmQueueConf

    def _check_host(self) -> None:
        from warpdem.errors import ConfigError

        missing = [c for c in ("sbatch", "srun") if shutil.which(c) is None]
        if missing:
            raise ConfigError(f"hydra/launcher=warpdem_submitit_slurm: {' and '.join(missing)} not on PATH (no "
                              "Slurm on this machine); run from a Slurm login node, or use "
                              "hydra/launcher=submitit_local to try the sweep here")

    def _run(self, executor, fn, calls):
        executor.update_parameters(slurm_array_parallelism=self.params["array_parallelism"])
        return executor.map_array(fn, *zip(*calls))


class LocalLauncher(_SubmititLauncher):
    cluster = "local"
    conf_class = LocalQueueConf

    def _run(self, executor, fn, calls):
        # submitit's local executor starts every job at once; keep at most array_parallelism running
        limit = self.params["array_parallelism"]
        jobs, running = [], []
        for args in calls:
            while len(running) >= limit:
                running = [j for j in running if not j.done()]
                if len(running) >= limit:
                    time.sleep(_POLL_S)
            job = executor.submit(fn, *args)
            jobs.append(job)
            running.append(job)
        return jobs


class DebugLauncher(LocalLauncher):
    cluster = "debug"
    conf_class = DebugQueueConf
