"""Normal damping ratio beta for a target coefficient of restitution.

The Hertz-Mindlin damping of EDEM/LIGGGHTS uses beta = ln e / sqrt(ln^2 e + pi^2), which is exact
for a *linear* spring-dashpot. With the Hertz spring, the sqrt(Sn m*) dashpot and the physical
clamp of the normal force at zero (no tension), the rebound velocity ratio it produces differs
from e: about 0.55 for e = 0.5 (cf. Thornton, Cummins & Cleary 2013, Powder Technol. 233:30,
who show this for the Tsuji-type model). Scaling the contact ODE shows the ratio depends only on
gamma = sqrt(5) |beta|:

    X'' = -X^1.5 - gamma X^0.25 X'  (force clamped at >= 0),  X(0) = 0, X'(0) = 1

so `restitution_exact` inverts this once per pair (float64, SciPy) and the kernel is handed the
beta that reproduces the requested e in a binary collision. `edem` keeps the published formula.

Each inversion is about ten float64 ODE solves, several per model, paid again by every run of
a sweep (tools/PERFORMANCE.md). So each result is also kept on disk, one small
file per e (warpdem.diskcache), keyed by the source of the computation and SciPy's version: a cached beta is
the bit-identical value this code would compute, so caching changes no result.
"""

from __future__ import annotations

import functools
import logging
import math

import scipy
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from warpdem.diskcache import load_json, source_fingerprint, store_json
from warpdem.errors import ConfigError

DAMPING_MODELS = ("restitution_exact", "edem")
log = logging.getLogger(__name__)


def _beta_section() -> str:
    return f"exact_beta-{source_fingerprint(*_BETA_SOURCE)}-scipy{scipy.__version__}"


def _cached_beta(e: float) -> float | None:
    doc = load_json(_beta_section(), float(e).hex())
    if doc is None:
        return None
    beta = doc.get("beta")
    if doc.get("e") == e and isinstance(beta, float) and math.isfinite(beta) and beta <= 0.0:
        return beta
    log.warning("ignoring the damping cache file of e = %r: it does not hold a beta for it", e)
    return None


def edem_beta(e: float) -> float:
    if e >= 1.0:
        return 0.0
    le = math.log(e)
    return le / math.sqrt(le * le + math.pi * math.pi)


def rebound_ratio(gamma: float) -> float:
    """Rebound / impact normal speed of the scaled Hertz dashpot contact with damping gamma."""
    if gamma <= 0.0:
        return 1.0

    def rhs(_t, y):
        x = max(y[0], 0.0)
        f = max(x ** 1.5 + gamma * x ** 0.25 * y[1], 0.0)
        return [y[1], -f]

    def force_zero(_t, y):
        x = max(y[0], 0.0)
        return x ** 1.5 + gamma * x ** 0.25 * y[1] if y[1] < 0 else 1.0

    def left(_t, y):
        return y[0]

    force_zero.terminal, force_zero.direction = True, -1
    left.terminal, left.direction = True, -1
    sol = solve_ivp(rhs, (0.0, 50.0), [1e-12, 1.0], events=[force_zero, left], rtol=1e-10,
                    atol=1e-13, max_step=0.01)
    return float(-sol.y[1, -1])


@functools.lru_cache(maxsize=256)
def exact_beta(e: float) -> float:
    """beta (<= 0) for which the clamped Hertz dashpot rebounds at exactly e (from the disk
    cache when an earlier process computed it)."""
    if e >= 1.0:
        return 0.0
    if not 0.0 < e < 1.0:
        raise ConfigError(f"restitution = {e!r} is outside the allowed range (0, 1]")
    beta = _cached_beta(e)
    if beta is None:
        beta = solve_exact_beta(e)
        store_json(_beta_section(), float(e).hex(), {"e": e, "beta": beta})
    return beta


def solve_exact_beta(e: float) -> float:
    """exact_beta's computation, without any cache: 0 < e < 1."""
    # rebound_ratio falls monotonically in gamma; bracket then bisect
    hi = 1.0
    while rebound_ratio(hi) > e:
        hi *= 2.0
        if hi > 1e4:
            raise ConfigError(f"restitution = {e!r} is too small to reach with Hertz damping")
    gamma = brentq(lambda g: rebound_ratio(g) - e, 0.0, hi, xtol=1e-12, rtol=1e-10)
    return -gamma / math.sqrt(5.0)


def damping_beta(e: float, model: str = "restitution_exact") -> float:
    if model == "restitution_exact":
        return exact_beta(float(e))
    if model == "edem":
        return edem_beta(float(e))
    raise ConfigError(f"contact.damping = {model!r} is not one of {DAMPING_MODELS}")


# the functions whose source names the cache section (bound here: a test may swap the globals)
_BETA_SOURCE = (rebound_ratio, solve_exact_beta)
