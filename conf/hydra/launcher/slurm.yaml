# Slurm through submitit (pip install 'warpdem[slurm]'): the jobs of each launch are one sbatch
# job array. Run from a login node whose file system the compute nodes share; set partition
# (and account) for your cluster, e.g. hydra.launcher.partition=gpu.
defaults:
  - warpdem_submitit_slurm
  - _self_
timeout_min: 120
cpus_per_task: 4
gpus_per_node: 1
tasks_per_node: 1
mem_gb: 16
nodes: 1
partition: null
array_parallelism: 32
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
