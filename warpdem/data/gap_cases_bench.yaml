# Twin-experiment cases for `warpdem gap validate --cases warpdem/data/gap_cases_bench.yaml
# --out DIR --scale bench --jobs 2`: the spec's full set (each effect at two strengths, null cases,
# a case whose effect the base parameters can mimic). Real stems (long_stem clumps, 16 throws, the
# study's group pairing) on three plate materials and five drop heights, plus the incline-sliding
# test of a leaf piece on steel and on leaf (leaf curl and cohesion act there; 4 orientations at
# 10 deg/s: ~8 s a run instead of ~50 s at the bench default, same onset within 0.01 of tan).
# Base parameters: the stem restitutions and the leaf-steel and leaf-leaf static friction.
# Noise: a stem's e from 16 throws has a single-run sd of ~0.1 (20x the lab's sigma of the mean),
# so the diagnosis averages 3 replicates, estimates the simulation sd from those and 12 more
# seeds at the base point (noise_seeds: 14 dof; seeds 1-3 alone put the 0.8 m landing distance's
# sd at a third of what other seeds give), and each truth reading is the mean of 5 truth runs with
# their sampling noise in its stated uncertainty. On steel, where both landing distances are
# recorded, e is left out: the study's e is a function of s1 and s2 (no information they lack)
# and so ill-conditioned at low drops that its replicate means are heavy-tailed (a single-run sd
# of 0.11 at 0.05 m against 0.0006 m for s1; the one null false alarm of the first study was that
# e at 4.98 sigma). Results: docs/gap-validation.md ("Bench twin study").
format: warpdem-gap-cases
version: 1
simulator:
  kind: hydra
  scale: bench
  overrides: [experiment.particle=long_stem, scale.inclined_plate.throws=16]
  experiment_overrides:
    incline_sliding: [experiment.particle=broken_leaf, scale.incline_sliding.orientations=4,
                      scale.incline_sliding.tilt_rate=10.0]
    cylinder_lift: ["experiment.particles=[long_stem]"]    # a pile of stems (next: stem_pile)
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
  - {name: vr_weak, effect: velocity_restitution, strength: 1.5e-5, seed: 1}
  - {name: vr_strong, effect: velocity_restitution, strength: 4.0e-5, seed: 2}
  - {name: coh_weak, effect: cohesion, strength: 1.5e+4, seed: 3}
  - {name: coh_strong, effect: cohesion, strength: 4.0e+4, seed: 4}
  - {name: rolling_half, effect: rolling_type, strength: 0.5, seed: 5}
  - {name: rolling_full, effect: rolling_type, strength: 1.0, seed: 6}
  - {name: poly_weak, effect: polydispersity, strength: 0.1, seed: 7}
  - {name: poly_strong, effect: polydispersity, strength: 0.2, seed: 8}    # 0.25: stems too long for the 0.15 m plate spacing
  - {name: curl_weak, effect: leaf_curl, strength: 40.0, seed: 9}
  - {name: curl_strong, effect: leaf_curl, strength: 100.0, seed: 10}
  # at this scale coarser clumps are the base's: a long stem keeps its 6 spheres (spacing capped at
  # 0.8 d) and a leaf raft its spacing (capped at one diameter), so this truth is the base model
  - {name: res_coarse, effect: clump_resolution, strength: -0.4, seed: 11}
  - {name: res_fine, effect: clump_resolution, strength: 1.0, seed: 12}
  - {name: null_1, effect: none, seed: 13}
  - {name: null_2, effect: none, seed: 14}
  - {name: null_3, effect: none, seed: 15}
  - name: vr_one_height
    effect: velocity_restitution
    strength: 4.0e-5
    seed: 16
    expect: not_identifiable
    heldout: [{drop_height: 0.05}, {drop_height: 0.5}, {drop_height: 0.8}, {partner: stem}, {partner: leaf}, {partner: steel, drop_height: 0.8}]
