# The Slurm path in one process: submitit's debug executor runs each job in the stage's own
# process (hydra/launcher=submitit_debug), one after the other.
name: submitit_debug
settings: {}
overrides: []
