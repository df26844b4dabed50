format: warpdem-measurements
version: 1
description: twin case rolling_full
provenance:
  warpdem_version: 0.1.0
  git_revision: 4174934f1623d8454e1b60562e3021a7ec88dabc-dirty
  seed: -1
  host: vm
  python: 3.11.7
  created_utc: '2026-12-22T04:08:00Z'
records:
- id: inclined_plate_0_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.0620182871337287
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.0056002513281757016
  uncertainty: 0.0011642597764752046
  source: 'twin experiment, case rolling_full: rolling_type 1.0; truth seeds [100600, 110600, 120600,
    130600, 140600]'
- id: inclined_plate_0_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.09472679777796124
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.0085538298393499
  uncertainty: 0.002045999174824335
  source: 'twin experiment, case rolling_full: rolling_type 1.0; truth seeds [100600, 110600, 120600,
    130600, 140600]'
- id: inclined_plate_1_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.0858212337574835
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.00774965740830076
  uncertainty: 0.0031510938195110035
  source: 'twin experiment, case rolling_full: rolling_type 1.0; truth seeds [100601, 110601, 120601,
    130601, 140601]'
- id: inclined_plate_1_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.13845157000918676
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.012502176771829562
  uncertainty: 0.005529443192412746
  source: 'twin experiment, case rolling_full: rolling_type 1.0; truth seeds [100601, 110601, 120601,
    130601, 140601]'
- id: inclined_plate_2_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.11205658767161411
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.010118709866746754
  uncertainty: 0.0038982268635734834
  source: 'twin experiment, case rolling_full: rolling_type 1.0; truth seeds [100602, 110602, 120602,
    130602, 140602]'
- id: inclined_plate_2_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.17970845167562388
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.016227673186308834
  uncertainty: 0.005503989114162779
  source: 'twin experiment, case rolling_full: rolling_type 1.0; truth seeds [100602, 110602, 120602,
    130602, 140602]'
- id: inclined_plate_3_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.08624723915222372
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.005459450238335761
  uncertainty: 0.03803272737360822
  source: 'twin experiment, case rolling_full: rolling_type 1.0; truth seeds [100603, 110603, 120603,
    130603, 140603]'
- id: inclined_plate_3_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.14558995940488073
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.00921584443032895
  uncertainty: 0.00269726986332892
  source: 'twin experiment, case rolling_full: rolling_type 1.0; truth seeds [100603, 110603, 120603,
    130603, 140603]'
- id: inclined_plate_4_restitution
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.027701733814269252
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.002315864946872909
  uncertainty: 0.06011840259208679
  source: 'twin experiment, case rolling_full: rolling_type 1.0; truth seeds [100604, 110604, 120604,
    130604, 140604]'
- id: inclined_plate_4_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.13712546310776222
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.011463688715808922
  uncertainty: 0.0024428076792035276
  source: 'twin experiment, case rolling_full: rolling_type 1.0; truth seeds [100604, 110604, 120604,
    130604, 140604]'
- id: incline_sliding_5_friction
  experiment: incline_sliding
  condition:
    partner: steel
  observable: friction
  unit: ''
  kind: measured
  value: 0.5161622482475078
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.025808112412375392
  uncertainty: 0.008161241733276895
  source: 'twin experiment, case rolling_full: rolling_type 1.0; truth seeds [100605, 110605, 120605,
    130605, 140605]'
- id: incline_sliding_6_friction
  experiment: incline_sliding
  condition:
    partner: leaf
  observable: friction
  unit: ''
  kind: measured
  value: 0.5475966031101789
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.027379830155508947
  uncertainty: 0.008658262523997045
  source: 'twin experiment, case rolling_full: rolling_type 1.0; truth seeds [100606, 110606, 120606,
    130606, 140606]'
- id: inclined_plate_7_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.1411167319069538
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.012742840891197928
  uncertainty: 0.0062330479811112905
  source: 'twin experiment, case rolling_full: rolling_type 1.0; truth seeds [100607, 110607, 120607,
    130607, 140607]'
- id: inclined_plate_7_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.22214143791803712
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.020059371843998752
  uncertainty: 0.008893276348471153
  source: 'twin experiment, case rolling_full: rolling_type 1.0; truth seeds [100607, 110607, 120607,
    130607, 140607]'
- id: inclined_plate_8_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: restitution
  unit: ''
  kind: measured
  value: 0.1358644469783036
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.008600219493726618
  uncertainty: 0.015194688974497907
  source: 'twin experiment, case rolling_full: rolling_type 1.0; truth seeds [100608, 110608, 120608,
    130608, 140608]'
- id: inclined_plate_8_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.17050304387384047
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.010792842677214101
  uncertainty: 0.002566236489652266
  source: 'twin experiment, case rolling_full: rolling_type 1.0; truth seeds [100608, 110608, 120608,
    130608, 140608]'
