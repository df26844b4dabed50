"""The exact-restitution damping ratio is cached on disk between processes: the value read back
is the one the solver computes, bit for bit, so caching changes no simulation; a bad cache file
is ignored and replaced, and another SciPy version's file is not used."""

import json
import math

import pytest

from warpdem.diskcache import cache_path, seal
from warpdem.engine import damping

E = 0.4375   # a restitution no other test asks for


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("WARPDEM_CACHE_DIR", str(tmp_path))
    damping.exact_beta.cache_clear()
    yield tmp_path
    damping.exact_beta.cache_clear()


def _files(root):
    return sorted(root.rglob("*.json"))


def test_the_cached_beta_is_the_computed_one_bit_for_bit(cache, monkeypatch):
    fresh = damping.solve_exact_beta(E)
    assert math.isclose(damping.rebound_ratio(-fresh * math.sqrt(5.0)), E, rel_tol=1e-8)
    first = damping.exact_beta(E)
    assert first == fresh   # computed here, stored
    (path,) = _files(cache)
    assert json.loads(path.read_text()) == seal({"e": E, "beta": fresh})   # with its checksum

    # a new process (the in-memory cache cleared) reads the file and solves nothing
    damping.exact_beta.cache_clear()
    monkeypatch.setattr(damping, "solve_exact_beta", lambda e: pytest.fail("solved again"))
    again = damping.exact_beta(E)
    assert again == fresh and math.copysign(1.0, again) == -1.0


@pytest.mark.parametrize("content", ["{not json", '{"e": 0.4375, "beta": 0.5}', '{"e": 0.5, "beta": -0.2}',
                                     '{"e": 0.4375, "beta": "x"}', '{"e": 0.4375}'])
def test_a_bad_cache_file_is_ignored_and_replaced(cache, content):
    path = cache_path(damping._beta_section(), E.hex())
    path.parent.mkdir(parents=True)
    path.write_text(content)
    assert damping.exact_beta(E) == damping.solve_exact_beta(E)
    assert json.loads(path.read_text())["beta"] == damping.solve_exact_beta(E)


def test_values_of_another_scipy_or_algorithm_version_are_not_used(cache, monkeypatch):
    damping.exact_beta(E)
    damping.exact_beta.cache_clear()
    monkeypatch.setattr(damping.scipy, "__version__", "0.0.0-other")
    calls = []
    real = damping.solve_exact_beta
    monkeypatch.setattr(damping, "solve_exact_beta", lambda e: calls.append(e) or real(e))
    damping.exact_beta(E)
    assert calls == [E] and len(_files(cache)) == 2


def test_an_unwritable_cache_only_costs_time(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("")
    monkeypatch.setenv("WARPDEM_CACHE_DIR", str(blocker / "sub"))   # under a file: cannot mkdir
    damping.exact_beta.cache_clear()
    try:
        assert damping.exact_beta(E) == damping.solve_exact_beta(E)
    finally:
        damping.exact_beta.cache_clear()


def test_the_cache_section_follows_the_source_of_the_computation():
    from warpdem.diskcache import source_fingerprint

    assert source_fingerprint(damping.rebound_ratio, damping.solve_exact_beta) in damping._beta_section()
    assert source_fingerprint(damping.rebound_ratio) != source_fingerprint(damping.solve_exact_beta)
