# Candidate conditions for the next lab test on the CI twin cases (a 5 mm sphere thrown on a
# steel plate): the drop height is what a lab changes; a throw's setup is the same at every
# height. Costs in lab hours: setting up the plate and camera once, then each repeat (a throw
# and reading its two landing marks).
format: warpdem-gap-conditions
version: 1
candidates:
  - experiment: inclined_plate
    condition: {partner: steel}
    vary: {drop_height: [0.02, 0.05, 0.2, 0.4, 0.6, 0.8]}
    observables: [restitution, landing_distance_s2]
    cv_percent: 3.0
    repeats: [10, 25, 50]
    cost: {setup_h: 0.5, per_repeat_h: 0.02}
