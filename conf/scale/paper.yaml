# paper: the study's full 160 x 480 mm cylinder, its particle sizes and the measured stiffness
# (no cap). Expensive: meant for a GPU.
_target_: warpdem.config.Scale
name: paper
stiffness_cap: null
resolution: 1.0
leaf_thickness: null
dt_fraction: 0.2
cylinder_lift: {diameter: 0.16, height: 0.48, fill_height: 0.40, batch_interval: 0.1,
                rest_velocity: 0.005, max_fill_time: 10.0, max_rest_time: 10.0, frame_interval: 0.05}
inclined_plate: {throws: 50}
incline_sliding: {orientations: 12}
pour_settle: {particles: 50000, box: 0.25}
