"""Summary of repeated readings, as the reference study reports them.

mean, sample standard deviation (ddof = 1), coefficient of variation in percent and a
two-sided 95 % Student-t interval for the mean, mean +- t(0.975, n-1) * sd / sqrt(n).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats as _st

from warpdem.errors import ConfigError


def _none_if_nan(x: float):
    return None if (x is None or not math.isfinite(x)) else float(x)


@dataclass(frozen=True)
class Summary:
    """Statistics of n repeated readings of one quantity (same unit as the readings).

    sd is the sample standard deviation (ddof = 1); sem = sd / sqrt(n) is the standard
    deviation of the mean; cv_percent = 100 sd / |mean|; ci95 = (low, high) is the 95 %
    t-interval for the mean. With n = 1 the spread is unknown: sd, sem, cv and the
    interval are NaN (None in `to_dict`).
    """

    n: int
    mean: float
    sd: float
    sem: float
    cv_percent: float
    ci95_low: float
    ci95_high: float
    minimum: float
    maximum: float

    def to_dict(self) -> dict:
        """Plain floats; NaN becomes None so the dict is valid JSON."""
        return {
            "n": int(self.n),
            "mean": _none_if_nan(self.mean),
            "sd": _none_if_nan(self.sd),
            "sem": _none_if_nan(self.sem),
            "cv_percent": _none_if_nan(self.cv_percent),
            "ci95": [_none_if_nan(self.ci95_low), _none_if_nan(self.ci95_high)],
            "min": _none_if_nan(self.minimum),
            "max": _none_if_nan(self.maximum),
        }

    def format(self, name: str = "value", unit: str = "", digits: int = 4) -> str:
        """One line in the study's style: mean, sd, CV %, 95 % interval, n."""
        u = f" {unit}" if unit else ""
        f = f"{{:.{digits}g}}"
        if self.n < 2:
            return f"{name} = {f.format(self.mean)}{u} (n = 1, no spread)"
        return (f"{name} = {f.format(self.mean)}{u}  (sd {f.format(self.sd)}, CV {self.cv_percent:.2f} %, "
                f"95 % CI [{f.format(self.ci95_low)}, {f.format(self.ci95_high)}], n = {self.n}, "
                f"range {f.format(self.minimum)}-{f.format(self.maximum)})")


def summarize(values, field: str = "values") -> Summary:
    """Summary of a 1-D sequence of finite readings. Raises ConfigError naming `field`
    if it is empty or holds a non-finite value (with its index)."""
    x = np.asarray(values, dtype=np.float64).ravel()
    if x.size == 0:
        raise ConfigError(f"{field} is empty: at least one reading is needed")
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        raise ConfigError(f"{field}[{bad[0]}] = {float(x[bad[0]])!r} is not a finite number")
    n = int(x.size)
    mean = float(x.mean())
    if n < 2:
        nan = float("nan")
        return Summary(n, mean, nan, nan, nan, nan, nan, mean, mean)
    sd = float(x.std(ddof=1))
    sem = sd / math.sqrt(n)
    cv = 100.0 * sd / abs(mean) if mean != 0.0 else float("nan")
    half = float(_st.t.ppf(0.975, n - 1)) * sem
    return Summary(n, mean, sd, sem, cv, mean - half, mean + half, float(x.min()), float(x.max()))


def sem_from_cv(value: float, cv_percent: float, n: int) -> float:
    """Standard deviation of the mean from a stated mean, CV (%) and number of repeats:
    sd = |value| cv / 100, sem = sd / sqrt(n)."""
    if n < 1:
        raise ConfigError(f"n_repeats = {n!r} is outside the allowed range [1, inf)")
    if cv_percent < 0:
        raise ConfigError(f"cv_percent = {cv_percent!r} is outside the allowed range [0, inf)")
    return abs(value) * cv_percent / 100.0 / math.sqrt(n)
