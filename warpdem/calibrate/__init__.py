"""The reference study's calibration chain (screening -> steepest ascent -> Box-Behnken ->
optimum -> verification), each stage a Hydra multirun through the `doe` sweeper."""
