# The known toy objective (warpdem.calibrate.toy_objective), for tests and the demo.
name: toy
module: warpdem.calibrate.toy_objective
command: null          # or an explicit argv list, e.g. [python, -m, myapp]
overrides: []          # fixed overrides for every job, e.g. [noise_sd=0.4]
response: angle_of_repose
seed_path: seed
factors_file: doe/sweet_potato_14.yaml   # relative to conf/
omit_factors: []       # factors of factors_file this app does not vary (e.g. one a stiffness cap makes inert)
