material:
  _target_: warpdem.config.MaterialSet
  name: measured
  stem:
    density: 987.91
    shear_modulus: 6000000.0
    poisson_ratio: 0.28
  leaf:
    density: 785.36
    shear_modulus: 253000000.0
    poisson_ratio: 0.345
  steel:
    density: 7850.0
    shear_modulus: 70000000000.0
    poisson_ratio: 0.3
interaction:
  _target_: warpdem.config.InteractionTable
  name: study_mid
  stem_stem:
    restitution: 0.32
    static_friction: 0.45
    rolling_friction: 0.175
    cohesion_energy_density: 0.0
  stem_leaf:
    restitution: 0.28
    static_friction: 0.434308155536
    rolling_friction: 0.109746858417
    cohesion_energy_density: 0.0
  stem_steel:
    restitution: 0.44
    static_friction: 0.55
    rolling_friction: 0.15
    cohesion_energy_density: 0.0
  leaf_leaf:
    restitution: 0.3
    static_friction: 0.487010617363
    rolling_friction: 0.104099131762
    cohesion_energy_density: 0.0
  leaf_steel:
    restitution: 0.3
    static_friction: 0.5
    rolling_friction: 0.15
    cohesion_energy_density: 0.0
  steel_steel:
    restitution: 0.5
    static_friction: 0.3
    rolling_friction: 0.0
    cohesion_energy_density: 0.0
shapes:
  long_stem:
    _target_: warpdem.config.ShapeSpec
    name: long_stem
    kind: rod
    material: stem
    mass_share: 0.2032
    length: 0.03
    diameter: 0.007
    cv_length: 0.1006
    cv_diameter: 0.0677
    resolution: 1.0
    size_classes: 3
  short_stem:
    _target_: warpdem.config.ShapeSpec
    name: short_stem
    kind: rod
    material: stem
    mass_share: 0.181
    length: 0.015
    diameter: 0.005
    cv_length: 0.0835
    cv_diameter: 0.0372
    resolution: 1.0
    size_classes: 3
  broken_leaf:
    _target_: warpdem.config.ShapeSpec
    name: broken_leaf
    kind: leaf
    material: leaf
    mass_share: 0.3824
    area: 0.00024
    thickness: 0.0015
    cv_area: 0.0613
    resolution: 1.0
    size_classes: 3
  fine_leaf:
    _target_: warpdem.config.ShapeSpec
    name: fine_leaf
    kind: leaf
    material: leaf
    mass_share: 0.2334
    area: 0.00015
    thickness: 0.0015
    cv_area: 0.0435
    resolution: 1.0
    size_classes: 3
  sphere:
    _target_: warpdem.config.ShapeSpec
    name: sphere
    kind: sphere
    material: stem
    mass_share: 1.0
    diameter: 0.005
contact:
  _target_: warpdem.config.ContactConfig
  name: hertz_mindlin_rolling_a
  damping: restitution_exact
  normal:
    _target_: warpdem.engine.contact.models.HertzNormal
  tangential:
    _target_: warpdem.engine.contact.models.MindlinTangential
  rolling:
    _target_: warpdem.engine.contact.models.RollingTypeA
  cohesion:
    _target_: warpdem.engine.contact.models.NullCohesion
experiment:
  _target_: warpdem.experiments.cylinder_lift.CylinderLift
  particles:
  - long_stem
  - short_stem
  - broken_leaf
  - fine_leaf
  lift_speed: 0.05
  wall_material: steel
  measure:
    n_sectors: 16
    fit_range:
    - 0.2
    - 0.8
scale:
  _target_: warpdem.config.Scale
  name: bench
  stiffness_cap: 5000000.0
  resolution: 0.75
  leaf_thickness: 0.0025
  dt_fraction: 0.25
  cylinder_lift:
    diameter: 0.1
    height: 0.15
    fill_height: 0.06
    batch_interval: 0.08
    max_solid_fraction: 0.35
    rest_velocity: 0.01
    max_fill_time: 1.5
    max_rest_time: 1.5
    frame_interval: 0.05
  inclined_plate:
    throws: 50
    spacing: 0.15
    sample_interval: 0.0002
    frame_interval: 0.01
  incline_sliding:
    orientations: 8
    tilt_rate: 5.0
    spacing: 0.12
    sample_interval: 0.002
    frame_interval: 0.05
  pour_settle:
    particles: 10000
    box: 0.15
device:
  _target_: warpdem.config.DeviceSpec
  name: cpu
  threads: 1
viewer: {}
seed: 3004
progress: true
