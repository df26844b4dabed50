format: warpdem-measurements
version: 1
description: twin case curl_weak
provenance:
  warpdem_version: 0.1.0
  git_revision: 4174934f1623d8454e1b60562e3021a7ec88dabc-dirty
  seed: -1
  host: vm
  python: 3.11.7
  created_utc: '2026-12-22T04:11:08Z'
records:
- id: inclined_plate_0_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.05919130810076746
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.005344975121499301
  uncertainty: 0.0011767269017628277
  source: 'twin experiment, case curl_weak: leaf_curl 40.0; truth seeds [100900, 110900, 120900, 130900,
    140900]'
- id: inclined_plate_0_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.08897762491295785
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.008034679529640093
  uncertainty: 0.0018556983070040559
  source: 'twin experiment, case curl_weak: leaf_curl 40.0; truth seeds [100900, 110900, 120900, 130900,
    140900]'
- id: inclined_plate_1_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.0869086191071585
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.007847848305376411
  uncertainty: 0.0023779535694876675
  source: 'twin experiment, case curl_weak: leaf_curl 40.0; truth seeds [100901, 110901, 120901, 130901,
    140901]'
- id: inclined_plate_1_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.13284519427637373
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.011995921043156547
  uncertainty: 0.003606785969040289
  source: 'twin experiment, case curl_weak: leaf_curl 40.0; truth seeds [100901, 110901, 120901, 130901,
    140901]'
- id: inclined_plate_2_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.10674369806001444
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.009638955934819303
  uncertainty: 0.0034289662090982347
  source: 'twin experiment, case curl_weak: leaf_curl 40.0; truth seeds [100902, 110902, 120902, 130902,
    140902]'
- id: inclined_plate_2_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.1797149868604547
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.01622826331349906
  uncertainty: 0.003740739887548657
  source: 'twin experiment, case curl_weak: leaf_curl 40.0; truth seeds [100902, 110902, 120902, 130902,
    140902]'
- id: inclined_plate_3_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.03230789487955611
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.0020450897458759018
  uncertainty: 0.03472356211602566
  source: 'twin experiment, case curl_weak: leaf_curl 40.0; truth seeds [100903, 110903, 120903, 130903,
    140903]'
- id: inclined_plate_3_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.14098413772525362
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.008924295918008553
  uncertainty: 0.002460906317262205
  source: 'twin experiment, case curl_weak: leaf_curl 40.0; truth seeds [100903, 110903, 120903, 130903,
    140903]'
- id: inclined_plate_4_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.12854344763493544
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.010746232222280603
  uncertainty: 0.002985173732965411
  source: 'twin experiment, case curl_weak: leaf_curl 40.0; truth seeds [100904, 110904, 120904, 130904,
    140904]'
- id: incline_sliding_5_friction
  experiment: incline_sliding
  condition:
    partner: steel
  observable: friction
  unit: ''
  kind: measured
  value: 0.4914857734297547
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.024574288671487733
  uncertainty: 0.007771072408037453
  source: 'twin experiment, case curl_weak: leaf_curl 40.0; truth seeds [100905, 110905, 120905, 130905,
    140905]'
- id: incline_sliding_6_friction
  experiment: incline_sliding
  condition:
    partner: leaf
  observable: friction
  unit: ''
  kind: measured
  value: 0.5478606083647629
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.027393030418238148
  uncertainty: 0.008662436813590737
  source: 'twin experiment, case curl_weak: leaf_curl 40.0; truth seeds [100906, 110906, 120906, 130906,
    140906]'
- id: inclined_plate_7_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.12705166461131548
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.011472765314401787
  uncertainty: 0.003988741707128326
  source: 'twin experiment, case curl_weak: leaf_curl 40.0; truth seeds [100907, 110907, 120907, 130907,
    140907]'
- id: inclined_plate_7_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.20718333053224366
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.0187086547470616
  uncertainty: 0.007730198052449799
  source: 'twin experiment, case curl_weak: leaf_curl 40.0; truth seeds [100907, 110907, 120907, 130907,
    140907]'
- id: inclined_plate_8_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: restitution
  unit: ''
  kind: measured
  value: 0.12883901377654952
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.008155509572055585
  uncertainty: 0.03441843011364913
  source: 'twin experiment, case curl_weak: leaf_curl 40.0; truth seeds [100908, 110908, 120908, 130908,
    140908]'
- id: inclined_plate_8_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.1783339307795186
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.011288537818343526
  uncertainty: 0.0033481208041110586
  source: 'twin experiment, case curl_weak: leaf_curl 40.0; truth seeds [100908, 110908, 120908, 130908,
    140908]'
