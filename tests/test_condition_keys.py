"""The condition keys a lab can change beyond height, partner and tube: the inclined plate's
plate_angle [deg] and the incline's tilt_rate [deg/s] reach the config the experiment reads; bad
values are refused naming the field, the value and the range before anything runs; and the pile
profile h(r) is a scalar observable (pile_height_r25, _r50, _r75) like any other. Hydra composes
only, nothing is simulated (the simulations are in tests/test_experiment_inclined_plate.py and
tests/test_experiment_incline_sliding.py)."""

import pytest
import yaml

from warpdem.errors import ConfigError
from warpdem.experiments.conditions import SCHEMAS, check_condition, schema_table
from warpdem.gap import next as nx
from warpdem.gap.simulator import HydraSimulator, extract_observables
from warpdem.measure.pile import PROFILE_OBSERVABLES
from warpdem.measure.records import OBSERVABLES, load_records


@pytest.fixture(scope="module")
def sim():
    return HydraSimulator(scale="ci")


def test_the_keys_are_declared_with_unit_range_and_the_config_value_they_set():
    plate, tilt = SCHEMAS["inclined_plate"]["plate_angle"], SCHEMAS["incline_sliding"]["tilt_rate"]
    assert (plate.unit, plate.low, plate.high, plate.path) == ("deg", 20.0, 80.0, "experiment.plate_angle")
    assert (tilt.unit, tilt.low, tilt.high, tilt.path) == ("deg/s", 0.0, 90.0, "++scale.incline_sliding.tilt_rate")
    table = schema_table()
    assert "inclined_plate.plate_angle: a finite number in [20.0, 80.0] deg; sets experiment.plate_angle" in table
    assert ("incline_sliding.tilt_rate: a finite number in (0.0, 90.0] deg/s; sets "
            "++scale.incline_sliding.tilt_rate") in table


@pytest.mark.parametrize("experiment, condition, path, value", [
    ("inclined_plate", {"partner": "steel", "plate_angle": 30}, "experiment.plate_angle", 30.0),
    ("inclined_plate", {"plate_angle": "60.5"}, "experiment.plate_angle", 60.5),
    ("incline_sliding", {"partner": "stem", "tilt_rate": 20}, "scale.incline_sliding.tilt_rate", 20.0),
])
def test_a_condition_reaches_the_composed_config(sim, experiment, condition, path, value):
    from omegaconf import OmegaConf

    cfg = sim.compose(sim.overrides_for(experiment, condition, {}, {}, seed=0))
    assert OmegaConf.select(cfg, path) == value
    # and the experiment built from it reads that value
    from warpdem.app import build_context
    from warpdem.safeconfig import build_experiment

    exp = build_experiment(cfg.experiment)
    if experiment == "inclined_plate":
        assert exp.plate_angle == value
    else:
        assert exp._section(build_context(cfg, None))["tilt_rate"] == value


def test_without_the_keys_the_defaults_stay(sim):
    from omegaconf import OmegaConf

    assert sim.condition_overrides("incline_sliding", {"partner": "stem"}) == ["experiment.partner=stem"]
    assert sim.condition_overrides("inclined_plate", {"partner": "steel"}) == ["experiment.partner=steel"]
    plate = sim.compose(sim.overrides_for("inclined_plate", {}, {}, {}, seed=0))
    tilt = sim.compose(sim.overrides_for("incline_sliding", {}, {}, {}, seed=0))
    assert OmegaConf.select(plate, "experiment.plate_angle") == 45.0
    assert OmegaConf.select(tilt, "scale.incline_sliding.tilt_rate") == 10.0   # scale=ci's


BAD = [("inclined_plate", "plate_angle", 19.9, "[20.0, 80.0] deg"),
       ("inclined_plate", "plate_angle", 90, "[20.0, 80.0] deg"),
       ("inclined_plate", "plate_angle", "steep", "[20.0, 80.0] deg"),
       ("inclined_plate", "plate_angle", float("inf"), "finite number"),
       ("incline_sliding", "tilt_rate", 0.0, "(0.0, 90.0] deg/s"),
       ("incline_sliding", "tilt_rate", -5, "(0.0, 90.0] deg/s"),
       ("incline_sliding", "tilt_rate", 120.0, "(0.0, 90.0] deg/s"),
       ("incline_sliding", "tilt_rate", True, "finite number")]


@pytest.mark.parametrize("experiment, key, value, allowed", BAD)
def test_a_bad_value_names_the_field_the_value_and_the_range(sim, experiment, key, value, allowed):
    for call in (lambda: check_condition(experiment, {key: value}),
                 lambda: sim.condition_overrides(experiment, {key: value})):
        with pytest.raises(ConfigError) as info:
            call()
        msg = str(info.value)
        assert f"condition.{key} = {value!r}" in msg and allowed in msg, msg


