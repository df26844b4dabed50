# The study's calibration chain (warpdem-calibrate). Every stage is a multirun of `app` through
# hydra/sweeper=doe with `launcher`. Rerun with the same out_dir to resume.
defaults:
  - app: toy
  - launcher: local    # local (joblib) | basic | slurm | ray | submitit_local | submitit_debug: conf/calibrate/launcher/
  - _self_

target: 40.12          # [deg] measured angle of repose (study: 40.12, CV 2.36 %)
seed: 0                # base of every job seed (stage offsets 0/1000/2000/3000 + run index)
alpha: 0.01            # screening significance level (the study kept p < 0.01)
max_factors: null      # keep at most this many significant factors (null: all)
screening: {runs: 20, center: 1}
ascent:
  steps: 6
  path: study          # study: equal increments over the screening box; steepest: textbook path
  step: 0.5            # coded step of the largest effect (path: steepest only)
box_behnken: {center: 5}
verification: {replicates: 5}
max_batch_size: null   # jobs per launcher call; the stage table is rewritten after each
app_cwd: null          # working directory of the app's processes (null: this one)
out_dir: ${hydra:runtime.output_dir}
hydra:
  run:
    dir: outputs/calibrate/${app.name}_${now:%Y-%m-%d_%H-%M-%S-%f}_${warpdem_run_suffix:}
  callbacks:
    run_lock:   # one chain per folder, taken before Hydra writes .hydra/ there
      _target_: warpdem.runlock.HydraRunLock
      what: calibration chain
      finished_marker: null
  job:
    chdir: false
