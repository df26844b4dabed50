"""Structured config of the Ray launcher, registered as `hydra/launcher=warpdem_ray`."""

from dataclasses import dataclass, field
from typing import Any, Dict

from hydra.core.config_store import ConfigStore


@dataclass
class RayConf:
    # keyword arguments of ray.init: address (auto: the cluster this machine belongs to, started
    # with `ray start`; HOST:6379 a head node; ray://HOST:10001 through Ray Client; null or local:
    # a private single-machine instance), runtime_env, namespace, ...
    init: Dict[str, Any] = field(default_factory=lambda: {"address": "auto"})
    # options of each job's Ray task: num_cpus, num_gpus, memory, resources, max_retries, ...
    remote: Dict[str, Any] = field(default_factory=lambda: {"num_cpus": 1, "num_gpus": 0})


@dataclass
class WarpdemRayLauncherConf:
    _target_: str = "hydra_plugins.warpdem_ray_launcher.ray_launcher.RayLauncher"
    ray: RayConf = field(default_factory=RayConf)
    # refuse, before any job runs, a job that asks for more CPUs, GPUs, memory or custom
    # resources than any one node of the cluster has (Ray would keep it pending for ever);
    # false for an autoscaling cluster that adds such nodes on demand
    check_resources: bool = True


ConfigStore.instance().store(group="hydra/launcher", name="warpdem_ray", node=WarpdemRayLauncherConf,
                             provider="warpdem_ray_launcher")
