format: warpdem-measurements
version: 1
description: twin case coh_double_a
provenance:
  warpdem_version: 0.1.0
  git_revision: 4174934f1623d8454e1b60562e3021a7ec88dabc-dirty
  seed: -1
  host: vm
  python: 3.11.7
  created_utc: '2026-12-22T04:00:07Z'
records:
- id: inclined_plate_0_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.051081474072343064
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.0046126571087325785
  uncertainty: 0.0027279175481841086
  source: 'twin experiment, case coh_double_a: cohesion 80000.0; truth seeds [101900, 111900, 121900,
    131900, 141900]'
- id: inclined_plate_0_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.06979320253278896
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.0063023261887108425
  uncertainty: 0.005028507145941324
  source: 'twin experiment, case coh_double_a: cohesion 80000.0; truth seeds [101900, 111900, 121900,
    131900, 141900]'
- id: inclined_plate_1_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.0777256823161053
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.007018629113144308
  uncertainty: 0.0029528694641186254
  source: 'twin experiment, case coh_double_a: cohesion 80000.0; truth seeds [101901, 111901, 121901,
    131901, 141901]'
- id: inclined_plate_1_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.11494215843473887
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.01037927690665692
  uncertainty: 0.004793450497794027
  source: 'twin experiment, case coh_double_a: cohesion 80000.0; truth seeds [101901, 111901, 121901,
    131901, 141901]'
- id: inclined_plate_2_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.09451165868299913
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.008534402779074822
  uncertainty: 0.003926740549907392
  source: 'twin experiment, case coh_double_a: cohesion 80000.0; truth seeds [101902, 111902, 121902,
    131902, 141902]'
- id: inclined_plate_2_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.15840198782566617
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.014303699500657654
  uncertainty: 0.004015029941649276
  source: 'twin experiment, case coh_double_a: cohesion 80000.0; truth seeds [101902, 111902, 121902,
    131902, 141902]'
- id: inclined_plate_3_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.10924645596830766
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.006915300662793875
  uncertainty: 0.0037315236364947437
  source: 'twin experiment, case coh_double_a: cohesion 80000.0; truth seeds [101903, 111903, 121903,
    131903, 141903]'
- id: inclined_plate_4_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.08790766369025853
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.007349080684505612
  uncertainty: 0.007351967933512233
  source: 'twin experiment, case coh_double_a: cohesion 80000.0; truth seeds [101904, 111904, 121904,
    131904, 141904]'
- id: inclined_plate_7_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.11918892131322216
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.010762759594583959
  uncertainty: 0.007056341233815425
  source: 'twin experiment, case coh_double_a: cohesion 80000.0; truth seeds [101907, 111907, 121907,
    131907, 141907]'
- id: inclined_plate_7_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.2007903551474331
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.01813136906981321
  uncertainty: 0.012059744152287643
  source: 'twin experiment, case coh_double_a: cohesion 80000.0; truth seeds [101907, 111907, 121907,
    131907, 141907]'
- id: inclined_plate_8_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: restitution
  unit: ''
  kind: measured
  value: -0.24221197112243142
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.015332017772049908
  uncertainty: 0.16307910944512116
  source: 'twin experiment, case coh_double_a: cohesion 80000.0; truth seeds [101908, 111908, 121908,
    131908, 141908]'
- id: inclined_plate_8_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.1397892356169695
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.008848658614554169
  uncertainty: 0.0062808933835224005
  source: 'twin experiment, case coh_double_a: cohesion 80000.0; truth seeds [101908, 111908, 121908,
    131908, 141908]'
