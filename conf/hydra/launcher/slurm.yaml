# Slurm via submitit (pip install 'warpdem[slurm]'). Adjust partition/account to your cluster.
defaults:
  - submitit_slurm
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
