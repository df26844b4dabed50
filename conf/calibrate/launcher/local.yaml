# Local processes via joblib (conf/hydra/launcher/local.yaml): the default on one machine.
name: local
overrides: []        # e.g. [hydra.launcher.n_jobs=4] (or: warpdem calibrate --jobs 4)
