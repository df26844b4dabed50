"""Materials and the material x material table of pair properties.

A wall is a material too (e.g. 45 steel). Pair properties are symmetric; a pair not given
explicitly is an error at build time, so no contact ever runs with silent defaults.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from warpdem.engine.damping import damping_beta
from warpdem.errors import ConfigError, check_range


@dataclass
class Material:
    """An elastic material.

    Attributes:
        name: unique name, used as the key in pair tables.
        density: [kg/m^3] particle (true) density, > 0.
        shear_modulus: [Pa] G, > 0.
        poisson_ratio: [-] nu in (-1, 0.5).
        youngs_modulus: [Pa] E = 2 G (1 + nu); give either E or G.
    """

    name: str
    density: float
    poisson_ratio: float
    shear_modulus: float | None = None
    youngs_modulus: float | None = None

    def __post_init__(self):
        f = f"material.{self.name}"
        self.density = check_range(f"{f}.density", self.density, 0.0, None, low_open=True)
        self.poisson_ratio = check_range(f"{f}.poisson_ratio", self.poisson_ratio, -1.0, 0.5,
                                         low_open=True, high_open=True)
        if self.shear_modulus is None and self.youngs_modulus is None:
            raise ConfigError(f"{f}: give shear_modulus or youngs_modulus (both missing)")
        if self.shear_modulus is not None:
            self.shear_modulus = check_range(f"{f}.shear_modulus", self.shear_modulus, 0.0, None,
                                             low_open=True)
            implied_e = 2.0 * self.shear_modulus * (1.0 + self.poisson_ratio)
            if self.youngs_modulus is not None:
                e = check_range(f"{f}.youngs_modulus", self.youngs_modulus, 0.0, None, low_open=True)
                if abs(e - implied_e) > 1e-3 * implied_e:
                    raise ConfigError(
                        f"{f}: youngs_modulus = {e!r} disagrees with E = 2G(1+nu) = {implied_e!r}; "
                        "give one of the two")
            self.youngs_modulus = implied_e
        else:
            self.youngs_modulus = check_range(f"{f}.youngs_modulus", self.youngs_modulus, 0.0, None,
                                              low_open=True)
            self.shear_modulus = self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))


@dataclass
class PairProperties:
    """Contact properties of one material pair.

    Attributes:
        restitution: [-] coefficient of restitution e in (0, 1].
        static_friction: [-] Coulomb mu_s >= 0.
        rolling_friction: [-] mu_r >= 0 (meaning depends on the rolling model).
        cohesion_energy_density: [J/m^3] SJKR k >= 0.
    """

    restitution: float
    static_friction: float
    rolling_friction: float = 0.0
    cohesion_energy_density: float = 0.0

    def validate(self, where: str) -> "PairProperties":
        self.restitution = check_range(f"{where}.restitution", self.restitution, 0.0, 1.0,
                                       low_open=True)
        self.static_friction = check_range(f"{where}.static_friction", self.static_friction, 0.0)
        self.rolling_friction = check_range(f"{where}.rolling_friction", self.rolling_friction, 0.0)
        self.cohesion_energy_density = check_range(
            f"{where}.cohesion_energy_density", self.cohesion_energy_density, 0.0)
        return self


@dataclass
class MaterialTable:
    """Materials by index and the symmetric pair table.

    `pairs` maps frozenset-like keys (name_a, name_b) in either order to PairProperties.
    """

    materials: list[Material] = field(default_factory=list)
    pairs: dict[tuple[str, str], PairProperties] = field(default_factory=dict)

    def add_material(self, material: Material) -> int:
        if any(m.name == material.name for m in self.materials):
            raise ConfigError(f"material name {material.name!r} is defined twice")
        self.materials.append(material)
        return len(self.materials) - 1

    def index(self, name: str) -> int:
        for i, m in enumerate(self.materials):
            if m.name == name:
                return i
        raise ConfigError(f"material {name!r} is not defined; known: {[m.name for m in self.materials]}")

    def set_pair(self, a: str, b: str, props: PairProperties):
        self.index(a), self.index(b)
        self.pairs[(a, b)] = props.validate(f"interaction.{a}_{b}")
        self.pairs.pop((b, a), None) if a != b else None

    def pair(self, a: str, b: str) -> PairProperties:
        p = self.pairs.get((a, b)) or self.pairs.get((b, a))
        if p is None:
            raise ConfigError(f"interaction between materials {a!r} and {b!r} is not defined")
        return p

    def effective_arrays(self, used: set[tuple[int, int]] | None = None,
                         damping: str = "restitution_exact") -> dict[str, np.ndarray]:
        """Flattened (nm*nm,) float64 arrays of E*, G*, beta, mu_s, mu_r, k_cohesion, e.

        Only pairs in `used` (index pairs) must be defined; others get zeros and are never
        looked up. `damping` picks how beta follows from e (warpdem.engine.damping).
        """
        nm = len(self.materials)
        out = {k: np.zeros(nm * nm) for k in
               ("e_star", "g_star", "beta", "mu_s", "mu_r", "cohesion", "restitution")}
        for i, mi in enumerate(self.materials):
            for j, mj in enumerate(self.materials):
                k = i * nm + j
                ei, ej, gi, gj = mi.youngs_modulus, mj.youngs_modulus, mi.shear_modulus, mj.shear_modulus
                out["e_star"][k] = 1.0 / ((1 - mi.poisson_ratio ** 2) / ei + (1 - mj.poisson_ratio ** 2) / ej)
                out["g_star"][k] = 1.0 / ((2 - mi.poisson_ratio) / gi + (2 - mj.poisson_ratio) / gj)
                has = (mi.name, mj.name) in self.pairs or (mj.name, mi.name) in self.pairs
                if not has:
                    if used is not None and ((i, j) in used or (j, i) in used):
                        self.pair(mi.name, mj.name)  # raises with the names
                    continue
                p = self.pair(mi.name, mj.name)
                out["beta"][k] = damping_beta(p.restitution, damping)
                out["mu_s"][k] = p.static_friction
                out["mu_r"][k] = p.rolling_friction
                out["cohesion"][k] = p.cohesion_energy_density
                out["restitution"][k] = p.restitution
        return out
