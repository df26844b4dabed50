"""The gap-diagnosis mathematics on synthetic simulators with known answers (pure NumPy, ms).

Simulator family: records at conditions x in [0, 1]; base model y = theta0 + theta1 x (so theta
can mimic any offset and slope); candidate effects: `curve` (signature x^2, partly beyond theta),
`offset` (signature 1: fully mimicable), `wave` (sin(2 pi x): beyond theta, distinct from curve).
"""

import numpy as np
import pytest
from scipy import stats

from warpdem.gap import core

X_CAL = np.linspace(0.0, 1.0, 9)
X_ALL = np.concatenate([X_CAL, [1.5]])          # a held-out extrapolated condition
SIGMA = 0.01
EFFECTS = {"curve": lambda x: x ** 2, "offset": lambda x: np.ones_like(x),
           "wave": lambda x: np.sin(2 * np.pi * x)}
NAMES = list(EFFECTS)
TYPICAL = [1.0, 1.0, 1.0]
# strength recovered from a linear model with noise sigma: within 5 standard errors
STRENGTH_TOL_SE = 5.0


def sim(x, theta, strengths=None):
    y = theta[0] + theta[1] * x
    for name, s in (strengths or {}).items():
        y = y + s * EFFECTS[name](x)
    return y


def setup(true_effect, strength, seed, theta0=(1.0, 0.5), theta_true=(1.1, 0.4)):
    rng = np.random.default_rng(seed)
    strengths = {true_effect: strength} if true_effect else {}
    y_real = sim(X_CAL, theta_true, strengths) + rng.normal(0, SIGMA, X_CAL.size)
    y0 = sim(X_CAL, theta0)
    z = core.standardised_residuals(y0, y_real, np.full(X_CAL.size, SIGMA))
    jw = np.column_stack([np.ones_like(X_CAL), X_CAL]) / SIGMA
    gw = np.column_stack([EFFECTS[n](X_CAL) for n in NAMES]) / SIGMA
    jw_all = np.column_stack([np.ones_like(X_ALL), X_ALL]) / SIGMA
    gw_all = np.column_stack([EFFECTS[n](X_ALL) for n in NAMES]) / SIGMA
    cal = np.r_[np.ones(X_CAL.size, bool), False]
    labels = [f"x={v:g}" for v in X_ALL]
    d = core.decompose(z, jw)
    ranking = core.effect_evidence(z, jw, gw, NAMES, TYPICAL, bounds=[(0, None)] * 3,
                                   separation_rows=(jw_all, gw_all, labels, cal))
    return d, ranking, core.verdict(d, ranking)


def test_standardised_residuals_closed_form_and_bad_sigma():
    z = core.standardised_residuals([1.0, 2.0], [0.0, 0.0], [3.0, 0.0], [4.0, 2.0])
    np.testing.assert_allclose(z, [1.0 / 5.0, 1.0], rtol=0, atol=1e-15)
    with pytest.raises(ValueError, match="sigma of record 0"):
        core.standardised_residuals([1.0], [0.0], [0.0], [0.0])


def test_decomposition_is_orthogonal_and_adds_up():
    rng = np.random.default_rng(0)
    z = rng.normal(size=12)
    jw = rng.normal(size=(12, 3))
    d = core.decompose(z, jw)
    # structural residual orthogonal to span(J); miscal^2 + structural^2 = gap^2 (RMS, Pythagoras)
    np.testing.assert_allclose(jw.T @ d.structural_residual, 0.0, atol=1e-12)
    assert d.rank == 3
    assert d.miscalibration ** 2 + d.structural_gap ** 2 == pytest.approx(d.gap ** 2, rel=1e-12)


def test_pure_miscalibration_has_no_structural_gap():
    y_real = sim(X_CAL, (1.2, 0.1))
    z = core.standardised_residuals(sim(X_CAL, (1.0, 0.5)), y_real, np.full(X_CAL.size, SIGMA))
    d = core.decompose(z, np.column_stack([np.ones_like(X_CAL), X_CAL]) / SIGMA)
    assert d.gap > 10 and d.structural_gap < 1e-9


