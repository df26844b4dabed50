"""Config plugin classes: every option of every Hydra config group instantiates one of these
(or an engine class) through `_target_`. They turn config values into engine objects."""

from __future__ import annotations

import copy
from dataclasses import dataclass, field

from warpdem.engine.contact.models import ContactLaw, HertzNormal, MindlinTangential, NullCohesion, NullRolling
from warpdem.engine.damping import DAMPING_MODELS
from warpdem.engine.materials import Material, MaterialTable, PairProperties
from warpdem.errors import ConfigError, check_range


class MaterialSet:
    """`material/`: named materials, e.g. stem, leaf, steel, each a dict of Material fields."""

    def __init__(self, name: str = "custom", **materials):
        self.name = name
        if not materials:
            raise ConfigError("material: no materials given")
        self.materials = {}
        for key, fields in materials.items():
            f = dict(fields)
            f.pop("name", None)
            self.materials[key] = Material(name=key, **f)

    def table(self, stiffness_cap: float | None = None) -> tuple[MaterialTable, dict]:
        """A MaterialTable; with `stiffness_cap` [Pa] particle materials' shear moduli are capped
        (reduced stiffness, an explicit scale option). Returns the table and what was reduced."""
        mt = MaterialTable()
        reduced = {}
        for key, m in self.materials.items():
            m = copy.copy(m)
            if stiffness_cap is not None and key != "steel" and m.shear_modulus > stiffness_cap:
                reduced[key] = {"shear_modulus": m.shear_modulus, "used": stiffness_cap}
                m = Material(name=m.name, density=m.density, poisson_ratio=m.poisson_ratio,
                             shear_modulus=stiffness_cap)
            mt.add_material(m)
        return mt, reduced


class InteractionTable:
    """`interaction/`: pair properties keyed "a_b" (material names), e.g. stem_steel."""

    def __init__(self, name: str = "custom", **pairs):
        self.name = name
        self.pairs = {}
        for key, fields in pairs.items():
            self.pairs[key] = PairProperties(**dict(fields))

    def apply(self, mt: MaterialTable):
        names = [m.name for m in mt.materials]
        for key, props in self.pairs.items():
            # material names may contain "_", so try every split point
            for cut in range(1, len(key)):
                if key[cut] == "_" and key[:cut] in names and key[cut + 1:] in names:
                    mt.set_pair(key[:cut], key[cut + 1:], copy.copy(props))
                    break
            else:
                raise ConfigError(f"interaction.{key}: not of the form <material>_<material> with "
                                  f"materials {names}")


class ContactConfig:
    """`contact/`: the sub-model choices and how beta follows from e."""

    def __init__(self, normal=None, tangential=None, rolling=None, cohesion=None,
                 damping: str = "restitution_exact", name: str = "custom"):
        if damping not in DAMPING_MODELS:
            raise ConfigError(f"contact.damping = {damping!r} is not one of {list(DAMPING_MODELS)}")
        self.name = name
        self.damping = damping
        self._law = ContactLaw(normal=normal or HertzNormal(), tangential=tangential or MindlinTangential(),
                               rolling=rolling or NullRolling(), cohesion=cohesion or NullCohesion())

    def law(self) -> ContactLaw:
        return self._law


