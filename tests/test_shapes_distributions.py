"""Size distributions: truncated-normal sampling and quantised size classes."""

import math

import numpy as np
import pytest
from scipy import stats

from warpdem.errors import ConfigError
from warpdem.shapes.builders import STUDY_TYPES, leaf, rod, study_shape
from warpdem.shapes.distributions import (
    DEFAULT_TRUNCATION,
    sample_classes,
    sample_scale_factors,
    scale_shape,
    size_class_templates,
    size_classes,
    size_classes_for,
    truncated_normal_factors,
)

QUADRATURE_RTOL = 1e-10        # discrete classes reproduce moments to round-off
STUDY_CVS = sorted({cv for t in STUDY_TYPES.values() for cv in t.size_cvs.values()})
N_SAMPLES = 200_000


def parent_sigma(cv, t=DEFAULT_TRUNCATION):
    return cv / stats.truncnorm.std(-t, t)


@pytest.mark.parametrize("cv", STUDY_CVS)
@pytest.mark.parametrize("k", [2, 3, 5, 8])
def test_size_classes_reproduce_mean_and_cv(cv, k):
    f, p = size_classes(cv, k)
    assert len(f) == k and np.all(np.diff(f) > 0)
    assert p.sum() == pytest.approx(1.0, abs=QUADRATURE_RTOL)
    mean = p @ f
    assert mean == pytest.approx(1.0, abs=QUADRATURE_RTOL)
    assert math.sqrt(p @ (f - mean) ** 2) / mean == pytest.approx(cv, rel=QUADRATURE_RTOL)
    # inside the truncation interval of the parent normal
    assert np.all(np.abs(f - 1) <= DEFAULT_TRUNCATION * parent_sigma(cv) * (1 + 1e-12))


@pytest.mark.parametrize("k, order", [(3, 4), (5, 4), (5, 6), (5, 8)])
def test_size_classes_match_higher_moments_of_truncated_normal(k, order):
    # a K-point Gauss rule is exact to order 2K-1: compare with scipy's truncnorm moments
    cv, t = 0.1006, DEFAULT_TRUNCATION
    f, p = size_classes(cv, k)
    z_ref = stats.truncnorm.moment(order, -t, t) / stats.truncnorm.std(-t, t) ** order
    assert p @ ((f - 1) / cv) ** order == pytest.approx(z_ref, rel=1e-9)


def test_size_classes_edge_cases():
    f, p = size_classes(0.0)
    np.testing.assert_array_equal(f, [1.0])
    np.testing.assert_array_equal(p, [1.0])
    with pytest.raises(ConfigError, match="k"):
        size_classes(0.05, 1)
    with pytest.raises(ConfigError, match="cv"):
        size_classes(-0.1)
    with pytest.raises(ConfigError, match="cv"):
        size_classes(0.29, truncation=5.0)  # would allow factors <= 0


@pytest.mark.parametrize("cv", [0.1006, 0.0372])
def test_truncated_normal_sampling(cv):
    x = truncated_normal_factors(np.random.default_rng(11), N_SAMPLES, cv)
    se_mean = cv / math.sqrt(N_SAMPLES)
    assert abs(x.mean() - 1.0) < 5 * se_mean
    # std of a sample std ~ sigma / sqrt(2n) (times a kurtosis term < 1 for a truncated normal)
    assert x.std(ddof=1) / x.mean() == pytest.approx(cv, rel=5 / math.sqrt(2 * N_SAMPLES))
    assert np.all(np.abs(x - 1) <= DEFAULT_TRUNCATION * parent_sigma(cv))
    # against the plain normal: the tails are really cut
    assert np.abs(x - 1).max() > 0.95 * DEFAULT_TRUNCATION * parent_sigma(cv)


def test_sampling_is_seeded():
    a = sample_scale_factors(np.random.default_rng(5), 100, {"length": 0.1, "diameter": 0.05})
    b = sample_scale_factors(np.random.default_rng(5), 100, {"length": 0.1, "diameter": 0.05})
    c = sample_scale_factors(np.random.default_rng(6), 100, {"length": 0.1, "diameter": 0.05})
    np.testing.assert_array_equal(a["length"], b["length"])
    assert not np.array_equal(a["length"], c["length"])
    assert not np.array_equal(a["length"], a["diameter"] * 2 - 1)  # independent streams
    with pytest.raises(ConfigError, match="rng"):
        truncated_normal_factors(np.random.RandomState(0), 3, 0.1)


def test_rod_classes_product_reproduces_each_marginal():
    t = STUDY_TYPES["long_stem"]
    classes = size_classes_for(t.size_cvs)
    assert len(classes) == 25 and classes.names == ("length", "diameter")
    p = classes.probabilities
    for name, cv in t.size_cvs.items():
        f = classes.factor(name)
        assert p @ f == pytest.approx(1.0, abs=QUADRATURE_RTOL)
        assert math.sqrt(p @ (f - 1) ** 2) == pytest.approx(cv, rel=QUADRATURE_RTOL)
    # independence: E[fl fd] = E[fl] E[fd]
    assert p @ (classes.factor("length") * classes.factor("diameter")) == pytest.approx(1.0, abs=QUADRATURE_RTOL)
    fewer = size_classes_for(t.size_cvs, k={"length": 5, "diameter": 3})
    assert len(fewer) == 15


def test_sample_classes_frequencies():
    classes = size_classes_for({"area": 0.0613})
    idx = sample_classes(np.random.default_rng(2), N_SAMPLES, classes)
    freq = np.bincount(idx, minlength=len(classes)) / N_SAMPLES
    se = np.sqrt(classes.probabilities * (1 - classes.probabilities) / N_SAMPLES)
    assert np.all(np.abs(freq - classes.probabilities) < 5 * se)


def test_scale_rod_keeps_count_and_envelope():
    base = rod(30e-3, 7e-3)
    s = scale_shape(base, length=1.1, diameter=0.95)
    assert s.n_spheres == base.n_spheres
    L, d = 33e-3, 6.65e-3
    assert (s.centers[:, 0] + s.radii).max() == pytest.approx(L / 2, abs=1e-12)
    np.testing.assert_allclose(s.radii, d / 2)
    with pytest.raises(ConfigError, match="area factor"):
        scale_shape(base, area=1.1)


def test_scale_leaf_area():
    base = leaf(1.5e-4)
    s = scale_shape(base, area=1.1)
    assert s.geometry["covered_area"] == pytest.approx(1.65e-4, rel=0.03)
    assert s.geometry["thickness"] == base.geometry["thickness"]
    with pytest.raises(ConfigError, match="length/diameter"):
        scale_shape(base, length=1.1)


def test_size_class_templates_for_a_rod():
    base = study_shape("short_stem")
    classes = size_classes_for(STUDY_TYPES["short_stem"].size_cvs, k=3)
    templates = size_class_templates(base, classes)
    assert len(templates) == 9 and len({t.name for t in templates}) == 9
    lengths = np.array([t.geometry["length"] for t in templates])
    # the envelope length is linear in the factor: its class mean is the model length
    assert classes.probabilities @ lengths == pytest.approx(15e-3, rel=QUADRATURE_RTOL)
    cv_len = math.sqrt(classes.probabilities @ (lengths / 15e-3 - 1) ** 2)
    assert cv_len == pytest.approx(STUDY_TYPES["short_stem"].cv_length, rel=QUADRATURE_RTOL)
