# The Slurm path without Slurm: submitit's local executor runs the same pickled jobs as
# processes on this machine (hydra/launcher=submitit_local), array_parallelism at a time.
name: submitit_local
array_parallelism: 2
settings:
  array_parallelism: ${launcher.array_parallelism}
overrides: []
