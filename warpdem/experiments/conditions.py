"""The condition schema of every experiment a measurement record can name: which condition keys
a record may give, in which unit and range, and which config value each one sets when the gap
diagnosis simulates the record (warpdem.gap.simulator).

A condition value is data, never code: a finite number within the key's range, or a plain
identifier (a letter, then letters, digits and `_`) where the key names a material, a shape or
a body. Anything else (a mapping, a list, text with `{`, `$`, `/`, spaces, ...) is refused
before anything runs, with the record, the key, the value and what is allowed.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from warpdem.errors import ConfigError
from warpdem.measure.friction import TILT_RATE_RANGE
from warpdem.measure.restitution import PLATE_ANGLE_RANGE

_IDENTIFIER = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,63}$")
#: words Hydra and YAML read as something other than a name
_RESERVED = {"true", "false", "null", "none", "nan", "inf", "yes", "no", "on", "off"}


@dataclass(frozen=True)
class ConditionKey:
    """One condition key. kind: 'number' (finite, in [low, high] with open ends where said) or
    'identifier' (a plain name, one of `choices` when given). path: the config value it sets
    when simulated; None: descriptive (recorded, fixed by the experiment as configured).
    simulated: False where the simulator cannot reproduce the key (it refuses such a record
    and names `instead`)."""

    name: str
    kind: str
    unit: str = ""
    low: float | None = None
    high: float | None = None
    low_open: bool = True
    high_open: bool = False
    choices: tuple[str, ...] | None = None
    path: str | None = None
    simulated: bool = True
    instead: str = ""
    doc: str = ""
    integer: bool = False

    def allowed(self) -> str:
        if self.kind == "identifier":
            return (f"one of {list(self.choices)}" if self.choices else
                    "a plain name (a letter, then letters, digits, '_')")
        lo = "-inf" if self.low is None else repr(self.low)
        hi = "inf" if self.high is None else repr(self.high)
        if self.integer:
            return f"a whole number in [{int(self.low)}, {int(self.high)}] {self.unit}".rstrip()
        return (f"a finite number in {'(' if self.low_open or self.low is None else '['}{lo}, {hi}"
                f"{')' if self.high_open or self.high is None else ']'} {self.unit}").rstrip()


def _num(name, unit, low, high, path=None, high_open=False, **kw):
    return ConditionKey(name, "number", unit, low, high, True, high_open, path=path, **kw)


def _ident(name, path=None, choices=None, **kw):
    return ConditionKey(name, "identifier", choices=choices, path=path, **kw)


#: a record's `body: stem | leaf` names the particle type the experiment throws or slides, or
#: the one a pile is made of
BODY_PARTICLE = {"stem": "long_stem", "leaf": "broken_leaf"}
_BODY = tuple(BODY_PARTICLE)

#: experiment -> {key: ConditionKey}; the one place a condition key is declared
SCHEMAS: dict[str, dict[str, ConditionKey]] = {
    name: {k.name: k for k in keys} for name, keys in {
        "inclined_plate": [
            _ident("partner", "experiment.partner", doc="material the plate is faced with"),
            _ident("particle", "experiment.particle", doc="the thrown shape (a shape/ option)"),
            _ident("body", "experiment.particle", choices=_BODY, doc="the thrown body: stem -> long_stem, leaf -> broken_leaf"),
            _num("drop_height", "m", 0.0, 10.0, "experiment.drop_height", doc="fall height h0"),
            ConditionKey("plate_angle", "number", "deg", *PLATE_ANGLE_RANGE, False, False,
                         path="experiment.plate_angle",
                         doc="the plate's inclination from the horizontal (the study's 45)"),
            _num("h0", "m", 0.0, 10.0, simulated=False, instead="drop_height",
                 doc="lab fall height (warpdem lab restitution)"),
            _num("h1", "m", 0.0, 10.0, simulated=False, instead="scale/experiment depths",
                 doc="lab depth of the first receiving plate"),
            _num("h2", "m", 0.0, 10.0, simulated=False, instead="scale/experiment depths",
                 doc="lab depth of the second receiving plate"),
        ],
        "incline_sliding": [
            _ident("partner", "experiment.partner", doc="material the plate is faced with"),
            _ident("particle", "experiment.particle", doc="the body's shape (a shape/ option)"),
            _ident("body", "experiment.particle", choices=_BODY, doc="the body: stem -> long_stem, leaf -> broken_leaf"),
            _num("tilt_rate", "deg/s", *TILT_RATE_RANGE, "++scale.incline_sliding.tilt_rate",
                 doc="how fast the plate tilts"),
        ],
        "cylinder_lift": [
            _num("lift_speed", "m/s", 0.0, 5.0, "experiment.lift_speed", doc="cylinder lift speed"),
            _num("diameter", "m", 0.0, 2.0, "scale.cylinder_lift.diameter", doc="simulated cylinder diameter"),
            _num("tube_height", "m", 0.0, 10.0, "scale.cylinder_lift.height", doc="simulated cylinder height"),
            _num("sample_mass", "kg", 0.0, 1.0e3, "++scale.cylinder_lift.sample_mass",
                 doc="the weighed sample, all of it poured in (one of sample_mass, particle_count, fill_height)"),
            ConditionKey("particle_count", "number", "", 1.0, 1.0e7, False, False, integer=True,
                         path="++scale.cylinder_lift.particle_count",
                         doc="the counted sample, all of it poured in (one of sample_mass, particle_count, fill_height)"),
            _num("fill_height", "m", 0.0, 10.0, "scale.cylinder_lift.fill_height",
                 doc="the tube filled to this level, the rest struck off (one of sample_mass, particle_count, fill_height)"),
            _num("cylinder_diameter", "m", 0.0, 5.0, doc="the lab cylinder (the scale sets the simulated one)"),
            _num("cylinder_height", "m", 0.0, 10.0, doc="the lab cylinder (the scale sets the simulated one)"),
            _ident("base", doc="material of the base plate"),
            _ident("body", "experiment.particles", choices=_BODY, doc="the sample piled: stem -> [long_stem], leaf -> [broken_leaf] "
                   "(without it, the experiment's mix)"),
        ],
        "density": [_ident("material")],
        "compression": [_ident("material")],
        "particle_geometry": [_ident("particle_type")],
    }.items()
}


#: experiment -> groups of keys a record gives at most one of; the simulator clears the others
#: (their paths set to null where they have a null, a sample given one way replaces the others)
ONE_OF: dict[str, tuple[tuple[str, ...], ...]] = {
    "cylinder_lift": (("sample_mass", "particle_count", "fill_height"),),
}


def check_identifier(field: str, value) -> str:
    """`value` if it is a plain identifier, else ConfigError naming `field`."""
    if isinstance(value, str) and value.lower() in _RESERVED:
        raise ConfigError(f"{field} = {value!r}: allowed is a plain name, and {value!r} reads as "
                          f"something else (not one of {sorted(_RESERVED)})")
    if not isinstance(value, str) or not _IDENTIFIER.match(value):
        raise ConfigError(f"{field} = {value!r}: allowed is a plain name (a letter, then at most 63 "
                          "letters, digits, '_')")
    return value


def check_condition_value(field: str, spec: ConditionKey, value):
    """The value as float (number) or str (identifier), or ConfigError naming field and range."""
    if spec.kind == "identifier":
        if isinstance(value, str) and spec.choices and value not in spec.choices:
            raise ConfigError(f"{field} = {value!r}: allowed: {spec.allowed()}")
        check_identifier(field, value)
        return value
    v = value
    if isinstance(v, str):    # PyYAML reads "1e-3" (no dot) as a string
        try:
            v = float(v)
        except ValueError:
            raise ConfigError(f"{field} = {value!r} is not a number; allowed: {spec.allowed()}") from None
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ConfigError(f"{field} = {value!r} is not a number; allowed: {spec.allowed()}")
    v = float(v)
    bad = not math.isfinite(v)
    if spec.low is not None and (v < spec.low or (spec.low_open and v == spec.low)):
        bad = True
    if spec.high is not None and (v > spec.high or (spec.high_open and v == spec.high)):
        bad = True
    if bad:
        raise ConfigError(f"{field} = {value!r} is outside the allowed range: {spec.allowed()}")
    if spec.integer:
        if v != int(v):
            raise ConfigError(f"{field} = {value!r} is not a whole number; allowed: {spec.allowed()}")
        return int(v)
    return v


def plain_value(field: str, value):
    """A condition value's type check on its own (before the schema is known): a finite number
    or a plain identifier."""
    if isinstance(value, str):
        return check_identifier(field, value) if not _is_number_text(value) else value
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
        raise ConfigError(f"{field} = {value!r}: allowed are a finite number or a plain name "
                          "(a letter, then letters, digits, '_')")
    return value


def _is_number_text(text: str) -> bool:
    try:
        return math.isfinite(float(text))
    except ValueError:
        return False


def check_condition(experiment: str, condition, where: str = "condition") -> dict:
    """The condition with each value checked against the experiment's schema: {key: float|str}.
    ConfigError names `where`.key, the value and what is allowed."""
    if experiment not in SCHEMAS:
        raise ConfigError(f"experiment = {experiment!r} has no condition schema; allowed: {sorted(SCHEMAS)}")
    if not isinstance(condition, dict):
        raise ConfigError(f"{where} = {condition!r} is not a mapping")
    schema = SCHEMAS[experiment]
    out = {}
    for key, value in condition.items():
        if not isinstance(key, str):
            raise ConfigError(f"{where} key {key!r} is not a string")
        plain_value(f"{where}.{key}", value)
        if key not in schema:
            raise ConfigError(f"{where}.{key} = {value!r}: {key!r} is not a condition of experiment "
                              f"{experiment!r}; allowed: {sorted(schema)}")
        out[key] = check_condition_value(f"{where}.{key}", schema[key], value)
    for group in ONE_OF.get(experiment, ()):
        given = [k for k in group if k in out]
        if len(given) > 1:
            raise ConfigError(f"{where}.{given[1]} = {condition[given[1]]!r} is given together with "
                              f"{where}.{given[0]} = {condition[given[0]]!r}; allowed: one of {list(group)}")
    return out


def condition_settings(experiment: str, condition, where: str = "condition") -> list[tuple[str, object]]:
    """The config values a record's condition sets for a simulation: [(path, float|int|str|list|None)]
    in a fixed order (None: set to null; a path starting `++` adds a key the scale may not have).
    ConfigError for a value outside the schema or a key the simulator cannot set."""
    checked = check_condition(experiment, condition, where)
    schema = SCHEMAS[experiment]
    out = []
    for group in ONE_OF.get(experiment, ()):
        if any(k in checked for k in group):  # the sample given one way: the others cleared
            out += [(schema[k].path, None) for k in group
                    if k not in checked and schema[k].path.startswith("++")]
    for key in sorted(checked):
        spec, value = schema[key], checked[key]
        if not spec.simulated:
            raise ConfigError(f"{where}.{key} = {value!r} of experiment {experiment!r} cannot be "
                              f"simulated: the simulator does not set it; give {spec.instead} instead")
        if key == "body":   # the body's particle type; a pile's sample is a list of them
            if "particle" not in checked:
                particle = BODY_PARTICLE[value]
                out.append((spec.path, [particle] if spec.path.endswith(".particles") else particle))
        elif spec.path is not None:
            out.append((spec.path, value))
    return out


def schema_table() -> str:
    """The schemas as text (one line per key), for documentation and error help."""
    lines = []
    for exp, keys in SCHEMAS.items():
        for k in keys.values():
            sets = k.path or ("(not simulated)" if not k.simulated else "(descriptive)")
            lines.append(f"{exp}.{k.name}: {k.allowed()}; sets {sets}")
    return "\n".join(lines)
