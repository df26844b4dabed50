import math

import numpy as np
import pytest

from warpdem.errors import ConfigError
from warpdem.measure.stats import sem_from_cv, summarize

TOL = 1e-12


def test_summary_matches_hand_computation():
    x = [1.0, 2.0, 4.0, 7.0]
    s = summarize(x)
    mean = 3.5
    sd = math.sqrt(((1 - 3.5) ** 2 + (2 - 3.5) ** 2 + (4 - 3.5) ** 2 + (7 - 3.5) ** 2) / 3)
    assert s.n == 4
    assert s.mean == pytest.approx(mean, abs=TOL)
    assert s.sd == pytest.approx(sd, abs=TOL)
    assert s.sem == pytest.approx(sd / 2, abs=TOL)
    assert s.cv_percent == pytest.approx(100 * sd / mean, abs=TOL)
    t975_df3 = 3.182446305284263  # Student t quantile, tabulated
    assert s.ci95_low == pytest.approx(mean - t975_df3 * sd / 2, abs=1e-9)
    assert s.ci95_high == pytest.approx(mean + t975_df3 * sd / 2, abs=1e-9)
    d = s.to_dict()
    assert d["ci95"][0] == pytest.approx(s.ci95_low) and d["min"] == 1.0 and d["max"] == 7.0


def test_ci_coverage_is_about_95_percent():
    rng = np.random.default_rng(1)
    samples = rng.normal(10.0, 2.0, size=(4000, 6))
    hits = 0
    for row in samples:
        s = summarize(row)
        hits += s.ci95_low <= 10.0 <= s.ci95_high
    # binomial sd of the coverage at p = 0.95, n = 4000 is 0.0034; allow 4 sd
    assert abs(hits / 4000 - 0.95) < 4 * 0.0034


def test_single_reading_has_no_spread_and_dict_is_json_safe():
    s = summarize([3.0])
    assert s.mean == 3.0 and math.isnan(s.sd)
    assert s.to_dict()["sd"] is None and s.to_dict()["ci95"] == [None, None]


def test_bad_input_names_field_and_index():
    with pytest.raises(ConfigError, match="angles is empty"):
        summarize([], field="angles")
    with pytest.raises(ConfigError, match=r"angles\[2\] = nan"):
        summarize([1.0, 2.0, float("nan")], field="angles")


def test_sem_from_cv():
    # study: angle of repose 40.12 deg, CV 2.36 %, 5 repeats
    assert sem_from_cv(40.12, 2.36, 5) == pytest.approx(40.12 * 0.0236 / math.sqrt(5), abs=TOL)
    with pytest.raises(ConfigError, match="n_repeats"):
        sem_from_cv(1.0, 1.0, 0)
