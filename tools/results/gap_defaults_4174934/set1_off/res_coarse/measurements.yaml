format: warpdem-measurements
version: 1
description: twin case res_coarse
provenance:
  warpdem_version: 0.1.0
  git_revision: 4174934f1623d8454e1b60562e3021a7ec88dabc-dirty
  seed: -1
  host: vm
  python: 3.11.7
  created_utc: '2026-12-22T04:13:22Z'
records:
- id: inclined_plate_0_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.060300563336922464
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.005445140869324097
  uncertainty: 0.0011653555137692037
  source: 'twin experiment, case res_coarse: clump_resolution -0.4; truth seeds [101100, 111100, 121100,
    131100, 141100]'
- id: inclined_plate_0_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.09181793780259287
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.008291159783574135
  uncertainty: 0.0017055154636115041
  source: 'twin experiment, case res_coarse: clump_resolution -0.4; truth seeds [101100, 111100, 121100,
    131100, 141100]'
- id: inclined_plate_1_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.08327581255006283
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.007519805873270673
  uncertainty: 0.0029120170908187855
  source: 'twin experiment, case res_coarse: clump_resolution -0.4; truth seeds [101101, 111101, 121101,
    131101, 141101]'
- id: inclined_plate_1_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.13497725473102146
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.012188446102211236
  uncertainty: 0.004505243061744036
  source: 'twin experiment, case res_coarse: clump_resolution -0.4; truth seeds [101101, 111101, 121101,
    131101, 141101]'
- id: inclined_plate_2_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.11177414458600032
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.010093205256115829
  uncertainty: 0.005703929175947904
  source: 'twin experiment, case res_coarse: clump_resolution -0.4; truth seeds [101102, 111102, 121102,
    131102, 141102]'
- id: inclined_plate_2_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.17424294539898924
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.015734137969528727
  uncertainty: 0.006163674563967188
  source: 'twin experiment, case res_coarse: clump_resolution -0.4; truth seeds [101102, 111102, 121102,
    131102, 141102]'
- id: inclined_plate_3_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.16368932977760053
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.010361534574922114
  uncertainty: 0.04307944079373527
  source: 'twin experiment, case res_coarse: clump_resolution -0.4; truth seeds [101103, 111103, 121103,
    131103, 141103]'
- id: inclined_plate_3_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.1476540675772255
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.009346502477638373
  uncertainty: 0.002515905695515454
  source: 'twin experiment, case res_coarse: clump_resolution -0.4; truth seeds [101103, 111103, 121103,
    131103, 141103]'
- id: inclined_plate_4_restitution
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.07916549009642707
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.006618234972061302
  uncertainty: 0.02795731077787087
  source: 'twin experiment, case res_coarse: clump_resolution -0.4; truth seeds [101104, 111104, 121104,
    131104, 141104]'
- id: inclined_plate_4_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.1322663044961964
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.011057463055882018
  uncertainty: 0.0022933086229978326
  source: 'twin experiment, case res_coarse: clump_resolution -0.4; truth seeds [101104, 111104, 121104,
    131104, 141104]'
- id: incline_sliding_5_friction
  experiment: incline_sliding
  condition:
    partner: steel
  observable: friction
  unit: ''
  kind: measured
  value: 0.5079512659353976
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.02539756329676988
  uncertainty: 0.008031414703608776
  source: 'twin experiment, case res_coarse: clump_resolution -0.4; truth seeds [101105, 111105, 121105,
    131105, 141105]'
- id: incline_sliding_6_friction
  experiment: incline_sliding
  condition:
    partner: leaf
  observable: friction
  unit: ''
  kind: measured
  value: 0.564583871516354
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.028229193575817702
  uncertainty: 0.008926854820937705
  source: 'twin experiment, case res_coarse: clump_resolution -0.4; truth seeds [101106, 111106, 121106,
    131106, 141106]'
- id: inclined_plate_7_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.1335349289967093
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.012058204088402849
  uncertainty: 0.00604257283041025
  source: 'twin experiment, case res_coarse: clump_resolution -0.4; truth seeds [101107, 111107, 121107,
    131107, 141107]'
- id: inclined_plate_7_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.2247121887617584
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.020291510645186785
  uncertainty: 0.01679681050322598
  source: 'twin experiment, case res_coarse: clump_resolution -0.4; truth seeds [101107, 111107, 121107,
    131107, 141107]'
- id: inclined_plate_8_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.17678517576144295
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.011190501625699338
  uncertainty: 0.0026950470326964865
  source: 'twin experiment, case res_coarse: clump_resolution -0.4; truth seeds [101108, 111108, 121108,
    131108, 141108]'
