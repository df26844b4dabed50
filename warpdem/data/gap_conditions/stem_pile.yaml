# A pile of stems as a candidate next test beside the bench's throws and slides (use it with
# them: --next-conditions stem_bench,stem_pile): 150 long stems counted into the tube the scale
# sets and lifted, the pile's angle, height and base radius read. A thrown stem or a sliding leaf
# barely rolls; in a pile stems roll over each other, so rolling resistance (its type among
# them) acts there. cv_percent is the error of reading one pile; 150 stems also scatter from pile
# to pile (between simulated seeds: angle sd ~6.6 deg, height ~8 %), which a lab's own cv would
# include. Each repeat is a pile of its own (repeat_is_a_run): a twin study's truth is the mean
# of as many piles as the lab's repeats, so more repeats average that scatter as they would in a
# lab. Costs in lab hours: setting up the tube and the camera, then a fill, a lift and a reading
# per repeat.
format: warpdem-gap-conditions
version: 1
candidates:
  - experiment: cylinder_lift
    condition: {particle_count: 150}
    observables: [angle_of_repose, pile_height, base_radius]
    cv_percent: 4.0
    repeats: [5, 10, 20]
    repeat_is_a_run: true
    cost: {setup_h: 1.0, per_repeat_h: 0.25}
