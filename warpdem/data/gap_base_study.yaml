# Base model for diagnosing the reference study's own measurements:
#   warpdem gap diagnose --measurements warpdem/data/sweet_potato_measurements.yaml \
#       --base warpdem/data/gap_base_study.yaml --out outputs/gap_study [--scale bench]
# The model is the study's calibrated one (interaction=study_optimum: its Table 8 restitutions,
# which are the plate-test readings used directly as inputs, and its calibrated friction), the
# four-type seedling mix in the cylinder lift and long stems thrown onto the inclined plate.
# Base parameters the diagnosis may re-fit (miscalibration): the three stem restitutions the
# plate test reads and the stem-stem static friction that the study calibrated on the angle of
# repose. Everything else is the study's. The measurements hold one condition per experiment, so
# expect effects the base parameters can mimic to come out as not identifiable, with the
# condition that would separate them.
# Noise sets the steps: at scale=ci a stem's plate reading from 50 throws scatters by ~0.03 and
# the angle of repose by ~3 deg between seeds, so the finite-difference steps are large (0.2 in
# e, 0.25 in mu) for the difference to stand above that scatter (a first run with steps of 0.04
# and 16 throws got Jacobians of noise, and its re-calibration went the wrong way).
format: warpdem-gap-cases
version: 1
simulator:
  kind: hydra
  scale: ci
  overrides: [interaction=study_optimum, scale.inclined_plate.throws=50]
  effect_settings: {cohesion: {pairs: "[stem_steel,stem_stem,stem_leaf,leaf_steel,leaf_leaf]"}}
parameters:
  - {name: e_stem_steel, path: interaction.stem_steel.restitution, step: 0.2, low: 0.05, high: 0.95}
  - {name: e_stem_stem, path: interaction.stem_stem.restitution, step: 0.2, low: 0.05, high: 0.95}
  - {name: e_stem_leaf, path: interaction.stem_leaf.restitution, step: 0.2, low: 0.05, high: 0.95}
  - {name: mu_stem_stem, path: interaction.stem_stem.static_friction, step: 0.25, low: 0.05, high: 1.5}
effects:
  - {name: velocity_restitution, typical: 2.0e-5, low: 0.0, high: 1.0e-3}
  - {name: cohesion, typical: 2.0e+4, low: 0.0, high: 1.0e+6}
  - {name: rolling_type, typical: 1.0, low: 0.0, high: 1.0}
  - {name: polydispersity, typical: 0.15, low: 0.0, high: 0.5}
  - {name: leaf_curl, typical: 60.0, low: 0.0, high: 140.0}
  - {name: clump_resolution, typical: 0.5, low: -0.5, high: 2.0}
seeds: [1, 2, 3]
# the simulation sd from 11 seeds at the base point (3 seeds misjudged the bench's by up to 9x)
noise_seeds: [4, 5, 6, 7, 8, 9, 10, 11]
gn_steps: 3
gn_trust_radius: 3.0
