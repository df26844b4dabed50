format: warpdem-measurements
version: 1
description: twin case vr_one_height
provenance:
  warpdem_version: 0.1.0
  git_revision: 4174934f1623d8454e1b60562e3021a7ec88dabc-dirty
  seed: -1
  host: vm
  python: 3.11.7
  created_utc: '2026-12-22T04:15:01Z'
records:
- id: inclined_plate_0_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.05960867551030102
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.005382663398580182
  uncertainty: 0.0010955077276756894
  source: 'twin experiment, case vr_one_height: velocity_restitution 4e-05; truth seeds [101600, 111600,
    121600, 131600, 141600]'
- id: inclined_plate_0_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.09282400501155456
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.008382007652543376
  uncertainty: 0.001738076556793065
  source: 'twin experiment, case vr_one_height: velocity_restitution 4e-05; truth seeds [101600, 111600,
    121600, 131600, 141600]'
- id: inclined_plate_1_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.08373778887999164
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.0075615223358632445
  uncertainty: 0.0033009114334522508
  source: 'twin experiment, case vr_one_height: velocity_restitution 4e-05; truth seeds [101601, 111601,
    121601, 131601, 141601]'
- id: inclined_plate_1_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.12530383049285124
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.011314935893504465
  uncertainty: 0.004669978784770894
  source: 'twin experiment, case vr_one_height: velocity_restitution 4e-05; truth seeds [101601, 111601,
    121601, 131601, 141601]'
- id: inclined_plate_2_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.10130803274332341
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.009148115356722103
  uncertainty: 0.002902418229168867
  source: 'twin experiment, case vr_one_height: velocity_restitution 4e-05; truth seeds [101602, 111602,
    121602, 131602, 141602]'
- id: inclined_plate_2_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.16383074788623384
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.014793916534126914
  uncertainty: 0.005038288397124167
  source: 'twin experiment, case vr_one_height: velocity_restitution 4e-05; truth seeds [101602, 111602,
    121602, 131602, 141602]'
- id: inclined_plate_3_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.020530084968006186
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.0012995543784747915
  uncertainty: 0.040797439979523405
  source: 'twin experiment, case vr_one_height: velocity_restitution 4e-05; truth seeds [101603, 111603,
    121603, 131603, 141603]'
- id: inclined_plate_3_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.13835434053204998
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.008757829755678764
  uncertainty: 0.002426394998885205
  source: 'twin experiment, case vr_one_height: velocity_restitution 4e-05; truth seeds [101603, 111603,
    121603, 131603, 141603]'
- id: inclined_plate_4_restitution
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.04978644836608366
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.004162147083404594
  uncertainty: 0.032084461297010806
  source: 'twin experiment, case vr_one_height: velocity_restitution 4e-05; truth seeds [101604, 111604,
    121604, 131604, 141604]'
- id: inclined_plate_4_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.12254142645521811
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.010244463251656233
  uncertainty: 0.0023231697149220993
  source: 'twin experiment, case vr_one_height: velocity_restitution 4e-05; truth seeds [101604, 111604,
    121604, 131604, 141604]'
- id: incline_sliding_5_friction
  experiment: incline_sliding
  condition:
    partner: steel
  observable: friction
  unit: ''
  kind: measured
  value: 0.5071091930243387
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.02535545965121693
  uncertainty: 0.008018100361834403
  source: 'twin experiment, case vr_one_height: velocity_restitution 4e-05; truth seeds [101605, 111605,
    121605, 131605, 141605]'
- id: incline_sliding_6_friction
  experiment: incline_sliding
  condition:
    partner: leaf
  observable: friction
  unit: ''
  kind: measured
  value: 0.5642297901127316
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.02821148950563658
  uncertainty: 0.008921256302374923
  source: 'twin experiment, case vr_one_height: velocity_restitution 4e-05; truth seeds [101606, 111606,
    121606, 131606, 141606]'
- id: inclined_plate_7_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.12130090374445711
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.010953471608124477
  uncertainty: 0.004194913920404608
  source: 'twin experiment, case vr_one_height: velocity_restitution 4e-05; truth seeds [101607, 111607,
    121607, 131607, 141607]'
- id: inclined_plate_7_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.201633812969614
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.018207533311156144
  uncertainty: 0.00651674144469289
  source: 'twin experiment, case vr_one_height: velocity_restitution 4e-05; truth seeds [101607, 111607,
    121607, 131607, 141607]'
- id: inclined_plate_8_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: restitution
  unit: ''
  kind: measured
  value: 0.11586814926691794
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.007334453848595906
  uncertainty: 0.025688792501801692
  source: 'twin experiment, case vr_one_height: velocity_restitution 4e-05; truth seeds [101608, 111608,
    121608, 131608, 141608]'
- id: inclined_plate_8_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.1762048640241524
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.011153767892728848
  uncertainty: 0.0038536073064718433
  source: 'twin experiment, case vr_one_height: velocity_restitution 4e-05; truth seeds [101608, 111608,
    121608, 131608, 141608]'
