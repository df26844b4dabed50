stage: 02_ascent
factors:
- name: x4
  path: interaction.stem_leaf.static_friction
  low: 0.2
  high: 0.8
  label: static friction stem-leaf
- name: x6
  path: interaction.leaf_leaf.static_friction
  low: 0.3
  high: 0.8
  label: static friction leaf-leaf
- name: x9
  path: interaction.stem_leaf.rolling_friction
  low: 0.0
  high: 0.3
  label: rolling friction stem-leaf
- name: x11
  path: interaction.leaf_leaf.rolling_friction
  low: 0.0
  high: 0.3
  label: rolling friction leaf-leaf
design:
  type: points
  coded:
  - - -0.9999999999999998
    - -1.0000000000000002
    - -1.0
    - -1.0
  - - -0.5999999999999998
    - -0.6000000000000001
    - -0.6
    - -0.6
  - - -0.1999999999999998
    - -0.20000000000000018
    - -0.2
    - -0.2
  - - 0.20000000000000015
    - 0.20000000000000018
    - 0.20000000000000018
    - 0.20000000000000018
  - - 0.6000000000000004
    - 0.5999999999999996
    - 0.6
    - 0.6
  - - 1.0
    - 1.0
    - 1.0
    - 1.0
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
base_seed: 1000
fail_on_error: true
max_batch_size: null
