"""The chain's choice of factors after screening: it stops right there (before any ascent run)
when fewer than three are significant, which a Box-Behnken needs, and says which alpha would
keep three; max_factors below three is refused before anything runs."""

import numpy as np
import pytest

from warpdem.calibrate.chain import BB_MIN_FACTORS, ChainError, check_max_factors, select_factors
from warpdem.doe.analysis import screening_analysis
from warpdem.doe.designs import plackett_burman
from warpdem.errors import ConfigError

NAMES = [f"x{i}" for i in range(1, 15)]


def _screen(effects: dict[str, float], alpha: float, noise_sd: float = 0.3, seed: int = 4):
    """A 20-run Plackett-Burman (+1 centre) of the 14 study factors, y = 30 + sum(effect/2 * x)."""
    pts = plackett_burman(14, 20, 1)
    rng = np.random.default_rng(seed)
    y = 30.0 + sum(e / 2 * pts[:, NAMES.index(n)] for n, e in effects.items()) + noise_sd * rng.standard_normal(len(pts))
    return screening_analysis(pts, y, NAMES, alpha=alpha)


def test_two_significant_factors_stop_the_chain_with_the_alpha_that_would_keep_three():
    scr = _screen({"x3": 8.0, "x9": -5.0}, alpha=0.01)
    assert scr.significant == ["x3", "x9"]
    with pytest.raises(ChainError) as err:
        select_factors(scr, NAMES)
    msg = str(err.value)
    third = sorted(scr.pvalues.values())[2]
    assert f"needs at least {BB_MIN_FACTORS}" in msg and f"alpha > {third:.3g}" in msg
    for n in scr.significant:
        assert n in msg
    # the alpha it names does keep three factors, from the same runs
    scr_wider = _screen({"x3": 8.0, "x9": -5.0}, alpha=float(f"{third:.3g}") * 1.05)
    kept = select_factors(scr_wider, NAMES)
    assert len(kept) == 3 and {"x3", "x9"} < set(kept)


def test_no_significant_factor_is_an_error_too():
    scr = _screen({}, alpha=0.01)
    assert not scr.significant
    with pytest.raises(ChainError, match="found 0 factor"):
        select_factors(scr, NAMES)


def test_max_factors_keeps_the_strongest_in_factor_order():
    scr = _screen({"x2": 3.0, "x5": -9.0, "x8": 6.0, "x13": 4.5}, alpha=0.01)
    assert set(scr.significant) == {"x2", "x5", "x8", "x13"}
    assert select_factors(scr, NAMES) == ["x2", "x5", "x8", "x13"]
    assert select_factors(scr, NAMES, max_factors=3) == ["x5", "x8", "x13"]


@pytest.mark.parametrize("bad", [2, 0, -1, 2.5, True, "3"])
def test_max_factors_below_three_or_not_an_integer_is_refused(bad):
    with pytest.raises(ConfigError, match=r"max_factors = .*allowed: null or an integer >= 3"):
        check_max_factors(bad)
    assert check_max_factors(None) is None and check_max_factors(3) == 3
