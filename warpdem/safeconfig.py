"""Config values that come from data files (gap cases and base files, measurement records) made
safe for Hydra: data, never code.

* `canonical_override(text)`: a `key=value` override from a file is parsed by warpdem's own
  small grammar (key: a dotted config path of plain names, optionally a group choice `a/b` or a
  package `a@b.c`, with `+`, `++` or `~`; value: a number, true/false, a plain name, or a list
  `[...]` of those) and written out again from the parsed values. A mapping, an interpolation
  `${...}`, a quoted string, a function call or a `_target_`-like key is refused before Hydra
  sees it, so nothing a file says is parsed by Hydra as a dict or resolved as an interpolation.
* `format_value(v)`: the override text of a checked number or name.
* `check_targets(cfg)`: after composing, every `_target_` in the config must be one that
  warpdem's shipped conf/ declares, and no other Hydra instantiation key (`_args_`,
  `_partial_`, ...) may appear, so an instantiate of the composed config only builds warpdem's
  own plugin classes.
* `build_experiment(node)`: the experiment object of a composed config: its `_target_` one of
  warpdem's experiment classes, built with plain values (not a recursive instantiate).
"""

from __future__ import annotations

import functools
import importlib
import math
import re

from warpdem.errors import ConfigError
from warpdem.paths import conf_dir

CONF_DIR = conf_dir()

#: the experiment classes an experiment config may name
EXPERIMENT_CLASSES = {
    "warpdem.experiments.cylinder_lift.CylinderLift",
    "warpdem.experiments.incline_sliding.InclineSliding",
    "warpdem.experiments.inclined_plate.InclinedPlate",
}

_NAME = r"[A-Za-z][A-Za-z0-9_]*"
_KEY = re.compile(rf"^(?P<prefix>\+\+|\+|~)?(?P<key>{_NAME}(?:/{_NAME})*(?:@{_NAME}(?:\.{_NAME})*)?"
                  rf"(?:\.{_NAME})*)$")
_PATH = re.compile(rf"^{_NAME}(?:\.{_NAME})*$")
_INT = re.compile(r"^[+-]?\d{1,18}$")
_FLOAT = re.compile(r"^[+-]?(?:\d+\.?\d*(?:[eE][+-]?\d+)?|\.\d+(?:[eE][+-]?\d+)?)$")
_IDENT = re.compile(rf"^{_NAME}$")
#: names Hydra reads as something else (null, nan, inf) or that a file must not set
_NOT_A_NAME = {"null", "none", "nan", "inf"}
#: config roots a data file may not touch: Hydra's own (output folders, launchers, callbacks)
_FORBIDDEN_ROOTS = {"hydra"}


def check_config_path(field: str, path) -> str:
    """A dotted config path of plain names (each starting with a letter, so no `_target_`),
    not under `hydra.`; else ConfigError naming field."""
    if not isinstance(path, str) or not _PATH.match(path) or path.split(".")[0] in _FORBIDDEN_ROOTS:
        raise ConfigError(f"{field} = {path!r}: allowed is a config path of plain names such as "
                          "interaction.stem_steel.restitution (each part a letter, then letters, "
                          "digits, '_'; not under hydra.)")
    return path


