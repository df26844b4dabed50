"""What every virtual experiment shares: the run context, material and shape set-up."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from warpdem.config import ContactConfig, DeviceSpec, InteractionTable, MaterialSet, Scale, ShapeSpec
from warpdem.engine.builder import ModelBuilder
from warpdem.engine.materials import MaterialTable
from warpdem.errors import ConfigError
from warpdem.fileio import atomic_write_json


@dataclass
class RunContext:
    """Everything an experiment needs, instantiated from the composed config."""

    materials: MaterialSet
    interactions: InteractionTable
    contact: ContactConfig
    shapes: dict
    scale: Scale
    device: DeviceSpec
    seed: int = 0
    output_dir: Path | None = None
    config_yaml: str = ""
    viewer: object = None
    progress: bool = False
    effects: list = field(default_factory=list)

    def __post_init__(self):
        # effects may swap contact sub-models (warpdem.effects; a no-op at strength 0)
        for effect in self.effects:
            hook = getattr(effect, "apply_contact", None)
            if hook is not None:
                self.contact = hook(self.contact)


@dataclass
class ExperimentResult:
    """observables: flat name -> float (what sweeps and the gap diagnosis read); details: richer
    data (profiles, per-throw values, per-sector angles); info: provenance and cost."""

    observables: dict
    details: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)


# Units of observables by name pattern (first match wins), for metrics.json.
# a clump this many times faster than the fastest physical speed of a test means the explicit
# step went unstable (Simulation.max_speed): stop the run rather than measure garbage
DIVERGED_SPEED_FACTOR = 20.0

OBSERVABLE_UNITS = (
    ("angle", "deg"), ("height", "m"), ("radius", "m"), ("density", "kg/m^3"), ("time", "s"),
    ("spin", "rad/s"), ("throws", "count"), ("fraction", "-"), ("restitution", "-"),
    ("friction", "-"),
)


def observable_unit(name: str) -> str:
    for key, unit in OBSERVABLE_UNITS:
        if key in name:
            return unit
    return "-"


class Experiment:
    name = "experiment"
    main_observable = ""  # what the app returns to a sweeper (e.g. Optuna wants one float)

    def run(self, ctx: RunContext) -> ExperimentResult:  # pragma: no cover - interface
        raise NotImplementedError


def check_particle_and_partner(ctx: RunContext, particle: str, partner: str):
    """A single-particle test's body and plate material must be configured (before any build)."""
    if particle not in ctx.shapes:
        raise ConfigError(f"experiment.particle = {particle!r}: not a configured shape; "
                          f"allowed: {', '.join(sorted(ctx.shapes))}")
    if partner not in ctx.materials.materials:
        raise ConfigError(f"experiment.partner = {partner!r}: not a material; "
                          f"allowed: {', '.join(sorted(ctx.materials.materials))}")
    check_shape_materials(ctx, [particle])


def check_shape_materials(ctx: RunContext, names):
    """Each named shape's material is a material of the set."""
    for name in names:
        material = ctx.shapes[name].material
        if material not in ctx.materials.materials:
            raise ConfigError(f"shape.{name}.material = {material!r}: not a material; "
                              f"allowed: {', '.join(sorted(ctx.materials.materials))}")


def check_shapes_and_material(ctx: RunContext, names, key: str, material: str, material_key: str):
    """The named shapes are configured and `material` is a material of the set (before any build)."""
    for name in names:
        if name not in ctx.shapes:
            raise ConfigError(f"{key} = {name!r}: not a configured shape; allowed: {', '.join(sorted(ctx.shapes))}")
    if material not in ctx.materials.materials:
        raise ConfigError(f"{material_key} = {material!r}: not a material; allowed: "
                          f"{', '.join(sorted(ctx.materials.materials))}")
    check_shape_materials(ctx, names)


def clump_span(shape) -> float:
    """[m] the largest distance across a clump (sphere surface to sphere surface)."""
    c = np.asarray(shape.centers, np.float64).reshape(-1, 3)
    r = np.asarray(shape.radii, np.float64).reshape(-1)
    if len(r) == 1:
        return float(2.0 * r[0])
    d = np.linalg.norm(c[:, None, :] - c[None, :, :], axis=2) + r[:, None] + r[None, :]
    return float(d.max())


def check_step_budget(ctx: RunContext, experiment: str, names, sim_time: float, what: str) -> float:
    """The least number of steps a run takes, refused above scale.max_steps before anything is
    built: `sim_time` [s] (the least the experiment simulates; `what` says which) over the
    largest step the config allows, scale.dt_fraction x the smallest Rayleigh time of the
    particles' spheres (the chosen dt is never larger: the Hertz time and damping only lower
    it). The message names the particle and material values that set the step."""
    from warpdem.engine.timestep import rayleigh_time

    mt, _ = material_table(ctx)
    t_r, worst = math.inf, None
    for name in names:
        spec = ctx.shapes[name]
        m = mt.materials[mt.index(spec.material)]
        for shape, _p in size_classes(spec, ctx):
            r_min = float(np.min(shape.radii))
            t = rayleigh_time(r_min, m.density, m.shear_modulus, m.poisson_ratio)
            if t < t_r:
                t_r, worst = t, (name, spec.material, m, r_min)
    dt_max = ctx.scale.dt_fraction * t_r
    steps = sim_time / dt_max
    if steps > ctx.scale.max_steps:
        name, mat, m, r_min = worst
        raise ConfigError(
            f"estimated steps = {steps:.3g}: the {experiment} run would take at least {steps:.3g} steps "
            f"({what}: {sim_time:.4g} s simulated, dt <= {dt_max:.3g} s = scale.dt_fraction "
            f"{ctx.scale.dt_fraction:g} x the Rayleigh time of shape {name} (sphere radius {r_min:.3g} m, "
            f"material.{mat}.density = {m.density:.4g}, shear modulus {m.shear_modulus:.4g} Pa)); "
            f"allowed: at most scale.max_steps = {ctx.scale.max_steps} (raise it with "
            f"scale.max_steps=N for a run meant to be this long)")
    return steps


