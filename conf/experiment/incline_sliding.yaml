# Inclined-plane sliding test (the study's static friction test): a body lies on a plate faced
# with the partner material; the plate tilts slowly until the body slides; mu = tan(alpha).
# Orientation count, tilt rate and sampling come from scale.incline_sliding.
_target_: warpdem.experiments.incline_sliding.InclineSliding
particle: long_stem       # a shapes.* name (long_stem, short_stem, broken_leaf, fine_leaf, sphere)
partner: steel            # plate facing: steel | stem | leaf (a material of the material set)
max_angle: 60.0           # [deg] the tilt stops here
settle_time: 0.1          # [s] on the level plate before tilting
stop_distance: 5.0e-3     # [m] a trial ends once its body moved this far on the plate
retire_finished: true     # deactivate a body whose trial is over (same bits for the others, faster)
detection:                # warpdem.measure.friction.detect_slide_onset thresholds
  slide_threshold: 1.0e-3 # [m] slip that counts as sliding
  move_threshold: 1.0e-3  # [m] motion that counts as rolling when it is not slip
  slip_fraction: 0.5
  min_consecutive: 3
  backtrack_fraction: 0.02  # onset = where the slip was still 0.02 mm (creep is ~1e-3 mm)
walls: []                 # extra walls: STL meshes or analytic, with prescribed motion (warpdem.experiments.walls)
