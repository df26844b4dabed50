"""The candidate effects of the gap diagnosis (spec gap-diagnosis.md, "library of candidate
effects"). Strength units are on each class; zero is the base model exactly (every hook returns
its input untouched)."""

from __future__ import annotations

import copy
import dataclasses
import math

import numpy as np

from warpdem.effects.base import Effect, check_pairs, register
from warpdem.errors import ConfigError, check_range


def _with_law(contact, **changes):
    """A copy of a ContactConfig whose law has the given sub-models replaced."""
    out = copy.copy(contact)
    out._law = dataclasses.replace(contact.law(), **changes)
    return out


@register
class Cohesion(Effect):
    """SJKR cohesion: energy density k = strength [J/m^3] on the chosen material pairs (all
    defined pairs when `pairs` is empty), and the contact law's cohesion switched to
    SJKRCohesion (with `cap_force`, repulsive or net: see there), only when strength > 0."""

    name = "cohesion"
    unit = "J/m^3"
    typical = 2.0e4

    def __init__(self, strength: float = 0.0, pairs=None, cap_force: str = "repulsive"):
        super().__init__(strength)
        self.pairs = check_pairs(self.name, pairs)
        from warpdem.engine.contact.models import COHESION_CAP_FORCES

        if cap_force not in COHESION_CAP_FORCES:
            raise ConfigError(f"effect.cohesion.cap_force = {cap_force!r}; allowed: {list(COHESION_CAP_FORCES)}")
        self.cap_force = cap_force

    def _selected(self, a: str, b: str) -> bool:
        return not self.pairs or f"{a}_{b}" in self.pairs or f"{b}_{a}" in self.pairs

    def apply_materials(self, mt):
        if not self.active:
            return
        names = {m.name for m in mt.materials}
        for p in self.pairs:
            if not any(p == f"{a}_{b}" or p == f"{b}_{a}" for a, b in mt.pairs):
                raise ConfigError(f"effect.cohesion.pairs entry {p!r} is not a defined pair of "
                                  f"materials {sorted(names)}")
        for key, props in list(mt.pairs.items()):
            if self._selected(*key):
                new = copy.copy(props)
                new.cohesion_energy_density = self.strength
                mt.pairs[key] = new

    def apply_contact(self, contact):
        if not self.active:
            return contact
        from warpdem.engine.contact.models import SJKRCohesion

        return _with_law(contact, cohesion=SJKRCohesion(cap_force=self.cap_force))


@register
class VelocityDependentRestitution(Effect):
    """Kuwabara-Kono viscoelastic damping on top of the Tsuji damping: restitution that falls
    with impact speed. strength = dissipation time A [s] (see ViscoelasticHertzNormal)."""

    name = "velocity_restitution"
    unit = "s"
    strength_range = (0.0, 1.0e-2)
    typical = 2.0e-5

    def apply_contact(self, contact):
        if not self.active:
            return contact
        from warpdem.engine.contact.models import HertzNormal
        from warpdem.engine.contact.models_effects import ViscoelasticHertzNormal

        if not isinstance(contact.law().normal, HertzNormal):
            raise ConfigError(f"effect.velocity_restitution needs the HertzNormal normal model; the "
                              f"contact config has {type(contact.law().normal).__name__}")
        return _with_law(contact, normal=ViscoelasticHertzNormal(self.strength))


@register
class RollingTypeBlend(Effect):
    """Rolling-resistance model type: torque (1 - s) tau_base + s tau_C, from the configured model
    (type A in the study) at s = 0 to type C (elastic-plastic spring-dashpot) at s = 1."""

    name = "rolling_type"
    unit = "1"
    strength_range = (0.0, 1.0)
    typical = 1.0

    def __init__(self, strength: float = 0.0, damping_ratio: float = 0.3):
        super().__init__(strength)
        self.damping_ratio = check_range("effect.rolling_type.damping_ratio", damping_ratio, 0.0)

    def apply_contact(self, contact):
        if not self.active:
            return contact
        from warpdem.engine.contact.models import RollingTypeC
        from warpdem.engine.contact.models_effects import BlendedRolling

        return _with_law(contact, rolling=BlendedRolling(weight=self.strength, base=contact.law().rolling,
                                                         target=RollingTypeC(self.damping_ratio)))


def _scaled(shape, factor: float, label: str):
    """The clump scaled isotropically about its template origin."""
    from warpdem.shapes.builders import ClumpShape

    geometry = dict(shape.geometry)
    if "mesh_volume" in geometry:  # an STL clump takes its mass from these: scale them too
        geometry.update(mesh_volume=geometry["mesh_volume"] * factor ** 3,
                        mesh_centroid=np.asarray(geometry["mesh_centroid"]) * factor,
                        mesh_second_moment=np.asarray(geometry["mesh_second_moment"]) * factor ** 5)
    return ClumpShape(name=f"{shape.name}[{label}]", kind=shape.kind, centers=shape.centers * factor,
                      radii=shape.radii * factor, geometry=geometry, build=dict(shape.build))


