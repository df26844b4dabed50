"""ANOVA and response-surface statistics against known polynomials with known, seeded noise,
and against an independent float64 reference written from textbook formulas (normal equations,
leave-one-out refits, explicit group means), not from the implementation."""


import numpy as np
import pytest
from scipy import stats

from warpdem.doe.analysis import (fit_model, quadratic_analysis, quadratic_terms, screening_analysis,
                                  term_name)
from warpdem.doe.designs import box_behnken, plackett_burman
from warpdem.doe.optimize import optimise_to_target, verification_stats
from warpdem.errors import ConfigError

NAMES4 = ["x3", "x5", "x8", "x9"]
REF_RTOL = 1e-9       # two float64 computations of the same quantity by different routes
OPT_TOL = 1e-6        # optimiser accuracy in coded units
# A full quadratic in the study's four factors (coded), as {term name: coefficient}.
TRUE_QUAD = {"1": 40.0, "x3": 2.0, "x5": 1.5, "x8": 3.0, "x9": -1.0, "x3*x8": 0.6, "x5*x9": -0.4,
             "x3^2": -0.8, "x8^2": 0.3}


def quad_response(x, coeffs=TRUE_QUAD):
    y = np.zeros(x.shape[0])
    for t in quadratic_terms(4):
        name = term_name(t, NAMES4)
        y += coeffs.get(name, 0.0) * np.prod(x ** np.asarray(t), axis=1)
    return y


def reference_anova(x_model, y, groups):
    """Textbook OLS/ANOVA: normal equations, SS_j = b_j^2 / C_jj (partial SS of a 1-df term),
    PRESS from n explicit leave-one-out refits, pure error from explicit group means."""
    n, p = x_model.shape
    c = np.linalg.inv(x_model.T @ x_model)
    b = c @ x_model.T @ y
    e = y - x_model @ b
    sse = e @ e
    mse = sse / (n - p)
    sst = np.sum((y - y.mean()) ** 2)
    press = 0.0
    for i in range(n):
        keep = np.arange(n) != i
        bi = np.linalg.lstsq(x_model[keep], y[keep], rcond=None)[0]
        press += (y[i] - x_model[i] @ bi) ** 2
    pe = sum(np.sum((y[g] - y[g].mean()) ** 2) for g in groups if len(g) > 1)
    df_pe = sum(len(g) - 1 for g in groups)
    df_lof = n - p - df_pe
    f_lof = ((sse - pe) / df_lof) / (pe / df_pe)
    f_model = ((sst - sse) / (p - 1)) / mse
    return {"b": b, "se": np.sqrt(np.diag(c) * mse), "ss": b**2 / np.diag(c), "mse": mse,
            "r2": 1 - sse / sst, "adj_r2": 1 - (sse / (n - p)) / (sst / (n - 1)),
            "pred_r2": 1 - press / sst, "f_model": f_model, "p_model": stats.f.sf(f_model, p - 1, n - p),
            "f_lof": f_lof, "p_lof": stats.f.sf(f_lof, df_lof, df_pe),
            "cv": 100 * np.sqrt(mse) / y.mean(),
            # adequate precision with the mean prediction variance computed point by point
            "adeq": np.ptp(x_model @ b) / np.sqrt(np.mean(np.einsum("ij,jk,ik->i", x_model, c, x_model)) * mse)}


def _groups(x):
    keys = {}
    for i, r in enumerate(map(tuple, x)):
        keys.setdefault(r, []).append(i)
    return [np.array(v) for v in keys.values()]


def test_quadratic_anova_matches_independent_reference():
    rng = np.random.default_rng(11)
    x = box_behnken(4, center=5)
    y = quad_response(x) + rng.normal(0.0, 0.3, x.shape[0])
    fit = quadratic_analysis(x, y, NAMES4)
    ref = reference_anova(np.column_stack([np.prod(x ** np.asarray(t), axis=1) for t in quadratic_terms(4)]),
                          y, _groups(x))
    s = fit.summary()
    np.testing.assert_allclose(fit.coef, ref["b"], rtol=REF_RTOL, atol=1e-12)
    np.testing.assert_allclose(fit.se, ref["se"], rtol=REF_RTOL)
    np.testing.assert_allclose([s["terms"][n]["ss"] for n in fit.names[1:]], ref["ss"][1:], rtol=1e-7)
    for key, ref_key in [("r2", "r2"), ("adj_r2", "adj_r2"), ("pred_r2", "pred_r2"), ("cv_percent", "cv"),
                         ("adeq_precision", "adeq")]:
        assert s[key] == pytest.approx(ref[ref_key], rel=REF_RTOL), key
    assert s["model"]["F"] == pytest.approx(ref["f_model"], rel=REF_RTOL)
    assert s["model"]["p"] == pytest.approx(ref["p_model"], rel=1e-6)
    assert s["lack_of_fit"]["F"] == pytest.approx(ref["f_lof"], rel=REF_RTOL)
    assert s["lack_of_fit"]["p"] == pytest.approx(ref["p_lof"], rel=1e-7)
    assert s["lack_of_fit"]["df"] == 10 and s["lack_of_fit"]["pure_error_df"] == 4
    assert s["residual"]["df"] == 14 and s["model"]["df"] == 14


