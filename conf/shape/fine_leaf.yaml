# Finely shredded leaf: flat piece of 1.5 cm^2 (CV 4.35 %), 23.34 % of mass
_target_: warpdem.config.ShapeSpec
name: fine_leaf
kind: leaf
material: leaf
mass_share: 0.2334
area: 1.5e-4
thickness: 1.5e-3
cv_area: 0.0435
resolution: 1.0
size_classes: 3   # discrete sizes per varying dimension reproducing the measured mean and CV
