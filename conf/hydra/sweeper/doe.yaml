# DOE sweeper (warpdem's Hydra plugin, hydra_plugins.warpdem_doe_sweeper). The schema and its
# defaults are the plugin's structured config `doe_schema` (also registered as `doe` for apps
# without this file). Typical use:
#   python -m APP --multirun hydra/sweeper=doe hydra.sweeper.spec=conf/doe/sweet_potato_pb.yaml
# Keys: spec, stage, factors [{name, path, low, high}], design {type, ...}, response, fixed,
#       seed_path, base_seed, result_file, table, job_subdir, resume, retry_failed,
#       max_batch_size, fail_on_error.
defaults:
  - doe_schema
  - _self_

response: angle_of_repose
seed_path: seed
