"""Walls an experiment's config adds to its own: STL meshes and analytic walls, each with a
prescribed motion (warpdem.engine.motion), e.g.

    experiment:
      walls:
        - kind: stl                 # stl | plane | rectangle | cylinder | disc
          path: hopper.stl          # a file path, validated (exists, regular file, .stl, readable)
          scale: 1.0e-3             # file units to metres
          offset: [0, 0, 0.2]       # [m] added to the scaled vertices
          material: steel
          name: hopper
          motion: {kind: translation, velocity: [0, 0, 0.05], t_start: 0.5, t_end: 2.0}

Analytic kinds take their wall class's fields (origin, normal, axis, axis_u, radius, height,
half_extent). Motion kinds: static; translation (velocity, t_start, t_end); rotation (axis,
pivot, rate, t_start, t_end); tilt (axis, pivot, rate, max_angle, t_start). The walls are added
after the experiment's own, so those keep their indices.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from warpdem.engine.motion import Rotation, Static, TiltRamp, Translation
from warpdem.engine.walls import CylinderWall, DiscWall, MeshWall, PlaneWall, RectangleWall
from warpdem.errors import ConfigError, check_range

WALL_KINDS = {"plane": PlaneWall, "rectangle": RectangleWall, "cylinder": CylinderWall, "disc": DiscWall}
MOTION_KINDS = {"static": Static, "translation": Translation, "rotation": Rotation, "tilt": TiltRamp}
STL_KEYS = ("kind", "name", "material", "motion", "path", "scale", "offset")


def _fields(cls, skip=()) -> list[str]:
    return [f.name for f in dataclasses.fields(cls) if f.name not in skip]


def _vector(field: str, v) -> tuple:
    a = np.asarray(v, dtype=np.float64) if isinstance(v, (list, tuple)) else None
    if a is None or a.shape != (3,) or not np.isfinite(a).all():
        raise ConfigError(f"{field} = {v!r} is not a 3-vector of finite numbers")
    return tuple(float(x) for x in a)


def motion_from_spec(spec, field: str):
    """A motion object from its config mapping (None or {} is static)."""
    if spec is None:
        return Static()
    if not isinstance(spec, dict):
        raise ConfigError(f"{field} = {spec!r} is not a mapping; allowed keys: kind and the motion's fields")
    spec = dict(spec)
    kind = spec.pop("kind", "static")
    if kind not in MOTION_KINDS:
        raise ConfigError(f"{field}.kind = {kind!r} is not one of {', '.join(MOTION_KINDS)}")
    cls = MOTION_KINDS[kind]
    allowed = _fields(cls, skip=("kind",))
    unknown = sorted(set(spec) - set(allowed))
    if unknown:
        raise ConfigError(f"{field} has unknown keys {unknown} for kind {kind}; allowed: {allowed}")
    for key in ("velocity", "axis", "pivot"):
        if key in spec:
            spec[key] = _vector(f"{field}.{key}", spec[key])
    for key in ("t_start", "t_end", "rate", "max_angle"):
        if key in spec:
            v = spec[key]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or math.isnan(v):
                raise ConfigError(f"{field}.{key} = {v!r} is not a number")
            spec[key] = float(v)
    if "t_start" in spec:
        check_range(f"{field}.t_start", spec["t_start"], 0.0, None)
    motion = cls(**spec)
    try:
        motion.fields()  # the motion's own checks (t_end >= t_start, unit axis, angle range)
    except ConfigError as e:
        raise ConfigError(f"{field}: {e}") from None
    return motion


def wall_from_spec(spec, index: int, field: str = "experiment.walls"):
    """One wall object from its config mapping (see the module docstring)."""
    f = f"{field}[{index}]"
    if not isinstance(spec, dict):
        raise ConfigError(f"{f} = {spec!r} is not a mapping with kind, material, ...")
    spec = dict(spec)
    kind = spec.get("kind")
    if kind != "stl" and kind not in WALL_KINDS:
        raise ConfigError(f"{f}.kind = {kind!r} is not one of stl, {', '.join(WALL_KINDS)}")
    if not isinstance(spec.get("material"), str):
        raise ConfigError(f"{f}.material = {spec.get('material')!r}: give the wall's material name")
    name = str(spec.get("name") or f"{kind}_{index}")
    motion = motion_from_spec(spec.get("motion"), f"{f}.motion")
    if kind == "stl":
        unknown = sorted(set(spec) - set(STL_KEYS))
        if unknown:
            raise ConfigError(f"{f} has unknown keys {unknown}; allowed: {list(STL_KEYS)}")
        wall = MeshWall(spec["material"], stl_path=spec.get("path"), scale=spec.get("scale", 1.0),
                        offset=_vector(f"{f}.offset", spec.get("offset", [0.0, 0.0, 0.0])), motion=motion,
                        name=name)
        try:
            wall.load()  # validates the path and reads the mesh before any simulation work
        except ConfigError as e:
            raise ConfigError(f"{f}: {e}") from None
        return wall
    cls = WALL_KINDS[kind]
    allowed = ["kind", "name", "motion"] + _fields(cls, skip=("name", "motion"))
    unknown = sorted(set(spec) - set(allowed))
    if unknown:
        raise ConfigError(f"{f} has unknown keys {unknown} for kind {kind}; allowed: {allowed}")
    kw = {k: v for k, v in spec.items() if k not in ("kind", "name", "motion")}
    for key in ("origin", "normal", "axis", "axis_u"):
        if key in kw:
            kw[key] = _vector(f"{f}.{key}", kw[key])
    wall = cls(motion=motion, name=name, **kw)
    try:
        wall.geometry()
    except ConfigError as e:
        raise ConfigError(f"{f}: {e}") from None
    return wall


def walls_from_config(specs, field: str = "experiment.walls") -> list:
    """The wall objects of an experiment's `walls` list (None or [] gives none)."""
    if specs is None:
        return []
    from omegaconf import Container, OmegaConf

    if isinstance(specs, Container):  # instantiated without _convert_ (plain containers from here)
        specs = OmegaConf.to_container(specs, resolve=True)
    if not isinstance(specs, (list, tuple)):
        raise ConfigError(f"{field} = {specs!r} is not a list of wall mappings")
    return [wall_from_spec(s, k, field) for k, s in enumerate(specs)]


def check_wall_materials(ctx, walls, field: str = "experiment.walls"):
    """Each configured wall's material is one of the run's materials (before any build)."""
    names = ctx.materials.materials
    for k, w in enumerate(walls):
        if w.material not in names:
            raise ConfigError(f"{field}[{k}].material = {w.material!r}: not a material; allowed: "
                              f"{', '.join(sorted(names))}")
