format: warpdem-measurements
version: 1
description: twin case coh_weak
provenance:
  warpdem_version: 0.1.0
  git_revision: 4174934f1623d8454e1b60562e3021a7ec88dabc-dirty
  seed: -1
  host: vm
  python: 3.11.7
  created_utc: '2026-12-22T04:04:38Z'
records:
- id: inclined_plate_0_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.05986580331354179
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.005405882039212824
  uncertainty: 0.0012850344223121828
  source: 'twin experiment, case coh_weak: cohesion 15000.0; truth seeds [100300, 110300, 120300, 130300,
    140300]'
- id: inclined_plate_0_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.0863830364291937
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.007800388189556191
  uncertainty: 0.0017937783791278045
  source: 'twin experiment, case coh_weak: cohesion 15000.0; truth seeds [100300, 110300, 120300, 130300,
    140300]'
- id: inclined_plate_1_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.08598597925800597
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.007764533926997938
  uncertainty: 0.0028797187474630887
  source: 'twin experiment, case coh_weak: cohesion 15000.0; truth seeds [100301, 110301, 120301, 130301,
    140301]'
- id: inclined_plate_1_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.12995286376043427
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.011734743597567215
  uncertainty: 0.0043431246161420075
  source: 'twin experiment, case coh_weak: cohesion 15000.0; truth seeds [100301, 110301, 120301, 130301,
    140301]'
- id: inclined_plate_2_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.11783613836449887
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.010640603294314249
  uncertainty: 0.0038773347903444076
  source: 'twin experiment, case coh_weak: cohesion 15000.0; truth seeds [100302, 110302, 120302, 130302,
    140302]'
- id: inclined_plate_2_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.18490963630788856
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.016697340158602338
  uncertainty: 0.007104106251912998
  source: 'twin experiment, case coh_weak: cohesion 15000.0; truth seeds [100302, 110302, 120302, 130302,
    140302]'
- id: inclined_plate_3_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.07892142088043944
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.004995725941731816
  uncertainty: 0.014897551065897654
  source: 'twin experiment, case coh_weak: cohesion 15000.0; truth seeds [100303, 110303, 120303, 130303,
    140303]'
- id: inclined_plate_3_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.13851642720889407
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.008768089842322994
  uncertainty: 0.0019573420351328722
  source: 'twin experiment, case coh_weak: cohesion 15000.0; truth seeds [100303, 110303, 120303, 130303,
    140303]'
- id: inclined_plate_4_restitution
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: -0.057317252467012886
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.004791722306242277
  uncertainty: 0.08927180447729549
  source: 'twin experiment, case coh_weak: cohesion 15000.0; truth seeds [100304, 110304, 120304, 130304,
    140304]'
- id: inclined_plate_4_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.12920542957095324
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.01080157391213169
  uncertainty: 0.002538924146837202
  source: 'twin experiment, case coh_weak: cohesion 15000.0; truth seeds [100304, 110304, 120304, 130304,
    140304]'
- id: incline_sliding_5_friction
  experiment: incline_sliding
  condition:
    partner: steel
  observable: friction
  unit: ''
  kind: measured
  value: 0.7767670672572531
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.038838353362862656
  uncertainty: 0.012281765719710602
  source: 'twin experiment, case coh_weak: cohesion 15000.0; truth seeds [100305, 110305, 120305, 130305,
    140305]'
- id: incline_sliding_6_friction
  experiment: incline_sliding
  condition:
    partner: leaf
  observable: friction
  unit: ''
  kind: measured
  value: 1.1685915331204713
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.058429576656023566
  uncertainty: 0.018477054495243915
  source: 'twin experiment, case coh_weak: cohesion 15000.0; truth seeds [100306, 110306, 120306, 130306,
    140306]'
- id: inclined_plate_7_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.1297965899877326
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.011720632075892254
  uncertainty: 0.004707905391270618
  source: 'twin experiment, case coh_weak: cohesion 15000.0; truth seeds [100307, 110307, 120307, 130307,
    140307]'
- id: inclined_plate_7_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.21366633213047723
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.019294069791382092
  uncertainty: 0.0075418811667914976
  source: 'twin experiment, case coh_weak: cohesion 15000.0; truth seeds [100307, 110307, 120307, 130307,
    140307]'
- id: inclined_plate_8_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: restitution
  unit: ''
  kind: measured
  value: 0.11019139279242035
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.006975115163760208
  uncertainty: 0.021913071885549685
  source: 'twin experiment, case coh_weak: cohesion 15000.0; truth seeds [100308, 110308, 120308, 130308,
    140308]'
- id: inclined_plate_8_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.17744915132181852
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.011232531278671111
  uncertainty: 0.002806609019550718
  source: 'twin experiment, case coh_weak: cohesion 15000.0; truth seeds [100308, 110308, 120308, 130308,
    140308]'
