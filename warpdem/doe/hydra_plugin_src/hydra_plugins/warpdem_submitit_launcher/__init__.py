"""Hydra launcher plugins `hydra/launcher=warpdem_submitit_slurm|_local|_debug`: every
job of a sweep a submitit job (a Slurm array task, a local process with the same pickles, or
in-process through submitit's debug executor)."""
