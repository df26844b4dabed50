"""Config plugin classes: every option of every Hydra config group instantiates one of these
(or an engine class) through `_target_`. They turn config values into engine objects."""

from __future__ import annotations

import copy
from collections.abc import Mapping
from dataclasses import dataclass, field

from warpdem.engine.contact.models import ContactLaw, HertzNormal, MindlinTangential, NullCohesion, NullRolling
from warpdem.engine.damping import DAMPING_MODELS
from warpdem.engine.materials import Material, MaterialTable, PairProperties
from warpdem.errors import ConfigError, check_range
from warpdem.stiffness import simulated_shear_modulus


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
            used = simulated_shear_modulus(key, m.shear_modulus, stiffness_cap)
            if used != m.shear_modulus:
                reduced[key] = {"shear_modulus": m.shear_modulus, "used": used}
                m = Material(name=m.name, density=m.density, poisson_ratio=m.poisson_ratio,
                             shear_modulus=used)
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

    kind: rod (length, diameter [m]) | leaf (area [m^2], thickness [m]) | sphere (diameter) |
    stl (path: a closed STL surface, scale: file units to metres, and one of sphere_radius [m]
    or spheres (a target count); filled by shapes.builders.from_stl, mass properties from the
    mesh).
    resolution: sphere density relative to the builder default (stl: count x resolution).
    cv_*: size CVs (fractions; none for stl);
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
    path: str | None = None
    scale: float = 1.0
    sphere_radius: float | None = None
    spheres: int | None = None

    def __post_init__(self):
        if self.kind not in ("rod", "leaf", "sphere", "stl"):
            raise ConfigError(f"shape.{self.name}.kind = {self.kind!r} is not one of rod, leaf, sphere, stl")
        check_range(f"shape.{self.name}.mass_share", self.mass_share, 0.0, 1.0)
        check_range(f"shape.{self.name}.resolution", self.resolution, 0.0, None, low_open=True)
        from warpdem.errors import check_int

        f = f"shape.{self.name}"
        self.size_classes = check_int(f"{f}.size_classes", self.size_classes, 1, None)
        for cv in ("cv_length", "cv_diameter", "cv_area"):  # a CV of 1 or more has no positive sizes
            check_range(f"{f}.{cv}", getattr(self, cv), 0.0, 1.0, high_open=True)
        check_range(f"{f}.aspect", self.aspect, 0.0, None, low_open=True)
        for key in ("length", "diameter", "area", "thickness"):  # the builders check what a kind needs
            if getattr(self, key) is not None:
                check_range(f"{f}.{key}", getattr(self, key), 0.0, None, low_open=True)
        if self.kind == "stl":
            self._check_stl()
        elif self.path is not None or self.sphere_radius is not None or self.spheres is not None:
            raise ConfigError(f"shape.{self.name}: path, sphere_radius and spheres apply only to kind stl "
                              f"(kind = {self.kind!r})")

    def _check_stl(self):
        from warpdem.fileio import check_input_file

        f = f"shape.{self.name}"
        # absolute from here on: a run's working directory may differ from where it was composed
        self.path = str(check_input_file(f"{f}.path", self.path, suffixes=(".stl",)))
        check_range(f"{f}.scale", self.scale, 0.0, None, low_open=True)
        from warpdem.shapes.builders import load_closed_stl

        load_closed_stl(self.path, self.scale, field=f"{f}.path")  # a readable, closed mesh
        if (self.sphere_radius is None) == (self.spheres is None):
            raise ConfigError(f"{f}: give exactly one of sphere_radius (got {self.sphere_radius!r}) and "
                              f"spheres (got {self.spheres!r})")
        if self.sphere_radius is not None:
            check_range(f"{f}.sphere_radius", self.sphere_radius, 0.0, None, low_open=True)
        elif isinstance(self.spheres, bool) or int(self.spheres) != self.spheres or self.spheres < 1:
            raise ConfigError(f"{f}.spheres = {self.spheres!r} is not an integer >= 1")
        for cv in ("cv_length", "cv_diameter", "cv_area"):
            if getattr(self, cv):
                raise ConfigError(f"{f}.{cv} = {getattr(self, cv)!r} does not apply to kind stl; allowed: 0")

    def build(self, resolution_factor: float = 1.0, thickness: float | None = None):
        """The ClumpShape at mean size (warpdem.shapes.builders); a builder's error names this shape."""
        try:
            return self._build(resolution_factor, thickness)
        except ConfigError as err:
            text = str(err)
            if text.startswith(f"shape.{self.name}"):
                raise
            raise ConfigError(f"shape.{self.name}.{text}") from None

    def _build(self, resolution_factor: float, thickness: float | None):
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
        if self.kind == "stl":
            # resolution multiplies the sphere count: the radius shrinks as its cube root
            if self.spheres is not None:
                return builders.from_stl(self.path, spheres=max(1, round(self.spheres * res)), scale=self.scale,
                                         name=self.name)
            return builders.from_stl(self.path, self.sphere_radius / res ** (1.0 / 3.0), scale=self.scale,
                                     name=self.name)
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

    # steps one run may take (the estimate of Experiment.check; above it the run is refused
    # before it starts, naming both: raise it with scale.max_steps=N when a run is meant to be long)
    max_steps: int = 200_000_000

    def __post_init__(self):
        from warpdem.errors import check_int

        if self.stiffness_cap is not None:
            self.stiffness_cap = check_range("scale.stiffness_cap", self.stiffness_cap, 0.0, None, low_open=True)
        self.resolution = check_range("scale.resolution", self.resolution, 0.0, None, low_open=True)
        if self.leaf_thickness is not None:
            self.leaf_thickness = check_range("scale.leaf_thickness", self.leaf_thickness, 0.0, None,
                                              low_open=True)
        self.dt_fraction = check_range("scale.dt_fraction", self.dt_fraction, 0.0, 1.0, low_open=True)
        self.max_steps = check_int("scale.max_steps", self.max_steps, 1, None)
        for key in ("cylinder_lift", "inclined_plate", "incline_sliding", "pour_settle"):
            value = getattr(self, key)
            if value is not None and not isinstance(value, Mapping):
                raise ConfigError(f"scale.{key} = {value!r}: not a section; allowed: a mapping of its keys")

    def section(self, experiment: str) -> dict:
        return dict(getattr(self, experiment, {}) or {})


