# Long stem: model 30 mm x 7 mm (measured 35.73 mm, CV 10.06 %; 6.7 mm, CV 6.77 %), 20.32 % of mass
_target_: warpdem.config.ShapeSpec
name: long_stem
kind: rod
material: stem
mass_share: 0.2032
length: 0.030
diameter: 0.007
cv_length: 0.1006
cv_diameter: 0.0677
resolution: 1.0
size_classes: 3   # discrete sizes per varying dimension reproducing the measured mean and CV
