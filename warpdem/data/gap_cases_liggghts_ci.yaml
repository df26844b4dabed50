# A cross-code twin study at scale=ci: the truth is run by LIGGGHTS 3.8 (truth: {kind: liggghts},
# warpdem.gap.liggghts_truth) from the same configs, and warpdem diagnoses it. The cylinder lift of
# 5 mm spheres (one sphere type: LIGGGHTS-PUBLIC has no clumps), a counted sample of 900 spheres in
# three tubes (50, 65 and 80 mm; the 80 mm tube held out), lifted at 0.05 m/s. Base parameters:
# the sphere-sphere rolling and sliding friction. Candidates LIGGGHTS has natively: SJKR cohesion,
# a size distribution, the rolling model (type C = epsd; strength 1 only, LIGGGHTS has no blend).
# Run:  warpdem gap validate --cases warpdem/data/gap_cases_liggghts_ci.yaml --out outputs/gap_lg --jobs 2
# The test suite runs its cohesion case, cut down (tests/test_gap_liggghts_truth.py); the full
# cross-code study: gap_cases_liggghts.yaml.
format: warpdem-gap-cases
version: 1
simulator:
  kind: hydra
  scale: ci
  overrides: ["experiment.particles=[sphere]"]
  # cohesion capped as LIGGGHTS caps it (cap_force net: friction and rolling on abs(F_rep - kA))
  effect_settings: {cohesion: {pairs: "[stem_stem,stem_steel]", cap_force: net}}
truth: {kind: liggghts}
parameters:
  - {name: mu_r, path: interaction.stem_stem.rolling_friction, step: 0.03, low: 0.0, high: 0.8}
  - {name: mu_s, path: interaction.stem_stem.static_friction, step: 0.05, low: 0.1, high: 1.2}
effects:
  - {name: cohesion, typical: 2.0e+4, low: 0.0, high: 1.0e+6}
  - {name: polydispersity, typical: 0.15, low: 0.0, high: 0.5}
  - {name: rolling_type, typical: 1.0, low: 0.0, high: 1.0}
seeds: [1, 2]
truth_replicates: 2
gn_steps: 3
design:
  - {experiment: cylinder_lift, condition: {diameter: 0.05, particle_count: 900}, observables: [angle_of_repose, pile_height], cv_percent: 4.0, n_repeats: 5}
  - {experiment: cylinder_lift, condition: {diameter: 0.065, particle_count: 900}, observables: [angle_of_repose, pile_height], cv_percent: 4.0, n_repeats: 5}
  - {experiment: cylinder_lift, condition: {diameter: 0.08, particle_count: 900}, observables: [angle_of_repose, pile_height], cv_percent: 4.0, n_repeats: 5, heldout: true}
cases:
  - {name: null_case, effect: none, seed: 1}
  - {name: cohesion, effect: cohesion, strength: 4.0e+4, seed: 2}
