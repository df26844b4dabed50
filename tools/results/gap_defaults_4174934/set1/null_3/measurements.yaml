format: warpdem-measurements
version: 1
description: twin case null_3
provenance:
  warpdem_version: 0.1.0
  git_revision: 4174934f1623d8454e1b60562e3021a7ec88dabc-dirty
  seed: -1
  host: vm
  python: 3.11.7
  created_utc: '2026-12-22T05:40:48Z'
records:
- id: inclined_plate_0_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.05959508726567809
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.0053814363800907304
  uncertainty: 0.0013756863798492674
  source: 'twin experiment, case null_3: none 0; truth seeds [101500, 111500, 121500, 131500, 141500]'
- id: inclined_plate_0_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.08898239110250983
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.008035109916556636
  uncertainty: 0.001978056294081958
  source: 'twin experiment, case null_3: none 0; truth seeds [101500, 111500, 121500, 131500, 141500]'
- id: inclined_plate_1_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.08574391440301231
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.007742675470592011
  uncertainty: 0.0039003271908346405
  source: 'twin experiment, case null_3: none 0; truth seeds [101501, 111501, 121501, 131501, 141501]'
- id: inclined_plate_1_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.13384811288769652
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.012086484593758995
  uncertainty: 0.0068459551960208115
  source: 'twin experiment, case null_3: none 0; truth seeds [101501, 111501, 121501, 131501, 141501]'
- id: inclined_plate_2_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.11523861644935066
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.010406047065376362
  uncertainty: 0.004273412435786479
  source: 'twin experiment, case null_3: none 0; truth seeds [101502, 111502, 121502, 131502, 141502]'
- id: inclined_plate_2_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.19056142894950476
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.01720769703414028
  uncertainty: 0.0064185963412571375
  source: 'twin experiment, case null_3: none 0; truth seeds [101502, 111502, 121502, 131502, 141502]'
- id: inclined_plate_3_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.0004580348695556435
  cv_percent: 6.33
  n_repeats: 25
  sd: 2.8993607242872233e-05
  uncertainty: 0.029427818850506174
  source: 'twin experiment, case null_3: none 0; truth seeds [101503, 111503, 121503, 131503, 141503]'
- id: inclined_plate_3_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.14237501301201008
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.00901233832366024
  uncertainty: 0.0023887818189455142
  source: 'twin experiment, case null_3: none 0; truth seeds [101503, 111503, 121503, 131503, 141503]'
- id: inclined_plate_4_restitution
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: -0.01361336664114516
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.0011380774511997353
  uncertainty: 0.07641965390600344
  source: 'twin experiment, case null_3: none 0; truth seeds [101504, 111504, 121504, 131504, 141504]'
- id: inclined_plate_4_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.12970482249391233
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.01084332316049107
  uncertainty: 0.002602266203060149
  source: 'twin experiment, case null_3: none 0; truth seeds [101504, 111504, 121504, 131504, 141504]'
- id: incline_sliding_5_friction
  experiment: incline_sliding
  condition:
    partner: steel
  observable: friction
  unit: ''
  kind: measured
  value: 0.5013477214794342
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.02506738607397171
  uncertainty: 0.007927003498053668
  source: 'twin experiment, case null_3: none 0; truth seeds [101505, 111505, 121505, 131505, 141505]'
- id: incline_sliding_6_friction
  experiment: incline_sliding
  condition:
    partner: leaf
  observable: friction
  unit: ''
  kind: measured
  value: 0.5681011799678766
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.02840505899839383
  uncertainty: 0.00898246835063856
  source: 'twin experiment, case null_3: none 0; truth seeds [101506, 111506, 121506, 131506, 141506]'
- id: inclined_plate_7_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.1313246037233122
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.01185861171621509
  uncertainty: 0.0046516069020526895
  source: 'twin experiment, case null_3: none 0; truth seeds [101507, 111507, 121507, 131507, 141507]'
- id: inclined_plate_7_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.21587135995596005
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.019493183804023193
  uncertainty: 0.008563599316696187
  source: 'twin experiment, case null_3: none 0; truth seeds [101507, 111507, 121507, 131507, 141507]'
- id: inclined_plate_8_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: restitution
  unit: ''
  kind: measured
  value: 0.1556231471794532
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.009850945216459387
  uncertainty: 0.0122262702934709
  source: 'twin experiment, case null_3: none 0; truth seeds [101508, 111508, 121508, 131508, 141508]'
- id: inclined_plate_8_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.17982390029302858
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.01138285288854871
  uncertainty: 0.0030153210939457735
  source: 'twin experiment, case null_3: none 0; truth seeds [101508, 111508, 121508, 131508, 141508]'
