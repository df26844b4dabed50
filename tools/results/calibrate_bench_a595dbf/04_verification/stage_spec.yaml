stage: 04_verification
factors:
- name: x4
  path: interaction.stem_leaf.static_friction
  low: 0.32000000000000006
  high: 0.56
  label: static friction stem-leaf
- name: x6
  path: interaction.leaf_leaf.static_friction
  low: 0.4
  high: 0.6000000000000001
  label: static friction leaf-leaf
- name: x9
  path: interaction.stem_leaf.rolling_friction
  low: 0.06
  high: 0.18000000000000002
  label: rolling friction stem-leaf
- name: x11
  path: interaction.leaf_leaf.rolling_friction
  low: 0.06
  high: 0.18000000000000002
  label: rolling friction leaf-leaf
design:
  type: points
  coded:
  - - -0.047432037203454146
    - -0.1298938263670757
    - -0.17088569305244494
    - -0.26501447063671535
  replicates: 5
fixed:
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
response: angle_of_repose
seed_path: seed
base_seed: 3000
fail_on_error: true
max_batch_size: null