def material_table(ctx: RunContext) -> tuple[MaterialTable, dict]:
    mt, reduced = ctx.materials.table(ctx.scale.stiffness_cap)
    ctx.interactions.apply(mt)
    for effect in ctx.effects:
        effect.apply_materials(mt)
    return mt, reduced


def shape_templates(builder: ModelBuilder, ctx: RunContext, names: list[str]) -> dict[str, dict]:
    """Register the named shapes as templates. Returns per name: template ids, class
    probabilities, template masses, mass share."""
    out = {}
    for name in names:
        if name not in ctx.shapes:
            raise ConfigError(f"experiment.particles names shape {name!r}, not in the shapes config "
                              f"({sorted(ctx.shapes)})")
        spec: ShapeSpec = ctx.shapes[name]
        classes = size_classes(spec, ctx)
        ids, probs, masses = [], [], []
        for k, (shape, p) in enumerate(classes):
            solid = None
            if shape.kind == "stl":  # the mesh's own mass properties, not the sphere union's
                g = shape.geometry
                solid = (g["mesh_volume"], g["mesh_centroid"], g["mesh_second_moment"])
            tid = builder.add_template(f"{name}_{k}", shape.centers, shape.radii, spec.material,
                                       type_name=name, solid_moments=solid)
            ids.append(tid)
            probs.append(p)
            masses.append(builder.templates[tid].mass)
        out[name] = {"templates": ids, "probabilities": np.asarray(probs), "masses": np.asarray(masses),
                     "mass_share": spec.mass_share, "spheres": [len(builder.templates[t].radii) for t in ids]}
    return out


def size_classes(spec: ShapeSpec, ctx: RunContext):
    """[(ClumpShape, probability)]: the mean shape, or discrete size classes from the CVs."""
    base = spec.build(ctx.scale.resolution, ctx.scale.leaf_thickness if spec.kind == "leaf" else None)
    shapes = [(base, 1.0)]
    cvs = {"rod": {"length": spec.cv_length, "diameter": spec.cv_diameter},
           "leaf": {"area": spec.cv_area}, "sphere": {"diameter": spec.cv_diameter}, "stl": {}}[spec.kind]
    cvs = {k: v for k, v in cvs.items() if v > 0}
    if spec.size_classes > 1 and cvs:
        from warpdem.shapes.distributions import size_class_templates, size_classes_for

        classes = size_classes_for(cvs, spec.size_classes)
        shapes = list(zip(size_class_templates(base, classes), classes.probabilities.tolist()))
    for effect in ctx.effects:
        shapes = effect.apply_shapes(spec, shapes, ctx)
    return shapes


def clump_counts(templates: dict[str, dict], total_mass: float, rng: np.random.Generator) -> list[int]:
    """A shuffled list of template ids whose masses add to ~total_mass with the mass shares."""
    shares = np.array([t["mass_share"] for t in templates.values()], float)
    if shares.sum() <= 0:
        raise ConfigError("shape mass shares add to zero")
    shares = shares / shares.sum()
    ids = []
    for share, t in zip(shares, templates.values()):
        mean_mass = float((t["probabilities"] * t["masses"]).sum())
        n = max(1, int(round(share * total_mass / mean_mass)))
        ids.extend(rng.choice(t["templates"], size=n, p=t["probabilities"] / t["probabilities"].sum()).tolist())
    rng.shuffle(ids)
    return ids


def write_json_atomic(path: Path, data: dict):
    atomic_write_json(path, data, indent=2, default=_json_default, allow_nan=False)


def _json_default(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serialisable: {type(o)}")


def finite_or_none(x):
    """JSON has no NaN: map non-finite floats to None, recursively."""
    if isinstance(x, dict):
        return {k: finite_or_none(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [finite_or_none(v) for v in x]
    if isinstance(x, np.ndarray):
        return finite_or_none(x.tolist())
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    return x


def json_safe(x):
    """x with numpy scalars and arrays as plain Python numbers and lists (for JSON)."""
    if isinstance(x, dict):
        return {str(k): json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [json_safe(v) for v in x]
    if isinstance(x, np.ndarray):
        return json_safe(x.tolist())
    if isinstance(x, np.bool_):
        return bool(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.floating):
        return float(x)
    return x


def run_fingerprint(ctx: RunContext) -> str:
    """What makes a run's result: its resolved config, seed and code (code_fingerprint); a
    checkpoint is resumed only by a run with the same fingerprint."""
    import hashlib

    from warpdem.run_info import code_fingerprint

    h = hashlib.sha256(ctx.config_yaml.encode())
    h.update(f"|seed={ctx.seed}|code={code_fingerprint()}".encode())
    return h.hexdigest()[:16]