@register
class SizePolydispersity(Effect):
    """Extra size spread: every size class split into isotropic scale classes whose scale factor
    has coefficient of variation strength (fraction) and mean 1, both in the measure `by`
    (number: the particle count's mean size kept; mass: the mass-weighted mean size, as a sieve
    analysis states it). `distribution`: three_point (1 - a, 1, 1 + a at equal shares,
    a = sqrt(3/2) s), normal or lognormal (k quadrature classes, truncated at +-truncation sd),
    or classes (a lab's table: `sizes`, any size measure, and `fractions` in the measure `by`;
    strength = the table's own CV reproduces it). The strength is reported as the CV by number
    and by mass (`strength_meaning`). `types`: particle types it applies to (all when empty)."""

    name = "polydispersity"
    unit = "1"
    strength_range = (0.0, 0.5)
    typical = 0.15

    def __init__(self, strength: float = 0.0, types=None, distribution: str = "three_point", by: str = "number",
                 k: int = 5, truncation: float = 2.0, sizes=None, fractions=None):
        super().__init__(strength)
        from warpdem.shapes.distributions import distribution_classes

        self.types = list(types or [])
        self.options = dict(distribution=distribution, by=by, k=k, truncation=truncation,
                            sizes=None if sizes is None else list(sizes),
                            fractions=None if fractions is None else list(fractions))
        # checked here, before any run: the messages name the effect's own keys
        self.factors, self.probabilities = distribution_classes(
            cv=self.strength, field=f"effect.{self.name}.strength", where=f"effect.{self.name}.", **self.options)

    def strength_meaning(self) -> dict:
        """What the strength is as a lab reads it: the classes' CV and mean of the size factor by
        number and by mass, and how the distribution was stated."""
        from warpdem.shapes.distributions import size_statistics

        stats = size_statistics(self.factors, self.probabilities)
        o = self.options
        stated = o["distribution"] + (f" ({len(self.factors)} classes)" if len(self.factors) > 1 else "")
        return {**stats, "distribution": o["distribution"], "by": o["by"], "classes": len(self.factors),
                "text": f"size CV {stats['cv_by_number']:.3g} by number, {stats['cv_by_mass']:.3g} by mass "
                        f"({stated}, strength = CV by {o['by']})"}

    def apply_shapes(self, spec, shapes, ctx):
        if not self.active or (self.types and spec.name not in self.types):
            return shapes
        out = []
        for shape, p in shapes:
            for f, q in zip(self.factors, self.probabilities):
                share = p / 3.0 if self.options["distribution"] == "three_point" else p * float(q)
                out.append((_scaled(shape, float(f), f"scale={f:.4f}"), share))
        return out


@register
class LeafCurl(Effect):
    """Curled leaves: the raft's sphere centres bent onto an arc of curvature strength [1/m]
    about the leaf's short (y) axis, arc length along the long (x) axis kept. Leaf types only."""

    name = "leaf_curl"
    unit = "1/m"
    strength_range = (0.0, 1000.0)
    typical = 60.0

    def apply_shapes(self, spec, shapes, ctx):
        if not self.active or spec.kind != "leaf":
            return shapes
        from warpdem.shapes.builders import ClumpShape

        k = self.strength
        out = []
        for shape, p in shapes:
            c = np.array(shape.centers, dtype=np.float64)
            x = c[:, 0]
            if np.max(np.abs(x)) * k > math.pi / 2:
                raise ConfigError(f"effect.leaf_curl.strength = {k!r} 1/m bends leaf {shape.name!r} "
                                  f"(half-length {np.max(np.abs(x)):.4g} m) past a half circle; allowed: "
                                  f"<= {math.pi / 2 / np.max(np.abs(x)):.4g}")
            bent = np.column_stack([np.sin(k * x) / k, c[:, 1], c[:, 2] + (1.0 - np.cos(k * x)) / k])
            out.append((ClumpShape(name=f"{shape.name}[curl={k:g}]", kind=shape.kind, centers=bent,
                                   radii=shape.radii, geometry={**shape.geometry, "curvature": k},
                                   build=dict(shape.build)), p))
        return out


@register
class ClumpResolution(Effect):
    """Particle-shape resolution: every shape rebuilt with its sphere resolution times
    (1 + strength) (strength -0.5 halves the sphere density, +1 doubles it), then its size classes
    as in the base. It rebuilds from the spec, so list it before other shape effects."""

    name = "clump_resolution"
    unit = "1"
    strength_range = (-0.8, 3.0)
    typical = 0.5

    def apply_shapes(self, spec, shapes, ctx):
        if not self.active or spec.kind == "sphere":
            return shapes
        from warpdem.experiments.base import size_classes

        finer = dataclasses.replace(spec, resolution=spec.resolution * (1.0 + self.strength))
        bare = dataclasses.replace(ctx, effects=[])
        return size_classes(finer, bare)
