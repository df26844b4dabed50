# Cylinder-lift angle of repose (study: 160 x 480 mm steel cylinder lifted at 0.05 m/s).
# Sizes come from scale.cylinder_lift.
_target_: warpdem.experiments.cylinder_lift.CylinderLift
particles: [long_stem, short_stem, broken_leaf, fine_leaf]
lift_speed: 0.05
wall_material: steel
measure:
  n_sectors: 16
  fit_range: [0.2, 0.8]
walls: []                 # extra walls: STL meshes or analytic, with prescribed motion (warpdem.experiments.walls)
