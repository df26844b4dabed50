# Measured values of the reference study: Mu, Qi, Zhang, Lv, Zhang, Wang, "DEM parameters of broken
# sweet-potato seedlings", American Journal of Biochemistry and Biotechnology 17(2):256-266, 2021,
# doi 10.3844/ajbbsp.2021.256.266 (summarised in shared/spec/sweet-potato-study.md).
#
# Format: see warpdem/measure/records.py and warpdem/data/README.md. Units SI, angles in degrees.
# kind: measured  -> the study's measured mean, with its stated CV; "uncertainty" (sd of the mean,
#                    sd / sqrt(n_repeats), sd = value * CV / 100) is derived on load where the
#                    number of repeats is stated; where it is not, only the single-reading sd is known.
# kind: range     -> the study reports only a range (static friction); not a measured mean.
# Not in this file, because they are not measurements: the study's simulation inputs (Table 8:
# stem density 998.91 and leaf density 885.36 kg/m^3, which differ from the measured values below)
# and the 45 steel properties it took from the literature (7850 kg/m^3, Poisson 0.30, G 7e4 MPa).
format: warpdem-measurements
version: 1
description: Broken sweet-potato seedlings, measured values of Mu et al. 2021
provenance:
  compiled_from: shared/spec/sweet-potato-study.md
  compiled_by: hand, from the study's reported figures
