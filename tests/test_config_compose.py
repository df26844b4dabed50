"""Every option of every config group composes and instantiates (lightning-hydra-template style)."""

from __future__ import annotations

from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.utils import instantiate

from warpdem.app import CONF_DIR, build_context

# groups whose options are plugins instantiated by the app (group -> config key)
GROUPS = {"material": "material", "interaction": "interaction", "contact": "contact",
          "experiment": "experiment", "scale": "scale", "device": "device", "viewer": "viewer"}


def options(group: str) -> list[str]:
    return sorted(p.stem for p in (Path(CONF_DIR) / group).glob("*.yaml"))


CASES = [(g, o) for g in GROUPS for o in options(g)]


@pytest.mark.parametrize("group,option", CASES, ids=[f"{g}={o}" for g, o in CASES])
def test_every_option_instantiates(group, option):
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"{group}={option}"])
    if group == "viewer" and option == "none":
        assert not cfg.viewer  # no viewer: nothing to instantiate, nothing of viser's imported
        return
    obj = instantiate(cfg[GROUPS[group]])
    assert obj is not None
    assert not isinstance(obj, dict), f"{group}={option} has no _target_"
    if group == "device" and option.startswith("cuda"):
        return  # instantiates; resolving needs a GPU
    ctx = build_context(cfg, output_dir=None)
    assert set(ctx.shapes) >= {"long_stem", "short_stem", "broken_leaf", "fine_leaf", "sphere"}


@pytest.mark.parametrize("option", options("shape"))
def test_every_shape_builds_a_clump(option):
    # shape=stl has one required input, the file (tests/test_stl_config.py tests it fully)
    need = {"stl": [f"shapes.probe.path={Path(__file__).parent / 'data' / 'tetra_30x20x12mm.stl'}",
                    "shapes.probe.scale=1.0e-3"]}
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"+shape@shapes.probe={option}", *need.get(option, [])])
    spec = instantiate(cfg.shapes.probe)
    shape = spec.build()
    assert len(shape.radii) >= 1 and (shape.radii > 0).all()


def test_groups_have_options():
    for g in GROUPS:
        assert options(g), f"config group {g} has no options"


def test_table8_densities_differ_from_measured():
    """The study's simulations used other densities than it measured; both presets exist."""
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        m = instantiate(compose(config_name="config", overrides=["material=measured"]).material)
        t = instantiate(compose(config_name="config", overrides=["material=table8"]).material)
    assert m.materials["stem"].density == pytest.approx(987.91)
    assert t.materials["stem"].density == pytest.approx(998.91)
    assert m.materials["leaf"].density == pytest.approx(785.36)
    assert t.materials["leaf"].density == pytest.approx(885.36)


def test_bad_material_value_names_field():
    from warpdem.config import MaterialSet
    from warpdem.errors import ConfigError

    with pytest.raises(ConfigError, match=r"material\.stem\.poisson_ratio = 0\.5: .*\(-1\.0, 0\.5\)"):
        MaterialSet(stem={"density": 1000, "shear_modulus": 1e6, "poisson_ratio": 0.5})


@pytest.mark.parametrize("threads", [0, 10_000, 1.5])
def test_bad_thread_count_names_field_and_range(threads):
    import os

    from warpdem.config import DeviceSpec
    from warpdem.errors import ConfigError

    with pytest.raises(ConfigError, match=rf"device\.threads = {threads!r}: .*\[1, {os.cpu_count()}\]"):
        DeviceSpec(threads=threads)


CALIBRATE_APPS = sorted(p.stem for p in (Path(CONF_DIR) / "calibrate" / "app").glob("*.yaml"))


@pytest.mark.parametrize("app", CALIBRATE_APPS)
def test_every_calibration_app_composes_with_valid_overrides(app):
    """warpdem-calibrate's app options compose, and their app overrides compose with the app's
    own config (a typo in a scale or experiment name fails here, not hours into a chain)."""
    with initialize_config_dir(config_dir=str(Path(CONF_DIR) / "calibrate"), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"app={app}"])
    assert cfg.app.name and cfg.app.response
    if cfg.app.module != "warpdem":
        return  # the toy objective has its own config
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        run_cfg = compose(config_name="config", overrides=list(cfg.app.overrides))
    assert run_cfg.experiment is not None and run_cfg.scale is not None