@pytest.mark.parametrize("seed", range(5))
def test_effect_with_known_signature_is_recovered(seed):
    true_s = 0.2
    d, ranking, v = setup("curve", true_s, seed)
    assert v["verdict"] == "curve"
    top = ranking[0]
    assert top.effect == "curve" and top.identifiable
    assert abs(top.strength_estimate - true_s) < STRENGTH_TOL_SE * top.strength_se
    # what it leaves is noise: chi2 with n - 3 dof (theta0, theta1, s) below its 99.9 % point
    left = d.structural_chi2 - top.delta_chi2
    assert left < stats.chi2.ppf(0.999, X_CAL.size - 3)
    assert top.explained_fraction > 0.5
    offset = next(e for e in ranking if e.effect == "offset")
    assert not offset.identifiable and "mimicable" in offset.reason


def test_mimicable_effect_is_flagged_with_the_separating_condition():
    # an offset alone is a change of theta0: the tool must not claim it, and must say so
    d, ranking, v = setup("offset", 0.3, 1)
    assert d.structural_p > core.STRUCTURAL_ALPHA
    assert v["verdict"] == "none"
    offset = next(e for e in ranking if e.effect == "offset")
    assert not offset.identifiable and offset.unmimicable_fraction < 1e-9
    # curve is separable: its x^2 departs most from the mimicking line at the extrapolated x = 1.5
    curve = next(e for e in ranking if e.effect == "curve")
    assert curve.separating_condition == "x=1.5"


@pytest.mark.parametrize("seed", range(20))
def test_null_case_says_none(seed):
    d, ranking, v = setup(None, 0.0, 100 + seed)
    assert v["verdict"] == "none", (v, d.structural_p)


def test_indistinguishable_effects_are_ambiguous():
    # two effects with the same unmimicable part (curve and curve + line) cannot be told apart
    names = ["curve", "curve_plus_line"]
    rng = np.random.default_rng(3)
    y_real = sim(X_CAL, (1.0, 0.5), {"curve": 0.3}) + rng.normal(0, SIGMA, X_CAL.size)
    z = core.standardised_residuals(sim(X_CAL, (1.0, 0.5)), y_real, np.full(X_CAL.size, SIGMA))
    jw = np.column_stack([np.ones_like(X_CAL), X_CAL]) / SIGMA
    gw = np.column_stack([X_CAL ** 2, X_CAL ** 2 + 0.7 * X_CAL]) / SIGMA
    ranking = core.effect_evidence(z, jw, gw, names, [1.0, 1.0])
    v = core.verdict(core.decompose(z, jw), ranking)
    assert v["verdict"] == "ambiguous" and set(v["candidates"]) == set(names)


def test_tension_between_experiments():
    x = np.linspace(0, 1, 6)
    jw = np.ones((12, 1)) / SIGMA
    groups = ["a"] * 6 + ["b"] * 6
    # a wants theta +0.1, b wants -0.1: no single theta satisfies both
    z = np.r_[np.full(6, -0.1), np.full(6, 0.1)] / SIGMA
    t = core.tension(z, jw, groups)
    assert t["tension"] and t["dof"] == 1
    np.testing.assert_allclose(t["per_experiment"]["a"]["theta_step"], [0.1], rtol=1e-12)
    np.testing.assert_allclose(t["per_experiment"]["b"]["theta_step"], [-0.1], rtol=1e-12)
    t2 = core.tension(np.full(12, -0.1) / SIGMA + 0 * np.r_[x, x], jw, groups)
    assert not t2["tension"] and t2["statistic"] == pytest.approx(0.0, abs=1e-9)


def test_gauss_newton_recovers_a_quadratic_simulator():
    # y = a + b x + s x^2 + s^2 x^3 (nonlinear in s); start from the base fit, truth (1.1, 0.4, 0.3)
    def f(p):
        a, b, s = p
        return a + b * X_CAL + s * X_CAL ** 2 + s ** 2 * X_CAL ** 3
    truth = np.array([1.1, 0.4, 0.3])
    y_real = f(truth)
    x0 = np.array([1.0, 0.5, 0.0])
    h = 1e-3
    jac = np.column_stack([(f(x0 + h * np.eye(3)[k]) - f(x0)) / h for k in range(3)])
    out = core.gauss_newton(f, x0, jac, y_real, np.full(X_CAL.size, SIGMA), steps=6,
                            bounds=([-10, -10, 0.0], [10, 10, 1.0]))
    # exact data: GN with Broyden updates converges to the truth within 1e-4 in each parameter
    np.testing.assert_allclose(out["x"], truth, atol=1e-4)
    assert out["history"][-1]["chi2"] < 1e-3 * out["history"][0]["chi2"]


