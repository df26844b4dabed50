# The densities the study's simulations used (its Table 8): 998.91 and 885.36 kg/m^3, which
# differ from its own measurements (987.91, 785.36; material=measured). Kept as its own preset
# so the difference is visible and testable.
_target_: warpdem.config.MaterialSet
name: table8
stem: {density: 998.91, shear_modulus: 6.0e6, poisson_ratio: 0.28}
leaf: {density: 885.36, shear_modulus: 253.0e6, poisson_ratio: 0.35}
steel: {density: 7850.0, shear_modulus: 7.0e10, poisson_ratio: 0.30}
