"""Particle shapes as rigid multi-sphere clumps, their mass properties and size distributions.

Pure NumPy/SciPy (no Warp): the engine builder calls these to make clump templates.
"""

from warpdem.shapes.builders import (
    STUDY_TYPES,
    ClumpShape,
    StudyType,
    covered_planform_area,
    leaf,
    rod,
    sphere,
    study_shape,
)
from warpdem.shapes.mass import MassProperties, mass_properties, to_principal_frame

__all__ = ["MassProperties", "mass_properties", "to_principal_frame", "ClumpShape", "StudyType",
           "STUDY_TYPES", "covered_planform_area", "leaf", "rod", "sphere", "study_shape"]
