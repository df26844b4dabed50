# bench: a realistic but affordable run on one workstation CPU core (a cylinder lift in about
# 10-20 minutes): particle shear moduli capped at 5 MPa, rods at 0.75 resolution, leaf rafts of
# 2.5 mm spheres, a 100 mm cylinder filled to 60 mm. The particle sizes are the study's.
_target_: warpdem.config.Scale
name: bench
stiffness_cap: 5.0e6
resolution: 0.75
leaf_thickness: 2.5e-3
dt_fraction: 0.25
cylinder_lift: {diameter: 0.10, height: 0.15, fill_height: 0.06, batch_interval: 0.08,
                max_solid_fraction: 0.35, rest_velocity: 0.01, max_fill_time: 1.5,
                max_rest_time: 1.5, frame_interval: 0.05}
inclined_plate: {throws: 50, spacing: 0.15, sample_interval: 2.0e-4, frame_interval: 0.01}
incline_sliding: {orientations: 8, tilt_rate: 5.0, spacing: 0.12, sample_interval: 2.0e-3, frame_interval: 0.05}
pour_settle: {particles: 10000, box: 0.15}
