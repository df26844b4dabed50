# bench: a realistic but affordable run on a workstation CPU: capped stiffness (10 MPa),
# default clump resolution, a 120 mm cylinder.
_target_: warpdem.config.Scale
name: bench
stiffness_cap: 1.0e7
resolution: 1.0
leaf_thickness: 2.0e-3
dt_fraction: 0.25
cylinder_lift: {diameter: 0.12, height: 0.30, fill_height: 0.15, batch_interval: 0.08,
                rest_velocity: 0.01, max_fill_time: 5.0, max_rest_time: 5.0, frame_interval: 0.02}
inclined_plate: {throws: 50, spacing: 0.15, sample_interval: 2.0e-4, frame_interval: 0.01}
incline_sliding: {orientations: 8, tilt_rate: 5.0, spacing: 0.12, sample_interval: 2.0e-3, frame_interval: 0.05}
pour_settle: {particles: 10000, box: 0.15}
