"""Inclined-plane sliding test at scale=ci, end to end through the Hydra app.

Closed forms: a rigid body on Coulomb contacts starts to slide at tan(alpha) = mu_s, whatever
its shape, as long as it cannot roll (a flat leaf raft). A rod across the slope rolls first: with
rolling model C (torque limit mu_r R |Fn|, R the sphere radius) it starts rolling at
tan(alpha) = mu_r, long before it would slide. The detector backtracks to where the slip began;
at the ci tilt rate (10 deg/s) what is left of its lag is a few tenths of a degree.
Rolling model C is used where the closed forms are checked; type A has its own raft test.
"""

from __future__ import annotations

import json
import math

import pytest
from hydra import compose, initialize_config_dir
from hydra.errors import InstantiationException

from warpdem.app import CONF_DIR, run
from warpdem.errors import ConfigError

# a bad experiment argument surfaces through hydra's instantiate, with the ConfigError's message
BAD = (ConfigError, InstantiationException)

SLIDE_TOL_DEG = 2.0   # sliding onset vs atan(mu_s)
ROLL_TOL_DEG = 1.5    # rolling onset vs atan(mu_r) for rolling model C


def _run(overrides, out=None):
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose(config_name="config", overrides=["experiment=incline_sliding", "scale=ci",
                                                       "progress=false", *overrides])
    return run(cfg, out)


@pytest.mark.parametrize("mu_s", [0.3, 0.5])
def test_leaf_raft_slides_at_atan_mu_s(mu_s, tmp_path):
    obs = _run(["experiment.particle=broken_leaf", "contact=hertz_mindlin_rolling_c",
                "scale.incline_sliding.orientations=2", f"interaction.leaf_steel.static_friction={mu_s}"],
               tmp_path)
    assert obs["friction_input"] == mu_s
    assert obs["trials_sliding"] == 2 and obs["trials_rolling"] == 0
    rec = json.loads((tmp_path / "result.json").read_text())
    for trial in rec["details"]["trials"]:  # along (0 deg) and across (90 deg) the slope
        assert trial["angle_deg"] == pytest.approx(math.degrees(math.atan(mu_s)), abs=SLIDE_TOL_DEG)
    assert obs["friction_angle"] == pytest.approx(math.degrees(math.atan(mu_s)), abs=SLIDE_TOL_DEG)
    assert obs["friction_measured"] == pytest.approx(math.tan(math.radians(obs["friction_angle"])), rel=0.01)


def test_stem_across_the_slope_rolls_and_is_left_out(tmp_path):
    obs = _run(["experiment.particle=long_stem", "contact=hertz_mindlin_rolling_c",
                "scale.incline_sliding.orientations=2"], tmp_path)
    rec = json.loads((tmp_path / "result.json").read_text())
    along, across = rec["details"]["trials"]
    assert along["yaw_deg"] == 0.0 and across["yaw_deg"] == 90.0
    assert along["mode"] == "sliding"
    assert along["angle_deg"] == pytest.approx(math.degrees(math.atan(0.55)), abs=SLIDE_TOL_DEG)
    assert across["mode"] == "rolling" and across["mu"] is None
    assert across["rolling_angle_deg"] == pytest.approx(math.degrees(math.atan(0.15)), abs=ROLL_TOL_DEG)
    # mu comes from the sliding trial only
    assert obs["trials_sliding"] == 1 and obs["trials_rolling"] == 1
    assert obs["friction_measured"] == pytest.approx(along["mu"], rel=1e-12)
    assert rec["metadata"]["seed"] == 0 and (tmp_path / "results.h5").exists()


def test_leaf_raft_slides_at_atan_mu_s_with_rolling_type_a():
    """The default contact (rolling type A) on a many-contact clump: its chatter guard shares
    the one-step stopping torque among the clump's contacts (it used to overshoot n-fold and
    let the raft creep off at ~20 deg)."""
    obs = _run(["experiment.particle=broken_leaf", "scale.incline_sliding.orientations=1"])
    assert obs["friction_angle"] == pytest.approx(math.degrees(math.atan(0.5)), abs=SLIDE_TOL_DEG)


def test_the_tilt_rate_condition_drives_the_simulated_plate(tmp_path):
    """A record's `tilt_rate` [deg/s] (the gap simulator's condition) sets the rate the plate
    tilts at: the leaf raft still slides at atan(mu_s), reached that much sooner."""
    from warpdem.gap.simulator import HydraSimulator

    sim = HydraSimulator(scale="ci")
    runs = {}
    for rate in (10.0, 30.0):
        cfg = sim.compose(sim.overrides_for("incline_sliding", {"body": "leaf", "tilt_rate": rate}, {}, {}, 0)
                          + ["scale.incline_sliding.orientations=1"])
        out = tmp_path / f"rate_{rate:g}"
        obs = run(cfg, out)
        rec = json.loads((out / "result.json").read_text())
        assert rec["details"]["tilt_rate_deg_s"] == rate
        trial = rec["details"]["trials"][0]
        assert trial["mode"] == "sliding"
        assert obs["friction_angle"] == pytest.approx(obs["friction_input_angle"], abs=SLIDE_TOL_DEG)
        # the plate's angle at the onset is the rate times the time since the tilt started
        assert trial["angle_deg"] == pytest.approx(rate * (trial["time"] - cfg.experiment.settle_time), rel=1e-6)
        runs[rate] = rec["info"]["sim_time"]
    assert runs[30.0] < 0.5 * runs[10.0]


def test_bad_config_fails_before_the_simulation():
    with pytest.raises(BAD, match=r"experiment\.partner = 'wood': not a material"):
        _run(["experiment.partner=wood"])
    with pytest.raises(BAD, match=r"experiment\.particle = 'twig': not a configured shape"):
        _run(["experiment.particle=twig"])
    with pytest.raises(BAD, match=r"experiment\.max_angle = 95\.0: outside the allowed range"):
        _run(["experiment.max_angle=95.0"])
    with pytest.raises(BAD, match=r"scale\.incline_sliding\.tilt_rate = 0\.0: outside"):
        _run(["scale.incline_sliding.tilt_rate=0.0"])
    with pytest.raises(BAD, match=r"experiment\.detection has unknown keys \['slide'\]"):
        _run(["+experiment.detection.slide=1"])


def test_retiring_finished_trials_keeps_every_trial_bit_for_bit(tmp_path):
    """A body whose trial is over is deactivated (experiment.retire_finished): each body has its
    own plate, so every trial's log, onset and the observables must be exactly those of the run
    that carries the finished bodies to the end, with fewer neighbour-list rebuilds."""
    over = ["experiment.particle=long_stem", "scale.incline_sliding.orientations=3"]
    fast = _run(over, tmp_path / "retire")
    slow = _run(over + ["experiment.retire_finished=false"], tmp_path / "carry")
    a = json.loads((tmp_path / "retire" / "result.json").read_text())
    b = json.loads((tmp_path / "carry" / "result.json").read_text())
    assert fast == slow and a["details"] == b["details"]
    assert a["info"]["steps"] == b["info"]["steps"]
    assert a["info"]["trials_retired_early"] >= 1 and b["info"]["trials_retired_early"] == 0
    assert a["info"]["list_rebuilds"] < b["info"]["list_rebuilds"]
    with pytest.raises(BAD, match="experiment.retire_finished = 'yes'"):
        _run(over + ["experiment.retire_finished=yes"], tmp_path / "bad")
