# The study's chain at scale=bench (100 mm cylinder, the study's particle sizes, 5 MPa cap):
# warpdem-calibrate app=cylinder_lift_bench target=40.12 "launcher.overrides=['hydra.launcher.n_jobs=2']"
# The real virtual experiment: angle of repose by lifting a cylinder (python -m warpdem
# experiment=cylinder_lift), which follows the same job protocol (result.json observables).
name: cylinder_lift_bench
module: warpdem
command: null
overrides: [experiment=cylinder_lift, scale=bench]
response: angle_of_repose
seed_path: seed
factors_file: doe/sweet_potato_14.yaml
