"""Strict reading of the YAML data files warpdem takes (measurement records, gap cases and base
files): UTF-8 text only, plain YAML only (safe_load: no Python tags), no key given twice in
one mapping (PyYAML would keep the last silently), every problem a ConfigError naming the
file, line and column.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import yaml

from warpdem.errors import ConfigError
from warpdem.fileio import read_user_text

#: larger than any data file of ours; a bigger one is not one
MAX_BYTES = 64 * 2**20


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader that refuses a mapping key given twice."""


def _mapping(loader: _StrictLoader, node, deep=False):
    seen = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=True)
        try:
            hash(key)
        except TypeError:
            raise yaml.constructor.ConstructorError(
                None, None, f"a mapping key must be a plain value, got {key!r}", key_node.start_mark) from None
        if key in seen:
            raise yaml.constructor.ConstructorError(
                f"while reading the mapping that starts at line {node.start_mark.line + 1}", node.start_mark,
                f"key {key!r} is given twice (first at line {seen[key].line + 1})", key_node.start_mark)
        seen[key] = key_node.start_mark
    return loader.construct_mapping(node, deep=deep)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping)


def _where(mark) -> str:
    return f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else "unknown position"


def load_yaml_text(text: str, name: str):
    try:
        return yaml.load(text, Loader=_StrictLoader)  # noqa: S506 (a SafeLoader subclass)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        raise ConfigError(f"{name} is not valid YAML at {_where(mark)}: {exc.problem or exc}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{name} is not valid YAML: {exc}") from None


def load_yaml_file(path: str | os.PathLike, what: str = "YAML file"):
    """The parsed document of a YAML data file, or ConfigError naming the file (and the line and
    column where the YAML is wrong)."""
    text = read_user_text(path, what=what, expected=f"a YAML {what}", max_bytes=MAX_BYTES)
    return load_yaml_text(text, str(path))


def item_lines(path: str | os.PathLike) -> dict[str, list[int]]:
    """{key: [line of each item]} for every top-level key of a YAML mapping file whose value is
    a sequence (records, cases, design, ...): where an error about `records[3]` points to.
    Empty when the file is not such a mapping."""
    try:
        node = yaml.compose(Path(path).read_text(encoding="utf-8-sig"), Loader=yaml.SafeLoader)
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        return {}
    if not isinstance(node, yaml.MappingNode):
        return {}
    out = {}
    for key, value in node.value:
        if isinstance(key, yaml.ScalarNode) and isinstance(value, yaml.SequenceNode):
            out[key.value] = [item.start_mark.line + 1 for item in value.value]
    return out


_ITEM = re.compile(r"^(?P<key>[A-Za-z_][A-Za-z0-9_]*)\[(?P<i>\d+)\]")


def with_item_line(exc: ConfigError, name: str, path: str | os.PathLike) -> ConfigError:
    """exc with the file line of the item it names added: `FILE: records[3]...` becomes
    `FILE, line 41: records[3]...`; exc unchanged when it names no item of the file."""
    msg = str(exc)
    head = f"{name}: "
    if not msg.startswith(head):
        return exc
    m = _ITEM.match(msg[len(head):])
    if not m:
        return exc
    lines = item_lines(path).get(m["key"], [])
    i = int(m["i"])
    if i >= len(lines):
        return exc
    return ConfigError(f"{name}, line {lines[i]}: {msg[len(head):]}")
