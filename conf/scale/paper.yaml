# paper: the study's full 160 x 480 mm cylinder, its particle sizes and the measured stiffness
# (no cap), the factory at the study's total rate 1.62 kg/s for up to 7 s. Expensive: meant for a GPU.
_target_: warpdem.config.Scale
name: paper
stiffness_cap: null
resolution: 1.0
leaf_thickness: null
dt_fraction: 0.2
cylinder_lift: {diameter: 0.16, height: 0.48, fill_height: 0.40, batch_interval: 0.1, mass_rate: 1.62,
                rest_velocity: 0.005, max_fill_time: 7.0, max_rest_time: 10.0, frame_interval: 0.05}
inclined_plate: {throws: 50, spacing: 0.15, sample_interval: 1.0e-4, frame_interval: 0.005}
incline_sliding: {orientations: 12, tilt_rate: 2.0, spacing: 0.12, sample_interval: 1.0e-3, frame_interval: 0.05}
pour_settle: {particles: 50000, box: 0.25}
