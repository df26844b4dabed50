"""Errors that name the field, the value and the allowed range."""

from __future__ import annotations

import math


class ConfigError(ValueError):
    """Bad input: the message names the field, the value given and what is allowed."""


class SimulationDiverged(RuntimeError):
    """A non-finite value appeared in the state; the message names step, particle, last values."""


def check_range(field: str, value, low=None, high=None, low_open=False, high_open=False):
    """Raise ConfigError unless low (<|<=) value (<|<=) high. Returns value as float."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ConfigError(f"{field} = {value!r} is not a number") from None
    if math.isnan(v):
        raise ConfigError(f"{field} = nan is not allowed")
    bad = False
    if low is not None and (v < low or (low_open and v == low)):
        bad = True
    if high is not None and (v > high or (high_open and v == high)):
        bad = True
    if bad:
        lo = "-inf" if low is None else repr(low)
        hi = "inf" if high is None else repr(high)
        allowed = ("(" if low_open or low is None else "[") + f"{lo}, {hi}" + (
            ")" if high_open or high is None else "]")
        raise ConfigError(f"{field} = {value!r} is outside the allowed range {allowed}")
    return v


def unit_vector(field: str, v):
    """v (3,) normalised to unit length; ConfigError naming the field if zero or not finite."""
    import numpy as np

    a = np.asarray(v, dtype=np.float64).reshape(3)
    n = float(np.linalg.norm(a))
    if not math.isfinite(n) or n == 0.0:
        raise ConfigError(f"{field} = {a.tolist()} must be a non-zero finite vector")
    return a / n
