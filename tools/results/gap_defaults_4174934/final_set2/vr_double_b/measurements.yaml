format: warpdem-measurements
version: 1
description: twin case vr_double_b
provenance:
  warpdem_version: 0.1.0
  git_revision: 4174934f1623d8454e1b60562e3021a7ec88dabc-dirty
  seed: -1
  host: vm
  python: 3.11.7
  created_utc: '2026-12-22T05:47:25Z'
records:
- id: inclined_plate_0_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.0604488898625241
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.005458534754585925
  uncertainty: 0.0013162937565394585
  source: 'twin experiment, case vr_double_b: velocity_restitution 8e-05; truth seeds [101800, 111800,
    121800, 131800, 141800]'
- id: inclined_plate_0_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.09146336305367406
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.008259141683746767
  uncertainty: 0.0019554469573040472
  source: 'twin experiment, case vr_double_b: velocity_restitution 8e-05; truth seeds [101800, 111800,
    121800, 131800, 141800]'
- id: inclined_plate_1_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.07784419993507226
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.007029331254137025
  uncertainty: 0.0019161392682784265
  source: 'twin experiment, case vr_double_b: velocity_restitution 8e-05; truth seeds [101801, 111801,
    121801, 131801, 141801]'
- id: inclined_plate_1_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.11819042107111465
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.010672595022721651
  uncertainty: 0.003260246921223364
  source: 'twin experiment, case vr_double_b: velocity_restitution 8e-05; truth seeds [101801, 111801,
    121801, 131801, 141801]'
- id: inclined_plate_2_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.09010409788996084
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.008136400039463462
  uncertainty: 0.002649328684749814
  source: 'twin experiment, case vr_double_b: velocity_restitution 8e-05; truth seeds [101802, 111802,
    121802, 131802, 141802]'
- id: inclined_plate_2_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.14389456844934415
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.012993679530975775
  uncertainty: 0.0045591001144775975
  source: 'twin experiment, case vr_double_b: velocity_restitution 8e-05; truth seeds [101802, 111802,
    121802, 131802, 141802]'
- id: inclined_plate_3_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.09456274926834288
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.005985822028686104
  uncertainty: 0.03792766950022638
  source: 'twin experiment, case vr_double_b: velocity_restitution 8e-05; truth seeds [101803, 111803,
    121803, 131803, 141803]'
- id: inclined_plate_3_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.13957432502163206
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.008835054773869309
  uncertainty: 0.002437162765215259
  source: 'twin experiment, case vr_double_b: velocity_restitution 8e-05; truth seeds [101803, 111803,
    121803, 131803, 141803]'
- id: inclined_plate_4_restitution
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.05190919828975416
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.004339608977023447
  uncertainty: 0.04270280883129216
  source: 'twin experiment, case vr_double_b: velocity_restitution 8e-05; truth seeds [101804, 111804,
    121804, 131804, 141804]'
- id: inclined_plate_4_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.12621246538242395
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.01055136210597064
  uncertainty: 0.0026437151465536703
  source: 'twin experiment, case vr_double_b: velocity_restitution 8e-05; truth seeds [101804, 111804,
    121804, 131804, 141804]'
- id: incline_sliding_5_friction
  experiment: incline_sliding
  condition:
    partner: steel
  observable: friction
  unit: ''
  kind: measured
  value: 0.5017082947454675
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.025085414737273375
  uncertainty: 0.007932704661973822
  source: 'twin experiment, case vr_double_b: velocity_restitution 8e-05; truth seeds [101805, 111805,
    121805, 131805, 141805]'
- id: incline_sliding_6_friction
  experiment: incline_sliding
  condition:
    partner: leaf
  observable: friction
  unit: ''
  kind: measured
  value: 0.5610051017751606
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.02805025508875803
  uncertainty: 0.008870269502920391
  source: 'twin experiment, case vr_double_b: velocity_restitution 8e-05; truth seeds [101806, 111806,
    121806, 131806, 141806]'
- id: inclined_plate_7_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.09834559978711861
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.00888060766077681
  uncertainty: 0.004532621541745083
  source: 'twin experiment, case vr_double_b: velocity_restitution 8e-05; truth seeds [101807, 111807,
    121807, 131807, 141807]'
- id: inclined_plate_7_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.17268915101727292
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.015593830336859744
  uncertainty: 0.007070174474629363
  source: 'twin experiment, case vr_double_b: velocity_restitution 8e-05; truth seeds [101807, 111807,
    121807, 131807, 141807]'
- id: inclined_plate_8_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.17140105622016816
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.010849686858736645
  uncertainty: 0.002495343888160742
  source: 'twin experiment, case vr_double_b: velocity_restitution 8e-05; truth seeds [101808, 111808,
    121808, 131808, 141808]'
