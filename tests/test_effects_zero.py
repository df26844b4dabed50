"""Every candidate effect at strength 0 reproduces the base model bit for bit (np.array_equal of
the observables and the per-throw trajectories' readings), and at a non-zero strength changes it
(so the identity is not vacuous). Cheap run: the inclined-plate test with a leaf piece (every
effect can act on it), two throws, at scale=ci."""

import math

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from hydra.utils import instantiate

from warpdem.app import CONF_DIR, build_context
from warpdem.effects import EFFECTS

BASE = ["experiment=inclined_plate", "progress=false", "experiment.particle=broken_leaf",
        "scale.inclined_plate.throws=2", "experiment.drop_height=0.05", "experiment.depths=[0.02,0.04]",
        "experiment.pairing=per_throw"]
NONZERO = {"cohesion": 2.0e4, "velocity_restitution": 2.0e-5, "rolling_type": 1.0,
           "polydispersity": 0.2, "leaf_curl": 60.0, "clump_resolution": 1.0}
_cache = {}


def run(extra):
    key = tuple(extra)
    if key not in _cache:
        with initialize_config_dir(CONF_DIR, version_base="1.3"):
            cfg = compose("config", overrides=BASE + list(extra))
        ctx = build_context(cfg, None)
        res = instantiate(cfg.experiment).run(ctx)
        th = res.details["throws"]
        _cache[key] = (res.observables, {k: np.asarray(th[k], float) for k in
                                         ("s1", "s2", "spin_after_impact", "lateral_offset_1")})
    return _cache[key]


def same(a, b) -> bool:
    (oa, ta), (ob, tb) = a, b
    if set(oa) != set(ob):
        return False
    for k in oa:
        x, y = oa[k], ob[k]
        if not (x == y or (isinstance(x, float) and isinstance(y, float) and math.isnan(x) and math.isnan(y))):
            return False
    return all(np.array_equal(ta[k], tb[k], equal_nan=True) for k in ta)


def with_effect(name, strength):
    return [f"+effect@effects.{name}={name}", f"effects.{name}.strength={strength!r}"]


def test_every_effect_has_a_config_and_a_nonzero_case():
    assert set(NONZERO) == set(EFFECTS)


@pytest.mark.parametrize("name", sorted(NONZERO))
def test_zero_strength_is_bit_identical(name):
    assert same(run([]), run(with_effect(name, 0.0)))


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(NONZERO))
def test_nonzero_strength_changes_the_result(name):
    assert not same(run([]), run(with_effect(name, NONZERO[name])))


@pytest.mark.parametrize("particle", ["long_stem", "broken_leaf"])
def test_coarser_clumps_at_the_bench_scale_are_the_base_clumps(particle):
    # the bench twin study's res_coarse case (clump resolution -0.4) is the base model there: a
    # stem's sphere spacing is capped at 0.8 d and a leaf raft's at one diameter, and the bench's
    # resolution 0.75 is at those caps already; finer clumps do change
    from warpdem.experiments.base import size_classes

    def clumps(extra):
        with initialize_config_dir(CONF_DIR, version_base="1.3"):
            cfg = compose("config", overrides=["experiment=inclined_plate", "scale=bench", "progress=false",
                                               f"experiment.particle={particle}"] + list(extra))
        ctx = build_context(cfg, None)
        return [(np.asarray(s.centers), np.asarray(s.radii), p) for s, p in size_classes(ctx.shapes[particle], ctx)]

    def equal(a, b):
        return len(a) == len(b) and all(np.array_equal(x[0], y[0]) and np.array_equal(x[1], y[1]) and x[2] == y[2]
                                        for x, y in zip(a, b))

    base = clumps([])
    if particle == "long_stem":
        assert {len(r) for _, r, _ in base} == {6}
    for s in (-0.25, -0.4, -0.5):
        assert equal(clumps(with_effect("clump_resolution", s)), base), s
    assert not equal(clumps(with_effect("clump_resolution", 0.5)), base)
