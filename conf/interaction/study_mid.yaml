# Pair tables of the study: measured restitutions (stem-stem 0.32, stem-leaf 0.28, stem-steel
# 0.44) and the screening mid levels for everything the tests could not measure
# (x3..x14, Plackett-Burman table of the study). These are the DOE factors' config paths.
_target_: warpdem.config.InteractionTable
name: study_mid
stem_stem:   {restitution: 0.32, static_friction: 0.45, rolling_friction: 0.175, cohesion_energy_density: 0.0}
stem_leaf:   {restitution: 0.28, static_friction: 0.50, rolling_friction: 0.15, cohesion_energy_density: 0.0}
stem_steel:  {restitution: 0.44, static_friction: 0.55, rolling_friction: 0.15, cohesion_energy_density: 0.0}
leaf_leaf:   {restitution: 0.30, static_friction: 0.55, rolling_friction: 0.15, cohesion_energy_density: 0.0}
leaf_steel:  {restitution: 0.30, static_friction: 0.50, rolling_friction: 0.15, cohesion_energy_density: 0.0}
steel_steel: {restitution: 0.50, static_friction: 0.30, rolling_friction: 0.0, cohesion_energy_density: 0.0}
