# Twin cases for the next-experiment loop at scale=ci (`warpdem gap validate --cases
# warpdem/data/gap_cases_ci_next.yaml --out DIR --jobs 1`): the sphere-on-steel restitution test
# of gap_cases_ci.yaml, but a lab that threw from two heights only (0.1 and 0.2 m; 0.4 m held
# out). With two heights velocity-dependent restitution and cohesion at their weak strengths
# are below the detection limit; the design picks the next drop heights from
# gap_conditions/inclined_plate_sphere_ci.yaml, the truth is thrown there, and the diagnosis
# runs again, up to two added conditions per case. Results: docs/gap-validation.md.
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
  - {experiment: inclined_plate, condition: {partner: steel, drop_height: 0.1}, observables: [restitution, landing_distance_s2], cv_percent: 3.0, n_repeats: 25}
  - {experiment: inclined_plate, condition: {partner: steel, drop_height: 0.2}, observables: [restitution, landing_distance_s2], cv_percent: 3.0, n_repeats: 25}
  - {experiment: inclined_plate, condition: {partner: steel, drop_height: 0.4}, observables: [restitution, landing_distance_s2], cv_percent: 3.0, n_repeats: 25, heldout: true}
next:
  candidates: inclined_plate_sphere_ci
  max_added: 2
cases:
  - {name: vr_weak, effect: velocity_restitution, strength: 1.5e-5, seed: 1}
  - {name: vr_weak_b, effect: velocity_restitution, strength: 1.5e-5, seed: 5}
  - {name: vr_weak_c, effect: velocity_restitution, strength: 1.5e-5, seed: 6}
  - {name: coh_weak, effect: cohesion, strength: 1.5e+4, seed: 2}
  - {name: coh_weak_b, effect: cohesion, strength: 1.5e+4, seed: 7}
  - {name: coh_weak_c, effect: cohesion, strength: 1.5e+4, seed: 8}
  - {name: vr_strong, effect: velocity_restitution, strength: 4.0e-5, seed: 9}
  - {name: coh_strong, effect: cohesion, strength: 4.0e+4, seed: 10}
  - {name: null_case, effect: none, seed: 3}
  - {name: null_b, effect: none, seed: 11}
  - {name: null_c, effect: none, seed: 12}
  - name: vr_one_height
    effect: velocity_restitution
    strength: 3.0e-5
    seed: 4
    expect: not_identifiable
    heldout: [{drop_height: 0.2}, {drop_height: 0.4}]
