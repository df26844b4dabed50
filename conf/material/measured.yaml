# Measured intrinsic parameters of the study (Mu et al. 2021). Stem E = 15.34 MPa was measured
# together with G = 6 MPa and nu = 0.28; E = 2G(1+nu) = 15.36 MPa agrees within 0.2 %, so the
# material is given by G and nu. Leaf nu and G are the screening mid levels (x1, x2).
_target_: warpdem.config.MaterialSet
name: measured
stem: {density: 987.91, shear_modulus: 6.0e6, poisson_ratio: 0.28}
leaf: {density: 785.36, shear_modulus: 253.0e6, poisson_ratio: 0.35}
steel: {density: 7850.0, shear_modulus: 7.0e10, poisson_ratio: 0.30}
