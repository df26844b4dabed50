format: warpdem-measurements
version: 1
description: twin case vr_weak
provenance:
  warpdem_version: 0.1.0
  git_revision: 4174934f1623d8454e1b60562e3021a7ec88dabc-dirty
  seed: -1
  host: vm
  python: 3.11.7
  created_utc: '2026-12-22T04:03:01Z'
records:
- id: inclined_plate_0_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.058296362186559966
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.005264161505446364
  uncertainty: 0.0011352315521495429
  source: 'twin experiment, case vr_weak: velocity_restitution 1.5e-05; truth seeds [100100, 110100, 120100,
    130100, 140100]'
- id: inclined_plate_0_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.08968963073461189
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.008098973655335453
  uncertainty: 0.0018740194495841895
  source: 'twin experiment, case vr_weak: velocity_restitution 1.5e-05; truth seeds [100100, 110100, 120100,
    130100, 140100]'
- id: inclined_plate_1_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.0820810334310499
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.0074119173188238055
  uncertainty: 0.003504072646768025
  source: 'twin experiment, case vr_weak: velocity_restitution 1.5e-05; truth seeds [100101, 110101, 120101,
    130101, 140101]'
- id: inclined_plate_1_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.12655131295600794
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.011427583559927517
  uncertainty: 0.004484550508365372
  source: 'twin experiment, case vr_weak: velocity_restitution 1.5e-05; truth seeds [100101, 110101, 120101,
    130101, 140101]'
- id: inclined_plate_2_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.11067418844416184
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.009993879216507814
  uncertainty: 0.0030281606418926053
  source: 'twin experiment, case vr_weak: velocity_restitution 1.5e-05; truth seeds [100102, 110102, 120102,
    130102, 140102]'
- id: inclined_plate_2_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.17832930739770828
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.016103136458013055
  uncertainty: 0.005435134598444257
  source: 'twin experiment, case vr_weak: velocity_restitution 1.5e-05; truth seeds [100102, 110102, 120102,
    130102, 140102]'
- id: inclined_plate_3_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: -0.006210099176197069
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.0003930992778532745
  uncertainty: 0.0477841436945372
  source: 'twin experiment, case vr_weak: velocity_restitution 1.5e-05; truth seeds [100103, 110103, 120103,
    130103, 140103]'
- id: inclined_plate_3_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.1418468151698223
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.008978903400249753
  uncertainty: 0.0020232736177542877
  source: 'twin experiment, case vr_weak: velocity_restitution 1.5e-05; truth seeds [100103, 110103, 120103,
    130103, 140103]'
- id: inclined_plate_4_restitution
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.09913985601002503
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.008288091962438092
  uncertainty: 0.04432227391330343
  source: 'twin experiment, case vr_weak: velocity_restitution 1.5e-05; truth seeds [100104, 110104, 120104,
    130104, 140104]'
- id: inclined_plate_4_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.1269639204934425
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.010614183753251792
  uncertainty: 0.0026130775922747476
  source: 'twin experiment, case vr_weak: velocity_restitution 1.5e-05; truth seeds [100104, 110104, 120104,
    130104, 140104]'
- id: incline_sliding_5_friction
  experiment: incline_sliding
  condition:
    partner: steel
  observable: friction
  unit: ''
  kind: measured
  value: 0.5089770409552216
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.02544885204776108
  uncertainty: 0.008047633630756517
  source: 'twin experiment, case vr_weak: velocity_restitution 1.5e-05; truth seeds [100105, 110105, 120105,
    130105, 140105]'
- id: incline_sliding_6_friction
  experiment: incline_sliding
  condition:
    partner: leaf
  observable: friction
  unit: ''
  kind: measured
  value: 0.5534085944666829
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.027670429723334146
  uncertainty: 0.008750158176135867
  source: 'twin experiment, case vr_weak: velocity_restitution 1.5e-05; truth seeds [100106, 110106, 120106,
    130106, 140106]'
- id: inclined_plate_7_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.12224760773116566
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.011038958978124258
  uncertainty: 0.003916910869546968
  source: 'twin experiment, case vr_weak: velocity_restitution 1.5e-05; truth seeds [100107, 110107, 120107,
    130107, 140107]'
- id: inclined_plate_7_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.20293978142686112
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.01832546226284556
  uncertainty: 0.006477953348365051
  source: 'twin experiment, case vr_weak: velocity_restitution 1.5e-05; truth seeds [100107, 110107, 120107,
    130107, 140107]'
- id: inclined_plate_8_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: restitution
  unit: ''
  kind: measured
  value: 0.0426171830847148
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.002697667689262447
  uncertainty: 0.07947525784891783
  source: 'twin experiment, case vr_weak: velocity_restitution 1.5e-05; truth seeds [100108, 110108, 120108,
    130108, 140108]'
- id: inclined_plate_8_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.1762070928040371
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.011153908974495547
  uncertainty: 0.003095164554934105
  source: 'twin experiment, case vr_weak: velocity_restitution 1.5e-05; truth seeds [100108, 110108, 120108,
    130108, 140108]'
