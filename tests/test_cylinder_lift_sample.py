"""The cylinder lift's sample as labs state it: a weighed mass or a particle count poured in
whole (instead of a fill to a level), the tube height as a condition, and records that give the
sample one way (the gap simulator clearing the others)."""

from __future__ import annotations

import json
import math

import pytest
from hydra import compose, initialize_config_dir

from warpdem.app import CONF_DIR, run
from warpdem.errors import ConfigError
from warpdem.experiments.conditions import check_condition, condition_settings

SPHERES = ["experiment=cylinder_lift", "scale=ci", "progress=false", "seed=7", "experiment.particles=[sphere]"]


def _cfg(*overrides):
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        return compose(config_name="config", overrides=[*SPHERES, *overrides])


@pytest.fixture(scope="module")
def weighed(tmp_path_factory):
    """The same weighed sample into two tubes (80 and 100 mm): the sample, not the particle
    count per tube area, is what stays."""
    out = {}
    for d in (0.08, 0.10):
        cfg = _cfg("++scale.cylinder_lift.sample_mass=0.06", f"scale.cylinder_lift.diameter={d}")
        out[d] = _run_record(cfg, tmp_path_factory.mktemp(f"weighed_{d}"))
    return out


def _run_record(cfg, out):
    run(cfg, out)
    return json.loads((out / "result.json").read_text())


def test_a_weighed_sample_is_poured_in_whole(weighed):
    sphere_mass = 988.0 * math.pi / 6 * 0.005 ** 3  # conf/shape/sphere.yaml: 5 mm, stem material (measured)
    for d, res in weighed.items():
        info = res["info"]
        assert info["fill_height"] is None
        # clump_counts rounds to whole particles: within half a particle of the stated mass
        assert abs(info["sample_mass"] - 0.06) <= 0.5 * sphere_mass * 1.01, (d, info["sample_mass"])
    n = {d: r["info"]["sample_particles"] for d, r in weighed.items()}
    assert n[0.08] == n[0.10]  # the same sample in both tubes
    # the same bed at a similar packing: its height goes as 1 / D^2 (within 20 %: the packing
    # near the wall differs between the tubes)
    ratio = weighed[0.08]["info"]["bed_height"] / weighed[0.10]["info"]["bed_height"]
    assert ratio == pytest.approx((0.10 / 0.08) ** 2, rel=0.2)


def test_a_counted_sample_has_exactly_its_particles(tmp_path):
    res = _run_record(_cfg("++scale.cylinder_lift.particle_count=300"), tmp_path)
    assert res["info"]["sample_particles"] == 300
    assert res["observables"]["angle_of_repose"] is not None


@pytest.mark.parametrize("overrides,match", [
    (["++scale.cylinder_lift.sample_mass=0.02", "++scale.cylinder_lift.particle_count=40"],
     r"scale\.cylinder_lift\.sample_mass = 0\.02: given together with scale\.cylinder_lift\.particle_count"),
    (["++scale.cylinder_lift.sample_mass=-1"], r"scale\.cylinder_lift\.sample_mass = -1.*\(0\.0, inf\)"),
    (["++scale.cylinder_lift.particle_count=2.5"], r"scale\.cylinder_lift\.particle_count = 2\.5"),
    # 3 kg of 1100 kg/m^3 spheres is > 2.7 l solid: no 80 x 120 mm tube holds that
    (["++scale.cylinder_lift.sample_mass=3.0"],
     r"scale\.cylinder_lift\.sample_mass = 3\.0: the sample .* above its height 0\.12 m; allowed: a sample below"),
])
def test_a_sample_the_tube_cannot_take_is_refused_before_any_step(tmp_path, overrides, match):
    with pytest.raises(ConfigError, match=match):
        run(_cfg(*overrides), tmp_path)
    assert not (tmp_path / "results.h5").exists()


def test_records_state_the_sample_one_way():
    assert check_condition("cylinder_lift", {"sample_mass": 1.0, "tube_height": 0.5}) == {
        "sample_mass": 1.0, "tube_height": 0.5}
    assert check_condition("cylinder_lift", {"particle_count": "400"}) == {"particle_count": 400}
    with pytest.raises(ConfigError, match=r"condition\.particle_count = 400\.5 is not a whole number"):
        check_condition("cylinder_lift", {"particle_count": 400.5})
    with pytest.raises(ConfigError, match=r"condition\.fill_height = 0\.3 is given together with "
                                          r"condition\.sample_mass = 1\.0; allowed: one of"):
        check_condition("cylinder_lift", {"fill_height": 0.3, "sample_mass": 1.0})
    # the sample given one way clears the others a base config may have set
    assert condition_settings("cylinder_lift", {"sample_mass": 1.0, "tube_height": 0.5}) == [
        ("++scale.cylinder_lift.particle_count", None), ("++scale.cylinder_lift.sample_mass", 1.0),
        ("scale.cylinder_lift.height", 0.5)]
    assert condition_settings("cylinder_lift", {"fill_height": 0.2}) == [
        ("++scale.cylinder_lift.sample_mass", None), ("++scale.cylinder_lift.particle_count", None),
        ("scale.cylinder_lift.fill_height", 0.2)]
    # a record without a sample leaves the base's as it is (existing files unchanged)
    assert condition_settings("cylinder_lift", {"diameter": 0.1}) == [("scale.cylinder_lift.diameter", 0.1)]


def test_the_gap_simulator_sets_a_records_sample():
    """The overrides the gap simulator makes from a record compose into a config whose
    cylinder lift takes the record's sample and tube (checked, not simulated)."""
    from warpdem.experiments.cylinder_lift import CylinderLift
    from warpdem.app import build_context
    from warpdem.gap.simulator import HydraSimulator

    # a base that counted its sample
    sim = HydraSimulator(scale="ci", overrides=["experiment.particles=[sphere]",
                                                "++scale.cylinder_lift.particle_count=50"])
    ov = sim.overrides_for("cylinder_lift", {"sample_mass": 0.02, "tube_height": 0.15}, {}, {}, seed=1)
    cfg = sim.compose(ov)
    sec = cfg.scale.cylinder_lift
    assert sec.sample_mass == 0.02 and sec.particle_count is None and sec.height == 0.15
    checked = CylinderLift(particles=["sphere"]).check(build_context(cfg, None, with_viewer=False))
    assert checked["sample_mass"] == 0.02 and checked["height"] == 0.15
