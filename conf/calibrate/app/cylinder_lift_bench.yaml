# The study's chain at scale=bench (100 mm cylinder, the study's particle sizes, 5 MPa cap):
# warpdem-calibrate app=cylinder_lift_bench target=40.12 "launcher.overrides=['hydra.launcher.n_jobs=2']"
# The real virtual experiment: angle of repose by lifting a cylinder (python -m warpdem
# experiment=cylinder_lift), which follows the same job protocol (result.json observables).
name: cylinder_lift_bench
module: warpdem
command: null
overrides: [experiment=cylinder_lift, scale=bench, progress=false]
response: angle_of_repose
seed_path: seed
factors_file: doe/sweet_potato_14.yaml
# x2, the leaf shear modulus (6 MPa ... 500 MPa), cannot act at scale=bench: its 5 MPa stiffness cap
# simulates both levels at 5 MPa, so the screening leaves it out (the chain prints a note) and the
# leaf keeps material.leaf.shear_modulus of the app config. At scale=paper (no cap) screen all 14:
# app.omit_factors=[]. A factor a cap makes inert and that is not listed here stops the chain
# before its first run.
omit_factors: [x2]
