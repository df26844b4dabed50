# ci: each experiment under a minute on one CPU core. Explicit cost reductions, all recorded in
# results: particle shear moduli capped at 2 MPa (reduced stiffness), coarse clumps (leaf rafts
# of 3 mm spheres, rods at half resolution), a small cylinder. Numbers at this scale test the
# plumbing and trends, not the study's values.
_target_: warpdem.config.Scale
name: ci
stiffness_cap: 2.0e6
resolution: 0.5
leaf_thickness: 3.0e-3
dt_fraction: 0.3
cylinder_lift: {diameter: 0.08, height: 0.12, fill_height: 0.05, batch_interval: 0.06,
                rest_velocity: 0.02, max_fill_time: 1.0, max_rest_time: 0.6, frame_interval: 0.02}
inclined_plate: {throws: 16, spacing: 0.15, sample_interval: 2.0e-4, frame_interval: 0.01}
incline_sliding: {orientations: 3, tilt_rate: 10.0, spacing: 0.12, sample_interval: 5.0e-3, frame_interval: 0.05}
pour_settle: {particles: 400, box: 0.06}