def test_coefficients_recovered_within_standard_errors():
    """Single seed: every coefficient within 4 SE (t with 14 df: P(|t|>4) = 0.0013 per term).
    Over 300 seeds: the 95 % t-intervals cover the true coefficients 95 % of the time
    (binomial 4-sigma band on 300*15 intervals)."""
    x = box_behnken(4, center=5)
    truth = np.array([TRUE_QUAD.get(term_name(t, NAMES4), 0.0) for t in quadratic_terms(4)])
    rng = np.random.default_rng(3)
    fit = quadratic_analysis(x, quad_response(x) + rng.normal(0, 0.3, 29), NAMES4)
    assert np.all(np.abs(fit.coef - truth) < 4 * fit.se)
    t_crit = stats.t.ppf(0.975, 14)
    covered = []
    for seed in range(300):
        f = quadratic_analysis(x, quad_response(x) + np.random.default_rng(seed).normal(0, 0.3, 29), NAMES4)
        covered.append(np.abs(f.coef - truth) < t_crit * f.se)
    rate = np.mean(covered)
    band = 4 * np.sqrt(0.95 * 0.05 / np.size(covered))
    assert abs(rate - 0.95) < band, rate


def test_real_unit_coefficients_give_the_same_surface():
    rng = np.random.default_rng(5)
    x = box_behnken(4, center=3)
    fit = quadratic_analysis(x, quad_response(x) + rng.normal(0, 0.3, x.shape[0]), NAMES4)
    low = np.array([0.36, 0.40, 0.10, 0.06])
    high = np.array([0.48, 0.60, 0.20, 0.18])
    mid, half = (low + high) / 2, (high - low) / 2
    real = fit.real_coefficients(mid, half)
    pts = rng.uniform(-1, 1, (50, 4))
    xr = mid + half * pts
    y_real = sum(real[term_name(t, NAMES4)] * np.prod(xr ** np.asarray(t), axis=1) for t in quadratic_terms(4))
    np.testing.assert_allclose(y_real, fit.predict(pts), rtol=1e-9)


def pb_response(x, rng, sd=0.4):
    # x3, x5, x8, x9 (columns 2, 4, 7, 8) matter; the other ten do not
    return 38 + 1.5 * x[:, 2] + 1.2 * x[:, 4] + 2.0 * x[:, 7] + 1.0 * x[:, 8] + rng.normal(0, sd, x.shape[0])


def test_screening_flags_the_right_factors():
    names = [f"x{i}" for i in range(1, 15)]
    x = plackett_burman(14, center=1)
    hits, false_pos = [], []
    for seed in range(200):
        res = screening_analysis(x, pb_response(x, np.random.default_rng(seed)), names, alpha=0.05)
        hits.append(all(n in res.significant for n in ("x3", "x5", "x8", "x9")))
        false_pos.append(len(set(res.significant) - {"x3", "x5", "x8", "x9"}))
    assert np.mean(hits) > 0.99  # effects are >= 6 SE: power ~1
    # the null factors' false-positive rate is alpha (10 null factors x 200 seeds), 4-sigma band
    rate = np.sum(false_pos) / (10 * 200)
    assert abs(rate - 0.05) < 4 * np.sqrt(0.05 * 0.95 / 2000), rate
    res = screening_analysis(x, pb_response(x, np.random.default_rng(0)), names)
    assert res.ranking[:4] == ["x8", "x3", "x5", "x9"]  # sorted by p: largest effect first here
    assert res.effects["x8"] == pytest.approx(4.0, abs=4 * 2 * 0.4 / np.sqrt(20))  # effect = 2 b