@dataclass
class ShapeSpec:
    """`shape/`: one particle type as a clump built from geometry.

    kind: rod (length, diameter [m]) | leaf (area [m^2], thickness [m]) | sphere (diameter).
    resolution: sphere density relative to the builder default. cv_*: size CVs (fractions);
    size_classes: discrete sizes that reproduce mean and CV (1 = all at the mean size).
    mass_share: fraction of the mixture's mass. material: material name.
    """

    name: str
    kind: str
    material: str
    mass_share: float = 1.0
    length: float | None = None
    diameter: float | None = None
    area: float | None = None
    thickness: float | None = None
    aspect: float = 1.5
    resolution: float = 1.0
    cv_length: float = 0.0
    cv_diameter: float = 0.0
    cv_area: float = 0.0
    size_classes: int = 1

    def __post_init__(self):
        if self.kind not in ("rod", "leaf", "sphere"):
            raise ConfigError(f"shape.{self.name}.kind = {self.kind!r} is not one of rod, leaf, sphere")
        check_range(f"shape.{self.name}.mass_share", self.mass_share, 0.0, 1.0)
        check_range(f"shape.{self.name}.resolution", self.resolution, 0.0, None, low_open=True)

    def build(self, resolution_factor: float = 1.0, thickness: float | None = None):
        """The ClumpShape at mean size (warpdem.shapes.builders)."""
        from warpdem.shapes import builders

        res = self.resolution * resolution_factor
        if self.kind == "rod":
            spacing = self.diameter * (1 - builders.DEFAULT_ROD_OVERLAP) / res
            # at most 0.8 d: size classes stretch the length at the same sphere count, and
            # neighbouring spheres must keep touching
            spacing = min(spacing, 0.8 * self.diameter)
            return builders.rod(self.length, self.diameter, spacing=spacing, name=self.name)
        if self.kind == "leaf":
            t = thickness or self.thickness or builders.DEFAULT_LEAF_THICKNESS
            ratio = min(builders.DEFAULT_LEAF_SPACING_RATIO / res, 1.0)
            return builders.leaf(self.area, t, aspect=self.aspect, spacing_ratio=ratio, name=self.name)
        return builders.sphere(self.diameter, name=self.name)


@dataclass
class Scale:
    """`scale/`: how big and how long, per experiment, plus explicit cost reductions.

    stiffness_cap: [Pa] cap on particle shear moduli (reduced stiffness, recorded in results);
    resolution: factor on every shape's sphere resolution; leaf_thickness: [m] raft sphere
    diameter override; dt_fraction: fraction of the critical time step; sections per experiment
    (cylinder_lift, inclined_plate, incline_sliding, pour_settle) with their sizes and counts.
    """

    name: str
    stiffness_cap: float | None = None
    resolution: float = 1.0
    leaf_thickness: float | None = None
    dt_fraction: float = 0.2
    cylinder_lift: dict = field(default_factory=dict)
    inclined_plate: dict = field(default_factory=dict)
    incline_sliding: dict = field(default_factory=dict)
    pour_settle: dict = field(default_factory=dict)

    def section(self, experiment: str) -> dict:
        return dict(getattr(self, experiment, {}) or {})


@dataclass
class DeviceSpec:
    """`device/`: Warp device, CPU host threads for the contact kernel, and how often the
    cylinder lift's (large) models sort their storage by cell (steps; 0 never; None: the
    engine's default, Simulation.sort_interval)."""

    name: str = "cpu"
    threads: int = 1
    sort_interval: int | None = None

    def __post_init__(self):
        import os

        if self.sort_interval is not None and (isinstance(self.sort_interval, bool) or not isinstance(
                self.sort_interval, int) or self.sort_interval < 0):
            raise ConfigError(f"device.sort_interval = {self.sort_interval!r}: steps between sorts of the "
                              f"storage by cell; allowed: null (the engine's default) or an integer >= 0 (0: never)")

        cpus = os.cpu_count() or 1
        if isinstance(self.threads, bool) or not isinstance(self.threads, int) or not 1 <= self.threads <= cpus:
            raise ConfigError(f"device.threads = {self.threads!r}: host threads of one simulation; allowed: "
                              f"an integer in [1, {cpus}] (this machine's CPUs; with several threads give "
                              f"each simulation its own cores: parallel jobs x threads <= CPUs)")

    def resolve(self) -> str:
        import warp as wp

        if self.name.startswith("cuda") and not wp.is_cuda_available():
            raise ConfigError(f"device.name = {self.name!r} but no CUDA device is present; use device=cpu")
        return self.name
