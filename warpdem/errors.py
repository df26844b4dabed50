"""Errors that name the field, the value and the allowed range.

Every bad-input message reads `<field> = <value>: <why>; allowed: <range or choices>`; the
command line prints it after `error: ` and exits with 2 (warpdem.cli_errors)."""

from __future__ import annotations

import math


class ConfigError(ValueError):
    """Bad input: the message names the field, the value given and what is allowed."""


class SimulationDiverged(RuntimeError):
    """A non-finite value appeared in the state; the message names step, particle, last values."""


def bad_value(field: str, value, why: str, allowed: str) -> ConfigError:
    """The ConfigError `<field> = <value>: <why>; allowed: <allowed>`."""
    return ConfigError(f"{field} = {value!r}: {why}; allowed: {allowed}")


def _interval(low, high, low_open, high_open) -> str:
    lo = "-inf" if low is None else repr(low)
    hi = "inf" if high is None else repr(high)
    return ("(" if low_open or low is None else "[") + f"{lo}, {hi}" + (
        ")" if high_open or high is None else "]")


def check_range(field: str, value, low=None, high=None, low_open=False, high_open=False):
    """Raise ConfigError unless low (<|<=) value (<|<=) high. Returns value as float.

    NaN is always refused; +-inf only where a bound allows it explicitly (high=math.inf with
    high_open False, likewise low=-math.inf): a missing bound means "any finite value"."""
    allowed = _interval(low, high, low_open, high_open)
    if isinstance(value, bool):
        raise bad_value(field, value, "a boolean, not a number", f"a number in {allowed}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise bad_value(field, value, "not a number", f"a number in {allowed}") from None
    if math.isnan(v):
        raise bad_value(field, value, "not a number (nan)", f"a number in {allowed}")
    if math.isinf(v):
        bound = high if v > 0 else low
        if bound is None or bound != v or (high_open if v > 0 else low_open):
            raise bad_value(field, value, "not finite", f"a finite number in {allowed}")
    bad = False
    if low is not None and (v < low or (low_open and v == low)):
        bad = True
    if high is not None and (v > high or (high_open and v == high)):
        bad = True
    if bad:
        raise bad_value(field, value, "outside the allowed range", allowed)
    return v


def check_int(field: str, value, low=None, high=None) -> int:
    """An integer in [low, high] (a float with an integral value is accepted); ConfigError naming
    the field otherwise."""
    allowed = "an integer" + (f" in {_interval(low, high, False, False)}" if low is not None or high is not None else "")
    if isinstance(value, bool):
        raise bad_value(field, value, "a boolean, not an integer", allowed)
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise bad_value(field, value, "not an integer", allowed) from None
    if not math.isfinite(v) or v != int(v):
        raise bad_value(field, value, "not an integer", allowed)
    v = int(v)
    if (low is not None and v < low) or (high is not None and v > high):
        raise bad_value(field, value, "outside the allowed range", allowed)
    return v


def unit_vector(field: str, v):
    """v (3,) normalised to unit length; ConfigError naming the field if zero or not finite."""
    import numpy as np

    a = np.asarray(v, dtype=np.float64).reshape(3)
    n = float(np.linalg.norm(a))
    if not math.isfinite(n) or n == 0.0:
        raise bad_value(field, a.tolist(), "not a non-zero finite vector", "three finite numbers, not all 0")
    return a / n
