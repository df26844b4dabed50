format: warpdem-measurements
version: 1
description: twin case coh_double_b
provenance:
  warpdem_version: 0.1.0
  git_revision: 4174934f1623d8454e1b60562e3021a7ec88dabc-dirty
  seed: -1
  host: vm
  python: 3.11.7
  created_utc: '2026-12-22T04:29:33Z'
records:
- id: inclined_plate_0_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.05302941316314647
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.004788556008632126
  uncertainty: 0.001358677130058046
  source: 'twin experiment, case coh_double_b: cohesion 80000.0; truth seeds [102000, 112000, 122000,
    132000, 142000]'
- id: inclined_plate_0_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.07640124139223692
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.006899032097718994
  uncertainty: 0.003023460198863658
  source: 'twin experiment, case coh_double_b: cohesion 80000.0; truth seeds [102000, 112000, 122000,
    132000, 142000]'
- id: inclined_plate_1_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.07783283682180353
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.007028305165008858
  uncertainty: 0.0023939009846661663
  source: 'twin experiment, case coh_double_b: cohesion 80000.0; truth seeds [102001, 112001, 122001,
    132001, 142001]'
- id: inclined_plate_1_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.11560436079381893
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.010439073779681849
  uncertainty: 0.005377284084601349
  source: 'twin experiment, case coh_double_b: cohesion 80000.0; truth seeds [102001, 112001, 122001,
    132001, 142001]'
- id: inclined_plate_2_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.09559511739445747
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.008632239100719509
  uncertainty: 0.004767718952965972
  source: 'twin experiment, case coh_double_b: cohesion 80000.0; truth seeds [102002, 112002, 122002,
    132002, 142002]'
- id: inclined_plate_2_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.16115840514804256
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.014552603984868242
  uncertainty: 0.008559233484753853
  source: 'twin experiment, case coh_double_b: cohesion 80000.0; truth seeds [102002, 112002, 122002,
    132002, 142002]'
- id: inclined_plate_3_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.10665346428704259
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.006751164289369795
  uncertainty: 0.003838241182235276
  source: 'twin experiment, case coh_double_b: cohesion 80000.0; truth seeds [102003, 112003, 122003,
    132003, 142003]'
- id: inclined_plate_4_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.10350167511709475
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.00865274003978912
  uncertainty: 0.009001319207311143
  source: 'twin experiment, case coh_double_b: cohesion 80000.0; truth seeds [102004, 112004, 122004,
    132004, 142004]'
- id: inclined_plate_7_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.11535039109542185
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.01041614031591659
  uncertainty: 0.007421897482842018
  source: 'twin experiment, case coh_double_b: cohesion 80000.0; truth seeds [102007, 112007, 122007,
    132007, 142007]'
- id: inclined_plate_7_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.18979117871276777
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.017138143437762928
  uncertainty: 0.01132137089460954
  source: 'twin experiment, case coh_double_b: cohesion 80000.0; truth seeds [102007, 112007, 122007,
    132007, 142007]'
- id: inclined_plate_8_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.13868810517097122
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.008778957057322479
  uncertainty: 0.00279504105003818
  source: 'twin experiment, case coh_double_b: cohesion 80000.0; truth seeds [102008, 112008, 122008,
    132008, 142008]'
