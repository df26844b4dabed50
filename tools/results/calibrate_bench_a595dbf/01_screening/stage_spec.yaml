stage: 01_screening
factors:
- name: x1
  path: material.leaf.poisson_ratio
  low: 0.2
  high: 0.49
  label: Poisson's ratio of leaf
- name: x2
  path: material.leaf.shear_modulus
  low: 6000000.0
  high: 500000000.0
  label: shear modulus of leaf
  units: Pa
- name: x3
  path: interaction.stem_stem.static_friction
  low: 0.3
  high: 0.6
  label: static friction stem-stem
- name: x4
  path: interaction.stem_leaf.static_friction
  low: 0.2
  high: 0.8
  label: static friction stem-leaf
- name: x5
  path: interaction.stem_steel.static_friction
  low: 0.3
  high: 0.8
  label: static friction stem-steel
- name: x6
  path: interaction.leaf_leaf.static_friction
  low: 0.3
  high: 0.8
  label: static friction leaf-leaf
- name: x7
  path: interaction.leaf_steel.static_friction
  low: 0.3
  high: 0.7
  label: static friction leaf-steel
- name: x8
  path: interaction.stem_stem.rolling_friction
  low: 0.05
  high: 0.3
  label: rolling friction stem-stem
- name: x9
  path: interaction.stem_leaf.rolling_friction
  low: 0.0
  high: 0.3
  label: rolling friction stem-leaf
- name: x10
  path: interaction.stem_steel.rolling_friction
  low: 0.0
  high: 0.3
  label: rolling friction stem-steel
- name: x11
  path: interaction.leaf_leaf.rolling_friction
  low: 0.0
  high: 0.3
  label: rolling friction leaf-leaf
- name: x12
  path: interaction.leaf_steel.rolling_friction
  low: 0.0
  high: 0.3
  label: rolling friction leaf-steel
- name: x13
  path: interaction.leaf_leaf.restitution
  low: 0.1
  high: 0.5
  label: restitution leaf-leaf
- name: x14
  path: interaction.leaf_steel.restitution
  low: 0.1
  high: 0.5
  label: restitution leaf-steel
design:
  type: plackett-burman
  runs: 20
  center: 1
fixed: {}
response: angle_of_repose
seed_path: seed
base_seed: 0
fail_on_error: true
max_batch_size: null
