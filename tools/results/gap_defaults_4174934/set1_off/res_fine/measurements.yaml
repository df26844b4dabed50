format: warpdem-measurements
version: 1
description: twin case res_fine
provenance:
  warpdem_version: 0.1.0
  git_revision: 4174934f1623d8454e1b60562e3021a7ec88dabc-dirty
  seed: -1
  host: vm
  python: 3.11.7
  created_utc: '2026-12-22T04:14:39Z'
records:
- id: inclined_plate_0_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.06153596803550743
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.00555669791360632
  uncertainty: 0.0013180591395035935
  source: 'twin experiment, case res_fine: clump_resolution 1.0; truth seeds [101200, 111200, 121200,
    131200, 141200]'
- id: inclined_plate_0_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.09195639295172597
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.008303662283540854
  uncertainty: 0.002011332990825823
  source: 'twin experiment, case res_fine: clump_resolution 1.0; truth seeds [101200, 111200, 121200,
    131200, 141200]'
- id: inclined_plate_1_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.08364525171831785
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.007553166230164101
  uncertainty: 0.00233382460179913
  source: 'twin experiment, case res_fine: clump_resolution 1.0; truth seeds [101201, 111201, 121201,
    131201, 141201]'
- id: inclined_plate_1_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.12596451102607287
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.01137459534565438
  uncertainty: 0.004448191233995932
  source: 'twin experiment, case res_fine: clump_resolution 1.0; truth seeds [101201, 111201, 121201,
    131201, 141201]'
- id: inclined_plate_2_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.1031971139995577
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.009318699394160058
  uncertainty: 0.0020138632670805177
  source: 'twin experiment, case res_fine: clump_resolution 1.0; truth seeds [101202, 111202, 121202,
    131202, 141202]'
- id: inclined_plate_2_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.1662283940037153
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.015010423978535492
  uncertainty: 0.003055774719417752
  source: 'twin experiment, case res_fine: clump_resolution 1.0; truth seeds [101202, 111202, 121202,
    131202, 141202]'
- id: inclined_plate_3_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.1555830457116489
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.009848406793547376
  uncertainty: 0.09206849256848158
  source: 'twin experiment, case res_fine: clump_resolution 1.0; truth seeds [101203, 111203, 121203,
    131203, 141203]'
- id: inclined_plate_3_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.1336086867422918
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.00845742987078707
  uncertainty: 0.002427079688118485
  source: 'twin experiment, case res_fine: clump_resolution 1.0; truth seeds [101203, 111203, 121203,
    131203, 141203]'
- id: inclined_plate_4_restitution
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: -0.0020522805016691334
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.00017157064993953954
  uncertainty: 0.033687822060918096
  source: 'twin experiment, case res_fine: clump_resolution 1.0; truth seeds [101204, 111204, 121204,
    131204, 141204]'
- id: inclined_plate_4_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.1284138587251093
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.010735398589419137
  uncertainty: 0.0026941486272055986
  source: 'twin experiment, case res_fine: clump_resolution 1.0; truth seeds [101204, 111204, 121204,
    131204, 141204]'
- id: incline_sliding_5_friction
  experiment: incline_sliding
  condition:
    partner: steel
  observable: friction
  unit: ''
  kind: measured
  value: 0.5050156690446409
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.025250783452232042
  uncertainty: 0.007984998841274278
  source: 'twin experiment, case res_fine: clump_resolution 1.0; truth seeds [101205, 111205, 121205,
    131205, 141205]'
- id: incline_sliding_6_friction
  experiment: incline_sliding
  condition:
    partner: leaf
  observable: friction
  unit: ''
  kind: measured
  value: 0.5611069224226627
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.028055346121133137
  uncertainty: 0.00887187942871509
  source: 'twin experiment, case res_fine: clump_resolution 1.0; truth seeds [101206, 111206, 121206,
    131206, 141206]'
- id: inclined_plate_7_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.12685546580714002
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.011455048562384744
  uncertainty: 0.005341728031302559
  source: 'twin experiment, case res_fine: clump_resolution 1.0; truth seeds [101207, 111207, 121207,
    131207, 141207]'
- id: inclined_plate_7_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.20094144247148785
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.01814501225517535
  uncertainty: 0.007905694926453759
  source: 'twin experiment, case res_fine: clump_resolution 1.0; truth seeds [101207, 111207, 121207,
    131207, 141207]'
- id: inclined_plate_8_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: restitution
  unit: ''
  kind: measured
  value: 0.027745705680692748
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.0017563031695878508
  uncertainty: 0.06662282602409961
  source: 'twin experiment, case res_fine: clump_resolution 1.0; truth seeds [101208, 111208, 121208,
    131208, 141208]'
- id: inclined_plate_8_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.1711239232991048
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.010832144344833334
  uncertainty: 0.0038204683257921537
  source: 'twin experiment, case res_fine: clump_resolution 1.0; truth seeds [101208, 111208, 121208,
    131208, 141208]'
