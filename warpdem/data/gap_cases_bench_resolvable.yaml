# A second, declared set of bench twin cases, run after the pre-registered set of
# gap_cases_bench.yaml: that set's strong cases sit at the detection limit (vr_strong's
# unmimicable signature 4.29 sigma against a limit of 4.22, coh_strong 5.26), where a strength is
# known to ~23 % per standard error, so "within +-30 %" is a coin flip there. These cases put the
# two effects the bench experiments can see at about twice their pre-registered strong strength
# (signature ~2x the limit if it grows linearly), each at two seeds the first set did not use.
# Everything else - simulator, parameters, effect ranges, design, seeds, noise seeds - is
# gap_cases_bench.yaml's, unchanged, so the base point's simulations are shared with it.
# The other effects cannot get there inside their physical range on these experiments (rolling
# type 1.36 sigma at its maximum 1.0; leaf curl 0; polydispersity 3.6 at 0.2 with stems too long
# for the plate spacing past 0.25; clump resolution 3.1 at 1.0). Results: docs/gap-validation.md ("Bench twin study").
format: warpdem-gap-cases
version: 1
simulator:
  kind: hydra
  scale: bench
  overrides: [experiment.particle=long_stem, scale.inclined_plate.throws=16]
  experiment_overrides:
    incline_sliding: [experiment.particle=broken_leaf, scale.incline_sliding.orientations=4,
                      scale.incline_sliding.tilt_rate=10.0]
  effect_settings: {cohesion: {pairs: "[stem_steel,stem_stem,stem_leaf,leaf_steel,leaf_leaf]"}}
parameters:
  - {name: e_stem_steel, path: interaction.stem_steel.restitution, step: 0.02, low: 0.05, high: 0.95}
  - {name: e_stem_stem, path: interaction.stem_stem.restitution, step: 0.02, low: 0.05, high: 0.95}
  - {name: e_stem_leaf, path: interaction.stem_leaf.restitution, step: 0.02, low: 0.05, high: 0.95}
  - {name: mu_leaf_steel, path: interaction.leaf_steel.static_friction, step: 0.03, low: 0.05, high: 1.5}
  - {name: mu_leaf_leaf, path: interaction.leaf_leaf.static_friction, step: 0.03, low: 0.05, high: 1.5}
effects:
  - {name: velocity_restitution, typical: 2.0e-5, low: 0.0, high: 1.0e-3}
  - {name: cohesion, typical: 2.0e+4, low: 0.0, high: 1.0e+6}
  - {name: rolling_type, typical: 1.0, low: 0.0, high: 1.0}
  - {name: polydispersity, typical: 0.15, low: 0.0, high: 0.5}
  - {name: leaf_curl, typical: 60.0, low: 0.0, high: 140.0}
  - {name: clump_resolution, typical: 0.5, low: -0.5, high: 2.0}
seeds: [1, 2, 3]
noise_seeds: [4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15]
truth_replicates: 5
gn_steps: 3
# After the verdict (docs/gap-validation.md, "Bench twin study"): a second start of the added
# effect's fit from the base parameters, the fits read and re-fitted at all 15 seeds without
# the control variate, the strength profiled there (2 points each side) and the interval's
# limits refined by simulation. Each is 0/false on the command line to switch it off.
restart_steps: 6
all_seed_steps: 3
profile_points: 2
profile_refine: 2
profile_all_seeds: true
design:
  - {experiment: inclined_plate, condition: {partner: steel, drop_height: 0.05}, observables: [landing_distance_s1, landing_distance_s2], cv_percent: 9.03, n_repeats: 25}
  - {experiment: inclined_plate, condition: {partner: steel, drop_height: 0.2}, observables: [landing_distance_s1, landing_distance_s2], cv_percent: 9.03, n_repeats: 25}
  - {experiment: inclined_plate, condition: {partner: steel, drop_height: 0.5}, observables: [landing_distance_s1, landing_distance_s2], cv_percent: 9.03, n_repeats: 25}
  - {experiment: inclined_plate, condition: {partner: stem, drop_height: 0.2}, observables: [restitution, landing_distance_s2], cv_percent: 6.33, n_repeats: 25}
  - {experiment: inclined_plate, condition: {partner: leaf, drop_height: 0.2}, observables: [restitution, landing_distance_s2], cv_percent: 8.36, n_repeats: 25}
  - {experiment: incline_sliding, condition: {partner: steel}, observables: [friction], cv_percent: 5.0, n_repeats: 10}
  - {experiment: incline_sliding, condition: {partner: leaf}, observables: [friction], cv_percent: 5.0, n_repeats: 10}
  - {experiment: inclined_plate, condition: {partner: steel, drop_height: 0.8}, observables: [landing_distance_s1, landing_distance_s2], cv_percent: 9.03, n_repeats: 25, heldout: true}
  - {experiment: inclined_plate, condition: {partner: stem, drop_height: 0.5}, observables: [restitution, landing_distance_s2], cv_percent: 6.33, n_repeats: 25, heldout: true}
cases:
  - {name: vr_double_a, effect: velocity_restitution, strength: 8.0e-5, seed: 17}
  - {name: coh_double_a, effect: cohesion, strength: 8.0e+4, seed: 19}
  - {name: vr_double_b, effect: velocity_restitution, strength: 8.0e-5, seed: 18}
  - {name: coh_double_b, effect: cohesion, strength: 8.0e+4, seed: 20}
