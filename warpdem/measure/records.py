"""Measurement records: the "real" data the gap diagnosis compares simulations against.

File format (YAML; written by `save_records`, read and validated by `load_records`):

    format: warpdem-measurements        # required, exactly this
    version: 1                          # required
    description: free text              # optional
    provenance: {...}                   # optional: who/what wrote it (run_metadata on save)
    records:                            # required, a list of records:
      - id: aor_160_005                 # optional, unique within the file
        experiment: cylinder_lift       # one of EXPERIMENTS
        condition: {cylinder_diameter: 0.16, lift_speed: 0.05}   # str -> number | str | bool
        observable: angle_of_repose     # one of OBSERVABLES[experiment]
        unit: deg                       # optional; if given must be the observable's unit
        kind: measured                  # measured (default) | range
        value: 40.12                    # number, or a list of numbers for a profile
        coordinate: [0.0, 0.01, ...]    # profiles only: same length as value
        coordinate_name: r              # profiles only
        coordinate_unit: m              # profiles only
        cv_percent: 2.36                # optional: stated coefficient of variation of one reading
        n_repeats: 5                    # optional: readings behind the value (int >= 1)
        sd: 0.947                       # optional: sd of one reading (from cv if absent)
        uncertainty: 0.423              # sd of the *mean* (from sd, or cv, and n_repeats if absent)
        range: [0.2, 0.8]               # kind: range only: [low, high]; value must be absent
        source: "Mu et al. 2021, ..."   # required: where the number comes from
        note: free text                 # optional

Units are SI throughout except angles (deg): m, kg/m^3, Pa, s; restitution, friction and
fractions are dimensionless. `uncertainty` is the standard deviation of the mean: a stated CV
and number of repeats give sd = |value| cv / 100 and uncertainty = sd / sqrt(n_repeats). Where
the number of repeats is not known, uncertainty stays empty (None) and `Record.mean_and_sd`
falls back to the single-reading sd, a conservative choice. A `range` record (the study's
friction coefficients) is not a measurement of a value; `mean_and_sd` reads it as a uniform
distribution (mid-point, width / sqrt(12)) for consumers that need numbers.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from warpdem.errors import ConfigError
from warpdem.experiments.conditions import check_condition
from warpdem.fileio import atomic_open, check_path_name
from warpdem.yamlfile import load_yaml_file, with_item_line

FORMAT = "warpdem-measurements"
VERSION = 1

#: observable -> unit, per experiment
OBSERVABLES: dict[str, dict[str, str]] = {
    "cylinder_lift": {
        "angle_of_repose": "deg", "pile_height": "m", "base_radius": "m", "height_profile": "m",
        "bulk_density": "kg/m^3", "toe_leaf_fraction": "1", "core_leaf_fraction": "1", "time_to_rest": "s",
        # h(r) at r = 0.25, 0.5, 0.75 of the base radius (warpdem.measure.pile.PROFILE_OBSERVABLES)
        "pile_height_r25": "m", "pile_height_r50": "m", "pile_height_r75": "m",
    },
    "inclined_plate": {"restitution": "1", "landing_distance_s1": "m", "landing_distance_s2": "m"},
    "incline_sliding": {"friction": "1", "slide_onset_angle": "deg"},
    "density": {"particle_density": "kg/m^3", "bulk_density": "kg/m^3"},
    "compression": {"elastic_modulus": "Pa", "shear_modulus": "Pa", "poisson_ratio": "1"},
    "particle_geometry": {"length": "m", "diameter": "m", "area": "m^2", "mass_fraction": "1"},
}
EXPERIMENTS = tuple(OBSERVABLES)
KINDS = ("measured", "range")
_FIELDS = ("id", "experiment", "condition", "observable", "unit", "kind", "value", "coordinate",
           "coordinate_name", "coordinate_unit", "cv_percent", "n_repeats", "sd", "uncertainty", "range",
           "source", "note")


@dataclass
class Record:
    """One measured observable at one condition. value / uncertainty / sd: float, or ndarray (k,)
    for a profile along `coordinate` (k,). See the module docstring for each field."""

    experiment: str
    condition: dict
    observable: str
    source: str
    value: float | np.ndarray | None = None
    uncertainty: float | np.ndarray | None = None
    n_repeats: int | None = None
    kind: str = "measured"
    unit: str = ""
    sd: float | np.ndarray | None = None
    cv_percent: float | None = None
    range: tuple[float, float] | None = None
    coordinate: np.ndarray | None = None
    coordinate_name: str | None = None
    coordinate_unit: str | None = None
    id: str | None = None
    note: str | None = None

    @property
    def is_profile(self) -> bool:
        return isinstance(self.value, np.ndarray)

    def mean_and_sd(self):
        """(value, sd of the mean) for use in residuals: uncertainty, else the single-reading sd
        (repeats unknown: conservative), else None; a range reads as uniform: (mid, width/sqrt 12)."""
        if self.kind == "range":
            lo, hi = self.range
            return 0.5 * (lo + hi), (hi - lo) / math.sqrt(12.0)
        return self.value, self.uncertainty if self.uncertainty is not None else self.sd

    def to_dict(self) -> dict:
        """The record as it is written to YAML (plain lists and floats, empty fields left out)."""
        out = {}
        for name in _FIELDS:
            v = getattr(self, name)
            if v is None:
                continue
            if name == "condition":
                v = {k: (x if isinstance(x, (str, bool)) else
                         int(x) if isinstance(x, (int, np.integer)) else float(x)) for k, x in v.items()}
            elif isinstance(v, np.ndarray):
                v = [float(x) for x in v]
            elif isinstance(v, tuple):
                v = [float(x) for x in v]
            elif isinstance(v, (np.floating, float)):
                v = float(v)
            elif isinstance(v, np.integer):
                v = int(v)
            out[name] = v
        return out


def _where(i, rid):
    return f"records[{i}]" + (f" (id {rid!r})" if rid else "")


def _number(where, name, v, low=None, low_open=False):
    if isinstance(v, bool):
        raise ConfigError(f"{where}.{name} = {v!r} is not a number")
    if isinstance(v, str):   # PyYAML reads "1e-3" (no dot) as a string
        try:
            v = float(v)
        except ValueError:
            raise ConfigError(f"{where}.{name} = {v!r} is not a number") from None
    if not isinstance(v, (int, float, np.integer, np.floating)):
        raise ConfigError(f"{where}.{name} = {v!r} is not a number")
    v = float(v)
    if not math.isfinite(v):
        raise ConfigError(f"{where}.{name} = {v!r} is not a finite number")
    if low is not None and (v < low or (low_open and v == low)):
        raise ConfigError(f"{where}.{name} = {v!r} is outside the allowed range "
                          f"{'(' if low_open else '['}{low}, inf)")
    return v


def _number_or_list(where, name, v, low=None):
    if isinstance(v, (list, tuple, np.ndarray)):
        if len(v) == 0:
            raise ConfigError(f"{where}.{name} is an empty list")
        return np.array([_number(where, f"{name}[{j}]", x, low) for j, x in enumerate(v)])
    return _number(where, name, v, low)


def validate_record(raw: dict, i: int = 0) -> Record:
    """A Record from a plain dict, or ConfigError naming the record, field, value and what is allowed."""
    if not isinstance(raw, dict):
        raise ConfigError(f"records[{i}] = {raw!r} is not a mapping")
    rid = raw.get("id")
    where = _where(i, rid)
    unknown = sorted(set(raw) - set(_FIELDS))
    if unknown:
        raise ConfigError(f"{where}: unknown field(s) {unknown}; allowed: {list(_FIELDS)}")
    for name in ("experiment", "observable", "source"):
        if name not in raw or raw[name] in (None, ""):
            raise ConfigError(f"{where}.{name} is missing")
    exp = raw["experiment"]
    if exp not in OBSERVABLES:
        raise ConfigError(f"{where}.experiment = {exp!r} is not one of {list(EXPERIMENTS)}")
    obs = raw["observable"]
    if obs not in OBSERVABLES[exp]:
        raise ConfigError(f"{where}.observable = {obs!r} is not one of {list(OBSERVABLES[exp])} "
                          f"(for experiment {exp!r})")
    unit = OBSERVABLES[exp][obs]
    if raw.get("unit") not in (None, "", unit):
        raise ConfigError(f"{where}.unit = {raw['unit']!r}: {obs} is recorded in {unit!r}")
    cond = raw.get("condition", {}) or {}
    if not isinstance(cond, dict):
        raise ConfigError(f"{where}.condition = {cond!r} is not a mapping")
    # data, never code: each value a finite number or a plain name, checked against the
    # experiment's condition schema (warpdem.experiments.conditions)
    checked = check_condition(exp, cond, where=f"{where}.condition")
    cond = {k: (checked[k] if isinstance(v, str) else v) for k, v in cond.items()}
    if rid is not None:
        if isinstance(rid, bool) or not isinstance(rid, (str, int)):
            raise ConfigError(f"{where}.id = {rid!r}: allowed is a name (letters, digits, '_', '.', '-')")
        check_path_name(f"{where}.id", str(rid))
    kind = raw.get("kind", "measured")
    if kind not in KINDS:
        raise ConfigError(f"{where}.kind = {kind!r} is not one of {list(KINDS)}")
    rec = Record(experiment=exp, condition=dict(cond), observable=obs, source=str(raw["source"]), kind=kind,
                 unit=unit, id=None if rid is None else str(rid), note=raw.get("note"))
    if kind == "range":
        if raw.get("value") is not None:
            raise ConfigError(f"{where}: a range record has no value (got value = {raw['value']!r})")
        rng = raw.get("range")
        if not isinstance(rng, (list, tuple)) or len(rng) != 2:
            raise ConfigError(f"{where}.range = {rng!r}: expected [low, high]")
        lo, hi = _number(where, "range[0]", rng[0]), _number(where, "range[1]", rng[1])
        if not lo <= hi:
            raise ConfigError(f"{where}.range = {rng!r}: need low <= high")
        rec.range = (lo, hi)
    else:
        if raw.get("range") is not None:
            raise ConfigError(f"{where}.range is only allowed with kind: range")
        if raw.get("value") is None:
            raise ConfigError(f"{where}.value is missing")
        rec.value = _number_or_list(where, "value", raw["value"])
    if raw.get("n_repeats") is not None:
        n = raw["n_repeats"]
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise ConfigError(f"{where}.n_repeats = {n!r}: allowed is an integer >= 1")
        rec.n_repeats = n
    if raw.get("cv_percent") is not None:
        rec.cv_percent = _number(where, "cv_percent", raw["cv_percent"], low=0.0)
    for name in ("sd", "uncertainty"):
        if raw.get(name) is not None:
            setattr(rec, name, _number_or_list(where, name, raw[name], low=0.0))
    if rec.is_profile:
        k = rec.value.size
        coord = raw.get("coordinate")
        if coord is None:
            raise ConfigError(f"{where}.coordinate is missing: a profile value needs its coordinate array")
        rec.coordinate = _number_or_list(where, "coordinate", coord)
        if np.ndim(rec.coordinate) != 1 or rec.coordinate.size != k:
            raise ConfigError(f"{where}.coordinate has {np.size(rec.coordinate)} entries, value has {k}")
        rec.coordinate_name = str(raw.get("coordinate_name") or "")
        if not rec.coordinate_name:
            raise ConfigError(f"{where}.coordinate_name is missing (e.g. 'r')")
        rec.coordinate_unit = str(raw.get("coordinate_unit") or "")
        for name in ("sd", "uncertainty"):
            v = getattr(rec, name)
            if isinstance(v, np.ndarray) and v.size != k:
                raise ConfigError(f"{where}.{name} has {v.size} entries, value has {k}")
    elif raw.get("coordinate") is not None:
        raise ConfigError(f"{where}.coordinate is only allowed with a list value (a profile)")
    for name in ("sd", "uncertainty"):
        if isinstance(getattr(rec, name), np.ndarray) and not rec.is_profile:
            raise ConfigError(f"{where}.{name} is a list but value is a scalar")
    # derive what the stated CV and repeats imply
    if rec.sd is None and rec.cv_percent is not None and rec.value is not None:
        rec.sd = np.abs(rec.value) * rec.cv_percent / 100.0
        rec.sd = float(rec.sd) if np.ndim(rec.sd) == 0 else rec.sd
    if rec.uncertainty is None and rec.sd is not None and rec.n_repeats is not None:
        u = rec.sd / math.sqrt(rec.n_repeats)
        rec.uncertainty = float(u) if np.ndim(u) == 0 else u
    return rec


def records_from_data(data, source_name: str = "<data>") -> list[Record]:
    """Validate a parsed measurements document (the YAML's top-level mapping)."""
    if not isinstance(data, dict):
        raise ConfigError(f"{source_name}: top level must be a mapping with format, version, records")
    if data.get("format") != FORMAT:
        raise ConfigError(f"{source_name}: format = {data.get('format')!r}, expected {FORMAT!r}")
    if data.get("version") != VERSION:
        raise ConfigError(f"{source_name}: version = {data.get('version')!r}; supported: [{VERSION}]")
    raw = data.get("records")
    if not isinstance(raw, list) or not raw:
        raise ConfigError(f"{source_name}: records must be a non-empty list")
    extra = sorted(set(data) - {"format", "version", "description", "provenance", "records"})
    if extra:
        raise ConfigError(f"{source_name}: unknown top-level field(s) {extra}; allowed: "
                          "['format', 'version', 'description', 'provenance', 'records']")
    out, seen = [], {}
    for i, r in enumerate(raw):
        try:
            rec = validate_record(r, i)
        except ConfigError as exc:
            raise ConfigError(f"{source_name}: {exc}") from None
        if rec.id is not None:
            if rec.id in seen:
                raise ConfigError(f"{source_name}: records[{i}].id = {rec.id!r} repeats records[{seen[rec.id]}]")
            seen[rec.id] = i
        out.append(rec)
    return out


def load_records(path: str | os.PathLike) -> list[Record]:
    """Read and validate a measurements file; ConfigError names the file, record, field and value."""
    path = Path(path)
    data = load_yaml_file(path, what="measurements file")
    try:
        return records_from_data(data, str(path))
    except ConfigError as exc:
        raise with_item_line(exc, str(path), path) from None


def save_records(path: str | os.PathLike, records: list[Record], description: str | None = None,
                 provenance: dict | None = None) -> Path:
    """Write records atomically (warpdem.fileio.atomic_open). Each record is
    validated first. provenance defaults to warpdem.run_info.run_metadata()."""
    from warpdem.run_info import run_metadata

    docs = [r.to_dict() for r in records]
    for i, d in enumerate(docs):
        validate_record(d, i)
    data = {"format": FORMAT, "version": VERSION}
    if description:
        data["description"] = description
    data["provenance"] = run_metadata() if provenance is None else provenance
    data["records"] = docs
    records_from_data(data, str(path))
    path = Path(path)
    with atomic_open(path, "w", encoding="utf-8") as fh:
        yaml.safe_dump(data, fh, sort_keys=False, allow_unicode=True, width=100)
    return path


def select(records: list[Record], experiment: str | None = None, observable: str | None = None,
           **condition) -> list[Record]:
    """Records matching the experiment, observable and every given condition item."""
    return [r for r in records
            if (experiment is None or r.experiment == experiment)
            and (observable is None or r.observable == observable)
            and all(r.condition.get(k) == v for k, v in condition.items())]


def shipped_dataset_path() -> Path:
    """Path of the reference study's measurements shipped with warpdem."""
    return Path(__file__).resolve().parent.parent / "data" / "sweet_potato_measurements.yaml"
