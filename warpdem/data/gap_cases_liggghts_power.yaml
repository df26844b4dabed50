# The cross-code twin study with a lab protocol sized for power: gap_cases_liggghts.yaml's setup
# (the truth run by LIGGGHTS 3.8, truth: {kind: liggghts}, warpdem.gap.liggghts_truth; warpdem
# diagnoses it) with the readings a lab takes at each lift. The cylinder lift of 5 mm spheres (one
# sphere type), a counted sample of 900 spheres in three tubes (50, 65 and 80 mm; the 80 mm tube
# held out), lifted at 0.05 m/s. Base parameters: the sphere-sphere rolling and sliding friction.
# Candidates LIGGGHTS has natively: SJKR cohesion, a size distribution, the rolling model
# (type C = epsd; strength 1 only, LIGGGHTS has no blend).
# The lab protocol: each tube filled and lifted 20 times (n_repeats 20); at each lift the angle of
# repose, the pile height and the pile's base radius read (a ruler across the base), each reading
# with a cv of 4 %. Each lift is a pile of its own: 20 LIGGGHTS piles a tube (truth_replicates
# 20), so a record's uncertainty holds the pile-to-pile scatter as 20 lifts know it (sd /
# sqrt(20), 19 degrees of freedom). The time to rest is not among the readings: the LIGGGHTS
# truth gives none.
# The diagnosis' own noise: a pile of 900 spheres scatters more between seeds than the records
# do (angle sd 2.6-3.3 deg against 0.4-0.8), so the diagnosis runs four seeds (a strength read at
# two seeds moves with the pair chosen) and eight noise seeds at the base point (the sd's degrees
# of freedom, and the seeds a claim is read again at).
# Effect strengths a real material has: cohesion 2e4 and 4e4 J/m^3 (above ~6e4 LIGGGHTS' sample
# stands as a column after the lift: no pile to read), a size spread of 15 % and 30 %, type C
# rolling.
# Run:  warpdem gap validate --cases warpdem/data/gap_cases_liggghts_power.yaml --out outputs/gap_lg_power --jobs 2
# (about 500 warpdem simulations and 60 LIGGGHTS runs a case, 20 to 26 min a case on two
# cores: about 3.5 h for the file). Results:
# docs/gap-validation.md.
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
seeds: [1, 2, 3, 4]
noise_seeds: [5, 6, 7, 8, 9, 10, 11, 12]
truth_replicates: 20
gn_steps: 3
# whether the tests can detect each case's effect, by simulation: the frictions re-fitted to the
# effect's own signature by three GN steps (the linear screen's figure is reported beside)
detectable_steps: 3
design:
  - {experiment: cylinder_lift, condition: {diameter: 0.05, particle_count: 900}, observables: [angle_of_repose, pile_height, base_radius], cv_percent: 4.0, n_repeats: 20}
  - {experiment: cylinder_lift, condition: {diameter: 0.065, particle_count: 900}, observables: [angle_of_repose, pile_height, base_radius], cv_percent: 4.0, n_repeats: 20}
  - {experiment: cylinder_lift, condition: {diameter: 0.08, particle_count: 900}, observables: [angle_of_repose, pile_height, base_radius], cv_percent: 4.0, n_repeats: 20, heldout: true}
cases:
  - {name: poly_strong, effect: polydispersity, strength: 0.3, seed: 7}
  - {name: rolling_epsd, effect: rolling_type, strength: 1.0, seed: 8}
  - {name: null_a, effect: none, seed: 1}
  - {name: poly_weak, effect: polydispersity, strength: 0.15, seed: 6}
  - {name: cohesion_strong, effect: cohesion, strength: 4.0e+4, seed: 4}
  - {name: null_b, effect: none, seed: 3}
  - name: cohesion_one_tube
    effect: cohesion
    strength: 4.0e+4
    seed: 9
    expect: not_identifiable
    heldout: [{diameter: 0.065}, {diameter: 0.08}]
  - {name: null_c, effect: none, seed: 5}
  - {name: cohesion_weak, effect: cohesion, strength: 2.0e+4, seed: 2}
