# The real virtual experiment: angle of repose by lifting a cylinder (python -m warpdem
# experiment=cylinder_lift), which follows the same job protocol (result.json observables).
name: cylinder_lift
module: warpdem
command: null
overrides: [experiment=cylinder_lift, scale=ci]
response: angle_of_repose
seed_path: seed
factors_file: doe/sweet_potato_14.yaml
