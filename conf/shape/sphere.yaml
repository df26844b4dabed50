# A plain sphere (5 mm), for cross-code checks and benchmarks; not part of the study's mix
_target_: warpdem.config.ShapeSpec
name: sphere
kind: sphere
material: stem
mass_share: 1.0
diameter: 0.005
