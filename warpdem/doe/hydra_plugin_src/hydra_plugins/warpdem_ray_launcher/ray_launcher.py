"""Hydra launcher on Ray's public API (ray.init, ray.remote, ray.get): each job of a sweep is a
Ray task that runs Hydra's run_job in a worker, with the config composed here
(warpdem.doe.remote_job). Ray is imported only when a sweep launches, so Hydra's plugin scan
stays fast where Ray is not installed.
"""

from __future__ import annotations

import logging
from typing import Any, Dict, List, Optional, Sequence

from hydra.core.singleton import Singleton
from hydra.core.utils import JobReturn, configure_log, setup_globals
from hydra.plugins.launcher import Launcher
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig, OmegaConf

from .config import WarpdemRayLauncherConf  # noqa: F401  (registers hydra/launcher=warpdem_ray)

log = logging.getLogger(__name__)

# task option -> the node resource it draws on
_RESOURCE_OF = {"num_cpus": "CPU", "num_gpus": "GPU", "memory": "memory"}


def _plain(v: Any) -> Any:
    return OmegaConf.to_container(v, resolve=True) if OmegaConf.is_config(v) else v


def requested_resources(remote: Dict[str, Any]) -> Dict[str, float]:
    """Ray resource name -> amount one job asks for."""
    req = {res: float(remote[opt]) for opt, res in _RESOURCE_OF.items() if remote.get(opt)}
    for name, amount in (remote.get("resources") or {}).items():
        req[str(name)] = float(amount)
    return req


def unfit_resources(req: Dict[str, float], nodes: List[Dict[str, float]]) -> Optional[str]:
    """None when some node has all of `req`; else which resource no node has enough of."""
    if not nodes:
        return "the cluster has no live node"
    if any(all(n.get(r, 0.0) >= a for r, a in req.items()) for n in nodes):
        return None
    for r, a in req.items():
        have = max(n.get(r, 0.0) for n in nodes)
        if have < a:
            return f"one job asks for {r} = {a:g} but the largest node has {have:g}"
    return "no one node has all of " + ", ".join(f"{r} = {a:g}" for r, a in req.items()) + " that one job asks for"


class RayLauncher(Launcher):
    def __init__(self, ray: Any = None, check_resources: bool = True, **unknown: Any) -> None:
        from warpdem.errors import ConfigError

        if unknown:
            raise ConfigError(f"hydra.launcher: unknown key(s) {sorted(unknown)}; allowed: ray, check_resources")
        ray = _plain(ray) or {}
        self.init_kwargs: Dict[str, Any] = dict(ray.get("init") or {})
        self.remote_options: Dict[str, Any] = dict(ray.get("remote") or {})
        self.check_resources = bool(check_resources)
        self.config: Optional[DictConfig] = None
        self.task_function: Optional[TaskFunction] = None
        self.hydra_context: Optional[HydraContext] = None
        for opt in ("num_cpus", "num_gpus"):
            v = self.remote_options.get(opt)
            if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float)) or v < 0):
                raise ConfigError(f"hydra.launcher.ray.remote.{opt} = {v!r}; allowed: a number >= 0")

    def setup(self, *, hydra_context: HydraContext, task_function: TaskFunction, config: DictConfig) -> None:
        self.config = config
        self.task_function = task_function
        self.hydra_context = hydra_context

    def _connect(self):
        from warpdem.errors import ConfigError

        try:
            import ray
        except ImportError:
            raise ConfigError("hydra/launcher=warpdem_ray needs Ray: pip install 'warpdem[ray]'") from None
        if not ray.is_initialized():
            kwargs = dict(self.init_kwargs)
            kwargs.setdefault("log_to_driver", True)
            try:
                ray.init(**kwargs)
            except ConnectionError as err:
                raise ConfigError(f"hydra.launcher.ray.init.address = {kwargs.get('address')!r}: no Ray cluster "
                                  f"there ({err}); start one with `ray start --head --port 6379` and give "
                                  "HOST:6379, or auto on a node of that cluster") from None
        if self.check_resources:
            req = requested_resources(self.remote_options)
            nodes = [{k: float(v) for k, v in n.get("Resources", {}).items()} for n in ray.nodes() if n.get("Alive")]
            why = unfit_resources(req, nodes)
            if why:
                opts = {o: self.remote_options.get(o) for o in _RESOURCE_OF if o in self.remote_options}
                raise ConfigError(f"hydra.launcher.ray.remote = {opts}: {why}, so no job could start; "
                                  "allowed: at most what one node has (e.g. hydra.launcher.ray.remote.num_gpus=0 "
                                  "on a CPU cluster), or hydra.launcher.check_resources=false on an autoscaling one")
        return ray

    def launch(self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int) -> Sequence[JobReturn]:
        from warpdem.doe.remote_job import compose_jobs, execute_job, failed_return

        assert self.config is not None and self.hydra_context is not None and self.task_function is not None
        setup_globals()
        configure_log(self.config.hydra.hydra_logging, self.config.hydra.verbose)
        ray = self._connect()
        log.info(f"Ray ({ray.get_runtime_context().gcs_address}) is launching {len(job_overrides)} jobs, "
                 f"each with {self.remote_options}")
        configs = compose_jobs(self.hydra_context, self.config, job_overrides, initial_job_idx)
        shared = [ray.put(x) for x in (self.hydra_context, self.task_function, Singleton.get_state())]
        task = ray.remote(execute_job).options(**self.remote_options)
        refs = [task.remote(shared[0], shared[1], cfg, shared[2]) for cfg in configs]
        out: List[JobReturn] = []
        for ref, cfg in zip(refs, configs):
            try:
                out.append(ray.get(ref))
            except ray.exceptions.RayError as err:  # worker or node lost, task cancelled, ...
                log.error(f"job {cfg.hydra.job.num} did not complete on Ray: {err}")
                out.append(failed_return(cfg, err))
        return out
