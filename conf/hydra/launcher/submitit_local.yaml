# submitit's local executor: the same pickled jobs as on Slurm, as processes on this machine
# (a dry run of a Slurm sweep without a cluster). array_parallelism: jobs at a time.
defaults:
  - warpdem_submitit_local
  - _self_
timeout_min: 120
array_parallelism: 2
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
