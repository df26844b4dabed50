# @package _global_
# A cheap known objective for the calibration chain: an analytic "angle of repose" of the study's
# four significant factors (x3 stem-stem static friction, x5 stem-steel static friction,
# x8 stem-stem rolling friction, x9 stem-leaf rolling friction) plus seeded Gaussian noise.
# The parameter tree mirrors the real app's `material.*` / `interaction.*` layout.
seed: 0
noise_sd: 0.4          # [deg] sd of the noise added to the angle
sleep_s: 0.0           # [s] pretend work per job (tests use it to kill a sweep half way)
run_log: null          # append one line per job to this file (tests use it to see what ran)
fail_if_exists: null   # raise in the job while this file exists (tests: failed points)
material:
  stem: {density: 998.91, poisson_ratio: 0.28, shear_modulus: 6.0e6}
  leaf: {density: 885.36, poisson_ratio: 0.35, shear_modulus: 2.53e8}
  steel: {density: 7850.0, poisson_ratio: 0.30, shear_modulus: 7.0e10}
interaction:
  stem_stem: {restitution: 0.32, static_friction: 0.45, rolling_friction: 0.175}
  stem_leaf: {restitution: 0.28, static_friction: 0.50, rolling_friction: 0.15}
  stem_steel: {restitution: 0.44, static_friction: 0.55, rolling_friction: 0.15}
  leaf_leaf: {restitution: 0.30, static_friction: 0.55, rolling_friction: 0.15}
  leaf_steel: {restitution: 0.30, static_friction: 0.50, rolling_friction: 0.15}
hydra:
  run:
    dir: outputs/toy_objective/${now:%Y-%m-%d_%H-%M-%S-%f}
  sweep:
    dir: multirun/toy_objective/${now:%Y-%m-%d_%H-%M-%S-%f}
  job:
    chdir: false
