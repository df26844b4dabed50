format: warpdem-measurements
version: 1
description: twin case coh_strong
provenance:
  warpdem_version: 0.1.0
  git_revision: 4174934f1623d8454e1b60562e3021a7ec88dabc-dirty
  seed: -1
  host: vm
  python: 3.11.7
  created_utc: '2026-12-22T04:06:25Z'
records:
- id: inclined_plate_0_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.05671586258987478
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.005121442391865693
  uncertainty: 0.0011317858024977806
  source: 'twin experiment, case coh_strong: cohesion 40000.0; truth seeds [100400, 110400, 120400, 130400,
    140400]'
- id: inclined_plate_0_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.08226244005754078
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.0074282983371959325
  uncertainty: 0.0019055306885468859
  source: 'twin experiment, case coh_strong: cohesion 40000.0; truth seeds [100400, 110400, 120400, 130400,
    140400]'
- id: inclined_plate_1_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.08529701195147583
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.007702320179218267
  uncertainty: 0.002999928321328208
  source: 'twin experiment, case coh_strong: cohesion 40000.0; truth seeds [100401, 110401, 120401, 130401,
    140401]'
- id: inclined_plate_1_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.136456429480818
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.012322015582117863
  uncertainty: 0.003701712155447861
  source: 'twin experiment, case coh_strong: cohesion 40000.0; truth seeds [100401, 110401, 120401, 130401,
    140401]'
- id: inclined_plate_2_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.10946061702760927
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.009884293717593117
  uncertainty: 0.0048813224853422295
  source: 'twin experiment, case coh_strong: cohesion 40000.0; truth seeds [100402, 110402, 120402, 130402,
    140402]'
- id: inclined_plate_2_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.18288710921127285
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.01651470596177794
  uncertainty: 0.009696065030039626
  source: 'twin experiment, case coh_strong: cohesion 40000.0; truth seeds [100402, 110402, 120402, 130402,
    140402]'
- id: inclined_plate_3_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.09808275683893866
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.006208638507904818
  uncertainty: 0.05479014394334435
  source: 'twin experiment, case coh_strong: cohesion 40000.0; truth seeds [100403, 110403, 120403, 130403,
    140403]'
- id: inclined_plate_3_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.13252681012205986
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.008388947080726388
  uncertainty: 0.002668722942218674
  source: 'twin experiment, case coh_strong: cohesion 40000.0; truth seeds [100403, 110403, 120403, 130403,
    140403]'
- id: inclined_plate_4_restitution
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.12508732015399326
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.010457299964873837
  uncertainty: 0.04286905821102352
  source: 'twin experiment, case coh_strong: cohesion 40000.0; truth seeds [100404, 110404, 120404, 130404,
    140404]'
- id: inclined_plate_4_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.11144588245132182
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.009316875772930505
  uncertainty: 0.0032367351825977214
  source: 'twin experiment, case coh_strong: cohesion 40000.0; truth seeds [100404, 110404, 120404, 130404,
    140404]'
- id: inclined_plate_7_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.12828782406507905
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.011584390513076637
  uncertainty: 0.017254935935583478
  source: 'twin experiment, case coh_strong: cohesion 40000.0; truth seeds [100407, 110407, 120407, 130407,
    140407]'
- id: inclined_plate_7_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.19887494673698225
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.017958407690349495
  uncertainty: 0.019580196573105228
  source: 'twin experiment, case coh_strong: cohesion 40000.0; truth seeds [100407, 110407, 120407, 130407,
    140407]'
- id: inclined_plate_8_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.16311436393861226
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.010325139237314157
  uncertainty: 0.004112130156873543
  source: 'twin experiment, case coh_strong: cohesion 40000.0; truth seeds [100408, 110408, 120408, 130408,
    140408]'
