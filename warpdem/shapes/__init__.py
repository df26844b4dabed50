"""Particle shapes as rigid multi-sphere clumps, their mass properties and size distributions.

Pure NumPy/SciPy (no Warp): the engine builder calls these to make clump templates.
"""

from warpdem.shapes.builders import (
    STUDY_TYPES,
    ClumpShape,
    StudyType,
    covered_planform_area,
    from_stl,
    leaf,
    rod,
    sphere,
    study_shape,
)
from warpdem.shapes.distributions import (
    SizeClasses,
    sample_classes,
    sample_scale_factors,
    scale_shape,
    size_class_templates,
    size_classes,
    size_classes_for,
    truncated_normal_factors,
)
from warpdem.shapes.fractions import (
    mean_particle_mass,
    number_fractions,
    particle_counts,
    realised_mass_shares,
    shares_from_rates,
)
from warpdem.shapes.mass import MassProperties, mass_properties, to_principal_frame

__all__ = ["MassProperties", "mass_properties", "to_principal_frame", "ClumpShape", "StudyType",
           "STUDY_TYPES", "covered_planform_area", "from_stl", "leaf", "rod", "sphere", "study_shape",
           "SizeClasses", "sample_classes", "sample_scale_factors", "scale_shape", "size_class_templates",
           "size_classes", "size_classes_for", "truncated_normal_factors",
           "mean_particle_mass", "number_fractions", "particle_counts", "realised_mass_shares",
           "shares_from_rates"]