def test_gauss_newton_standard_errors_match_the_scatter_of_noisy_refits():
    # a linear simulator y = a + b x + s x^2: GN lands on the least-squares fit, and its covariance
    # must be the closed form (A'A)^-1 / sigma^-2 and describe how the fit scatters over noisy data
    design = np.column_stack([np.ones_like(X_CAL), X_CAL, X_CAL ** 2])
    truth = np.array([1.1, 0.4, 0.3])
    sigma = np.full(X_CAL.size, SIGMA)
    closed = np.linalg.inv((design / SIGMA).T @ (design / SIGMA))
    rng = np.random.default_rng(11)
    fits = []
    for _ in range(400):
        y_real = design @ truth + rng.normal(0.0, SIGMA, X_CAL.size)
        out = core.gauss_newton(lambda p: design @ p, np.zeros(3), design, y_real, sigma, steps=2)
        fits.append(out["x"])
    np.testing.assert_allclose(out["covariance"], closed, rtol=1e-9)
    # 400 refits: the sample sd of each parameter within 10 % of the standard error (the sd of a
    # sample sd of 400 normal values is 3.5 %)
    np.testing.assert_allclose(np.std(fits, axis=0, ddof=1), np.sqrt(np.diag(closed)), rtol=0.10)


def test_gn_step_is_the_best_linear_step_inside_bounds_and_trust_radius():
    rng = np.random.default_rng(3)
    jw = rng.normal(size=(6, 3))
    r = 10.0 * rng.normal(size=6)
    x, lo, hi = np.array([0.0, 0.0, 0.9]), np.full(3, -1.0), np.full(3, 1.0)
    dx = core._gn_step(jw, r, x, lo, hi, trust_radius=0.5)
    assert np.all(np.abs(dx) <= 0.5 + 1e-12) and x[2] + dx[2] <= 1.0 + 1e-12
    predicted = np.sum((r - jw @ dx) ** 2)
    # no point of a fine grid over the same box predicts a lower chi2 (grid spacing 0.025)
    axes = [np.linspace(-0.5, 0.5, 41), np.linspace(-0.5, 0.5, 41), np.linspace(-0.5, 0.1, 25)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    assert predicted <= np.min(np.sum((r[None] - grid @ jw.T) ** 2, axis=1)) + 1e-9
    # a free step inside the box is the plain least-squares step
    small = jw @ np.array([0.1, -0.2, 0.05])
    np.testing.assert_allclose(core._gn_step(jw, small, x, lo, hi, 0.5), [0.1, -0.2, 0.05], atol=1e-12)


def test_excess_over_noise_is_the_structural_part_of_a_gap():
    from warpdem.gap.core import excess_over_noise

    rng = np.random.default_rng(0)
    z = rng.normal(size=200_000)
    assert excess_over_noise(z) < 0.1    # a right model: sqrt(|mean z^2 - 1|) ~ sqrt(3e-3) at most
    assert excess_over_noise(z + 2.0) == pytest.approx(2.0, abs=0.01)   # offset 2 sigma on top of noise
    assert excess_over_noise(np.array([0.5, -0.5])) == 0.0    # below the floor: none, not imaginary
    assert np.isnan(excess_over_noise(np.array([])))


def test_structural_excess_puts_few_dof_residuals_on_the_noise_floor():
    """A residual whose sigma comes from 6 repeats (5 dof) is Student t: its mean square is 5/3,
    so excess_over_noise reads 0.82 of 'structure' from a right model; on the normal scores the
    floor is 1 again, and a real 2-sigma offset still reads as one."""
    from scipy import stats

    from warpdem.gap.core import excess_over_noise, structural_excess

    t = stats.t.rvs(5, size=200_000, random_state=np.random.default_rng(3))
    assert excess_over_noise(t) == pytest.approx(np.sqrt(5 / 3 - 1), abs=0.05)
    assert structural_excess(t, np.full(t.size, 5.0)) < 0.05
    assert structural_excess(t, np.inf) == pytest.approx(excess_over_noise(t), rel=1e-12)
    big = stats.t.rvs(200, size=200_000, random_state=np.random.default_rng(4)) + 2.0
    assert structural_excess(big, np.full(big.size, 200.0)) == pytest.approx(2.0, abs=0.05)


def test_pooled_noise_matches_the_pooled_variance():
    rng = np.random.default_rng(1)
    groups = [rng.normal(0.0, 0.3, size=(3, 4)) + rng.normal(size=4) for _ in range(6)]
    ref = np.sqrt(sum(np.var(g, axis=0, ddof=1) * 2 for g in groups) / 12)
    np.testing.assert_allclose(core.pooled_noise(groups), ref, rtol=1e-12)
    # 12 dof pin the sd to ~20 %; 2 dof (one group) often miss it 2x
    big = [rng.normal(0.0, 0.3, size=(3, 2000)) for _ in range(6)]
    assert np.median(np.abs(core.pooled_noise(big) / 0.3 - 1.0)) < 0.15
    assert np.mean(np.abs(core.pooled_noise(big[:1]) / 0.3 - 1.0) > 0.5) > 0.15
    assert np.all(core.pooled_noise([np.ones((1, 3))]) == 0.0)


def test_detection_limit_is_where_the_claim_test_has_its_power():
    from warpdem.gap.core import detection_limit_sigma

    for m in (1, 3, 6):
        mu = detection_limit_sigma(m)
        crit = stats.chi2.isf(core.STRUCTURAL_ALPHA / m, 1)
        power = stats.ncx2.sf(crit, 1, mu ** 2)
        assert power == pytest.approx(0.9, abs=0.01), (m, mu, power)
    assert detection_limit_sigma(6) > detection_limit_sigma(1)


# --- the strength profile on a simulated response ladder -------------------------------------

def _linear_ladder(g, knots):
    return np.asarray(knots, float), np.outer(g, knots)


def test_profile_on_a_linear_ladder_is_the_linear_evidence():
    # a response linear in s, simulated at any knots, must give the closed-form linear answer
    _, lin, _ = setup("curve", 0.2, 3)
    rng = np.random.default_rng(3)
    y_real = sim(X_CAL, (1.1, 0.4), {"curve": 0.2}) + rng.normal(0, SIGMA, X_CAL.size)
    z = core.standardised_residuals(sim(X_CAL, (1.0, 0.5)), y_real, np.full(X_CAL.size, SIGMA))
    jw = np.column_stack([np.ones_like(X_CAL), X_CAL]) / SIGMA
    gw = np.column_stack([EFFECTS[n](X_CAL) for n in NAMES]) / SIGMA
    ladders = [_linear_ladder(gw[:, k], [0.05, 1.0, 2.0]) for k in range(3)]
    prof = core.effect_evidence(z, jw, gw, NAMES, TYPICAL, bounds=[(0, None)] * 3, ladders=ladders)
    for a in lin:
        b = next(e for e in prof if e.effect == a.effect)
        assert b.identifiable == a.identifiable
        if a.unmimicable_fraction < 1e-6:   # offset: no estimate (linear: noise / 1e-13)
            assert b.delta_chi2 < 1e-9 and a.delta_chi2 < 1e-9
            continue
        assert b.strength_estimate == pytest.approx(a.strength_estimate, rel=1e-9, abs=1e-12)
        assert b.delta_chi2 == pytest.approx(a.delta_chi2, rel=1e-9, abs=1e-9)
        assert b.unmimicable_fraction == pytest.approx(a.unmimicable_fraction, rel=1e-9)


@pytest.mark.parametrize("seed", range(5))
def test_profile_is_the_exact_minimum_of_the_piecewise_linear_chi2(seed):
    # independent float64 reference: the same chi2 on a dense grid of strengths
    rng = np.random.default_rng(seed)
    n, p = 12, 2
    z, jw = rng.normal(0, 3, n), rng.normal(0, 1, (n, p))
    knots = np.array([-0.7, 0.3, 1.0, 2.5])
    changes = rng.normal(0, 4, (n, knots.size))
    prof = core.profile_strength(z, jw, knots, changes, bounds=(-1.0, 4.0))
    proj = np.eye(n) - jw @ np.linalg.pinv(jw)
    grid = np.linspace(-1.0, 4.0, 200001)           # within the bounds and 2x the ladder
    chi2 = [float(np.sum((proj @ (z + core.response_at(knots, changes, s))) ** 2)) for s in grid[::50]]
    best_grid = min(chi2)
    chi2_hat = float(np.sum((proj @ (z + core.response_at(knots, changes, prof.s_hat))) ** 2))
    assert chi2_hat <= best_grid + 1e-9
    assert prof.delta_chi2 == pytest.approx(float(np.sum((proj @ z) ** 2)) - chi2_hat, abs=1e-9)
    assert -1.0 <= prof.s_hat <= 4.0


def test_profile_recovers_a_threshold_effect_the_derivative_at_zero_misses():
    # cohesion-like: nothing below s = 1, then the x^2 signature; simulated at 0.5, 1, 2 (the
    # response is piecewise linear between those knots, so the ladder is exact); truth s = 1.6
    g = X_CAL ** 2 / SIGMA
    response = lambda s: g * max(s - 1.0, 0.0)          # noqa: E731
    knots = np.array([0.5, 1.0, 2.0])
    changes = np.column_stack([response(s) for s in knots])
    rng = np.random.default_rng(11)
    z = -(response(1.6) + np.ones_like(X_CAL) * 2.0) + rng.normal(0, 1, X_CAL.size)  # + miscalibration
    jw = np.column_stack([np.ones_like(X_CAL), X_CAL]) / SIGMA
    prof = core.profile_strength(z, jw, knots, changes, bounds=(0.0, None))
    gp = core.orthogonal_part(g, core.column_space(jw))
    assert abs(prof.s_hat - 1.6) < STRENGTH_TOL_SE / np.linalg.norm(gp)
    assert prof.delta_chi2 > 100
    # the derivative at zero (the first knot's secant) sees no effect at all
    lin = core.effect_evidence(z, jw, (changes[:, :1] / 0.5), ["coh"], [1.0], bounds=[(0, None)])[0]
    assert lin.delta_chi2 == 0.0 and not lin.identifiable


def test_a_threshold_effect_is_judged_identifiable_where_the_data_puts_it():
    """At its typical strength (1.0) the threshold effect above moves nothing, so judged there it
    is 'no visible signature'; the data put it at 1.6, where its unmimicable part is far past the
    threshold: identifiable, judged at the estimate. Pure noise leaves it judged at typical."""
    g = X_CAL ** 2 / SIGMA
    response = lambda s: g * max(s - 1.0, 0.0)          # noqa: E731
    knots = np.array([0.5, 1.0, 2.0])
    ladder = (knots, np.column_stack([response(s) for s in knots]))
    jw = np.column_stack([np.ones_like(X_CAL), X_CAL]) / SIGMA
    rng = np.random.default_rng(11)
    noise = rng.normal(0, 1, X_CAL.size)
    hit = core.effect_evidence(-response(1.6) + noise, jw, ladder[1][:, 1:2], ["coh"], [1.0],
                               bounds=[(0, None)], ladders=[ladder])[0]
    assert hit.identifiable and hit.strength_estimate - 2 * hit.strength_se > 1.0
    assert hit.judged_at_strength == pytest.approx(hit.strength_estimate - 2 * hit.strength_se)
    assert abs(hit.strength_estimate - 1.6) < 0.1 and "(the estimate less 2 se)" in hit.reason
    null = core.effect_evidence(noise, jw, ladder[1][:, 1:2], ["coh"], [1.0], bounds=[(0, None)],
                                ladders=[ladder])[0]
    assert not null.identifiable and null.judged_at_strength == 1.0
    assert null.strength_estimate <= 1.0


def test_response_ladder_interpolates_extrapolates_to_2x_and_no_further():
    knots, changes = np.array([-1.0, 1.0, 2.0]), np.array([[-3.0, 1.0, 4.0]])
    assert core.response_at(knots, changes, 0.0)[0] == 0.0
    assert core.response_at(knots, changes, 0.5)[0] == pytest.approx(0.5)
    assert core.response_at(knots, changes, 1.5)[0] == pytest.approx(2.5)
    assert core.response_at(knots, changes, 4.0)[0] == pytest.approx(10.0)     # last segment, 2x
    assert core.response_at(knots, changes, -2.0)[0] == pytest.approx(-6.0)
    assert core.response_slope(knots, changes, 1.0)[0] == pytest.approx(3.0)   # away from zero
    assert core.response_slope(knots, changes, 0.0)[0] == pytest.approx(1.0)
    assert core.response_slope(knots, changes, -1.0)[0] == pytest.approx(3.0)  # beyond: last segment
    with pytest.raises(ValueError, match="beyond 2x"):
        core.response_at(knots, changes, 4.5)
    with pytest.raises(ValueError, match="distinct and non-zero"):
        core.response_at(np.array([0.0, 1.0]), np.zeros((1, 2)), 0.5)


# --- rows whose sigma is estimated from a few repeats: the t model ---------------------------

def test_welch_dof_and_normal_score_closed_forms():
    assert core.welch_dof([1.0, 1.0], [4.0, np.inf]) == pytest.approx(16.0)
    assert core.welch_dof([2.0, 0.0], [3.0, 2.0]) == pytest.approx(3.0)
    assert np.isinf(core.welch_dof([1.0, 1.0], [np.inf, np.inf]))
    r = np.linspace(-9, 9, 19)
    for nu in (2.0, 4.0, 30.0):     # same two-sided tail probability (scipy, independent)
        q = core.normal_score(r, nu)
        assert np.allclose(2 * stats.norm.sf(np.abs(q)), 2 * stats.t.sf(np.abs(r), nu), rtol=1e-9)
        assert np.all(np.sign(q) == np.sign(r)) and np.all(np.abs(q) <= np.abs(r) + 1e-12)
    assert np.allclose(core.score_deviance(r, np.inf), r ** 2)
    # the IRLS weight is rho'(r) / 2r: against a central difference of rho
    for nu in (3.0, 10.0):
        h = 1e-6
        rr = np.array([0.3, 1.0, 2.5, 6.0])
        d_rho = (core.score_deviance(rr + h, nu) - core.score_deviance(rr - h, nu)) / (2 * h)
        assert np.allclose(core._score_weight(rr, nu), d_rho / (2 * rr), rtol=1e-5)


def test_robust_theta_fit_is_the_minimum_of_the_t_deviance():
    from scipy.optimize import minimize

    rng = np.random.default_rng(4)
    n = 14
    jw = rng.normal(0, 1, (n, 3))
    z = rng.standard_t(3, n) * 2.0
    z[5] += 9.0
    nu = np.full(n, 3.0)
    a, dev = core.robust_theta_fit(z, jw, nu)
    ref = minimize(lambda x: float(np.sum(core.score_deviance(z + jw @ x, nu))), np.zeros(3), method="BFGS",
                   options={"gtol": 1e-10})
    assert dev == pytest.approx(ref.fun, rel=1e-8, abs=1e-8)
    # nu = inf: the Gaussian (projection) answer
    _, dev_g = core.robust_theta_fit(z, jw, np.full(n, np.inf))
    assert dev_g == pytest.approx(float(np.sum(core.orthogonal_part(z, core.column_space(jw)) ** 2)), rel=1e-10)


def test_robust_profile_with_known_sigmas_is_the_gaussian_profile():
    rng = np.random.default_rng(2)
    n = 12
    z, jw = rng.normal(0, 3, n), rng.normal(0, 1, (n, 2))
    knots, changes = np.array([0.3, 1.0, 2.5]), rng.normal(0, 4, (n, 3))
    g = core.profile_strength(z, jw, knots, changes, bounds=(0.0, 4.0))
    s_hat, delta, d0 = core.robust_profile(z, jw, np.full(n, np.inf), knots, changes, bounds=(0.0, 4.0))
    assert d0 == pytest.approx(g.chi2_zero, rel=1e-10)
    assert delta == pytest.approx(g.delta_chi2, rel=1e-6, abs=1e-6)
    assert s_hat == pytest.approx(g.s_hat, rel=1e-4, abs=1e-5)


def test_one_reading_off_on_a_few_repeats_claims_no_effect_but_a_real_effect_is_still_found():
    # a "spike" effect acts on one record only; that record is 6 sigma off in a null case, its
    # sigma estimated with 3 dof. Gaussian: the spike explains ~36 chi2 (p ~ 1e-9), a false claim;
    # with the normal scores: p ~ the t tail of a 6 sigma reading (~0.01), no claim at the
    # verdict's alpha. The x^2 effect of a real case, spread over the records, stays significant
    # with 4 dof everywhere.
    rng = np.random.default_rng(8)
    jw = np.column_stack([np.ones_like(X_CAL), X_CAL]) / SIGMA
    spike = np.zeros(X_CAL.size)
    spike[4] = 1.0 / SIGMA
    z = rng.normal(0, 1, X_CAL.size)
    z[4] = -6.0
    ladder = (np.array([0.05]), (spike * 0.05)[:, None])
    gauss = core.effect_evidence(z, jw, spike[:, None], ["spike"], [0.05], bounds=[(0, None)], ladders=[ladder])[0]
    robust = core.effect_evidence(z, jw, spike[:, None], ["spike"], [0.05], bounds=[(0, None)], ladders=[ladder],
                                  dof=np.full(X_CAL.size, 3.0))[0]
    assert gauss.identifiable and robust.identifiable
    assert gauss.lr_p_value < 1e-6
    assert core.STRUCTURAL_ALPHA / 3 < robust.lr_p_value < 0.05
    y_real = sim(X_CAL, (1.1, 0.4), {"curve": 0.2}) + rng.normal(0, SIGMA, X_CAL.size)
    zc = core.standardised_residuals(sim(X_CAL, (1.0, 0.5)), y_real, np.full(X_CAL.size, SIGMA))
    g = (X_CAL ** 2 / SIGMA)[:, None]
    curve = core.effect_evidence(zc, jw, g, ["curve"], [1.0], bounds=[(0, None)],
                                 ladders=[(np.array([1.0]), g)], dof=np.full(X_CAL.size, 4.0))[0]
    assert curve.lr_p_value < core.STRUCTURAL_ALPHA / 3
    assert abs(curve.strength_estimate - 0.2) < STRENGTH_TOL_SE * curve.strength_se


def test_normal_score_efficiency_under_t_is_nu_plus_1_over_nu_plus_3():
    # the detectability of a case weighs each row by this (diagnose's oracle): check it against
    # the efficiency (E psi')^2 / E psi^2 of the score psi = q q' under Student t, by quadrature
    from scipy import integrate

    for nu in (3.0, 7.0, 25.0):
        def psi(r):
            return float(core._score_weight(np.array([r]), nu)[0] * r)

        h = 1e-5
        e_d = integrate.quad(lambda r: (psi(r + h) - psi(r - h)) / (2 * h) * stats.t.pdf(r, nu), -60, 60, limit=200)[0]
        e_2 = integrate.quad(lambda r: psi(r) ** 2 * stats.t.pdf(r, nu), -60, 60, limit=200)[0]
        # tolerance: the quadrature stops at |r| = 60 (t_3 leaves ~1e-5 of its mass beyond)
        assert e_d ** 2 / e_2 == pytest.approx((nu + 1) / (nu + 3), rel=1e-3)


def test_prediction_variance_is_the_spread_of_refitted_predictions():
    """Independent check by simulation: refit a linear model on 20,000 noisy copies of the
    calibration rows (unit sigma), predict three unseen rows; the spread of those predictions
    is prediction_variance's (to 3 %, the Monte Carlo error ~1 %)."""
    from warpdem.gap.core import prediction_variance

    rng = np.random.default_rng(8)
    jc = rng.normal(size=(12, 3))
    jn = rng.normal(size=(3, 3)) * 2.0
    beta = np.array([0.3, -1.0, 2.0])
    noise = rng.normal(size=(20_000, 12))
    fits = np.linalg.lstsq(jc, (jc @ beta)[:, None] + noise.T, rcond=None)[0]     # (3, 20000)
    spread = (jn @ fits).var(axis=1, ddof=1)
    np.testing.assert_allclose(prediction_variance(jc, jn), spread, rtol=0.03)
    # a direction the fit never sees adds nothing (minimum norm), and nothing is negative
    blind = np.column_stack([jc[:, :2], np.zeros(12)])
    v = prediction_variance(blind, np.array([[0.0, 0.0, 5.0], [1.0, 0.0, 0.0]]))
    assert v[0] == pytest.approx(0.0, abs=1e-12) and v[1] > 0


def _walled_quadratic(limit):
    """The quadratic simulator of the test above, which cannot run for s > limit (as a strength
    whose particles no longer fit the experiment)."""
    from warpdem.errors import ConfigError

    calls = []

    def f(p):
        a, b, s = p
        calls.append(float(s))
        if s > limit:
            raise ConfigError(f"strength {s:g} > {limit:g}: cannot be simulated")
        return a + b * X_CAL + s * X_CAL ** 2 + s ** 2 * X_CAL ** 3
    return f, calls


def test_gauss_newton_halves_a_step_the_simulator_cannot_run():
    f, calls = _walled_quadratic(0.32)
    truth = np.array([1.1, 0.4, 0.3])
    y_real = f(truth)
    calls.clear()
    x0 = np.array([1.0, 0.5, 0.0])
    # a Jacobian at s = 0 that sees half the strength's effect: the first step overshoots to ~0.6
    jac = np.column_stack([np.ones(X_CAL.size), X_CAL, 0.5 * X_CAL ** 2])
    out = core.gauss_newton(f, x0, jac, y_real, np.full(X_CAL.size, SIGMA), steps=8,
                            bounds=([-10, -10, 0.0], [10, 10, 1.0]))
    failed = [h for h in out["history"] if "error" in h]
    assert failed and all(h["x"][2] > 0.32 and not h["accepted"] for h in failed)
    assert max(calls) > 0.32                    # it did try beyond the wall, and went on
    np.testing.assert_allclose(out["x"], truth, atol=2e-3)
    assert out["simulations"] == sum(1 for c in calls if c <= 0.32)


def test_runnable_start_halves_the_strength_until_it_runs():
    f, calls = _walled_quadratic(0.32)
    np.testing.assert_array_equal(core.runnable_start(f, [1.0, 0.5, 0.3], 2), [1.0, 0.5, 0.3])
    np.testing.assert_array_equal(core.runnable_start(f, [1.0, 0.5, 1.0], 2), [1.0, 0.5, 0.25])
    np.testing.assert_array_equal(core.runnable_start(f, [1.0, 0.5, 100.0], 2), [1.0, 0.5, 0.0])


def test_an_imprecise_overestimate_does_not_make_an_effect_identifiable():
    """A weak linear effect whose unmimicable part moves the records by 1 sigma at typical (below
    the threshold of 2), read at 2.5x typical with a standard error of 1x typical: at the
    estimate it would show 2.5 sigma, but the data are sure only of 0.5x typical, so it is judged
    at typical and reported mimicable."""
    jw = np.column_stack([np.ones_like(X_CAL), X_CAL]) / SIGMA
    gp = core.orthogonal_part(X_CAL ** 2, core.column_space(jw))
    g = (X_CAL ** 2 + 0.3 * X_CAL) * (1.0 / np.linalg.norm(gp))   # unmimicable norm 1 per unit strength
    typical = 1.0
    ev = core.effect_evidence(-g * 2.5, jw, g[:, None], ["weak"], [typical], bounds=[(0, None)])[0]
    assert ev.strength_estimate == pytest.approx(2.5) and ev.strength_se == pytest.approx(1.0)
    assert ev.judged_at_strength == typical and not ev.identifiable and "mimicable" in ev.reason
    # the same effect read precisely (signature 3x stronger, se 1/3): judged at 2.5 - 2/3
    strong = core.effect_evidence(-3 * g * 2.5, jw, 3 * g[:, None], ["strong"], [typical], bounds=[(0, None)])[0]
    assert strong.judged_at_strength == pytest.approx(2.5 - 2 / 3) and strong.identifiable
