"""The reduced-stiffness rule of a scale (`scale.stiffness_cap`), in one place for the engine's
material table, the calibration's factor check and its material card. Pure Python."""

from __future__ import annotations

#: materials a cap never softens: the walls' steel (its stiffness sets no particle time step)
CAP_EXEMPT = frozenset({"steel"})


def simulated_shear_modulus(material: str, shear_modulus: float, stiffness_cap: float | None) -> float:
    """The shear modulus [Pa] a material is simulated with under `stiffness_cap` [Pa] (None: no cap)."""
    if stiffness_cap is not None and material not in CAP_EXEMPT and shear_modulus > stiffness_cap:
        return float(stiffness_cap)
    return float(shear_modulus)
