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
progress: true
# where the run writes results.h5, result.json; Hydra's run dir by default
hydra:
  run:
    dir: outputs/${hydra:runtime.choices.experiment}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: outputs/multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra:job.num}
  job:
    chdir: false
