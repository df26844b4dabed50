"""Hydra jobs composed on the submitting machine and run anywhere (a Ray worker, a Slurm node).

The cluster launchers (hydra_plugins.warpdem_ray_launcher, hydra_plugins.warpdem_submitit_launcher)
compose every job's config where the sweep runs, so a worker needs neither the config files nor
the clock: `${now:}` and relative sweep dirs are resolved once, here, and mean the same on every
node (the nodes share the sweep's file system, as Slurm and Ray clusters for batch work do).
A job that cannot even run (worker lost, timeout, unpicklable result) comes back as a FAILED
JobReturn, so the DOE sweeper records that point as failed and keeps the others.
"""

from __future__ import annotations

import logging
import os
import pickle
from pathlib import Path
from typing import Any, List, Sequence

from hydra.core.hydra_config import HydraConfig
from hydra.core.singleton import Singleton
from hydra.core.utils import JobReturn, JobStatus, filter_overrides, run_job, setup_globals
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig, open_dict, read_write

log = logging.getLogger(__name__)


def compose_jobs(hydra_context: HydraContext, config: DictConfig, job_overrides: Sequence[Sequence[str]],
                 initial_job_idx: int) -> List[DictConfig]:
    """One fully composed config per job, its output dir absolute."""
    sweep_dir = Path(str(config.hydra.sweep.dir)).absolute()
    sweep_dir.mkdir(parents=True, exist_ok=True)
    saved = HydraConfig.instance().cfg
    configs = []
    try:
        for i, overrides in enumerate(job_overrides):
            idx = initial_job_idx + i
            cfg = hydra_context.config_loader.load_sweep_config(config, list(overrides))
            with read_write(cfg.hydra.job), read_write(cfg.hydra.sweep), open_dict(cfg.hydra.job):
                cfg.hydra.job.id = f"{cfg.hydra.job.name}_{idx}"
                cfg.hydra.job.num = idx
                HydraConfig.instance().set_config(cfg)  # `${hydra:job.num}` in the subdir
                cfg.hydra.sweep.dir = str(sweep_dir)
                cfg.hydra.sweep.subdir = str(cfg.hydra.sweep.subdir)
            configs.append(cfg)
            log.info(f"\t#{idx} : {' '.join(filter_overrides(list(overrides)))}")
    finally:
        HydraConfig.instance().cfg = saved
    return configs


def failed_return(config: DictConfig, error: BaseException) -> JobReturn:
    """A job that never produced Hydra's own JobReturn (lost worker, timeout, ...)."""
    ret = JobReturn(overrides=list(config.hydra.overrides.task), status=JobStatus.FAILED,
                    working_dir=os.path.join(str(config.hydra.sweep.dir), str(config.hydra.sweep.subdir)))
    ret.return_value = error if isinstance(error, Exception) else RuntimeError(str(error))
    return ret


def _portable(ret: JobReturn) -> JobReturn:
    """The return value (or the job's exception) as something the submitter can unpickle
    without the job's code: otherwise the whole batch would fail for one odd value."""
    try:
        pickle.loads(pickle.dumps(ret._return_value))
    except Exception as err:  # noqa: BLE001 - any value that does not round-trip
        v = ret._return_value
        if isinstance(v, BaseException):
            ret._return_value = RuntimeError(f"{type(v).__name__}: {v}")
        else:
            ret.status = JobStatus.FAILED
            ret._return_value = RuntimeError(f"job returned a value that cannot be sent back "
                                             f"({type(v).__name__}: {err})")
    return ret


def execute_job(hydra_context: HydraContext, task_function: TaskFunction, config: DictConfig,
                singleton_state: Any) -> JobReturn:
    """Run one composed job in this process (a worker), from the submitting directory when this
    node has it (relative paths in the app then mean what they meant at submission)."""
    setup_globals()
    Singleton.set_state(singleton_state)
    HydraConfig.instance().set_config(config)
    old = os.getcwd()
    cwd = str(config.hydra.runtime.cwd)
    moved = os.path.isdir(cwd) and cwd != old
    if moved:
        os.chdir(cwd)
    try:
        return _portable(run_job(hydra_context=hydra_context, task_function=task_function, config=config,
                                 job_dir_key="hydra.sweep.dir", job_subdir_key="hydra.sweep.subdir"))
    finally:
        if moved:
            os.chdir(old)

