# warpdem run configuration: python -m warpdem [group=option ...] [key=value ...]
defaults:
  - material: measured
  - interaction: study_mid
  - shape@shapes.long_stem: long_stem
  - shape@shapes.short_stem: short_stem
  - shape@shapes.broken_leaf: broken_leaf
  - shape@shapes.fine_leaf: fine_leaf
  - shape@shapes.sphere: sphere
  - contact: hertz_mindlin_rolling_a
  - experiment: cylinder_lift
  - scale: ci
  - device: cpu
  - viewer: none
  - _self_

seed: 0
progress: true         # a bar per run, on a terminal only (never in a sweep or a log file)
# a folder that holds a finished run (result.json) is only run into again with overwrite=true
# (run it again from the start) or resume=true (keep it and report its result); an interrupted
# run's folder is continued from its checkpoint (resume=true says so explicitly)
overwrite: false
resume: false
# where the run writes results.h5, result.json; Hydra's run dir by default (microseconds and a
# per-process suffix: two runs started at once never share a folder). One run per folder: the
# run_lock callback holds a lock on the folder while the run (or sweep) writes into it.
hydra:
  run:
    dir: outputs/${hydra:runtime.choices.experiment}/${now:%Y-%m-%d_%H-%M-%S-%f}_${warpdem_run_suffix:}
  sweep:
    dir: outputs/multirun/${now:%Y-%m-%d_%H-%M-%S-%f}_${warpdem_run_suffix:}
    subdir: ${hydra:job.num}
  callbacks:
    run_lock:
      _target_: warpdem.runlock.HydraRunLock
  job:
    chdir: false
