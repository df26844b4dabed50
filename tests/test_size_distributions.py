"""Size distributions as labs state them (the polydispersity effect): named distributions by
number or by mass and a class table (a sieve analysis, another code's radii), checked against
independent float64 integrals and hand computation, and the strength reported as the CV by
number and by mass."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate, stats

from warpdem.effects import strength_meaning
from warpdem.effects.library import SizePolydispersity
from warpdem.errors import ConfigError
from warpdem.shapes.builders import sphere
from warpdem.shapes.distributions import distribution_classes, size_statistics

TRUNC = 2.0


def _continuous_moments(weight_pdf, lo, hi):
    """Mean and CV of f under the density weight_pdf on [lo, hi] (adaptive quadrature)."""
    m0 = integrate.quad(weight_pdf, lo, hi, epsabs=0, epsrel=1e-12)[0]
    m1 = integrate.quad(lambda f: f * weight_pdf(f), lo, hi, epsabs=0, epsrel=1e-12)[0] / m0
    m2 = integrate.quad(lambda f: f * f * weight_pdf(f), lo, hi, epsabs=0, epsrel=1e-12)[0] / m0
    return m1, math.sqrt(m2 - m1 * m1) / m1


@pytest.mark.parametrize("by", ["number", "mass"])
@pytest.mark.parametrize("cv", [0.05, 0.2, 0.35])
def test_normal_classes_have_the_stated_cv_and_mean_in_their_measure(cv, by):
    f, p = distribution_classes("normal", cv, by=by, k=5, truncation=TRUNC)
    s = size_statistics(f, p)
    assert s[f"mean_by_{by}"] == pytest.approx(1.0, abs=1e-12)
    assert s[f"cv_by_{by}"] == pytest.approx(cv, rel=1e-10)
    assert p.sum() == pytest.approx(1.0, abs=1e-14) and (p > 0).all()


@pytest.mark.parametrize("cv", [0.1, 0.3])
def test_lognormal_classes_match_the_truncated_lognormal(cv):
    """Five quadrature classes against the continuous truncated lognormal with the same shape
    parameter: the other measure's CV agrees to 1e-3 relative (the classes' stated CV is exact)."""
    f, p = distribution_classes("lognormal", cv, by="number", k=5, truncation=TRUNC)
    s = size_statistics(f, p)
    assert s["cv_by_number"] == pytest.approx(cv, rel=1e-10)
    # the continuous law: log f = sigma x + c, x a standard normal cut at +-2, sigma solved
    # so that its CV by number is cv
    lo_x, hi_x = -TRUNC, TRUNC

    def cv_cont(sig):
        pdf = lambda f: stats.norm.pdf(np.log(f) / sig) / f if lo_x * sig < np.log(f) < hi_x * sig else 0.0
        return _continuous_moments(pdf, math.exp(lo_x * sig), math.exp(hi_x * sig))

    from scipy.optimize import brentq

    sig = brentq(lambda s_: cv_cont(s_)[1] - cv, 1e-3, 2.0, xtol=1e-13)
    mean_n, _ = cv_cont(sig)
    pdf_mass = lambda f: f ** 3 * stats.norm.pdf(np.log(f) / sig) / f
    _, cv_mass = _continuous_moments(pdf_mass, math.exp(lo_x * sig), math.exp(hi_x * sig))
    assert s["cv_by_mass"] == pytest.approx(cv_mass, rel=1e-3)
    # the class factors span the truncation interval of that law (mean-1 normalised)
    assert f.min() > math.exp(lo_x * sig) / mean_n and f.max() < math.exp(hi_x * sig) / mean_n


def test_a_table_of_radii_at_equal_mass_fractions_is_reproduced():
    """Another code's five radii at equal mass fractions (a LIGGGHTS `particledistribution`
    style statement): at strength = the table's own CV the classes are the table, the number
    shares go as 1 / r^3 and the CVs are the table's, computed here by hand."""
    r = np.array([1.6, 1.8, 2.0, 2.2, 2.4]) * 1e-3
    w = np.full(5, 0.2)
    mean_mass = float(w @ r)
    cv_mass = math.sqrt(float(w @ (r / mean_mass - 1) ** 2))
    f, p = distribution_classes("classes", cv_mass, by="mass", sizes=r.tolist(), fractions=w.tolist())
    np.testing.assert_allclose(f, r / mean_mass, rtol=1e-13)
    n = w / r ** 3
    np.testing.assert_allclose(p, n / n.sum(), rtol=1e-13)
    pn = n / n.sum()
    mean_n = float(pn @ r)
    s = size_statistics(f, p)
    assert s["cv_by_mass"] == pytest.approx(cv_mass, rel=1e-12)
    assert s["cv_by_number"] == pytest.approx(math.sqrt(float(pn @ (r - mean_n) ** 2)) / mean_n, rel=1e-12)
    # half the strength halves the spread about the mean, mean kept
    f2, p2 = distribution_classes("classes", cv_mass / 2, by="mass", sizes=r.tolist(), fractions=w.tolist())
    np.testing.assert_allclose(f2 - 1.0, (f - 1.0) / 2, rtol=1e-12)
    assert size_statistics(f2, p2)["mean_by_mass"] == pytest.approx(1.0, abs=1e-12)


