format: warpdem-measurements
version: 1
description: twin case vr_double_a
provenance:
  warpdem_version: 0.1.0
  git_revision: 4174934f1623d8454e1b60562e3021a7ec88dabc-dirty
  seed: -1
  host: vm
  python: 3.11.7
  created_utc: '2026-12-22T05:45:44Z'
records:
- id: inclined_plate_0_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.05969847431540127
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.0053907722306807335
  uncertainty: 0.0011944109601145748
  source: 'twin experiment, case vr_double_a: velocity_restitution 8e-05; truth seeds [101700, 111700,
    121700, 131700, 141700]'
- id: inclined_plate_0_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.08955821035868215
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.008087106395388998
  uncertainty: 0.001807807432342544
  source: 'twin experiment, case vr_double_a: velocity_restitution 8e-05; truth seeds [101700, 111700,
    121700, 131700, 141700]'
- id: inclined_plate_1_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.07631084273114556
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.006890869098622444
  uncertainty: 0.0017916445572807894
  source: 'twin experiment, case vr_double_a: velocity_restitution 8e-05; truth seeds [101701, 111701,
    121701, 131701, 141701]'
- id: inclined_plate_1_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.12205644665516582
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.011021697132961472
  uncertainty: 0.0023473569144072254
  source: 'twin experiment, case vr_double_a: velocity_restitution 8e-05; truth seeds [101701, 111701,
    121701, 131701, 141701]'
- id: inclined_plate_2_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.09147115986619245
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.008259845735917178
  uncertainty: 0.0029633331623920615
  source: 'twin experiment, case vr_double_a: velocity_restitution 8e-05; truth seeds [101702, 111702,
    121702, 131702, 141702]'
- id: inclined_plate_2_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.15679820297996375
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.014158877729090726
  uncertainty: 0.0038348298211988477
  source: 'twin experiment, case vr_double_a: velocity_restitution 8e-05; truth seeds [101702, 111702,
    121702, 131702, 141702]'
- id: inclined_plate_3_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.06073309807575189
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.0038444051081950948
  uncertainty: 0.03449114438398648
  source: 'twin experiment, case vr_double_a: velocity_restitution 8e-05; truth seeds [101703, 111703,
    121703, 131703, 141703]'
- id: inclined_plate_3_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.13824775684444562
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.008751083008253408
  uncertainty: 0.0027275214808684515
  source: 'twin experiment, case vr_double_a: velocity_restitution 8e-05; truth seeds [101703, 111703,
    121703, 131703, 141703]'
- id: inclined_plate_4_restitution
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.06860417729201305
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.005735309221612291
  uncertainty: 0.05902967170786378
  source: 'twin experiment, case vr_double_a: velocity_restitution 8e-05; truth seeds [101704, 111704,
    121704, 131704, 141704]'
- id: inclined_plate_4_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.12297011842946878
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.01028030190070359
  uncertainty: 0.002552963949092153
  source: 'twin experiment, case vr_double_a: velocity_restitution 8e-05; truth seeds [101704, 111704,
    121704, 131704, 141704]'
- id: incline_sliding_5_friction
  experiment: incline_sliding
  condition:
    partner: steel
  observable: friction
  unit: ''
  kind: measured
  value: 0.5034610254753136
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.02517305127376568
  uncertainty: 0.007960417768130237
  source: 'twin experiment, case vr_double_a: velocity_restitution 8e-05; truth seeds [101705, 111705,
    121705, 131705, 141705]'
- id: incline_sliding_6_friction
  experiment: incline_sliding
  condition:
    partner: leaf
  observable: friction
  unit: ''
  kind: measured
  value: 0.5539916577823356
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.02769958288911678
  uncertainty: 0.00875937721662363
  source: 'twin experiment, case vr_double_a: velocity_restitution 8e-05; truth seeds [101706, 111706,
    121706, 131706, 141706]'
- id: inclined_plate_7_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.11273312849694847
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.010179801503274445
  uncertainty: 0.005637482320808021
  source: 'twin experiment, case vr_double_a: velocity_restitution 8e-05; truth seeds [101707, 111707,
    121707, 131707, 141707]'
- id: inclined_plate_7_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.1806753785378652
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.016314986681969224
  uncertainty: 0.007883520922324192
  source: 'twin experiment, case vr_double_a: velocity_restitution 8e-05; truth seeds [101707, 111707,
    121707, 131707, 141707]'
- id: inclined_plate_8_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: restitution
  unit: ''
  kind: measured
  value: 0.035118472976605336
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.0022229993394191176
  uncertainty: 0.03902518345327442
  source: 'twin experiment, case vr_double_a: velocity_restitution 8e-05; truth seeds [101708, 111708,
    121708, 131708, 141708]'
- id: inclined_plate_8_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.16659997701294865
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.01054577854491965
  uncertainty: 0.002740117671391464
  source: 'twin experiment, case vr_double_a: velocity_restitution 8e-05; truth seeds [101708, 111708,
    121708, 131708, 141708]'
