"""Inclined-plate restitution test at scale=ci, end to end through the Hydra app.

What is exact: the study's formula is the normal restitution of a point mass (see
warpdem.measure.restitution), independent of any tangential loss. A sphere's centre of mass is
such a point mass (its spin does not change its flight), so for a sphere the measured e must
equal the e the contact law was given, up to gravity acting during the (soft, capped-stiffness)
contact, ~g t_c cos45 / (e v0 sin45), about 1 % at e = 0.2 and less above.
A stem is not: it turns at impact, so its measured e is lower, but must still rise with the input.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from hydra.errors import InstantiationException

from warpdem.app import CONF_DIR, run
from warpdem.errors import ConfigError

# a bad experiment argument surfaces through hydra's instantiate, with the ConfigError's message
BAD = (ConfigError, InstantiationException)
from warpdem.measure.restitution import restitution_from_distances

SPHERE_RTOL = 0.03        # measured vs input e for a sphere (gravity during contact, discretisation)
SPHERE_SPREAD = 1e-3      # a sphere's e does not depend on its initial orientation
STEM_INPUTS = (0.2, 0.5, 0.8)


def _run(overrides, out=None):
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose(config_name="config", overrides=["experiment=inclined_plate", "scale=ci",
                                                       "progress=false", *overrides])
    return run(cfg, out)


@pytest.mark.parametrize("e_input", [0.2, 0.5, 0.8])
def test_sphere_measures_the_input_restitution(e_input):
    obs = _run(["experiment.particle=sphere", "experiment.pairing=per_throw",
                "scale.inclined_plate.throws=2", f"interaction.stem_steel.restitution={e_input}"])
    assert obs["restitution_input"] == e_input
    assert obs["throws_valid"] == 2 and obs["throws_discarded"] == 0
    assert obs["restitution_measured"] == pytest.approx(e_input, rel=SPHERE_RTOL)
    assert obs["restitution_measured_sd"] < SPHERE_SPREAD


@pytest.mark.parametrize("angle", [20.0, 60.0, 80.0])
def test_sphere_measures_the_input_restitution_on_a_plate_at_another_angle(angle, tmp_path):
    """experiment.plate_angle tilts the simulated plate and the formula alike: a sphere's normal
    restitution is still read exactly, and its readings taken for a 45 deg plate would not be."""
    e_input = 0.5
    obs = _run(["experiment.particle=sphere", "experiment.pairing=per_throw", "scale.inclined_plate.throws=2",
                f"interaction.stem_steel.restitution={e_input}", f"experiment.plate_angle={angle}"], tmp_path)
    assert obs["throws_valid"] == 2 and obs["throws_discarded"] == 0
    assert obs["restitution_measured"] == pytest.approx(e_input, rel=SPHERE_RTOL)
    d = json.loads((tmp_path / "result.json").read_text())["details"]
    assert d["plate_angle"] == angle
    assert d["throws"]["contact_episodes"] == [1, 1]   # one impact, then free flight
    s1, s2 = d["throws"]["s1"][0], d["throws"]["s2"][0]
    as_if_45 = restitution_from_distances(d["h0"], d["h1"], d["h2"], s1, s2, on_invalid="signed")
    assert abs(as_if_45 - e_input) > 0.1


@pytest.fixture(scope="module")
def stem_runs():
    return {e: _run(["experiment.pairing=per_throw", f"interaction.stem_steel.restitution={e}"])
            for e in STEM_INPUTS}


def test_stem_restitution_rises_with_the_input(stem_runs):
    measured = [stem_runs[e]["restitution_measured"] for e in STEM_INPUTS]
    # same seed, same initial orientations: the trend is not masked by throw-to-throw scatter
    assert all(a < b for a, b in zip(measured, measured[1:])), measured
    for e in STEM_INPUTS:
        obs = stem_runs[e]
        # a rigid body hit off its centre rebounds slower at its centre of mass than at the
        # contact point ((1 + e) m_eff / m - 1 <= e): rotation takes up the difference
        assert 0.0 < obs["restitution_measured"] < e
        assert obs["restitution_method_bias"] == pytest.approx(obs["restitution_measured"] - e)
        assert obs["spin_after_impact_mean"] > 1.0  # rad/s: the stems do turn
        assert obs["throws_valid"] >= 4


def test_study_pairing_on_a_leaf_plate_records_readings_and_band(tmp_path):
    obs = _run(["experiment.partner=leaf", "scale.inclined_plate.throws=10"], tmp_path)
    assert obs["restitution_input"] == 0.28  # the stem_leaf pair of interaction=study_mid
    rec = json.loads((tmp_path / "result.json").read_text())
    d = rec["details"]
    assert d["pairing"] == "groups"
    t = {k: np.array(v, dtype=float) for k, v in d["throws"].items()
         if k in ("s1", "s2", "lateral_offset_1", "lateral_offset_2")}
    g = d["groups"]
    v1, v2 = np.array(g["h1_valid"], int), np.array(g["h2_valid"], int)
    # the study's pairing: half the throws read at h1, the other half at h2, inside the band only
    assert set(g["h1_throws"]).isdisjoint(g["h2_throws"]) and len(g["h1_throws"]) == 5
    assert np.all(np.abs(t["lateral_offset_1"][v1]) <= d["band_half_width"])
    assert np.all(np.abs(t["lateral_offset_2"][v2]) <= d["band_half_width"])
    assert obs["throws_valid"] == len(v1) + len(v2)
    assert obs["throws_valid"] + obs["throws_discarded"] == 10
    if len(v1) >= 2 and len(v2) >= 2:
        e_ref = restitution_from_distances(d["h0"], d["h1"], d["h2"], t["s1"][v1].mean(), t["s2"][v2].mean())
        assert obs["restitution_measured"] == pytest.approx(e_ref, rel=1e-12)
    # the deeper plane is reached farther out: the trajectory is a falling parabola
    both = np.isfinite(t["s1"]) & np.isfinite(t["s2"])
    assert both.sum() >= 8 and np.all(t["s2"][both] > t["s1"][both])
    assert rec["metadata"]["seed"] == 0 and rec["metadata"]["git_revision"]
    assert rec["info"]["reduced_stiffness"]["stem"]["used"] == 2.0e6
    assert (tmp_path / "results.h5").exists()


def test_bad_config_fails_before_the_simulation():
    with pytest.raises(BAD, match=r"experiment\.partner = 'wood': not a material"):
        _run(["experiment.partner=wood"])
    with pytest.raises(BAD, match=r"experiment\.pairing = 'pairs' is not one of"):
        _run(["experiment.pairing=pairs"])
    with pytest.raises(BAD, match=r"experiment\.depths = \[0\.1, 0\.1\]: h1 and h2 must differ"):
        _run(["experiment.depths=[0.1,0.1]"])
    with pytest.raises(BAD, match=r"scale\.inclined_plate\.throws = 1: outside"):
        _run(["scale.inclined_plate.throws=1"])
    for angle in ("10", "85.5", "90"):
        with pytest.raises(BAD, match=rf"experiment\.plate_angle = {angle}: outside the allowed range; "
                                      r"allowed: \[20\.0, 80\.0\]"):
            _run([f"experiment.plate_angle={angle}"])


def _analyse_readings(s1, s2):
    """InclinedPlate's analysis on given landing distances (a recorder stand-in, no simulation):
    throws 0, 1 read at h1, throws 2, 3 at h2, all in the band."""
    from types import SimpleNamespace

    from warpdem.experiments.inclined_plate import InclinedPlate

    n = 4
    rec = SimpleNamespace(distance=np.column_stack([s1, s2]), lateral=np.zeros((n, 2)),
                          episodes=np.ones(n), spin=np.zeros(n), impact=np.zeros((n, 3)), done=True)
    sim = SimpleNamespace(model=SimpleNamespace(sphere_count=n), step_count=1,
                          state=SimpleNamespace(time=0.1), wall_time=1.0)
    ts = SimpleNamespace(as_dict=lambda: {})
    return InclinedPlate(drop_height=0.2)._analyse(None, {}, rec, sim, ts, {}, 0.3, np.zeros((n, 4)),
                                                   np.zeros(n, int), 0.0)


def test_inconsistent_mean_distances_leave_e_undefined():
    """Group means that no 45 deg rebound produces (seen with 50 stem throws on a stem plate at
    scale=ci: mean s1 = 0.0832, s2 = 0.1477 m) give an undefined reading, not a crash; consistent
    distances from the forward model give their e back."""
    from warpdem.measure.restitution import forward_landing_distances

    bad = _analyse_readings(np.full(4, 0.0832), np.full(4, 0.1477))
    assert bad.observables["restitution_measured"] is None
    assert "points into the plate" in bad.details["groups"]["undefined"]
    e_signed = bad.observables["restitution_signed"]
    assert e_signed < 0
    assert e_signed == pytest.approx(
        restitution_from_distances(0.2, 0.1, 0.2, 0.0832, 0.1477, on_invalid="signed"), rel=1e-12)
    s1, s2 = forward_landing_distances(0.25, 0.2, 0.1, 0.2)
    good = _analyse_readings(np.full(4, s1), np.full(4, s2))
    assert good.observables["restitution_measured"] == pytest.approx(0.25, rel=1e-9)
    assert good.observables["restitution_signed"] == pytest.approx(0.25, rel=1e-9)
