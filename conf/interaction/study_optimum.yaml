# The study's calibrated optimum (x3 = 0.41, x5 = 0.53, x8 = 0.17, x9 = 0.13), other factors at
# their mid levels.
_target_: warpdem.config.InteractionTable
name: study_optimum
stem_stem:   {restitution: 0.32, static_friction: 0.41, rolling_friction: 0.17, cohesion_energy_density: 0.0}
stem_leaf:   {restitution: 0.28, static_friction: 0.50, rolling_friction: 0.13, cohesion_energy_density: 0.0}
stem_steel:  {restitution: 0.44, static_friction: 0.53, rolling_friction: 0.15, cohesion_energy_density: 0.0}
leaf_leaf:   {restitution: 0.30, static_friction: 0.55, rolling_friction: 0.15, cohesion_energy_density: 0.0}
leaf_steel:  {restitution: 0.30, static_friction: 0.50, rolling_friction: 0.15, cohesion_energy_density: 0.0}
steel_steel: {restitution: 0.50, static_friction: 0.30, rolling_friction: 0.0, cohesion_energy_density: 0.0}