@dataclass
class DeviceSpec:
    """`device/`: Warp device, CPU host threads for one simulation, how often large models sort
    their storage by cell (steps; 0 never; None: the engine's default, Simulation.sort_interval),
    and whether the CPU runs its native layer (`cpu_native`: auto; off, the plain-Warp schedule a
    GPU runs, which gives one native thread's results whatever the thread count, more slowly)."""

    name: str = "cpu"
    threads: int = 1
    sort_interval: int | None = None
    cpu_native: str = "auto"

    def __post_init__(self):
        import os

        if self.cpu_native not in ("auto", "off"):
            raise ConfigError(f"device.cpu_native = {self.cpu_native!r}: the CPU's native routines; "
                              f"allowed: auto or off")

        if self.sort_interval is not None and (isinstance(self.sort_interval, bool) or not isinstance(
                self.sort_interval, int) or self.sort_interval < 0):
            raise ConfigError(f"device.sort_interval = {self.sort_interval!r}: steps between sorts of the "
                              f"storage by cell; allowed: null (the engine's default) or an integer >= 0 (0: never)")

        cpus = os.cpu_count() or 1
        if isinstance(self.threads, bool) or not isinstance(self.threads, int) or not 1 <= self.threads <= cpus:
            raise ConfigError(f"device.threads = {self.threads!r}: host threads of one simulation; allowed: "
                              f"an integer in [1, {cpus}] (this machine's CPUs; with several threads give "
                              f"each simulation its own cores: parallel jobs x threads <= CPUs)")

    def solver_options(self) -> dict:
        """The SolverDEM options this section sets."""
        # (auto: the solver's default, which WARPDEM_CPU_NATIVE=off turns off)
        return {"threads": self.threads, "cpu_native": None if self.cpu_native == "auto" else False}

    def resolve(self) -> str:
        import warp as wp

        if self.name.startswith("cuda") and not wp.is_cuda_available():
            raise ConfigError(f"device.name = {self.name!r} but no CUDA device is present; use device=cpu")
        return self.name