def test_three_point_is_the_classes_it_always_was():
    """The default statement: 1 - a, 1, 1 + a at a third each, a = sqrt(3/2) s (the
    classes every existing case and cache was made with)."""
    shape = sphere(0.005, name="s")
    eff = SizePolydispersity(0.15)
    out = eff.apply_shapes(type("Spec", (), {"name": "s"})(), [(shape, 0.5)], None)
    a = math.sqrt(1.5) * 0.15
    assert [o[1] for o in out] == [0.5 / 3.0] * 3
    for (clump, _), fac in zip(out, (1.0 - a, 1.0, 1.0 + a)):
        assert clump.radii[0] == shape.radii[0] * fac
    assert SizePolydispersity(0.0).apply_shapes(None, [(shape, 1.0)], None) == [(shape, 1.0)]


def test_the_strength_is_reported_by_number_and_by_mass():
    m = strength_meaning("polydispersity", 0.2, {"distribution": "lognormal", "by": "mass"})
    assert m["cv_by_mass"] == pytest.approx(0.2, rel=1e-10)
    assert 0.15 < m["cv_by_number"] < 0.25 and m["classes"] == 5
    assert "by number" in m["text"] and "by mass" in m["text"] and "lognormal" in m["text"]
    assert strength_meaning("cohesion", 1e4) is None


@pytest.mark.parametrize("kwargs,match", [
    (dict(distribution="lognorm"), r"effect\.polydispersity\.distribution = 'lognorm'; allowed: \['three_point'"),
    (dict(by="volume"), r"effect\.polydispersity\.by = 'volume'; allowed: \['number', 'mass'\]"),
    (dict(distribution="classes"), r"needs sizes .* and fractions"),
    (dict(distribution="classes", sizes=[1, 2], fractions=[1]), r"sizes has 2 entries and fractions 1"),
    (dict(distribution="classes", sizes=[1, -2], fractions=[1, 1]), r"sizes\[1\] = -2"),
    (dict(distribution="normal", sizes=[1, 2]), r"sizes/fractions are for distribution = 'classes'"),
    (dict(distribution="normal", k=1), r"k = 1: the number of size classes; allowed: a whole number in \[2, 15\]"),
    # a few fines far below the mean: spread 3x the table's own, its smallest class below zero
    (dict(strength=0.3, distribution="classes", sizes=[0.1, 1.0], fractions=[0.01, 0.99]),
     r"effect\.polydispersity\.strength = 0\.3 makes the smallest size class .*; allowed: <= 0\.1\d* for this table"),
])
def test_a_bad_statement_is_refused_with_the_field(kwargs, match):
    kwargs = {"strength": 0.1, **kwargs}
    with pytest.raises(ConfigError, match=match):
        SizePolydispersity(**kwargs)


def test_a_sieve_table_reaches_the_particles_through_the_gap_simulator():
    """A cases file's effect_settings (flat lists, data) compose into the run's size classes."""
    from warpdem.app import build_context
    from warpdem.experiments.base import size_classes
    from warpdem.gap.simulator import HydraSimulator

    sim = HydraSimulator(scale="ci", overrides=["experiment.particles=[sphere]"],
                         effect_settings={"polydispersity": {"distribution": "classes", "by": "mass",
                                                             "sizes": [1.6, 2.0, 2.4], "fractions": [0.3, 0.4, 0.3]}})
    cfg = sim.compose(sim.overrides_for("cylinder_lift", {}, {}, {"polydispersity": 0.08}, seed=0))
    ctx = build_context(cfg, None, with_viewer=False)
    classes = size_classes(ctx.shapes["sphere"], ctx)
    f, p = distribution_classes("classes", 0.08, by="mass", sizes=[1.6, 2.0, 2.4], fractions=[0.3, 0.4, 0.3])
    base_r = sphere(0.005).radii[0]
    np.testing.assert_allclose([c.radii[0] / base_r for c, _ in classes], f, rtol=1e-12)
    np.testing.assert_allclose([q for _, q in classes], p, rtol=1e-12)
