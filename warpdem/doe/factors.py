"""Factor spaces: named factors bound to config paths, with coded <-> real conversion.

A factor's coded level is -1 at `low`, +1 at `high` and 0 at the midpoint:
    real = mid + coded * half_range,   mid = (low + high) / 2,   half_range = (high - low) / 2.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from warpdem.errors import ConfigError

_NAME_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_PATH_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$")


@dataclass(frozen=True)
class Factor:
    """One factor. `path` is the dotted config path the factor sets (e.g.
    `interaction.stem_stem.static_friction`); `low`/`high` are real levels in the config's units."""

    name: str
    path: str
    low: float
    high: float
    label: str = ""
    units: str = ""

    def __post_init__(self):
        if not isinstance(self.name, str) or not _NAME_RE.match(self.name):
            raise ConfigError(f"factor name = {self.name!r} is not an identifier (letters, digits, _)")
        if not isinstance(self.path, str) or not _PATH_RE.match(self.path):
            raise ConfigError(f"factor {self.name}: path = {self.path!r} is not a dotted config path")
        from warpdem.safeconfig import check_config_path

        check_config_path(f"factor {self.name}: path", self.path)   # no `_target_`-like part, no hydra.*
        for key in ("low", "high"):
            v = getattr(self, key)
            try:
                fv = float(v)
            except (TypeError, ValueError):
                raise ConfigError(f"factor {self.name}: {key} = {v!r} is not a number") from None
            if not np.isfinite(fv):
                raise ConfigError(f"factor {self.name}: {key} = {v!r} must be finite")
            object.__setattr__(self, key, fv)
        if not self.high > self.low:
            raise ConfigError(
                f"factor {self.name}: high = {self.high!r} must be greater than low = {self.low!r}")

    @property
    def mid(self) -> float:
        return 0.5 * (self.low + self.high)

    @property
    def half_range(self) -> float:
        return 0.5 * (self.high - self.low)

    def to_real(self, coded):
        return self.mid + np.asarray(coded, dtype=float) * self.half_range

    def to_coded(self, real):
        return (np.asarray(real, dtype=float) - self.mid) / self.half_range

    def with_levels(self, low: float, high: float) -> "Factor":
        return Factor(self.name, self.path, low, high, self.label, self.units)

    def as_dict(self) -> dict:
        d = {"name": self.name, "path": self.path, "low": self.low, "high": self.high}
        if self.label:
            d["label"] = self.label
        if self.units:
            d["units"] = self.units
        return d


@dataclass(frozen=True)
class FactorSpace:
    """An ordered set of factors; points are arrays of shape (n_points, n_factors)."""

    factors: tuple[Factor, ...] = field(default_factory=tuple)

    def __post_init__(self):
        object.__setattr__(self, "factors", tuple(self.factors))
        if not self.factors:
            raise ConfigError("factors = [] is empty; at least one factor is needed")
        seen_names, seen_paths = set(), set()
        for f in self.factors:
            if f.name in seen_names:
                raise ConfigError(f"factor name {f.name!r} appears more than once")
            if f.path in seen_paths:
                raise ConfigError(f"factor path {f.path!r} appears more than once")
            seen_names.add(f.name)
            seen_paths.add(f.path)

    @classmethod
    def from_config(cls, items: Iterable[Mapping[str, Any]]) -> "FactorSpace":
        """From a list of mappings with keys name, path, low, high (label, units optional)."""
        factors = []
        for i, item in enumerate(items):
            if not isinstance(item, Mapping):
                raise ConfigError(f"factors[{i}] = {item!r} is not a mapping {{name, path, low, high}}")
            item = dict(item)
            missing = [k for k in ("name", "path", "low", "high") if k not in item]
            if missing:
                raise ConfigError(f"factors[{i}] = {item!r} lacks {', '.join(missing)}")
            unknown = set(item) - {"name", "path", "low", "high", "label", "units"}
            if unknown:
                raise ConfigError(f"factors[{i}] has unknown keys {sorted(unknown)}; allowed: "
                                  "name, path, low, high, label, units")
            factors.append(Factor(**item))
        return cls(tuple(factors))

    def __len__(self) -> int:
        return len(self.factors)

    def __iter__(self):
        return iter(self.factors)

    @property
    def names(self) -> list[str]:
        return [f.name for f in self.factors]

    @property
    def paths(self) -> list[str]:
        return [f.path for f in self.factors]

    def __getitem__(self, name: str) -> Factor:
        for f in self.factors:
            if f.name == name:
                return f
        raise ConfigError(f"factor {name!r} is not one of {self.names}")

    def subset(self, names: Sequence[str]) -> "FactorSpace":
        return FactorSpace(tuple(self[n] for n in names))

    @property
    def low(self) -> np.ndarray:
        return np.array([f.low for f in self.factors])

    @property
    def high(self) -> np.ndarray:
        return np.array([f.high for f in self.factors])

    @property
    def mid(self) -> np.ndarray:
        return np.array([f.mid for f in self.factors])

    @property
    def half_range(self) -> np.ndarray:
        return np.array([f.half_range for f in self.factors])

    def _check_shape(self, points, what: str) -> np.ndarray:
        a = np.atleast_2d(np.asarray(points, dtype=float))
        if a.shape[1] != len(self):
            raise ConfigError(f"{what} has {a.shape[1]} columns; the factor space has {len(self)} "
                              f"factors {self.names}")
        return a

    def to_real(self, coded) -> np.ndarray:
        """Coded points (n, k) -> real points (n, k)."""
        return self.mid + self._check_shape(coded, "coded points") * self.half_range

    def to_coded(self, real) -> np.ndarray:
        """Real points (n, k) -> coded points (n, k)."""
        return (self._check_shape(real, "real points") - self.mid) / self.half_range

    def overrides(self, real_point: Sequence[float]) -> list[str]:
        """Hydra override strings `path=value` that set each factor to its real value."""
        vals = np.asarray(real_point, dtype=float).ravel()
        if vals.size != len(self):
            raise ConfigError(f"point has {vals.size} values; expected {len(self)} ({self.names})")
        return [f"{f.path}={format_value(v)}" for f, v in zip(self.factors, vals)]

    def as_list(self) -> list[dict]:
        return [f.as_dict() for f in self.factors]


def format_value(v: float) -> str:
    """A float as a short, exact-enough override string (12 significant digits); the same value
    always gives the same string, which is what sweep resumption keys on."""
    v = float(v)
    if v == 0.0:
        return "0.0"  # also folds -0.0, so a point keys the same whichever sign its zero has
    s = f"{v:.12g}"
    if "e" not in s and "." not in s and "inf" not in s and "nan" not in s:
        s += ".0"  # keep it a float for Hydra/OmegaConf
    return s