def format_value(value) -> str:
    """Override text of a checked scalar or list: int, finite float, bool, plain name."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ConfigError(f"value {value!r} is not finite")
        return repr(value)
    if isinstance(value, str) and _IDENT.match(value) and value.lower() not in _NOT_A_NAME:
        return value
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(format_value(v) for v in value) + "]"
    raise ConfigError(f"value {value!r}: allowed are a number, true/false, a plain name or a list of those")


def _parse_scalar(field: str, text: str):
    t = text.strip()
    if _INT.match(t):
        return int(t)
    if _FLOAT.match(t):
        v = float(t)
        if math.isfinite(v):
            return v
    if t in ("true", "false"):
        return t == "true"
    if _IDENT.match(t) and t.lower() not in _NOT_A_NAME:
        return t
    raise ConfigError(f"{field}: value {text!r}; allowed: a finite number, true/false, a plain name "
                      "(a letter, then letters, digits, '_') or a list [a, b] of those")


def parse_value(field: str, value):
    """A value given in a file (text of an override, or a YAML scalar or list) as checked Python
    data: int, float, bool, plain name, or a flat list of those."""
    if isinstance(value, bool) or isinstance(value, int):
        return value
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ConfigError(f"{field}: value {value!r} is not finite")
        return value
    if isinstance(value, (list, tuple)):
        out = []
        for j, v in enumerate(value):
            if isinstance(v, (list, tuple, dict)):
                raise ConfigError(f"{field}[{j}]: value {v!r}: a nested list or mapping is not allowed")
            out.append(parse_value(f"{field}[{j}]", v))
        return out
    if isinstance(value, str):
        t = value.strip()
        if t.startswith("[") and t.endswith("]"):
            inner = t[1:-1].strip()
            return [] if not inner else [_parse_scalar(field, part) for part in inner.split(",")]
        return _parse_scalar(field, t)
    raise ConfigError(f"{field}: value {value!r}; allowed: a finite number, true/false, a plain name "
                      "or a list of those")


def canonical_override(field: str, text) -> str:
    """The override `text` (from a data file) re-written from its checked parts; ConfigError
    naming field for anything outside the grammar of the module docstring."""
    if not isinstance(text, str):
        raise ConfigError(f"{field} = {text!r}: an override is text key=value")
    if text.startswith("~") and "=" not in text:
        key, value = text, None
    else:
        if "=" not in text:
            raise ConfigError(f"{field} = {text!r}: expected key=value")
        key, value = text.split("=", 1)
    m = _KEY.match(key.strip())
    if not m:
        raise ConfigError(f"{field} = {text!r}: the key {key!r} is not a config path of plain names "
                          "(each part a letter, then letters, digits, '_')")
    root = re.split(r"[./@]", m["key"])[0]
    if root in _FORBIDDEN_ROOTS:
        raise ConfigError(f"{field} = {text!r}: a data file may not set hydra.* (output folders, "
                          "launchers)")
    head = (m["prefix"] or "") + m["key"]
    return head if value is None else f"{head}={format_value(parse_value(f'{field} = {text!r}', value))}"


@functools.lru_cache(maxsize=1)
def shipped_targets() -> frozenset:
    """Every `_target_` that warpdem's conf/ declares (the classes a composed config may build)."""
    import yaml

    out = set()

    def walk(node):
        if isinstance(node, dict):
            for k, v in node.items():
                if k == "_target_" and isinstance(v, str):
                    out.add(v)
                walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)

    for f in sorted(CONF_DIR.rglob("*.yaml")):
        try:
            walk(yaml.safe_load(f.read_text(encoding="utf-8")))
        except yaml.YAMLError:
            continue
    return frozenset(out)


_INSTANTIATE_KEYS = {"_args_", "_partial_", "_recursive_", "_convert_"}


def check_targets(cfg, where: str = "config") -> None:
    """ConfigError unless every `_target_` of the composed config is one of shipped_targets()
    and no other instantiation key appears (so instantiate builds only warpdem's classes)."""
    from omegaconf import DictConfig, ListConfig, OmegaConf

    allowed = shipped_targets()
    container = OmegaConf.to_container(cfg, resolve=False) if isinstance(cfg, (DictConfig, ListConfig)) else cfg

    def walk(node, path):
        if isinstance(node, dict):
            for k, v in node.items():
                p = f"{path}.{k}" if path else str(k)
                if k == "_target_":
                    if not isinstance(v, str) or v not in allowed:
                        raise ConfigError(f"{where}: {p} = {v!r} is not one of warpdem's plugin classes; "
                                          "a data file cannot choose what is instantiated")
                elif k in _INSTANTIATE_KEYS:
                    raise ConfigError(f"{where}: {p} is not allowed (an instantiation key)")
                walk(v, p)
        elif isinstance(node, list):
            for j, v in enumerate(node):
                walk(v, f"{path}[{j}]")

    walk(container, "")


def build_experiment(node):
    """The experiment object of a composed `experiment` node: its `_target_` must be one of
    EXPERIMENT_CLASSES; it gets plain values (lists, dicts, numbers), nothing is instantiated
    from inside it."""
    from omegaconf import OmegaConf

    values = dict(node) if isinstance(node, dict) else OmegaConf.to_container(node, resolve=True)
    target = values.pop("_target_", None)
    if target not in EXPERIMENT_CLASSES:
        raise ConfigError(f"experiment._target_ = {target!r}; allowed: {sorted(EXPERIMENT_CLASSES)}")
    module, name = target.rsplit(".", 1)
    cls = getattr(importlib.import_module(module), name)
    return cls(**values)
