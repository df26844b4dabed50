# A pile of leaf pieces as a candidate next test beside the bench's throws and slides (use it with
# them: --next-conditions stem_bench,leaf_pile): 150 broken-leaf pieces counted into the tube the
# scale sets and lifted, the pile's angle, height, base radius and the sample's bulk density read.
# A sliding leaf piece meets the plate at a few spheres, and its friction changes with the curl in
# a step (flat up to about 40 1/m, lower from 45); in a pile, curled pieces stack less densely and
# spread further at any curl (tools/gap_effect_scatter.py --condition body=leaf). cv_percent is the
# error of reading one pile; the scatter from pile to pile, which a lab's own cv would include,
# is in the simulation. Each repeat is a pile of its own (repeat_is_a_run). A leaf pile is about
# 45 s a run at the bench scale, so a design that simulates it at every point and seed takes
# hours of one core. Costs in lab hours: setting up the tube and the camera, then a fill, a lift
# and a reading per repeat.
format: warpdem-gap-conditions
version: 1
candidates:
  - experiment: cylinder_lift
    condition: {body: leaf, particle_count: 150}
    observables: [angle_of_repose, pile_height, base_radius, bulk_density]
    cv_percent: 4.0
    repeats: [5, 10, 20]
    repeat_is_a_run: true
    cost: {setup_h: 1.0, per_repeat_h: 0.25}
