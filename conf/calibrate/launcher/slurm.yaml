# Each stage one Slurm job array through submitit (hydra/launcher=slurm; pip install 'warpdem[slurm]').
# From a login node, with out_dir on the file system the compute nodes share:
#   warpdem calibrate launcher=slurm launcher.partition=gpu launcher.account=myproject
name: slurm
partition: null
account: null
timeout_min: 120       # per job
gpus_per_node: 1
array_parallelism: 32  # jobs running at a time
settings:
  partition: ${launcher.partition}
  account: ${launcher.account}
  timeout_min: ${launcher.timeout_min}
  gpus_per_node: ${launcher.gpus_per_node}
  array_parallelism: ${launcher.array_parallelism}
overrides: []          # more hydra.launcher.* overrides, e.g. ["hydra.launcher.setup=[module load cuda]"]
