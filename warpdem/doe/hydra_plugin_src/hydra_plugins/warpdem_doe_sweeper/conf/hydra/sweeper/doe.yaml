# DOE sweeper defaults for any Hydra app (an app's own hydra/sweeper/doe.yaml takes precedence).
defaults:
  - doe_schema
  - _self_
