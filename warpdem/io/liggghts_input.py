"""A LIGGGHTS input script's materials and contact model, read as data.

`read_input(path)` tokenizes a LIGGGHTS 3.x input (comments `#`, continuation `&`, `${name}` /
`$x` substitution from `variable name equal NUMBER` lines) with a strict grammar of its own:
nothing in the file is evaluated, and an expression variable is an error where it is used.
Of the commands, these are read:

* `fix ID GROUP property/global youngsModulus|poissonsRatio peratomtype v1 ... vN`
* `fix ID GROUP property/global coefficientRestitution|coefficientFriction|
  coefficientRollingFriction|cohesionEnergyDensity|coefficientRollingViscousDamping
  peratomtypepair N v11 v12 ... vNN`
* `pair_style gran model hertz tangential history|no_history [cohesion sjkr]
  [rolling_friction cdt|epsd|epsd2] [keyword value ...]`
* the wall types of `fix ... wall/gran ... primitive type T` and `fix ... mesh/surface ... type T`,
  densities of `set type T density RHO` and `fix ... particletemplate/sphere ... atom_type T
  density constant RHO`, and `create_box N` (checked against the tables)

Every other command is skipped and counted. The comments warpdem's own fragment writer
(warpdem.calibrate.report.liggghts_fragment) puts in are read too: the atom type names, the
wall material, the damping model and the restitutions configured before conversion.

`to_warpdem(parsed, ...)` undoes the exporter's conversions (cdt rolling friction between
particles halved; restitution through the damping equivalence) and returns the material,
interaction and contact configs as plain dicts in the formats of conf/."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from warpdem.errors import ConfigError
from warpdem.fileio import read_user_text

MAX_INPUT_BYTES = 64 * 1024 * 1024
#: property/global names read, and whether each is a per-type vector or a per-pair matrix
PROPERTIES = {
    "youngsModulus": "peratomtype", "poissonsRatio": "peratomtype",
    "coefficientRestitution": "peratomtypepair", "coefficientFriction": "peratomtypepair",
    "coefficientRollingFriction": "peratomtypepair", "cohesionEnergyDensity": "peratomtypepair",
    "coefficientRollingViscousDamping": "peratomtypepair",
}
#: pair_style gran sub-model keyword -> value -> warpdem class (conf/contact/*.yaml `_target_`)
SUB_MODELS = {
    "model": {"hertz": "HertzNormal"},
    "tangential": {"history": "MindlinTangential", "no_history": "NullTangential"},
    "cohesion": {"off": "NullCohesion", "sjkr": "SJKRCohesion"},
    "rolling_friction": {"off": "NullRolling", "cdt": "RollingTypeA", "epsd": "RollingTypeC",
                         "epsd2": "RollingTypeC"},
    "surface": {"default": None, "sphere": None},
}
MODEL_ORDER = ("model", "tangential", "cohesion", "rolling_friction", "surface")
MODELS_PACKAGE = "warpdem.engine.contact.models"
_NUMBER = re.compile(r"^[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?$")
_INT = re.compile(r"^\d{1,9}$")
_VAR_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_MATERIAL_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,63}$")
#: names a material cannot take: MaterialSet's own keys and words Hydra reads as values
RESERVED_NAMES = {"name", "null", "none", "nan", "inf", "true", "false", "custom"}
# the exporter's comments (warpdem.calibrate.report.liggghts_fragment)
_ATOM_TYPES = re.compile(r"^# atom types: (?P<types>\d+=\w+(?:, \d+=\w+)*)(?:; wall material: (?P<walls>\w+(?:, \w+)*))?")
_CONTACT = re.compile(r"^# contact (?P<name>\S+): normal (?P<normal>\w+), tangential (?P<tangential>\w+), "
                      r"rolling (?P<rolling>\w+), cohesion (?P<cohesion>\w+); damping (?P<damping>\w+)")
_CONFIGURED_E = re.compile(r"^# coefficientRestitution: warpdem's damping restitution_exact .*Configured e: (?P<pairs>.*)$")
_PLACEHOLDERS = re.compile(r"^# pairs (?P<pairs>\S+(?:, \S+)*) are not in the config: wall-wall pairs")
_DEFAULT_CONTACT = re.compile(r"^# the app records no contact model: written for warpdem's default")
_CAPPED = re.compile(r"^# MODULI CAPPED: at scale=(?P<scale>\S+) particle shear moduli are capped at (?P<cap>\S+) Pa")


class InputError(ConfigError):
    """A bad LIGGGHTS input: the message names file, line and what was expected."""


@dataclass
class Word:
    text: str
    line: int


@dataclass
class Command:
    words: list[Word]
    line: int
    error: InputError | None = None   # a substitution or quoting error, raised if the command is read

    @property
    def name(self) -> str:
        return self.words[0].text


@dataclass
class Property:
    name: str
    values: list[float]
    n: int | None          # the matrix size of a peratomtypepair table, None for peratomtype
    line: int


@dataclass
class ParsedInput:
    path: Path
    properties: dict[str, Property] = field(default_factory=dict)
    pair_style: dict[str, str] | None = None     # sub-model keyword -> value
    pair_options: dict[str, str] = field(default_factory=dict)
    pair_style_line: int | None = None
    wall_types: set[int] = field(default_factory=set)
    densities: dict[int, tuple[float, int]] = field(default_factory=dict)   # type -> (rho, line)
    n_box_types: tuple[int, int] | None = None    # (create_box N, line)
    skipped: dict[str, int] = field(default_factory=dict)
    unknown_properties: dict[str, int] = field(default_factory=dict)
    includes: list[str] = field(default_factory=list)
    # what warpdem's own fragment says about itself (None: not written by warpdem, or not stated)
    export_types: dict[int, str] | None = None
    export_walls: list[str] | None = None
    export_damping: str | None = None
    export_default_contact: bool = False
    export_configured_e: dict[str, float] | None = None
    export_placeholders: set[frozenset] = field(default_factory=set)
    export_capped: tuple[str, str] | None = None


# --------------------------------------------------------------------------------- tokenizer
def _fail(path, line, msg) -> InputError:
    return InputError(f"{path}, line {line}: {msg}")


def read_text(path: Path) -> str:
    """The file as text, or InputError naming the line of the first byte that is not text."""
    try:
        return read_user_text(path, what="LIGGGHTS input", expected="a LIGGGHTS input script",
                              max_bytes=MAX_INPUT_BYTES)
    except ConfigError as exc:
        raise InputError(str(exc)) from None


def _strip_comment(seg: str) -> tuple[str, bool]:
    """The segment up to a `#` outside quotes, and whether one was found."""
    quote = None
    for k, ch in enumerate(seg):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "\"'":
            quote = ch
        elif ch == "#":
            return seg[:k], True
    return seg, False


def _split_words(path, line, seg: str) -> list[str]:
    words, cur, quote, k = [], [], None, 0
    while k < len(seg):
        ch = seg[k]
        if quote:
            if ch == quote:
                quote = None
                words.append("".join(cur)) if cur else words.append("")
                cur = []
            else:
                cur.append(ch)
        elif ch in "\"'":
            if cur:
                raise _fail(path, line, f"a quote inside the word {''.join(cur)!r}")
            quote = ch
        elif ch.isspace():
            if cur:
                words.append("".join(cur))
                cur = []
        else:
            cur.append(ch)
        k += 1
    if quote:
        raise _fail(path, line, f"unterminated quote {quote}")
    if cur:
        words.append("".join(cur))
    return words


class _Variables:
    """`variable NAME equal NUMBER` values; anything else is remembered to explain an error on use."""

    def __init__(self, path):
        self.path, self.values, self.unsupported = path, {}, {}

    def define(self, cmd: Command):
        w = cmd.words
        if len(w) < 3:
            raise _fail(self.path, cmd.line, "variable needs a name, a style and a value; expected "
                        "`variable NAME equal NUMBER`")
        name, style = w[1].text, w[2].text
        if not _VAR_NAME.match(name):
            raise _fail(self.path, cmd.line, f"variable name {name!r} is not a name (letters, digits, _)")
        if style == "equal" and len(w) == 4 and _NUMBER.match(w[3].text):
            self.values[name] = w[3].text
            self.unsupported.pop(name, None)
        else:
            self.unsupported[name] = (f"`variable {name} {' '.join(x.text for x in w[2:])}` (line {cmd.line}): "
                                      "only `variable NAME equal NUMBER` is read, no expressions")
            self.values.pop(name, None)

    def substitute(self, line: int, seg: str) -> str:
        out, k = [], 0
        while k < len(seg):
            ch = seg[k]
            if ch != "$":
                out.append(ch)
                k += 1
                continue
            if k + 1 >= len(seg):
                raise _fail(self.path, line, "a `$` at the end of the line; expected ${name} or $x")
            nxt = seg[k + 1]
            if nxt == "{":
                end = seg.find("}", k + 2)
                if end < 0:
                    raise _fail(self.path, line, "`${` without its `}`")
                name, k = seg[k + 2:end], end + 1
            elif nxt == "(":
                raise _fail(self.path, line, "an immediate expression $(...) is not read; expected a number "
                            "or ${name} of a `variable name equal NUMBER` line")
            else:
                name, k = nxt, k + 2
            if name in self.values:
                out.append(self.values[name])
            elif name in self.unsupported:
                raise _fail(self.path, line, f"${{{name}}} is {self.unsupported[name]}")
            else:
                raise _fail(self.path, line, f"${{{name}}} is not defined; expected a `variable {name} equal "
                            "NUMBER` line before it")
        return "".join(out)


def commands(path: Path, text: str, parsed: ParsedInput):
    """The file's commands, variables substituted; the exporter's comments are read on the way."""
    variables = _Variables(path)
    lines = text.splitlines()
    k = 0
    while k < len(lines):
        start = k
        segs = []
        while True:
            raw = lines[k].rstrip()
            k += 1
            if raw.endswith("&") and k < len(lines):
                segs.append((k, raw[:-1]))
                continue
            segs.append((k, raw[:-1] if raw.endswith("&") else raw))
            break
        words, error = [], None
        for line, seg in segs:
            body, had_comment = _strip_comment(seg)
            if had_comment and not body.strip() and line == start + 1:
                _read_marker(seg.strip(), parsed)
            # a `#` ends the logical line, continuation segments after it included
            try:
                split = _split_words(path, line, variables.substitute(line, body))
            except InputError as exc:
                # kept for later: an error only where the command is one that is read (a `print`
                # of an expression variable is not this reader's business)
                error = error or exc
                split = body.split()
            words += [Word(w, line) for w in split]
            if had_comment:
                break
        if not words:
            continue
        cmd = Command(words, start + 1, error)
        if cmd.name == "variable":
            if error is not None and len(words) > 1 and _VAR_NAME.match(words[1].text):
                variables.unsupported[words[1].text] = f"defined on line {cmd.line} from a value not read ({error})"
                variables.values.pop(words[1].text, None)
            else:
                variables.define(cmd)
            continue
        yield cmd


def _read_marker(comment: str, parsed: ParsedInput):
    m = _ATOM_TYPES.match(comment)
    if m:
        parsed.export_types = {int(a): b for a, b in (t.split("=") for t in m.group("types").split(", "))}
        parsed.export_walls = m.group("walls").split(", ") if m.group("walls") else []
        return
    m = _CONTACT.match(comment)
    if m:
        parsed.export_damping = m.group("damping")
        return
    if _DEFAULT_CONTACT.match(comment):
        parsed.export_default_contact = True
        return
    m = _CONFIGURED_E.match(comment)
    if m:
        got = {}
        for item in m.group("pairs").split(", "):
            parts = item.split(" ")
            if len(parts) == 2 and _NUMBER.match(parts[1]):
                got[parts[0]] = float(parts[1])
        parsed.export_configured_e = got
        return
    m = _PLACEHOLDERS.match(comment)
    if m:
        parsed.export_placeholders = {frozenset(p.split("-")) for p in m.group("pairs").split(", ")}
        return
    m = _CAPPED.match(comment)
    if m:
        parsed.export_capped = (m.group("scale"), m.group("cap"))


# ----------------------------------------------------------------------------------- commands
def _number(path, word: Word, what: str, allow_nan: bool = False) -> float:
    if allow_nan and word.text == "NaN":
        return math.nan
    if not _NUMBER.match(word.text):
        raise _fail(path, word.line, f"{what} = {word.text!r} is not a number")
    v = float(word.text)
    if not math.isfinite(v):
        raise _fail(path, word.line, f"{what} = {word.text!r} is not finite")
    return v


def _int(path, word: Word, what: str) -> int:
    if not _INT.match(word.text) or int(word.text) < 1:
        raise _fail(path, word.line, f"{what} = {word.text!r} is not a positive integer")
    return int(word.text)


def _read_property(path, cmd: Command, parsed: ParsedInput):
    w = cmd.words
    if len(w) < 5:
        raise _fail(path, cmd.line, "fix property/global needs ID GROUP property/global NAME STYLE values")
    prop = w[4].text if len(w) > 4 else ""
    if prop not in PROPERTIES:
        parsed.unknown_properties[prop] = parsed.unknown_properties.get(prop, 0) + 1
        return
    style = PROPERTIES[prop]
    if len(w) < 6 or w[5].text != style:
        got = w[5].text if len(w) > 5 else "nothing"
        raise _fail(path, cmd.line, f"{prop}: expected style {style}, got {got}")
    if prop in parsed.properties:
        raise _fail(path, cmd.line, f"{prop} is given twice (first on line {parsed.properties[prop].line})")
    if style == "peratomtype":
        vals = [_number(path, x, f"{prop} value") for x in w[6:]]
        if not vals:
            raise _fail(path, cmd.line, f"{prop} peratomtype needs one value per atom type, got none")
        parsed.properties[prop] = Property(prop, vals, None, cmd.line)
        return
    if len(w) < 7:
        raise _fail(path, cmd.line, f"{prop} peratomtypepair needs the number of atom types N and N*N values")
    n = _int(path, w[6], f"{prop} peratomtypepair N")
    vals = [_number(path, x, f"{prop} value", allow_nan=True) for x in w[7:]]
    if len(vals) != n * n:
        raise _fail(path, cmd.line, f"{prop} peratomtypepair {n} needs {n * n} values, got {len(vals)}")
    for i in range(n):
        for j in range(i + 1, n):
            a, b = vals[i * n + j], vals[j * n + i]
            if not (a == b or (math.isnan(a) and math.isnan(b))):
                raise _fail(path, cmd.line, f"{prop}: the table is not symmetric: types {i + 1}-{j + 1} = {a:g}, "
                            f"{j + 1}-{i + 1} = {b:g}")
    parsed.properties[prop] = Property(prop, vals, n, cmd.line)


def _read_pair_style(path, cmd: Command, parsed: ParsedInput):
    w = [x for x in cmd.words[1:]]
    if w[0].text != "gran":
        raise _fail(path, cmd.line, f"pair_style {w[0].text}: expected pair_style gran (LIGGGHTS' granular "
                    "style with model/tangential sub-models)")
    if parsed.pair_style is not None:
        raise _fail(path, cmd.line, f"pair_style given twice (first on line {parsed.pair_style_line})")
    models, options, order = {}, {}, -1
    k = 1
    while k < len(w):
        key = w[k].text
        if k + 1 >= len(w):
            raise _fail(path, w[k].line, f"pair_style gran: {key} needs a value")
        value = w[k + 1]
        if key in SUB_MODELS:
            if key in models:
                raise _fail(path, w[k].line, f"pair_style gran: {key} given twice")
            if MODEL_ORDER.index(key) < order or options:
                raise _fail(path, w[k].line, f"pair_style gran: {key} out of order; expected "
                            f"{' '.join(MODEL_ORDER)} first, then keyword value pairs")
            order = MODEL_ORDER.index(key)
            if value.text not in SUB_MODELS[key]:
                raise _fail(path, value.line, f"pair_style gran {key} {value.text}: no warpdem counterpart; "
                            f"allowed: {', '.join(SUB_MODELS[key])}")
            models[key] = value.text
        else:
            options[key] = value.text
        k += 2
    for required in ("model", "tangential"):
        if required not in models:
            raise _fail(path, cmd.line, f"pair_style gran: no `{required}` sub-model; expected "
                        f"{required} {'|'.join(SUB_MODELS[required])}")
    for key in ("limitForce", "tangential_damping"):
        if key in options and options[key] not in ("on", "off"):
            raise _fail(path, cmd.line, f"pair_style gran {key} {options[key]}: expected on or off")
    parsed.pair_style, parsed.pair_options, parsed.pair_style_line = models, options, cmd.line


def _keyword_int(path, cmd: Command, key: str, after: int = 0) -> int | None:
    texts = [x.text for x in cmd.words]
    for k in range(after, len(texts) - 1):
        if texts[k] == key:
            return _int(path, cmd.words[k + 1], f"{cmd.words[3].text if len(texts) > 3 else cmd.name} {key}")
    return None


def read_input(path) -> ParsedInput:
    """Parse a LIGGGHTS input file (InputError on anything malformed, naming file and line)."""
    path = Path(path)
    parsed = ParsedInput(path)
    for cmd in commands(path, read_text(path), parsed):
        w = [x.text for x in cmd.words]
        style = w[3] if cmd.name == "fix" and len(w) > 3 else None
        read = (cmd.name in ("pair_style", "set", "create_box")
                or (style is not None and style.startswith(("property/global", "wall/gran", "mesh/surface",
                                                            "particletemplate/"))))
        if cmd.error is not None:
            if read and not (style == "property/global" and len(w) > 4 and w[4] not in PROPERTIES):
                raise cmd.error
            parsed.skipped[cmd.name] = parsed.skipped.get(cmd.name, 0) + 1
            continue
        if style == "property/global":
            _read_property(path, cmd, parsed)
        elif cmd.name == "pair_style" and len(w) > 1:
            _read_pair_style(path, cmd, parsed)
        elif style is not None and style.startswith("wall/gran") and "primitive" in w:
            t = _keyword_int(path, cmd, "type", w.index("primitive"))
            if t is None:
                raise _fail(path, cmd.line, "fix wall/gran primitive needs `type T`")
            parsed.wall_types.add(t)
        elif style is not None and style.startswith("mesh/surface"):
            t = _keyword_int(path, cmd, "type", 4)
            if t is None:
                raise _fail(path, cmd.line, "fix mesh/surface needs `type T`")
            parsed.wall_types.add(t)
        elif style is not None and style.startswith("particletemplate/"):
            t = _keyword_int(path, cmd, "atom_type", 4)
            if t is not None and "density" in w:
                k = w.index("density")
                if k + 2 < len(w) and w[k + 1] == "constant":
                    parsed.densities[t] = (_number(path, cmd.words[k + 2], "density constant"), cmd.line)
        elif cmd.name == "set" and len(w) >= 3 and w[1] == "type" and "density" in w[3:]:
            if _INT.match(w[2]):
                k = w.index("density", 3)
                if k + 1 >= len(w):
                    raise _fail(path, cmd.line, "set type T density needs a value")
                parsed.densities[int(w[2])] = (_number(path, cmd.words[k + 1], "set density"), cmd.line)
            else:
                parsed.skipped["set"] = parsed.skipped.get("set", 0) + 1
        elif cmd.name == "create_box" and len(w) > 1:
            parsed.n_box_types = (_int(path, cmd.words[1], "create_box N"), cmd.line)
        elif cmd.name == "include":
            parsed.includes.append(" ".join(w[1:]))
        else:
            parsed.skipped[cmd.name] = parsed.skipped.get(cmd.name, 0) + 1
    return parsed


# ---------------------------------------------------------------------------- to warpdem configs
def warpdem_restitution(e_liggghts: float) -> float:
    """The e for which warpdem's restitution_exact damping gives the dashpot LIGGGHTS builds from
    e_liggghts (beta = ln e / sqrt(ln^2 e + pi^2)): the rebound ratio of the clamped Hertz contact
    with that beta. The inverse of warpdem.calibrate.report.liggghts_restitution."""
    from warpdem.engine.damping import edem_beta, rebound_ratio

    if e_liggghts >= 1.0:
        return float(e_liggghts)
    return rebound_ratio(math.sqrt(5.0) * abs(edem_beta(float(e_liggghts))))


def _round12(v: float) -> float:
    # E/(2(1+nu)) in binary is a few ulps off the G the exporter started from (6e6 -> 5999999.999999999)
    return float(f"{v:.15g}")


def check_type_names(names: list[str], n: int, field: str = "--types") -> list[str]:
    if len(names) != n:
        raise ConfigError(f"{field} = {','.join(names)!r}: {len(names)} names for {n} atom types")
    for name in names:
        if not _MATERIAL_NAME.match(name) or name.lower() in RESERVED_NAMES:
            raise ConfigError(f"{field}: {name!r} is not a material name; allowed: a letter, then letters, "
                              f"digits, '_' (at most 64), not one of {sorted(RESERVED_NAMES)}")
    if len(set(names)) != len(names):
        raise ConfigError(f"{field} = {','.join(names)!r}: a name is given twice")
    # the interaction table splits "a_b" at the first cut where both halves are names
    for a in names:
        for b in names:
            key = f"{a}_{b}"
            cuts = [c for c in range(1, len(key)) if key[c] == "_" and key[:c] in names and key[c + 1:] in names]
            if len(cuts) > 1:
                raise ConfigError(f"{field}: the pair key {key!r} splits into materials more than one way; "
                                  "rename a type")
    return names


def to_warpdem(parsed: ParsedInput, types: list[str] | None = None, densities: list[float] | None = None,
               damping: str | None = None, name: str = "imported") -> dict:
    """The material, interaction and contact configs (plain dicts, conf/ formats) and the notes
    that say what was assumed. InputError names the file and line of what is missing."""
    path, props = parsed.path, parsed.properties
    notes = []
    for required in ("youngsModulus", "poissonsRatio", "coefficientRestitution", "coefficientFriction"):
        if required not in props:
            raise InputError(f"{path}: no `fix ... property/global {required} ...` line; warpdem needs it")
    if parsed.pair_style is None:
        raise InputError(f"{path}: no `pair_style gran ...` line; expected e.g. pair_style gran model hertz "
                         "tangential history rolling_friction cdt")
    n = len(props["youngsModulus"].values)
    for p in props.values():
        size = len(p.values) if p.n is None else p.n
        if size != n:
            what = f"{len(p.values)} values" if p.n is None else f"peratomtypepair {p.n}"
            raise _fail(path, p.line, f"{p.name}: {what}, but youngsModulus (line {props['youngsModulus'].line}) "
                        f"gives {n} atom types")
    if parsed.n_box_types is not None and parsed.n_box_types[0] != n:
        raise _fail(path, parsed.n_box_types[1], f"create_box {parsed.n_box_types[0]} atom types, but the "
                    f"property tables give {n}")
    models = parsed.pair_style
    normal, tangential = SUB_MODELS["model"][models["model"]], SUB_MODELS["tangential"][models["tangential"]]
    rolling_kw, cohesion_kw = models.get("rolling_friction", "off"), models.get("cohesion", "off")
    rolling, cohesion = SUB_MODELS["rolling_friction"][rolling_kw], SUB_MODELS["cohesion"][cohesion_kw]
    line = parsed.pair_style_line
    if rolling != "NullRolling" and "coefficientRollingFriction" not in props:
        raise _fail(path, line, f"rolling_friction {rolling_kw} needs a coefficientRollingFriction table; none given")
    if rolling_kw == "epsd" and "coefficientRollingViscousDamping" not in props:
        raise _fail(path, line, "rolling_friction epsd needs a coefficientRollingViscousDamping table; none given")
    if cohesion != "NullCohesion" and "cohesionEnergyDensity" not in props:
        raise _fail(path, line, "cohesion sjkr needs a cohesionEnergyDensity table; none given")

    # names and walls
    from_export = parsed.export_types is not None and sorted(parsed.export_types) == list(range(1, n + 1))
    if types is None:
        if from_export:
            types = [parsed.export_types[i] for i in range(1, n + 1)]
            notes.append("atom types named as the file's `# atom types:` line says: "
                         + ", ".join(f"{i + 1}={t}" for i, t in enumerate(types)))
        else:
            types = [f"type{i + 1}" for i in range(n)]
    names = check_type_names(list(types), n)
    if from_export and parsed.export_walls is not None:
        walls = {i for i in range(1, n + 1) if parsed.export_types[i] in parsed.export_walls}
        wall_source = "the file's `wall material:` comment"
    else:
        walls = {t for t in parsed.wall_types if 1 <= t <= n}
        wall_source = "the types of its fix wall/gran and mesh/surface lines"
    bad_walls = sorted(t for t in parsed.wall_types if not 1 <= t <= n)
    if bad_walls:
        raise InputError(f"{path}: a wall uses atom type {bad_walls[0]}, but the property tables give {n} types")

    # materials
    dens = {}
    if densities is not None:
        if len(densities) != n:
            raise ConfigError(f"--density: {len(densities)} values for {n} atom types ({', '.join(names)})")
        dens = {i + 1: float(v) for i, v in enumerate(densities)}
    else:
        dens = {t: rho for t, (rho, _) in parsed.densities.items()}
    missing = [f"{t}={names[t - 1]}" for t in range(1, n + 1) if t not in dens]
    if missing:
        raise InputError(f"{path}: no density for atom type(s) {', '.join(missing)} (LIGGGHTS keeps density per "
                         "atom); give --density RHO1,RHO2,... in atom type order, or `set type T density RHO` lines")
    material = {"_target_": "warpdem.config.MaterialSet", "name": name}
    for i, mat in enumerate(names):
        e, nu = props["youngsModulus"].values[i], props["poissonsRatio"].values[i]
        if not -1.0 < nu < 0.5:
            raise _fail(path, props["poissonsRatio"].line, f"poissonsRatio of type {i + 1} = {nu!r} is outside (-1, 0.5)")
        if e <= 0:
            raise _fail(path, props["youngsModulus"].line, f"youngsModulus of type {i + 1} = {e!r} is not positive")
        if dens[i + 1] <= 0 or not math.isfinite(dens[i + 1]):
            raise ConfigError(f"density of atom type {i + 1} ({mat}) = {dens[i + 1]!r} is not positive")
        material[mat] = {"density": dens[i + 1], "shear_modulus": _round12(e / (2.0 * (1.0 + nu))),
                         "poisson_ratio": nu}
    if parsed.export_capped:
        notes.append(f"the moduli are those simulated at scale={parsed.export_capped[0]} (particle shear moduli "
                     f"capped at {parsed.export_capped[1]} Pa), as the file's MODULI CAPPED comment says; the "
                     "measured values are in that comment")

    # damping convention
    if damping is None:
        if parsed.export_damping in ("restitution_exact", "edem"):
            damping = parsed.export_damping
            notes.append(f"damping {damping}: as the file's `# contact` comment says"
                         + ("; coefficientRestitution converted back to warpdem's e" if damping == "restitution_exact" else ""))
        elif parsed.export_default_contact:
            damping = "edem"
            notes.append("damping edem: the file was written for a model with no damping recorded, e kept")
        else:
            damping = "edem"
            notes.append("damping edem assumed (LIGGGHTS' own beta(e) formula): coefficientRestitution kept as e; "
                         "--damping restitution_exact converts each e to the one warpdem's exact damping needs for "
                         "the same dashpot")
    elif damping == "restitution_exact":
        notes.append("damping restitution_exact (--damping): coefficientRestitution converted to the e whose exact "
                     "damping is LIGGGHTS' dashpot")
    else:
        notes.append("damping edem (--damping): coefficientRestitution kept as e (LIGGGHTS' own beta(e) formula)")

    # pair tables
    placeholder_pairs = parsed.export_placeholders if from_export else set()
    skipped_nan, snapped, unsnapped = [], 0, []
    interaction = {"_target_": "warpdem.config.InteractionTable", "name": name}
    key_of = {"coefficientRestitution": "restitution", "coefficientFriction": "static_friction",
              "coefficientRollingFriction": "rolling_friction", "cohesionEnergyDensity": "cohesion_energy_density"}
    for i in range(n):
        for j in range(i, n):
            a, b = names[i], names[j]
            if from_export and frozenset((parsed.export_types[i + 1], parsed.export_types[j + 1])) in placeholder_pairs:
                continue
            pair = {}
            for prop, key in key_of.items():
                if prop not in props:
                    continue
                v = props[prop].values[i * n + j]
                if math.isnan(v):
                    pair = None
                    break
                if v < 0:
                    raise _fail(path, props[prop].line, f"{prop} of types {i + 1}-{j + 1} = {v:g} is negative")
                if key == "restitution":
                    if not 0.0 < v <= 1.0:
                        raise _fail(path, props[prop].line, f"coefficientRestitution of types {i + 1}-{j + 1} = "
                                    f"{v:g} is outside (0, 1]")
                    if damping == "restitution_exact":
                        v = warpdem_restitution(v)
                        # the fragment's comment holds the e before conversion (6 digits, like the
                        # table): where it agrees with the inversion, it is the value that was exported
                        conf = _configured_e(parsed, i, j) if from_export else None
                        if conf is not None and abs(conf - v) <= 1e-4 * conf:
                            v, snapped = conf, snapped + 1
                        elif conf is not None:
                            unsnapped.append(f"{a}_{b}")
                if key == "rolling_friction" and rolling == "RollingTypeA" and (i + 1) not in walls and (j + 1) not in walls:
                    v = v / 2.0
                pair[key] = v
            if pair is None:
                skipped_nan.append(f"{a}_{b}")
                continue
            interaction[f"{a}_{b}"] = pair
    if skipped_nan:
        notes.append(f"pairs {', '.join(skipped_nan)} have NaN in the file (not set): left out of the interaction table")
    if unsnapped:
        notes.append(f"restitution of {', '.join(unsnapped)}: the table disagrees with the file's `Configured e` "
                     "comment; the table's value, converted, is used")
    if rolling == "RollingTypeA":
        wall_names = [names[t - 1] for t in sorted(walls)]
        notes.append("rolling_friction cdt: coefficientRollingFriction between particle types halved (LIGGGHTS' lever "
                     "is R_eff = R_i R_j / (R_i + R_j), warpdem's the contact point's distance ~R_i; exact for equal "
                     "radii), pairs with a wall type kept; wall types from " + wall_source + ": "
                     + (", ".join(wall_names) if wall_names else "none"))
    contact = {"_target_": "warpdem.config.ContactConfig", "name": name, "damping": damping,
               "normal": {"_target_": f"{MODELS_PACKAGE}.{normal}"},
               "tangential": {"_target_": f"{MODELS_PACKAGE}.{tangential}"},
               "rolling": {"_target_": f"{MODELS_PACKAGE}.{rolling}"},
               "cohesion": {"_target_": f"{MODELS_PACKAGE}.{cohesion}",
                            # LIGGGHTS caps friction and rolling on abs(F_n - k A)
                            **({"cap_force": "net"} if cohesion == "SJKRCohesion" else {})}}
    if rolling == "RollingTypeC":
        if rolling_kw == "epsd2":
            contact["rolling"]["damping_ratio"] = 0.0
            notes.append("WARNING rolling_friction epsd2 read as warpdem's type C (epsd) with no viscous damping: "
                         "epsd2 takes k_r from k_t R*^2, type C uses 2.25 k_n mu_r^2 R*^2, so the rolling stiffness differs")
        else:
            tab = props["coefficientRollingViscousDamping"]
            vals = {v for v in tab.values if not math.isnan(v)}
            if len(vals) != 1:
                raise _fail(path, tab.line, f"coefficientRollingViscousDamping: warpdem has one rolling damping ratio "
                            f"for all pairs; the table has {sorted(vals)}")
            contact["rolling"]["damping_ratio"] = vals.pop()
    if parsed.pair_options.get("limitForce", "off") == "off":
        notes.append("limitForce off in the file: warpdem always clamps the normal force at zero (limitForce on)")
    if parsed.pair_options.get("tangential_damping") == "off":
        notes.append("tangential_damping off in the file: warpdem's Mindlin tangential force is always damped")
    other = sorted(k for k in parsed.pair_options if k not in ("limitForce", "tangential_damping"))
    if other:
        notes.append(f"pair_style gran options {', '.join(other)} have no warpdem counterpart: ignored")
    if parsed.unknown_properties:
        notes.append(f"{sum(parsed.unknown_properties.values())} fix property/global line(s) not read: "
                     + ", ".join(sorted(parsed.unknown_properties)))
    if parsed.includes:
        notes.append(f"include {', '.join(parsed.includes)}: not followed (import that file on its own)")
    skipped = sum(parsed.skipped.values())
    if skipped:
        notes.append(f"{skipped} other command(s) skipped ({', '.join(f'{k} x{v}' for k, v in sorted(parsed.skipped.items()))})")
    return {"material": material, "interaction": interaction, "contact": contact, "types": names,
            "walls": [names[t - 1] for t in sorted(walls)], "notes": notes, "restitution_from_comment": snapped,
            "contact_summary": f"{models['model']}, tangential {models['tangential']}, rolling {rolling_kw}, "
                               f"cohesion {cohesion_kw}, damping {damping}"}


def _configured_e(parsed: ParsedInput, i: int, j: int) -> float | None:
    """The pair's e before conversion, from the fragment's comment (its key in either order)."""
    a, b = parsed.export_types[i + 1], parsed.export_types[j + 1]
    got = parsed.export_configured_e or {}
    return got.get(f"{a}_{b}", got.get(f"{b}_{a}"))
