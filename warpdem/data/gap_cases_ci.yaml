# Twin-experiment cases for `warpdem gap validate` at scale=ci (run inside the test suite,
# tests/test_gap_validate_ci.py). Cheap experiment only: the inclined-plate restitution test with a
# 5 mm sphere (the formula is exact for a sphere, so the simulation is deterministic and fast:
# ~1-2 s per run on one core), 2 throws per condition, at four drop heights; 0.8 m is held out
# (an extrapolation). Base parameter: the sphere-steel restitution. Candidates: velocity-dependent
# restitution, cohesion on the sphere-steel pair, rolling-resistance type (which leaves a sphere's
# bounce alone: it must come out as "no visible signature").
format: warpdem-gap-cases
version: 1
simulator:
  kind: hydra
  scale: ci
  overrides: [experiment.particle=sphere, experiment.pairing=per_throw, scale.inclined_plate.throws=2]
  effect_settings: {cohesion: {pairs: "[stem_steel]"}}
parameters:
  - {name: e_sphere_steel, path: interaction.stem_steel.restitution, step: 0.02, low: 0.05, high: 0.95}
effects:
  - {name: velocity_restitution, typical: 2.0e-5, low: 0.0, high: 1.0e-3}
  - {name: cohesion, typical: 2.0e+4, low: 0.0, high: 1.0e+6}
  - {name: rolling_type, typical: 1.0, low: 0.0, high: 1.0}
seeds: [1, 2]
gn_steps: 3
design:
  - {experiment: inclined_plate, condition: {partner: steel, drop_height: 0.02}, observables: [restitution, landing_distance_s2], cv_percent: 3.0, n_repeats: 25}
  - {experiment: inclined_plate, condition: {partner: steel, drop_height: 0.1}, observables: [restitution, landing_distance_s2], cv_percent: 3.0, n_repeats: 25}
  - {experiment: inclined_plate, condition: {partner: steel, drop_height: 0.4}, observables: [restitution, landing_distance_s2], cv_percent: 3.0, n_repeats: 25}
  - {experiment: inclined_plate, condition: {partner: steel, drop_height: 0.8}, observables: [restitution, landing_distance_s2], cv_percent: 3.0, n_repeats: 25, heldout: true}
cases:
  - {name: velocity_restitution, effect: velocity_restitution, strength: 3.0e-5, seed: 1}
  - {name: cohesion, effect: cohesion, strength: 3.0e+4, seed: 2}
  - {name: null_case, effect: none, seed: 3}
  - name: velocity_restitution_one_height
    effect: velocity_restitution
    strength: 3.0e-5
    seed: 4
    expect: not_identifiable
    heldout: [{drop_height: 0.02}, {drop_height: 0.4}, {drop_height: 0.8}]
