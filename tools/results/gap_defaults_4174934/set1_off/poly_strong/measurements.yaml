format: warpdem-measurements
version: 1
description: twin case poly_strong
provenance:
  warpdem_version: 0.1.0
  git_revision: 4174934f1623d8454e1b60562e3021a7ec88dabc-dirty
  seed: -1
  host: vm
  python: 3.11.7
  created_utc: '2026-12-22T04:09:30Z'
records:
- id: inclined_plate_0_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.06384833438777085
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.005765504595215707
  uncertainty: 0.0013153649709026528
  source: 'twin experiment, case poly_strong: polydispersity 0.2; truth seeds [100800, 110800, 120800,
    130800, 140800]'
- id: inclined_plate_0_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.09975812755521575
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.00900815891823598
  uncertainty: 0.00194060951568632
  source: 'twin experiment, case poly_strong: polydispersity 0.2; truth seeds [100800, 110800, 120800,
    130800, 140800]'
- id: inclined_plate_1_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.08694889693728791
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.007851485393437097
  uncertainty: 0.002139833438605691
  source: 'twin experiment, case poly_strong: polydispersity 0.2; truth seeds [100801, 110801, 120801,
    130801, 140801]'
- id: inclined_plate_1_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.12811311723697807
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.01156861448649912
  uncertainty: 0.002586803325266977
  source: 'twin experiment, case poly_strong: polydispersity 0.2; truth seeds [100801, 110801, 120801,
    130801, 140801]'
- id: inclined_plate_2_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.11139843390843959
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.010059278581932094
  uncertainty: 0.004709812188614412
  source: 'twin experiment, case poly_strong: polydispersity 0.2; truth seeds [100802, 110802, 120802,
    130802, 140802]'
- id: inclined_plate_2_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.1839214047376095
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.016608102847806137
  uncertainty: 0.0070922638366320324
  source: 'twin experiment, case poly_strong: polydispersity 0.2; truth seeds [100802, 110802, 120802,
    130802, 140802]'
- id: inclined_plate_3_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.009478808272108048
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.0006000085636244394
  uncertainty: 0.03726279008457938
  source: 'twin experiment, case poly_strong: polydispersity 0.2; truth seeds [100803, 110803, 120803,
    130803, 140803]'
- id: inclined_plate_3_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.139545609592136
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.008833237087182208
  uncertainty: 0.0023256037009882
  source: 'twin experiment, case poly_strong: polydispersity 0.2; truth seeds [100803, 110803, 120803,
    130803, 140803]'
- id: inclined_plate_4_restitution
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.07917514723265559
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.006619042308650007
  uncertainty: 0.034371486426789444
  source: 'twin experiment, case poly_strong: polydispersity 0.2; truth seeds [100804, 110804, 120804,
    130804, 140804]'
- id: inclined_plate_4_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.13692809497948952
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.011447188740285323
  uncertainty: 0.002682395196624869
  source: 'twin experiment, case poly_strong: polydispersity 0.2; truth seeds [100804, 110804, 120804,
    130804, 140804]'
- id: incline_sliding_5_friction
  experiment: incline_sliding
  condition:
    partner: steel
  observable: friction
  unit: ''
  kind: measured
  value: 0.5036702532317284
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.025183512661586423
  uncertainty: 0.007963725949430227
  source: 'twin experiment, case poly_strong: polydispersity 0.2; truth seeds [100805, 110805, 120805,
    130805, 140805]'
- id: incline_sliding_6_friction
  experiment: incline_sliding
  condition:
    partner: leaf
  observable: friction
  unit: ''
  kind: measured
  value: 0.5565292319265877
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.027826461596329382
  uncertainty: 0.008799499786760574
  source: 'twin experiment, case poly_strong: polydispersity 0.2; truth seeds [100806, 110806, 120806,
    130806, 140806]'
- id: inclined_plate_7_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.12226609479682228
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.01104062836015305
  uncertainty: 0.00521523642815268
  source: 'twin experiment, case poly_strong: polydispersity 0.2; truth seeds [100807, 110807, 120807,
    130807, 140807]'
- id: inclined_plate_7_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.2073694056640966
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.01872545733146792
  uncertainty: 0.007155016580874809
  source: 'twin experiment, case poly_strong: polydispersity 0.2; truth seeds [100807, 110807, 120807,
    130807, 140807]'
- id: inclined_plate_8_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: restitution
  unit: ''
  kind: measured
  value: 0.12097055404694688
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.007657436071171738
  uncertainty: 0.023434868080394043
  source: 'twin experiment, case poly_strong: polydispersity 0.2; truth seeds [100808, 110808, 120808,
    130808, 140808]'
- id: inclined_plate_8_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.18023288029608964
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.011408741322742475
  uncertainty: 0.003817611026125215
  source: 'twin experiment, case poly_strong: polydispersity 0.2; truth seeds [100808, 110808, 120808,
    130808, 140808]'
