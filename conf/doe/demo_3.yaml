# A small calibration for the demo: three of the study's four significant factors, those that
# act on a pile of stem-material spheres (x3, x5, x8); Plackett-Burman levels from the study.
factors:
  - {name: x3, path: interaction.stem_stem.static_friction, low: 0.30, high: 0.60, label: static friction stem-stem}
  - {name: x5, path: interaction.stem_steel.static_friction, low: 0.30, high: 0.80, label: static friction stem-steel}
  - {name: x8, path: interaction.stem_stem.rolling_friction, low: 0.05, high: 0.30, label: rolling friction stem-stem}
