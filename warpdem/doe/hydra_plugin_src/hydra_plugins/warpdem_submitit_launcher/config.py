"""Structured configs of the submitit launchers (hydra/launcher=warpdem_submitit_slurm,
warpdem_submitit_local, warpdem_submitit_debug). Field names follow submitit's executor parameters."""

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

from hydra.core.config_store import ConfigStore


@dataclass
class BaseQueueConf:
    # where submitit keeps each job's pickles and logs (%j: the job id)
    submitit_folder: str = "${hydra.sweep.dir}/.submitit/%j"
    timeout_min: int = 60
    cpus_per_task: Optional[int] = None
    gpus_per_node: Optional[int] = None
    tasks_per_node: int = 1
    mem_gb: Optional[int] = None
    nodes: int = 1
    name: str = "${hydra.job.name}"
    # at most this many jobs at a time (Slurm: the array's %N; local: running processes)
    array_parallelism: int = 256
    stderr_to_stdout: bool = False


@dataclass
class SlurmQueueConf(BaseQueueConf):
    _target_: str = "hydra_plugins.warpdem_submitit_launcher.submitit_launcher.SlurmLauncher"
    partition: Optional[str] = None
    qos: Optional[str] = None
    account: Optional[str] = None
    comment: Optional[str] = None
    constraint: Optional[str] = None
    exclude: Optional[str] = None
    gres: Optional[str] = None
    cpus_per_gpu: Optional[int] = None
    gpus_per_task: Optional[int] = None
    mem_per_gpu: Optional[str] = None
    mem_per_cpu: Optional[str] = None
    signal_delay_s: int = 120
    max_num_timeout: int = 0
    # any other sbatch option, e.g. {mail-type: END}
    additional_parameters: Dict[str, Any] = field(default_factory=dict)
    # shell lines run before each job, e.g. ["module load cuda", "source venv/bin/activate"]
    setup: Optional[List[str]] = None


@dataclass
class LocalQueueConf(BaseQueueConf):
    _target_: str = "hydra_plugins.warpdem_submitit_launcher.submitit_launcher.LocalLauncher"
    array_parallelism: int = 2


@dataclass
class DebugQueueConf(BaseQueueConf):
    # submitit's debug executor: each job in the submitting process, one after the other
    # (breakpoints work; a job that cannot run opens pdb)
    _target_: str = "hydra_plugins.warpdem_submitit_launcher.submitit_launcher.DebugLauncher"
    array_parallelism: int = 1


ConfigStore.instance().store(group="hydra/launcher", name="warpdem_submitit_slurm", node=SlurmQueueConf,
                             provider="warpdem_submitit_launcher")
ConfigStore.instance().store(group="hydra/launcher", name="warpdem_submitit_local", node=LocalQueueConf,
                             provider="warpdem_submitit_launcher")
ConfigStore.instance().store(group="hydra/launcher", name="warpdem_submitit_debug", node=DebugQueueConf,
                             provider="warpdem_submitit_launcher")
