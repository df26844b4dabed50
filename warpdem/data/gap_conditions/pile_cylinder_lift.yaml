# Candidate conditions for the next lab test on angle-of-repose piles: the tube a lab lifts
# (diameter), how fast it lifts it, and what it reads off the pile besides its angle (the pile's
# height and the time it takes to come to rest). Costs in lab hours: a tube of another diameter
# is a new tube to set up; each repeat is a fill, a lift and a reading: a pile of its own
# (repeat_is_a_run, so a twin study's truth averages as many piles).
format: warpdem-gap-conditions
version: 1
candidates:
  - experiment: cylinder_lift
    condition: {particle_count: 900}
    vary: {diameter: [0.05, 0.065, 0.08, 0.1]}
    observables: [angle_of_repose, pile_height, time_to_rest]
    cv_percent: 4.0
    repeats: [3, 5, 10]
    repeat_is_a_run: true
    cost: {setup_h: 1.0, per_repeat_h: 0.25}
  - experiment: cylinder_lift
    condition: {particle_count: 900, diameter: 0.065}
    vary: {lift_speed: [0.01, 0.2]}
    observables: [angle_of_repose, pile_height]
    cv_percent: 4.0
    repeats: [3, 5, 10]
    repeat_is_a_run: true
    cost: {setup_h: 0.5, per_repeat_h: 0.25}
