format: warpdem-measurements
version: 1
description: twin case curl_strong
provenance:
  warpdem_version: 0.1.0
  git_revision: 4174934f1623d8454e1b60562e3021a7ec88dabc-dirty
  seed: -1
  host: vm
  python: 3.11.7
  created_utc: '2026-12-22T04:12:13Z'
records:
- id: inclined_plate_0_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.062255305358528114
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.005621654073875089
  uncertainty: 0.0012247308736301789
  source: 'twin experiment, case curl_strong: leaf_curl 100.0; truth seeds [101000, 111000, 121000, 131000,
    141000]'
- id: inclined_plate_0_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.09409262250054617
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.008496563811799319
  uncertainty: 0.0018651047473784317
  source: 'twin experiment, case curl_strong: leaf_curl 100.0; truth seeds [101000, 111000, 121000, 131000,
    141000]'
- id: inclined_plate_1_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.08903751584567535
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.008040087680864482
  uncertainty: 0.004217031058535624
  source: 'twin experiment, case curl_strong: leaf_curl 100.0; truth seeds [101001, 111001, 121001, 131001,
    141001]'
- id: inclined_plate_1_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.13540942165922007
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.012227470775827571
  uncertainty: 0.004464160927427896
  source: 'twin experiment, case curl_strong: leaf_curl 100.0; truth seeds [101001, 111001, 121001, 131001,
    141001]'
- id: inclined_plate_2_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.11012676179481967
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.009944446590072216
  uncertainty: 0.0038988490989044365
  source: 'twin experiment, case curl_strong: leaf_curl 100.0; truth seeds [101002, 111002, 121002, 131002,
    141002]'
- id: inclined_plate_2_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.18482610736997215
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.016689797495508484
  uncertainty: 0.005274873427405645
  source: 'twin experiment, case curl_strong: leaf_curl 100.0; truth seeds [101002, 111002, 121002, 131002,
    141002]'
- id: inclined_plate_3_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: -0.02903519062234063
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.0018379275663941619
  uncertainty: 0.08989222389251295
  source: 'twin experiment, case curl_strong: leaf_curl 100.0; truth seeds [101003, 111003, 121003, 131003,
    141003]'
- id: inclined_plate_3_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.14343102231316388
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.009079183712423273
  uncertainty: 0.002600681661834051
  source: 'twin experiment, case curl_strong: leaf_curl 100.0; truth seeds [101003, 111003, 121003, 131003,
    141003]'
- id: inclined_plate_4_restitution
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.08556564788484068
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.007153288163172681
  uncertainty: 0.032364527502200716
  source: 'twin experiment, case curl_strong: leaf_curl 100.0; truth seeds [101004, 111004, 121004, 131004,
    141004]'
- id: inclined_plate_4_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.1265405239083167
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.010578787798735273
  uncertainty: 0.002429760046604854
  source: 'twin experiment, case curl_strong: leaf_curl 100.0; truth seeds [101004, 111004, 121004, 131004,
    141004]'
- id: incline_sliding_5_friction
  experiment: incline_sliding
  condition:
    partner: steel
  observable: friction
  unit: ''
  kind: measured
  value: 0.37399217326487016
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.018699608663243508
  uncertainty: 0.005913335472966603
  source: 'twin experiment, case curl_strong: leaf_curl 100.0; truth seeds [101005, 111005, 121005, 131005,
    141005]'
- id: incline_sliding_6_friction
  experiment: incline_sliding
  condition:
    partner: leaf
  observable: friction
  unit: ''
  kind: measured
  value: 0.3928824114810802
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.01964412057405401
  uncertainty: 0.006212016364498503
  source: 'twin experiment, case curl_strong: leaf_curl 100.0; truth seeds [101006, 111006, 121006, 131006,
    141006]'
- id: inclined_plate_7_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.12122334146763089
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.010946467734527067
  uncertainty: 0.0037802768810968703
  source: 'twin experiment, case curl_strong: leaf_curl 100.0; truth seeds [101007, 111007, 121007, 131007,
    141007]'
- id: inclined_plate_7_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.20213993061404756
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.018253235734448495
  uncertainty: 0.010157876018031102
  source: 'twin experiment, case curl_strong: leaf_curl 100.0; truth seeds [101007, 111007, 121007, 131007,
    141007]'
- id: inclined_plate_8_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.18047305836040348
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.01142394459421354
  uncertainty: 0.0025909990051422214
  source: 'twin experiment, case curl_strong: leaf_curl 100.0; truth seeds [101008, 111008, 121008, 131008,
    141008]'
