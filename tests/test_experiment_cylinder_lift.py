"""Cylinder-lift angle of repose at scale=ci, end to end through the Hydra app."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from warpdem.app import CONF_DIR, run

CYLINDER_RADIUS = 0.04  # scale=ci: 80 mm cylinder


@pytest.fixture(scope="module")
def lifted(tmp_path_factory):
    out = tmp_path_factory.mktemp("cylinder_lift")
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose(config_name="config", overrides=["experiment=cylinder_lift", "scale=ci",
                                                       "progress=false", "seed=3"])
    obs = run(cfg, out)
    return obs, out


def test_pile_forms_with_a_measured_angle(lifted):
    obs, _ = lifted
    # a pile of stems and leaves with mu ~0.5 and rolling friction stands between these
    assert 15.0 < obs["angle_of_repose"] < 70.0
    assert obs["angle_of_repose_sd"] is not None and obs["angle_of_repose_sd"] >= 0
    # the material slumped out of the cylinder: the pile is wider than the cylinder was
    assert obs["base_radius"] > CYLINDER_RADIUS
    assert 0 < obs["pile_height"] < 0.05  # below the fill height once slumped
    # seedling beds are loose: bulk density well below the particle densities (785-988 kg/m^3)
    assert 50.0 < obs["bulk_density"] < 700.0
    leaf = obs["toe_fraction_broken_leaf"] + obs["toe_fraction_fine_leaf"]
    stem = obs["toe_fraction_long_stem"] + obs["toe_fraction_short_stem"]
    assert leaf + stem == pytest.approx(1.0, abs=1e-6)


def test_the_pile_profile_is_reported_at_fixed_fractions_of_its_radius(lifted):
    obs, out = lifted
    d = json.loads((out / "result.json").read_text())["details"]
    r, h = np.asarray(d["height_profile"]["r"], float), np.asarray(d["height_profile"]["h"], float)
    for name, frac in (("pile_height_r25", 0.25), ("pile_height_r50", 0.5), ("pile_height_r75", 0.75)):
        assert obs[name] == pytest.approx(float(np.interp(frac * obs["base_radius"], r, h)), rel=1e-12)
    assert obs["pile_height"] > obs["pile_height_r25"] > obs["pile_height_r75"] > 0


def test_run_records_config_provenance_and_frames(lifted):
    obs, out = lifted
    rec = json.loads((out / "result.json").read_text())
    assert rec["metadata"]["seed"] == 3
    assert rec["metadata"]["warpdem_version"]
    assert rec["metadata"]["git_revision"]
    assert rec["config"]["experiment"]["lift_speed"] == 0.05
    assert rec["info"]["reduced_stiffness"]["stem"]["used"] == 2.0e6
    assert rec["info"]["rested"] is True
    assert rec["observables"] == obs
    from warpdem.io.hdf5 import ResultsReader

    with ResultsReader(out / "results.h5") as r:
        assert len(r) > 10
        last = r.frame(len(r) - 1)
        act = last["active"].astype(bool)
        # nothing fell through the base plate
        assert (last["clump_position"][act][:, 2] > 0).all()
        # the cylinder moved up by the lift
        assert r.frame(len(r) - 1)["wall_pose"][1][2] > 0.04
        lines = r.pile_lines()
    assert lines is not None and len(lines) >= 8
    assert np.isfinite(lines).all() and lines.shape[1:] == (2, 3)
    import h5py

    with h5py.File(out / "results.h5", "r") as f:
        assert "lift_speed: 0.05" in f.attrs["config"]
        assert int(f.attrs["seed"]) == 3


def _sphere_pile(tmp_path, mu_s, mu_r):
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose(config_name="config", overrides=[
            "experiment=cylinder_lift", "scale=ci", "progress=false", "seed=5",
            "experiment.particles=[sphere]",
            f"interaction.stem_stem.static_friction={mu_s}", f"interaction.stem_steel.static_friction={mu_s}",
            f"interaction.stem_stem.rolling_friction={mu_r}", f"interaction.stem_steel.rolling_friction={mu_r}"])
    return run(cfg, tmp_path)


def test_pile_falls_when_friction_falls(tmp_path):
    """Spheres (a pile with a well-defined slope at this scale): less sliding and rolling
    friction gives a lower angle, by far more than the run-to-run spread (~1 deg)."""
    high = _sphere_pile(tmp_path / "high", 0.6, 0.3)
    low = _sphere_pile(tmp_path / "low", 0.3, 0.05)
    assert high["angle_of_repose"] > low["angle_of_repose"] + 8.0
    assert high["pile_height"] > low["pile_height"]
    assert low["base_radius"] > high["base_radius"]


@pytest.mark.parametrize("override,match", [
    ("experiment.lift_speed=-0.05", r"experiment\.lift_speed = -0\.05: .*\(0\.0, inf\)"),
    ("scale.cylinder_lift.diameter=0", r"scale\.cylinder_lift\.diameter = 0"),
    ("+scale.cylinder_lift.diamter=0.1", r"unknown keys \['diamter'\]"),
    ("experiment.particles=[stalk]", r"experiment\.particles = 'stalk': not a configured shape"),
])
def test_bad_config_fails_before_simulating(tmp_path, override, match):
    from warpdem.errors import ConfigError

    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose(config_name="config", overrides=["experiment=cylinder_lift", "scale=ci",
                                                       "progress=false", override])
    with pytest.raises(ConfigError, match=match):
        run(cfg, tmp_path)
    assert not (tmp_path / "results.h5").exists()


def test_clumps_jammed_in_the_raised_cylinder_are_not_pile():
    """Long stems can arch across a narrow tube and ride up with it; the real test removes the
    cylinder, so clumps inside its radius above its raised rim are carried, not piled."""
    from types import SimpleNamespace

    from warpdem.experiments.cylinder_lift import CylinderLift

    class Host:  # what Simulation.state's arrays give: .numpy()
        def __init__(self, a):
            self.a = np.asarray(a)

        def numpy(self):
            return self.a

    x = [[0.0, 0.0, 0.01],    # on the plate, under the rim: pile
         [0.01, 0.0, 0.07],   # inside, above the rim (0.06): carried
         [0.05, 0.0, 0.07],   # above the rim but outside the radius (0.04): not carried
         [0.0, 0.02, 0.08],   # inside and above, but inactive: not counted
         [0.0, -0.03, 0.065]]  # inside and above: carried
    sim = SimpleNamespace(state=SimpleNamespace(clump_position=Host(x), clump_active=Host([1, 1, 1, 0, 1])))
    carried = CylinderLift._carried(sim, radius=0.04, rim_z=0.06)
    assert carried.tolist() == [False, True, False, False, True]
