format: warpdem-measurements
version: 1
description: twin case vr_strong
provenance:
  warpdem_version: 0.1.0
  git_revision: 4174934f1623d8454e1b60562e3021a7ec88dabc-dirty
  seed: -1
  host: vm
  python: 3.11.7
  created_utc: '2026-12-22T03:32:43Z'
records:
- id: inclined_plate_0_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.05890088182062902
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.0053187496284028005
  uncertainty: 0.0012651593448697518
  source: 'twin experiment, case vr_strong: velocity_restitution 4e-05; truth seeds [100200, 110200, 120200,
    130200, 140200]'
- id: inclined_plate_0_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.09072058550683015
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.008192068871266762
  uncertainty: 0.002097309004729492
  source: 'twin experiment, case vr_strong: velocity_restitution 4e-05; truth seeds [100200, 110200, 120200,
    130200, 140200]'
- id: inclined_plate_1_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.0792939959641227
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.00716024783556028
  uncertainty: 0.002081412218298616
  source: 'twin experiment, case vr_strong: velocity_restitution 4e-05; truth seeds [100201, 110201, 120201,
    130201, 140201]'
- id: inclined_plate_1_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.12459936610779371
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.01125132275953377
  uncertainty: 0.0026771634969763505
  source: 'twin experiment, case vr_strong: velocity_restitution 4e-05; truth seeds [100201, 110201, 120201,
    130201, 140201]'
- id: inclined_plate_2_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.09843354067687493
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.008888548723121805
  uncertainty: 0.0036031406050078935
  source: 'twin experiment, case vr_strong: velocity_restitution 4e-05; truth seeds [100202, 110202, 120202,
    130202, 140202]'
- id: inclined_plate_2_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.16762177476532492
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.015136246261308838
  uncertainty: 0.007422415941149677
  source: 'twin experiment, case vr_strong: velocity_restitution 4e-05; truth seeds [100202, 110202, 120202,
    130202, 140202]'
- id: inclined_plate_3_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.03566697906410698
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.002257719774757972
  uncertainty: 0.04599141189531319
  source: 'twin experiment, case vr_strong: velocity_restitution 4e-05; truth seeds [100203, 110203, 120203,
    130203, 140203]'
- id: inclined_plate_3_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.13888210451512395
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.008791237215807346
  uncertainty: 0.002105455175555669
  source: 'twin experiment, case vr_strong: velocity_restitution 4e-05; truth seeds [100203, 110203, 120203,
    130203, 140203]'
- id: inclined_plate_4_restitution
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.12178073756653177
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.010180869660562055
  uncertainty: 0.022781154929834575
  source: 'twin experiment, case vr_strong: velocity_restitution 4e-05; truth seeds [100204, 110204, 120204,
    130204, 140204]'
- id: inclined_plate_4_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.12897267961171027
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.010782116015538978
  uncertainty: 0.002429784243336179
  source: 'twin experiment, case vr_strong: velocity_restitution 4e-05; truth seeds [100204, 110204, 120204,
    130204, 140204]'
- id: incline_sliding_5_friction
  experiment: incline_sliding
  condition:
    partner: steel
  observable: friction
  unit: ''
  kind: measured
  value: 0.5180483157754342
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.02590241578877171
  uncertainty: 0.008191063079322549
  source: 'twin experiment, case vr_strong: velocity_restitution 4e-05; truth seeds [100205, 110205, 120205,
    130205, 140205]'
- id: incline_sliding_6_friction
  experiment: incline_sliding
  condition:
    partner: leaf
  observable: friction
  unit: ''
  kind: measured
  value: 0.5501173020509211
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.02750586510254606
  uncertainty: 0.008698118273738642
  source: 'twin experiment, case vr_strong: velocity_restitution 4e-05; truth seeds [100206, 110206, 120206,
    130206, 140206]'
- id: inclined_plate_7_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.111622791683426
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.010079538089013367
  uncertainty: 0.0029402201074865903
  source: 'twin experiment, case vr_strong: velocity_restitution 4e-05; truth seeds [100207, 110207, 120207,
    130207, 140207]'
- id: inclined_plate_7_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.18515166585415216
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.01671919542662994
  uncertainty: 0.0035160091376966684
  source: 'twin experiment, case vr_strong: velocity_restitution 4e-05; truth seeds [100207, 110207, 120207,
    130207, 140207]'
- id: inclined_plate_8_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.16786308729913316
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.010625733426035129
  uncertainty: 0.004104191515663049
  source: 'twin experiment, case vr_strong: velocity_restitution 4e-05; truth seeds [100208, 110208, 120208,
    130208, 140208]'