records:
  # ---- bulk test: angle of repose by lifting a steel cylinder ----
  - id: aor_cylinder_lift
    experiment: cylinder_lift
    condition: {cylinder_diameter: 0.16, cylinder_height: 0.48, lift_speed: 0.05, base: steel}
    observable: angle_of_repose
    kind: measured
    value: 40.12
    cv_percent: 2.36
    n_repeats: 5
    source: Mu et al. 2021, physical cylinder-lift test
    note: mean of five repeats; uncertainty = sd / sqrt(5)

  # ---- inclined-plate collision test: coefficient of restitution of a stem ----
  - id: e_stem_stem
    experiment: inclined_plate
    condition: {body: stem, partner: stem, plate_angle: 45}
    observable: restitution
    kind: measured
    value: 0.32
    cv_percent: 6.33
    n_repeats: 25
    source: Mu et al. 2021, inclined-plate collision test
    note: &e_note >-
      50 stems, 25 per receiving-plate height; n_repeats = 25 assumes one e per pair of throws
      (the study does not say how the CV was formed). h0, h1, h2 are not stated in the source.
  - id: e_stem_leaf
    experiment: inclined_plate
    condition: {body: stem, partner: leaf, plate_angle: 45}
    observable: restitution
    kind: measured
    value: 0.28
    cv_percent: 8.36
    n_repeats: 25
    source: Mu et al. 2021, inclined-plate collision test
    note: *e_note
  - id: e_stem_steel
    experiment: inclined_plate
    condition: {body: stem, partner: steel, plate_angle: 45}
    observable: restitution
    kind: measured
    value: 0.44
    cv_percent: 9.03
    n_repeats: 25
    source: Mu et al. 2021, inclined-plate collision test
    note: *e_note

  # ---- inclined-plane sliding test: static friction, reported as ranges only ----
  - {id: mu_stem_stem, experiment: incline_sliding, condition: {body: stem, partner: stem},
     observable: friction, kind: range, range: [0.2, 0.8], source: "Mu et al. 2021, inclined-plane sliding test"}
  - {id: mu_stem_leaf, experiment: incline_sliding, condition: {body: stem, partner: leaf},
     observable: friction, kind: range, range: [0.3, 0.6], source: "Mu et al. 2021, inclined-plane sliding test"}
  - {id: mu_leaf_leaf, experiment: incline_sliding, condition: {body: leaf, partner: leaf},
     observable: friction, kind: range, range: [0.3, 0.8], source: "Mu et al. 2021, inclined-plane sliding test"}
  - {id: mu_stem_steel, experiment: incline_sliding, condition: {body: stem, partner: steel},
     observable: friction, kind: range, range: [0.3, 0.8], source: "Mu et al. 2021, inclined-plane sliding test"}
  - {id: mu_leaf_steel, experiment: incline_sliding, condition: {body: leaf, partner: steel},
     observable: friction, kind: range, range: [0.3, 0.7], source: "Mu et al. 2021, inclined-plane sliding test"}

  # ---- particle density by water displacement ----
  - id: rho_stem
    experiment: density
    condition: {material: stem}
    observable: particle_density
    kind: measured
    value: 987.91
    cv_percent: 3.34
    source: Mu et al. 2021, water displacement
    note: &rho_note >-
      number of samples not stated: only the single-reading sd (from the CV) is known. The study's
      simulations used a different value (Table 8), see the header.
  - id: rho_leaf
    experiment: density
    condition: {material: leaf}
    observable: particle_density
    kind: measured
    value: 785.36
    cv_percent: 3.69
    source: Mu et al. 2021, water displacement
    note: *rho_note

  # ---- stem compression test (no CV stated) ----
  - {id: E_stem, experiment: compression, condition: {material: stem}, observable: elastic_modulus,
     kind: measured, value: 15.34e+6, source: "Mu et al. 2021, compression test", note: 15.34 MPa}
  - {id: G_stem, experiment: compression, condition: {material: stem}, observable: shear_modulus,
     kind: measured, value: 6.0e+6, source: "Mu et al. 2021, compression test", note: 6 MPa}
  - {id: nu_stem, experiment: compression, condition: {material: stem}, observable: poisson_ratio,
     kind: measured, value: 0.28, source: "Mu et al. 2021, compression test"}

  # ---- particle geometry of the four model types (measured means and CVs; repeats not stated) ----
  - {id: len_long_stem, experiment: particle_geometry, condition: {particle_type: long_stem},
     observable: length, kind: measured, value: 0.03573, cv_percent: 10.06, source: Mu et al. 2021,
     note: "model length 30 mm"}
  - {id: dia_long_stem, experiment: particle_geometry, condition: {particle_type: long_stem},
     observable: diameter, kind: measured, value: 0.0067, cv_percent: 6.77, source: Mu et al. 2021,
     note: "model diameter 7 mm"}
  - {id: len_short_stem, experiment: particle_geometry, condition: {particle_type: short_stem},
     observable: length, kind: measured, value: 0.01456, cv_percent: 8.35, source: Mu et al. 2021,
     note: "model length 15 mm"}
  - {id: dia_short_stem, experiment: particle_geometry, condition: {particle_type: short_stem},
     observable: diameter, kind: measured, value: 0.00456, cv_percent: 3.72, source: Mu et al. 2021,
     note: "model diameter 5 mm"}
  - {id: area_broken_leaf, experiment: particle_geometry, condition: {particle_type: broken_leaf},
     observable: area, kind: measured, value: 2.40e-4, cv_percent: 6.13, source: Mu et al. 2021}
  - {id: area_fine_leaf, experiment: particle_geometry, condition: {particle_type: fine_leaf},
     observable: area, kind: measured, value: 1.5e-4, cv_percent: 4.35, source: Mu et al. 2021}
  - {id: share_long_stem, experiment: particle_geometry, condition: {particle_type: long_stem},
     observable: mass_fraction, kind: measured, value: 0.2032, source: Mu et al. 2021}
  - {id: share_short_stem, experiment: particle_geometry, condition: {particle_type: short_stem},
     observable: mass_fraction, kind: measured, value: 0.1810, source: Mu et al. 2021}
  - {id: share_broken_leaf, experiment: particle_geometry, condition: {particle_type: broken_leaf},
     observable: mass_fraction, kind: measured, value: 0.3824, source: Mu et al. 2021}
  - {id: share_fine_leaf, experiment: particle_geometry, condition: {particle_type: fine_leaf},
     observable: mass_fraction, kind: measured, value: 0.2334, source: Mu et al. 2021}