@pytest.mark.parametrize("experiment, key, value, allowed", BAD[:1] + BAD[4:5])
def test_a_bad_value_in_a_measurements_file_or_a_condition_set_is_refused_on_loading(tmp_path, experiment,
                                                                                     key, value, allowed):
    obs = "restitution" if experiment == "inclined_plate" else "friction"
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump({"format": "warpdem-measurements", "version": 1, "records": [
        {"id": "r1", "experiment": experiment, "observable": obs, "value": 0.4, "cv_percent": 5.0,
         "n_repeats": 3, "source": "lab", "condition": {key: value}}]}))
    with pytest.raises(ConfigError, match=rf"records\[0\] \(id 'r1'\)\.condition\.{key} = {value!r}") as info:
        load_records(path)
    assert allowed in str(info.value)
    entry = {"experiment": experiment, "vary": {key: [45.0 if key == "plate_angle" else 5.0, value]},
             "observables": [obs], "cv_percent": 5.0, "repeats": [10], "cost": {"per_repeat_h": 0.1}}
    with pytest.raises(ConfigError, match=rf"set: candidates\[0\]\.condition\.{key} = {value!r}") as info:
        nx.check_condition_set([entry], "set")
    assert allowed in str(info.value)


def test_the_bench_condition_set_offers_plate_angles_and_tilt_rates():
    cands = nx.load_condition_set("stem_bench")
    angles = [c.condition for c in cands if "plate_angle" in c.condition]
    rates = [c.condition for c in cands if "tilt_rate" in c.condition]
    assert angles == [{"partner": "stem", "plate_angle": 30.0}, {"partner": "stem", "plate_angle": 60.0}]
    assert rates == [{"partner": "stem", "tilt_rate": 2.0}, {"partner": "stem", "tilt_rate": 20.0}]
    # the entries that were there stay
    assert {"partner": "steel", "drop_height": 0.1} in [c.condition for c in cands]
    assert {"partner": "stem"} in [c.condition for c in cands if c.experiment == "incline_sliding"]


def test_the_pile_profile_is_a_scalar_observable_of_records_designs_and_the_simulator():
    assert PROFILE_OBSERVABLES == ("pile_height_r25", "pile_height_r50", "pile_height_r75")
    for name in PROFILE_OBSERVABLES:
        assert OBSERVABLES["cylinder_lift"][name] == "m"
    entry = {"experiment": "cylinder_lift", "condition": {"particle_count": 900},
             "vary": {"diameter": [0.05, 0.08]}, "observables": ["angle_of_repose", *PROFILE_OBSERVABLES],
             "cv_percent": 4.0, "repeats": [3], "cost": {"per_repeat_h": 0.25}}
    cands = nx.check_condition_set([entry], "set")
    assert [c.observables for c in cands] == [["angle_of_repose", *PROFILE_OBSERVABLES]] * 2
    # the simulator's record observables carry them from the experiment's observables
    obs = {"angle_of_repose": 30.0, "pile_height": 0.03, "base_radius": 0.05, "bulk_density": 300.0,
           "time_to_rest": 0.2, "pile_height_r25": 0.02, "pile_height_r50": 0.012, "pile_height_r75": 0.005}
    out = extract_observables("cylinder_lift", obs, {})
    assert {k: out[k] for k in PROFILE_OBSERVABLES} == {"pile_height_r25": 0.02, "pile_height_r50": 0.012,
                                                       "pile_height_r75": 0.005}


def test_the_bench_cases_file_composes_a_pile_of_stems_beside_its_throws_and_slides():
    """A shared `experiment.particle=` goes only to the experiments that have one particle; the
    pile gets its own list. The throws' and slides' overrides keep their order (what a cached
    simulation is matched by)."""
    from omegaconf import OmegaConf

    from warpdem.gap.simulator import HydraSimulator
    from warpdem.gap.validate import load_cases, make_setup

    sim = make_setup(load_cases("warpdem/data/gap_cases_bench.yaml"), scale="bench").simulator
    plate = sim.overrides_for("inclined_plate", {"partner": "steel", "drop_height": 0.2}, {}, {}, seed=1)
    slide = sim.overrides_for("incline_sliding", {"partner": "stem"}, {}, {}, seed=1)
    pile = sim.overrides_for("cylinder_lift", {"particle_count": 150}, {}, {}, seed=1)
    assert plate[4:6] == ["experiment.particle=long_stem", "scale.inclined_plate.throws=16"]
    assert slide[4:7] == ["experiment.particle=long_stem", "scale.inclined_plate.throws=16",
                          "experiment.particle=broken_leaf"]
    assert "experiment.particle=long_stem" not in pile
    cfg = sim.compose(pile)
    assert list(cfg.experiment.particles) == ["long_stem"]
    assert OmegaConf.select(cfg, "scale.cylinder_lift.particle_count") == 150
    assert OmegaConf.select(sim.compose(slide), "experiment.particle") == "broken_leaf"

    other = HydraSimulator(scale="ci", overrides=["experiment.particle=sphere", "scale.ci.x=1", "+experiment.tag=a"],
                           experiment_overrides={"cylinder_lift": ["a=1"]})
    assert other.shared_overrides("inclined_plate") == ["experiment.particle=sphere", "scale.ci.x=1", "+experiment.tag=a"]
    assert other.shared_overrides("incline_sliding") == other.shared_overrides("inclined_plate")
    assert other.shared_overrides("cylinder_lift") == ["scale.ci.x=1", "+experiment.tag=a"]
    assert other.overrides_for("cylinder_lift", {}, {}, {}, seed=1)[4:] == ["scale.ci.x=1", "+experiment.tag=a", "a=1"]
    with pytest.raises(ConfigError, match=r"simulator.experiment_overrides.pour: allowed experiments"):
        HydraSimulator(experiment_overrides={"pour": ["a=1"]})
    with pytest.raises(ConfigError, match=r"simulator.overrides = 'a=1': expected a list"):
        HydraSimulator(overrides="a=1")
