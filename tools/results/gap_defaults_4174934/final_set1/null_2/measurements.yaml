format: warpdem-measurements
version: 1
description: twin case null_2
provenance:
  warpdem_version: 0.1.0
  git_revision: 4174934f1623d8454e1b60562e3021a7ec88dabc-dirty
  seed: -1
  host: vm
  python: 3.11.7
  created_utc: '2026-12-22T05:48:15Z'
records:
- id: inclined_plate_0_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.059968039832978784
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.005415113996917984
  uncertainty: 0.0013093842526536662
  source: 'twin experiment, case null_2: none 0; truth seeds [101400, 111400, 121400, 131400, 141400]'
- id: inclined_plate_0_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.09208394709267072
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.008315180422468165
  uncertainty: 0.0022188208580703602
  source: 'twin experiment, case null_2: none 0; truth seeds [101400, 111400, 121400, 131400, 141400]'
- id: inclined_plate_1_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.0866101403290826
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.007820895671716158
  uncertainty: 0.0028040324787576014
  source: 'twin experiment, case null_2: none 0; truth seeds [101401, 111401, 121401, 131401, 141401]'
- id: inclined_plate_1_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.13680593929969131
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.012353576318762126
  uncertainty: 0.004107069844120648
  source: 'twin experiment, case null_2: none 0; truth seeds [101401, 111401, 121401, 131401, 141401]'
- id: inclined_plate_2_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.11019129484556747
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.009950273924554743
  uncertainty: 0.0032083074252723634
  source: 'twin experiment, case null_2: none 0; truth seeds [101402, 111402, 121402, 131402, 141402]'
- id: inclined_plate_2_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.1789001787430483
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.01615468614049726
  uncertainty: 0.005725409822462582
  source: 'twin experiment, case null_2: none 0; truth seeds [101402, 111402, 121402, 131402, 141402]'
- id: inclined_plate_3_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.056439195143258014
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.0035726010525682322
  uncertainty: 0.06130209099775525
  source: 'twin experiment, case null_2: none 0; truth seeds [101403, 111403, 121403, 131403, 141403]'
- id: inclined_plate_3_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.14099580643684045
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.008925034547452
  uncertainty: 0.0021598803174114104
  source: 'twin experiment, case null_2: none 0; truth seeds [101403, 111403, 121403, 131403, 141403]'
- id: inclined_plate_4_restitution
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.11327846822552891
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.009470079943654217
  uncertainty: 0.027400869267568264
  source: 'twin experiment, case null_2: none 0; truth seeds [101404, 111404, 121404, 131404, 141404]'
- id: inclined_plate_4_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.12815888447138316
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.01071408274180763
  uncertainty: 0.0025734195473635572
  source: 'twin experiment, case null_2: none 0; truth seeds [101404, 111404, 121404, 131404, 141404]'
- id: incline_sliding_5_friction
  experiment: incline_sliding
  condition:
    partner: steel
  observable: friction
  unit: ''
  kind: measured
  value: 0.49931215477973206
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.024965607738986605
  uncertainty: 0.007894818362552415
  source: 'twin experiment, case null_2: none 0; truth seeds [101405, 111405, 121405, 131405, 141405]'
- id: incline_sliding_6_friction
  experiment: incline_sliding
  condition:
    partner: leaf
  observable: friction
  unit: ''
  kind: measured
  value: 0.5640813733362682
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.028204068666813412
  uncertainty: 0.008918909627091902
  source: 'twin experiment, case null_2: none 0; truth seeds [101406, 111406, 121406, 131406, 141406]'
- id: inclined_plate_7_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.14158790516762226
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.01278538783663629
  uncertainty: 0.007403140792413526
  source: 'twin experiment, case null_2: none 0; truth seeds [101407, 111407, 121407, 131407, 141407]'
- id: inclined_plate_7_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.22261144598655683
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.02010181357258608
  uncertainty: 0.00995312082896353
  source: 'twin experiment, case null_2: none 0; truth seeds [101407, 111407, 121407, 131407, 141407]'
- id: inclined_plate_8_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.17106922405384117
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.010828681882608146
  uncertainty: 0.0034792756084422757
  source: 'twin experiment, case null_2: none 0; truth seeds [101408, 111408, 121408, 131408, 141408]'
