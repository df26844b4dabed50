# Local processes via joblib (default for calibration on one machine). n_jobs: parallel jobs;
# with GPU simulations keep it at the number of jobs that fit the GPU(s).
defaults:
  - joblib
  - _self_
n_jobs: 2
prefer: processes
