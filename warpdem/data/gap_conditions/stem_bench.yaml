# Candidate conditions for the next lab test on the bench twin cases (stems thrown on steel,
# stem and leaf plates; a leaf piece sliding on an incline): plate material, drop height and
# plate angle for the throws, the partner and tilt rate for the slide. The cv of one reading is
# the study's per material. Costs in lab hours: a plate faced with another material takes
# longer to set up than a new drop height, setting the plate to another angle (and the camera
# to it) about as long; a slide is read off the tilt angle, and another tilt rate is a setting
# of the tilting drive.
format: warpdem-gap-conditions
version: 1
candidates:
  - experiment: inclined_plate
    condition: {partner: steel}
    vary: {drop_height: [0.1, 0.35, 0.65]}
    observables: [landing_distance_s1, landing_distance_s2]
    cv_percent: 9.03
    repeats: [25, 50]
    cost: {setup_h: 0.5, per_repeat_h: 0.03}
  - experiment: inclined_plate
    condition: {partner: stem}
    vary: {drop_height: [0.05, 0.8]}
    observables: [restitution, landing_distance_s2]
    cv_percent: 6.33
    repeats: [25, 50]
    cost: {setup_h: 1.5, per_repeat_h: 0.03}
  - experiment: inclined_plate
    condition: {partner: leaf}
    vary: {drop_height: [0.05, 0.5, 0.8]}
    observables: [restitution, landing_distance_s2]
    cv_percent: 8.36
    repeats: [25, 50]
    cost: {setup_h: 1.5, per_repeat_h: 0.03}
  - experiment: incline_sliding
    condition: {partner: stem}
    observables: [friction]
    cv_percent: 5.0
    repeats: [10, 20]
    cost: {setup_h: 1.0, per_repeat_h: 0.05}
  - experiment: inclined_plate
    condition: {partner: stem}
    vary: {plate_angle: [30.0, 60.0]}
    observables: [restitution, landing_distance_s2]
    cv_percent: 6.33
    repeats: [25, 50]
    cost: {setup_h: 1.5, per_repeat_h: 0.03}
  - experiment: incline_sliding
    condition: {partner: stem}
    vary: {tilt_rate: [2.0, 20.0]}
    observables: [friction]
    cv_percent: 5.0
    repeats: [10, 20]
    cost: {setup_h: 0.5, per_repeat_h: 0.05}
