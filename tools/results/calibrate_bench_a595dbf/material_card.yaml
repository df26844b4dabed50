calibration:
  target: 40.12
  response: angle_of_repose
  app: cylinder_lift_bench
  verification_mean: 38.95751485608717
  verification_sd: 4.167350205143041
  relative_error_percent: 2.8975202988854063
  calibrated:
    interaction.stem_leaf.static_friction: 0.43430815553558555
    interaction.leaf_leaf.static_friction: 0.48701061736329243
    interaction.stem_leaf.rolling_friction: 0.1097468584168533
    interaction.leaf_leaf.rolling_friction: 0.10409913176179708
  held_at_mid_level:
    material.leaf.poisson_ratio: 0.345
    material.leaf.shear_modulus: 253000000.0
    interaction.stem_stem.static_friction: 0.44999999999999996
    interaction.stem_steel.static_friction: 0.55
    interaction.leaf_steel.static_friction: 0.5
    interaction.stem_stem.rolling_friction: 0.175
    interaction.stem_steel.rolling_friction: 0.15
    interaction.leaf_steel.rolling_friction: 0.15
    interaction.leaf_leaf.restitution: 0.3
    interaction.leaf_steel.restitution: 0.3
  provenance:
    warpdem_version: 0.1.0
    git_revision: a595dbf07f37a3a7baebb76ea5ed75f3610921fa
    seed: 0
    host: vm
    python: 3.11.7
    created_utc: '2026-12-18T12:30:44Z'
material:
  _target_: warpdem.config.MaterialSet
  name: measured
  stem:
    density: 987.91
    shear_modulus: 6000000.0
    poisson_ratio: 0.28
  leaf:
    density: 785.36
    shear_modulus: 253000000.0
    poisson_ratio: 0.345
  steel:
    density: 7850.0
    shear_modulus: 70000000000.0
    poisson_ratio: 0.3
interaction:
  _target_: warpdem.config.InteractionTable
  name: study_mid
  stem_stem:
    restitution: 0.32
    static_friction: 0.45
    rolling_friction: 0.175
    cohesion_energy_density: 0.0
  stem_leaf:
    restitution: 0.28
    static_friction: 0.434308155536
    rolling_friction: 0.109746858417
    cohesion_energy_density: 0.0
  stem_steel:
    restitution: 0.44
    static_friction: 0.55
    rolling_friction: 0.15
    cohesion_energy_density: 0.0
  leaf_leaf:
    restitution: 0.3
    static_friction: 0.487010617363
    rolling_friction: 0.104099131762
    cohesion_energy_density: 0.0
  leaf_steel:
    restitution: 0.3
    static_friction: 0.5
    rolling_friction: 0.15
    cohesion_energy_density: 0.0
  steel_steel:
    restitution: 0.5
    static_friction: 0.3
    rolling_friction: 0.0
    cohesion_energy_density: 0.0
