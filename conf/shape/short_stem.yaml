# Short stem: model 15 mm x 5 mm (measured 14.56 mm, CV 8.35 %; 4.56 mm, CV 3.72 %), 18.10 % of mass
_target_: warpdem.config.ShapeSpec
name: short_stem
kind: rod
material: stem
mass_share: 0.1810
length: 0.015
diameter: 0.005
cv_length: 0.0835
cv_diameter: 0.0372
resolution: 1.0
size_classes: 3   # discrete sizes per varying dimension reproducing the measured mean and CV
