format: warpdem-measurements
version: 1
description: twin case null_1
provenance:
  warpdem_version: 0.1.0
  git_revision: 4174934f1623d8454e1b60562e3021a7ec88dabc-dirty
  seed: -1
  host: vm
  python: 3.11.7
  created_utc: '2026-12-22T05:30:25Z'
records:
- id: inclined_plate_0_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.059857224564042466
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.005405107378133034
  uncertainty: 0.0012400611074317514
  source: 'twin experiment, case null_1: none 0; truth seeds [101300, 111300, 121300, 131300, 141300]'
- id: inclined_plate_0_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.05
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.09107755535630854
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.00822430324867466
  uncertainty: 0.0021667007425152447
  source: 'twin experiment, case null_1: none 0; truth seeds [101300, 111300, 121300, 131300, 141300]'
- id: inclined_plate_1_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.08505413271188655
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.007680388183883355
  uncertainty: 0.0017523743811666311
  source: 'twin experiment, case null_1: none 0; truth seeds [101301, 111301, 121301, 131301, 141301]'
- id: inclined_plate_1_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.13431447642706051
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.012128597221363564
  uncertainty: 0.0029937646022934594
  source: 'twin experiment, case null_1: none 0; truth seeds [101301, 111301, 121301, 131301, 141301]'
- id: inclined_plate_2_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.11182568680138277
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.010097859518164864
  uncertainty: 0.007410595679642089
  source: 'twin experiment, case null_1: none 0; truth seeds [101302, 111302, 121302, 131302, 141302]'
- id: inclined_plate_2_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.1789210554527971
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.01615657130738758
  uncertainty: 0.010844616623245013
  source: 'twin experiment, case null_1: none 0; truth seeds [101302, 111302, 121302, 131302, 141302]'
- id: inclined_plate_3_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: 0.019721599159535752
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.0012483772267986133
  uncertainty: 0.08572927788593909
  source: 'twin experiment, case null_1: none 0; truth seeds [101303, 111303, 121303, 131303, 141303]'
- id: inclined_plate_3_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.14249190266181858
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.009019737438493117
  uncertainty: 0.0021796655757667922
  source: 'twin experiment, case null_1: none 0; truth seeds [101303, 111303, 121303, 131303, 141303]'
- id: inclined_plate_4_restitution
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: restitution
  unit: ''
  kind: measured
  value: -0.025127940114655464
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.0021006957935851968
  uncertainty: 0.09217880969157266
  source: 'twin experiment, case null_1: none 0; truth seeds [101304, 111304, 121304, 131304, 141304]'
- id: inclined_plate_4_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: leaf
    drop_height: 0.2
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.1270637585319975
  cv_percent: 8.36
  n_repeats: 25
  sd: 0.01062253021327499
  uncertainty: 0.0028935254985513865
  source: 'twin experiment, case null_1: none 0; truth seeds [101304, 111304, 121304, 131304, 141304]'
- id: incline_sliding_5_friction
  experiment: incline_sliding
  condition:
    partner: steel
  observable: friction
  unit: ''
  kind: measured
  value: 0.5025373442506607
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.025126867212533033
  uncertainty: 0.007945813085621053
  source: 'twin experiment, case null_1: none 0; truth seeds [101305, 111305, 121305, 131305, 141305]'
- id: incline_sliding_6_friction
  experiment: incline_sliding
  condition:
    partner: leaf
  observable: friction
  unit: ''
  kind: measured
  value: 0.5699316985901142
  cv_percent: 5.0
  n_repeats: 10
  sd: 0.028496584929505707
  uncertainty: 0.00901141139136668
  source: 'twin experiment, case null_1: none 0; truth seeds [101306, 111306, 121306, 131306, 141306]'
- id: inclined_plate_7_landing_distance_s1
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s1
  unit: ''
  kind: measured
  value: 0.1308617453794834
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.01181681560776735
  uncertainty: 0.0038614399029856415
  source: 'twin experiment, case null_1: none 0; truth seeds [101307, 111307, 121307, 131307, 141307]'
- id: inclined_plate_7_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: steel
    drop_height: 0.8
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.21523816079625926
  cv_percent: 9.03
  n_repeats: 25
  sd: 0.01943600591990221
  uncertainty: 0.008589233366875214
  source: 'twin experiment, case null_1: none 0; truth seeds [101307, 111307, 121307, 131307, 141307]'
- id: inclined_plate_8_restitution
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: restitution
  unit: ''
  kind: measured
  value: 0.055677383148235955
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.003524378353283336
  uncertainty: 0.027110568165392267
  source: 'twin experiment, case null_1: none 0; truth seeds [101308, 111308, 121308, 131308, 141308]'
- id: inclined_plate_8_landing_distance_s2
  experiment: inclined_plate
  condition:
    partner: stem
    drop_height: 0.5
  observable: landing_distance_s2
  unit: ''
  kind: measured
  value: 0.1774016713686578
  cv_percent: 6.33
  n_repeats: 25
  sd: 0.01122952579763604
  uncertainty: 0.003802154105164833
  source: 'twin experiment, case null_1: none 0; truth seeds [101308, 111308, 121308, 131308, 141308]'
