format: warpdem-measurements
version: 1
description: twin case poly_weak
provenance:
  warpdem_version: 0.1.0
  git_revision: 4174934f1623d8454e1b60562e3021a7ec88dabc-dirty
  seed: -1
  host: vm
  python: 3.11.7
  created_utc: '2026-12-22T04:08:06Z'
records:
- id: inclined_plate_0_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.06565517604529048
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.005928662396889729
  uncertainty: 0.0013657942249341672
  source: 'twin experiment, case poly_weak: polydispersity 0.1; truth seeds [100700, 110700, 120700, 130700,
    140700]'
- id: inclined_plate_0_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.10220890023992449
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.00922946369166518
  uncertainty: 0.0020760330799142893
  source: 'twin experiment, case poly_weak: polydispersity 0.1; truth seeds [100700, 110700, 120700, 130700,
    140700]'
- id: inclined_plate_1_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.09106090458681317
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.008222799684189229
  uncertainty: 0.003376898001364205
  source: 'twin experiment, case poly_weak: polydispersity 0.1; truth seeds [100701, 110701, 120701, 130701,
    140701]'
- id: inclined_plate_1_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.1372928427211336
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.012397543697718363
  uncertainty: 0.0033390332469336675
  source: 'twin experiment, case poly_weak: polydispersity 0.1; truth seeds [100701, 110701, 120701, 130701,
    140701]'
- id: inclined_plate_2_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.12130854751107528
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.010954161840250096
  uncertainty: 0.005235891935837737
  source: 'twin experiment, case poly_weak: polydispersity 0.1; truth seeds [100702, 110702, 120702, 130702,
    140702]'
- id: inclined_plate_2_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.19244950943114814
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.017378190701632677
  uncertainty: 0.008782711237163137
  source: 'twin experiment, case poly_weak: polydispersity 0.1; truth seeds [100702, 110702, 120702, 130702,
    140702]'
- id: inclined_plate_3_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.07969369332961138
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.0050446107877643994
  uncertainty: 0.03263979239982931
  source: 'twin experiment, case poly_weak: polydispersity 0.1; truth seeds [100703, 110703, 120703, 130703,
    140703]'
- id: inclined_plate_3_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.13354090905663502
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.008453139543284997
  uncertainty: 0.001799826559071454
  source: 'twin experiment, case poly_weak: polydispersity 0.1; truth seeds [100703, 110703, 120703, 130703,
    140703]'
- id: inclined_plate_4_restitution
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.16424784141209728
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.013731119542051331
  uncertainty: 0.021873806462203237
  source: 'twin experiment, case poly_weak: polydispersity 0.1; truth seeds [100704, 110704, 120704, 130704,
    140704]'
- id: inclined_plate_4_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.13192888687423
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.011029254942685626
  uncertainty: 0.0026311113021192443
  source: 'twin experiment, case poly_weak: polydispersity 0.1; truth seeds [100704, 110704, 120704, 130704,
    140704]'
- id: incline_sliding_5_friction
  experiment: incline_sliding
  condition:
    partner: steel
  observable: friction
  unit: ''
  kind: measured
  value: 0.49615135383202297
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.024807567691601147
  uncertainty: 0.007844841711426515
  source: 'twin experiment, case poly_weak: polydispersity 0.1; truth seeds [100705, 110705, 120705, 130705,
    140705]'
- id: incline_sliding_6_friction
  experiment: incline_sliding
  condition:
    partner: leaf
  observable: friction
  unit: ''
  kind: measured
  value: 0.5598234847840653
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.027991174239203262
  uncertainty: 0.00885158649785131
  source: 'twin experiment, case poly_weak: polydispersity 0.1; truth seeds [100706, 110706, 120706, 130706,
    140706]'
- id: inclined_plate_7_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.13909754696236068
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.012560508490701167
  uncertainty: 0.0103562190798391
  source: 'twin experiment, case poly_weak: polydispersity 0.1; truth seeds [100707, 110707, 120707, 130707,
    140707]'
- id: inclined_plate_7_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.2223557108282001
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.020078720687786468
  uncertainty: 0.013073167354731402
  source: 'twin experiment, case poly_weak: polydispersity 0.1; truth seeds [100707, 110707, 120707, 130707,
    140707]'
- id: inclined_plate_8_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: restitution
  unit: ''
  kind: measured
  value: 0.09515357221800454
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.006023221121399688
  uncertainty: 0.04096250499136815
  source: 'twin experiment, case poly_weak: polydispersity 0.1; truth seeds [100708, 110708, 120708, 130708,
    140708]'
- id: inclined_plate_8_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.17096771100949495
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.010822256106901032
  uncertainty: 0.004756301977710495
  source: 'twin experiment, case poly_weak: polydispersity 0.1; truth seeds [100708, 110708, 120708, 130708,
    140708]'
