# `make demo`: a small calibration end to end on the real cylinder-lift test at scale=ci, with
# 5 mm spheres of the stem material (a sphere pile gives a well-defined angle at this small
# scale; the four-type seedling mix at scale=ci is too coarse for a stable response, see docs/calibration.md).
# 3 factors: 8+1 screening, 6 ascent steps, 12+3 Box-Behnken, 3 verification runs.
name: cylinder_lift_demo
module: warpdem
command: null
overrides: [experiment=cylinder_lift, scale=ci, progress=false, "experiment.particles=[sphere]"]
response: angle_of_repose
seed_path: seed
factors_file: doe/demo_3.yaml
omit_factors: []       # factors of factors_file this app does not vary (e.g. one a stiffness cap makes inert)