def test_screening_matches_classic_effect_formulas_and_curvature():
    names = [f"x{i}" for i in range(1, 15)]
    x = plackett_burman(14, center=3)
    rng = np.random.default_rng(2)
    y = pb_response(x, rng) + 2.5 * (np.all(x == 0, axis=1))  # centre runs sit 2.5 above the plane
    res = screening_analysis(x, y, names)
    f, c = x[:20], ~np.any(x != 0, axis=1)
    for j, n in enumerate(names):  # effect = mean(high) - mean(low); SS = N effect^2 / 4
        eff = y[:20][f[:, j] > 0].mean() - y[:20][f[:, j] < 0].mean()
        assert res.effects[n] == pytest.approx(eff, rel=1e-10)
        assert res.fit.term_table()[n]["ss"] == pytest.approx(20 * eff**2 / 4, rel=1e-8)
    yf, yc = y[:20].mean(), y[c].mean()
    assert res.curvature["ss"] == pytest.approx(20 * 3 * (yf - yc) ** 2 / 23, rel=1e-8)
    assert res.curvature["significant"]
    no_curv = screening_analysis(x, pb_response(x, np.random.default_rng(2)), names)
    assert no_curv.curvature["p"] > 0.05


def _lof_p(x, rng, cubic):
    y = quad_response(x) + cubic * x[:, 0] ** 2 * x[:, 1] + rng.normal(0, 0.3, x.shape[0])
    return quadratic_analysis(x, y, NAMES4).lack_of_fit()["p"]


def test_lack_of_fit_detected_with_cubic_term_only():
    # cubic coefficient 3.0 = 10 noise sd. x3^2*x5 is not aliased with any quadratic term on a Box-Behnken design (x3^3 would be: = x3)
    x = box_behnken(4, center=5)
    with_cubic = [_lof_p(x, np.random.default_rng(s), 3.0) for s in range(100)]
    without = [_lof_p(x, np.random.default_rng(s), 0.0) for s in range(400)]
    assert np.mean(np.array(with_cubic) < 0.05) > 0.9
    # without it the test rejects at its nominal 5 % rate (4-sigma binomial band)
    assert abs(np.mean(np.array(without) < 0.05) - 0.05) < 4 * np.sqrt(0.05 * 0.95 / 400)


def test_no_lack_of_fit_without_replicates_and_estimability_error():
    x = box_behnken(4, center=1)
    fit = quadratic_analysis(x, quad_response(x), NAMES4)
    assert fit.lack_of_fit() is None and fit.summary()["lack_of_fit"] is None
    with pytest.raises(ConfigError, match="not estimable"):
        quadratic_analysis(x[:10], quad_response(x[:10]), NAMES4)
    with pytest.raises(ConfigError, match=r"response\[2\] = nan"):
        fit_model(x[:5, :1], [1, 2, np.nan, 4, 5], [(0,), (1,)], ["a"])


def test_optimum_is_min_norm_point_of_a_linear_level_set():
    b, c, t = np.array([1.0, 2.0, -0.5]), 10.0, 11.0
    res = optimise_to_target(lambda x: c + x @ b, ["a", "b", "c"], t)
    np.testing.assert_allclose(res.point, (t - c) * b / (b @ b), atol=OPT_TOL)
    assert res.reachable and not res.unique and res.solutions.shape[0] > 10
    assert res.spread_max[1] - res.spread_min[1] > 0.2  # the level set really spreads


def test_optimum_unique_in_one_factor_and_unreachable_target():
    one = optimise_to_target(lambda x: 2.0 + 3.0 * x[:, 0], ["a"], 3.5)
    assert one.unique and one.point[0] == pytest.approx(0.5, abs=OPT_TOL)
    far = optimise_to_target(lambda x: x[:, 0] + x[:, 1], ["a", "b"], 5.0)
    assert not far.reachable
    np.testing.assert_allclose(far.point, [1.0, 1.0], atol=OPT_TOL)
    assert "closest reachable" in far.summary()["note"]


def test_verification_statistics():
    v = verification_stats([40.1, 40.9, 40.3, 40.7, 40.55], 40.12)
    assert v["mean"] == pytest.approx(40.51, abs=1e-12)
    assert v["sd"] == pytest.approx(np.std([40.1, 40.9, 40.3, 40.7, 40.55], ddof=1), rel=1e-12)
    assert v["relative_error_percent"] == pytest.approx(100 * 0.39 / 40.12, rel=1e-10)  # study: 0.97 %
    with pytest.raises(ConfigError, match="empty"):
        verification_stats([], 40.0)
