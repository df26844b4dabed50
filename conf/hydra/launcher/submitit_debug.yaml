# submitit's debug executor: every job in the sweep's own process, one after the other, through
# the same submitit job API as Slurm (breakpoints in the app work; a job that cannot run opens pdb).
defaults:
  - warpdem_submitit_debug
  - _self_
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
