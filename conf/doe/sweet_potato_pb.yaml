# Stage 1 of the study as a standalone sweep: 20-run Plackett-Burman + 1 centre run on 14 factors.
#   python -m warpdem experiment=cylinder_lift --multirun hydra/sweeper=doe \
#       hydra.sweeper.spec=conf/doe/sweet_potato_pb.yaml
stage: screening
response: angle_of_repose
seed_path: seed
design: {type: plackett-burman, runs: 20, center: 1}
factors:
  # x1 high: the study's 0.50 is the incompressible limit, outside the open range (-1, 0.5) the
  # engine accepts for a Poisson's ratio; 0.49 is the nearest admissible level (coded +1)
  - {name: x1, path: material.leaf.poisson_ratio, low: 0.20, high: 0.49, label: "Poisson's ratio of leaf"}
  - {name: x2, path: material.leaf.shear_modulus, low: 6.0e6, high: 5.0e8, label: shear modulus of leaf, units: Pa}
  - {name: x3, path: interaction.stem_stem.static_friction, low: 0.30, high: 0.60, label: static friction stem-stem}
  - {name: x4, path: interaction.stem_leaf.static_friction, low: 0.20, high: 0.80, label: static friction stem-leaf}
  - {name: x5, path: interaction.stem_steel.static_friction, low: 0.30, high: 0.80, label: static friction stem-steel}
  - {name: x6, path: interaction.leaf_leaf.static_friction, low: 0.30, high: 0.80, label: static friction leaf-leaf}
  - {name: x7, path: interaction.leaf_steel.static_friction, low: 0.30, high: 0.70, label: static friction leaf-steel}
  - {name: x8, path: interaction.stem_stem.rolling_friction, low: 0.05, high: 0.30, label: rolling friction stem-stem}
  - {name: x9, path: interaction.stem_leaf.rolling_friction, low: 0.00, high: 0.30, label: rolling friction stem-leaf}
  - {name: x10, path: interaction.stem_steel.rolling_friction, low: 0.00, high: 0.30, label: rolling friction stem-steel}
  - {name: x11, path: interaction.leaf_leaf.rolling_friction, low: 0.00, high: 0.30, label: rolling friction leaf-leaf}
  - {name: x12, path: interaction.leaf_steel.rolling_friction, low: 0.00, high: 0.30, label: rolling friction leaf-steel}
  - {name: x13, path: interaction.leaf_leaf.restitution, low: 0.10, high: 0.50, label: restitution leaf-leaf}
  - {name: x14, path: interaction.leaf_steel.restitution, low: 0.10, high: 0.50, label: restitution leaf-steel}
