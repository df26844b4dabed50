format: warpdem-measurements
version: 1
description: twin case rolling_half
provenance:
  warpdem_version: 0.1.0
  git_revision: 4174934f1623d8454e1b60562e3021a7ec88dabc-dirty
  seed: -1
  host: vm
  python: 3.11.7
  created_utc: '2026-12-22T04:06:31Z'
records:
- id: inclined_plate_0_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.06234542828138632
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.005629792173809184
  uncertainty: 0.001304866130986703
  source: 'twin experiment, case rolling_half: rolling_type 0.5; truth seeds [100500, 110500, 120500,
    130500, 140500]'
- id: inclined_plate_0_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.09013225572685074
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.00813894269213462
  uncertainty: 0.0018790638463128605
  source: 'twin experiment, case rolling_half: rolling_type 0.5; truth seeds [100500, 110500, 120500,
    130500, 140500]'
- id: inclined_plate_1_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.090851392067994
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.008203880703739858
  uncertainty: 0.003706246937141577
  source: 'twin experiment, case rolling_half: rolling_type 0.5; truth seeds [100501, 110501, 120501,
    130501, 140501]'
- id: inclined_plate_1_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.14192737415717627
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.012816041886393017
  uncertainty: 0.005641798131457126
  source: 'twin experiment, case rolling_half: rolling_type 0.5; truth seeds [100501, 110501, 120501,
    130501, 140501]'
- id: inclined_plate_2_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.11718932333127917
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.010582195896814507
  uncertainty: 0.003406525985805042
  source: 'twin experiment, case rolling_half: rolling_type 0.5; truth seeds [100502, 110502, 120502,
    130502, 140502]'
- id: inclined_plate_2_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.18164123353561906
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.016402203388266402
  uncertainty: 0.005256466341595068
  source: 'twin experiment, case rolling_half: rolling_type 0.5; truth seeds [100502, 110502, 120502,
    130502, 140502]'
- id: inclined_plate_3_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.033198278041213856
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.002101451000008837
  uncertainty: 0.055789152450083965
  source: 'twin experiment, case rolling_half: rolling_type 0.5; truth seeds [100503, 110503, 120503,
    130503, 140503]'
- id: inclined_plate_3_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.14087503457325654
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.008917389688487138
  uncertainty: 0.0026556031427874436
  source: 'twin experiment, case rolling_half: rolling_type 0.5; truth seeds [100503, 110503, 120503,
    130503, 140503]'
- id: inclined_plate_4_restitution
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.0801260340860197
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.006698536449591247
  uncertainty: 0.04747889208857976
  source: 'twin experiment, case rolling_half: rolling_type 0.5; truth seeds [100504, 110504, 120504,
    130504, 140504]'
- id: inclined_plate_4_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.12948398732488378
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.010824861340360283
  uncertainty: 0.0026276132992399852
  source: 'twin experiment, case rolling_half: rolling_type 0.5; truth seeds [100504, 110504, 120504,
    130504, 140504]'
- id: incline_sliding_5_friction
  experiment: incline_sliding
  condition:
    partner: steel
  observable: friction
  unit: ''
  kind: measured
  value: 0.5098130653840474
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.025490653269202367
  uncertainty: 0.008060852337629671
  source: 'twin experiment, case rolling_half: rolling_type 0.5; truth seeds [100505, 110505, 120505,
    130505, 140505]'
- id: incline_sliding_6_friction
  experiment: incline_sliding
  condition:
    partner: leaf
  observable: friction
  unit: ''
  kind: measured
  value: 0.5619508200535076
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.02809754100267538
  uncertainty: 0.00888522262184254
  source: 'twin experiment, case rolling_half: rolling_type 0.5; truth seeds [100506, 110506, 120506,
    130506, 140506]'
- id: inclined_plate_7_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.12529098554146184
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.011313775994394005
  uncertainty: 0.004607392030366475
  source: 'twin experiment, case rolling_half: rolling_type 0.5; truth seeds [100507, 110507, 120507,
    130507, 140507]'
- id: inclined_plate_7_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.21815053376646842
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.0196989931991121
  uncertainty: 0.011753294391071362
  source: 'twin experiment, case rolling_half: rolling_type 0.5; truth seeds [100507, 110507, 120507,
    130507, 140507]'
- id: inclined_plate_8_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: restitution
  unit: ''
  kind: measured
  value: 0.07425349081345999
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.004700245968492017
  uncertainty: 0.02431748083067322
  source: 'twin experiment, case rolling_half: rolling_type 0.5; truth seeds [100508, 110508, 120508,
    130508, 140508]'
- id: inclined_plate_8_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.1723491123479583
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.01090969881162576
  uncertainty: 0.0033017168995992073
  source: 'twin experiment, case rolling_half: rolling_type 0.5; truth seeds [100508, 110508, 120508,
    130508, 140508]'
