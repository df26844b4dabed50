# Broken leaf: flat piece of 2.40 cm^2 (CV 6.13 %), 38.24 % of mass. Thickness = raft sphere
# diameter (the study gives none; see warpdem.shapes.builders for the default's reasoning).
_target_: warpdem.config.ShapeSpec
name: broken_leaf
kind: leaf
material: leaf
mass_share: 0.3824
area: 2.40e-4
thickness: 1.5e-3
cv_area: 0.0613
resolution: 1.0
size_classes: 3   # discrete sizes per varying dimension reproducing the measured mean and CV
