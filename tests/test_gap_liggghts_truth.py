"""A twin study's truth made by LIGGGHTS 3.8 from warpdem's own configs (warpdem.gap
.liggghts_truth): the deck maps the composed config (materials after the stiffness cap, pair
tables, the rolling and cohesion sub-models, the sample and the tube), what LIGGGHTS lacks is
refused before any run, and a CI-scale cross-code case runs through `warpdem gap validate`.
The LIGGGHTS runs skip, with the reason printed, where the binary is missing
(tools/install_test_deps.sh installs it)."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from warpdem.errors import ConfigError
from warpdem.gap.simulator import HydraSimulator

SPHERES = ["experiment.particles=[sphere]"]
PARAMS = {"mu_r": "interaction.stem_stem.rolling_friction"}


def _deck(strengths=None, condition=None, extra=(), seed=3):
    from warpdem.app import build_context
    from warpdem.gap.liggghts_truth import cylinder_lift_deck
    from warpdem.safeconfig import build_experiment

    sim = HydraSimulator(scale="ci", overrides=[*SPHERES, *extra], parameters=PARAMS,
                         effect_settings={"cohesion": {"pairs": "[stem_stem,stem_steel]"}})
    cfg = sim.compose(sim.overrides_for("cylinder_lift", condition or {"particle_count": 300}, {}, strengths or {}, seed))
    ctx = build_context(cfg, None, with_viewer=False)
    exp = build_experiment(cfg.experiment)
    return cylinder_lift_deck(ctx, exp, exp.check(ctx), seed), ctx


def _fix(deck: str, name: str) -> list[float]:
    """The values of a `fix ... property/global NAME peratomtype[pair] [n] v...` line (type 1 is
    the spheres, type 2 the walls: a pair table reads 11 12 21 22)."""
    words = next(ln for ln in deck.splitlines() if f"property/global {name} " in ln).split()
    values = words[words.index(name) + 2:]
    return [float(v) for v in (values[1:] if words[words.index(name) + 1] == "peratomtypepair" else values)]


def test_the_deck_is_the_composed_config():
    from warpdem.calibrate.report import liggghts_restitution
    from warpdem.experiments.base import material_table

    run, ctx = _deck({"cohesion": 4.0e4})
    deck = run["deck"]
    mt, _ = material_table(ctx)
    pp, pw = mt.pair("stem", "stem"), mt.pair("stem", "steel")
    assert "pair_style gran model hertz tangential history cohesion sjkr rolling_friction cdt limitForce on" in deck
    stem, steel = (mt.materials[mt.index(m)] for m in ("stem", "steel"))
    assert stem.shear_modulus == 2.0e6   # scale=ci's stiffness cap
    assert _fix(deck, "youngsModulus") == [stem.youngs_modulus, steel.youngs_modulus]
    assert _fix(deck, "poissonsRatio") == [stem.poisson_ratio, steel.poisson_ratio]
    assert "hard_particles yes" in deck   # the walls' steel, above LIGGGHTS' SI ceiling
    e_pp, e_pw = (liggghts_restitution(p.restitution, ctx.contact.damping) for p in (pp, pw))
    assert _fix(deck, "coefficientRestitution") == pytest.approx([e_pp, e_pw, e_pw, e_pw], rel=1e-15)
    assert _fix(deck, "coefficientFriction") == [pp.static_friction] + [pw.static_friction] * 3
    # cdt's lever between two equal spheres is R/2, warpdem's ~R: the particle-particle value doubled
    assert _fix(deck, "coefficientRollingFriction") == [2 * pp.rolling_friction] + [pw.rolling_friction] * 3
    assert _fix(deck, "cohesionEnergyDensity") == [4.0e4] * 4
    # the counted sample inserted by LIGGGHTS' random packing inside the tube, one sphere size
    assert run["expected"] == 300 and "particles_in_region 300" in deck
    assert "fix pts1 all particletemplate/sphere 13001 atom_type 1 density constant 987.91 radius constant 0.0025" in deck
    tube = re.search(r"region tube cylinder z 0\.0 0\.0 (\S+) (\S+) (\S+) units box", deck)
    assert run["tube_radius"] - 0.0025 < float(tube[1]) < run["tube_radius"] and float(tube[2]) == 0.0


def test_type_c_rolling_is_epsd_and_sizes_follow_the_classes():
    from warpdem.shapes.distributions import distribution_classes

    run, ctx = _deck({"rolling_type": 1.0, "polydispersity": 0.2})
    assert "rolling_friction epsd" in run["deck"]
    assert _fix(run["deck"], "coefficientRollingViscousDamping") == [0.3] * 4
    # epsd's stiffness and limit use R_eff in both codes: the pair values as they are
    assert _fix(run["deck"], "coefficientRollingFriction") == [0.175] + [0.15] * 3  # interaction/study_mid
    f, p = distribution_classes("three_point", 0.2)
    np.testing.assert_allclose(run["class_radii"], 0.0025 * f, rtol=1e-12)
    np.testing.assert_allclose(run["class_probabilities"], p, rtol=1e-12)
    # one template per class, inserted by number in the classes' shares
    line = next(ln for ln in run["deck"].splitlines() if "particledistribution/discrete/numberbased" in ln)
    assert [float(w) for w in line.split()[7::2]] == pytest.approx(p.tolist(), rel=1e-15)
    radii = [float(ln.split()[-1]) for ln in run["deck"].splitlines() if "particletemplate/sphere" in ln]
    assert radii == pytest.approx((0.0025 * f).tolist(), rel=1e-15)


def test_a_weighed_sample_and_a_fill_to_a_level():
    run, _ = _deck(condition={"sample_mass": 0.03})
    assert "mass_in_region 0.03 " in run["deck"] and run["expected"] is None
    run, _ = _deck(condition={"fill_height": 0.03})
    assert "delete_atoms region above" in run["deck"] and "region above block INF INF INF INF 0.03 INF" in run["deck"]


def test_a_sample_the_tube_cannot_take_loosely_is_refused():
    with pytest.raises(ConfigError, match=r"fills the tube .* at solid fraction .*, above max_solid_fraction = 0\.6"):
        _deck(condition={"particle_count": 3000, "diameter": 0.05})


@pytest.mark.parametrize("strengths,extra,match", [
    ({"velocity_restitution": 3e-5}, (), r"ViscoelasticHertzNormal .* has no LIGGGHTS counterpart"),
    ({"rolling_type": 0.5}, (), r"rolling_type strength = 0\.5: LIGGGHTS has no blend"),
    ({}, ("experiment.particles=[long_stem]",), r"a LIGGGHTS truth .* runs spheres only"),
])
def test_what_liggghts_lacks_is_refused_before_any_run(strengths, extra, match):
    from warpdem.gap.liggghts_truth import LiggghtsTruthSimulator

    sim = LiggghtsTruthSimulator(scale="ci", overrides=list(extra) or SPHERES,
                                 parameters=PARAMS, executable="/nonexistent/liggghts")
    with pytest.raises(ConfigError, match=match):
        sim.check_runnable("cylinder_lift", {"particle_count": 300}, strengths)
    with pytest.raises(ConfigError, match=r"a LIGGGHTS truth runs the cylinder lift only"):
        sim.check_runnable("inclined_plate", {"drop_height": 0.1}, {})


@pytest.mark.liggghts
def test_cohesion_in_the_liggghts_truth_steepens_the_pile(liggghts):
    """900 spheres in a 65 mm tube, in LIGGGHTS with and without SJKR cohesion (4e4 J/m^3):
    cohesion raises the pile (its height) and its angle of repose by more than two seeds of the
    dry pile differ by."""
    from warpdem.gap.liggghts_truth import LiggghtsTruthSimulator

    sim = LiggghtsTruthSimulator(scale="ci", overrides=SPHERES, parameters=PARAMS, executable=liggghts,
                                 effect_settings={"cohesion": {"pairs": "[stem_stem,stem_steel]"}})
    cond = {"particle_count": 900, "diameter": 0.065}
    dry = [sim.simulate("cylinder_lift", cond, {}, {}, s) for s in (1, 2)]
    wet = sim.simulate("cylinder_lift", cond, {}, {"cohesion": 4.0e4}, 1)
    angles = [o["angle_of_repose"] for o in dry]
    assert all(10.0 < a < 60.0 for a in angles), angles
    assert wet["angle_of_repose"] > max(angles) + 2.0 * max(abs(angles[0] - angles[1]), 1.0), (angles, wet)
    assert wet["pile_height"] > max(o["pile_height"] for o in dry)


@pytest.mark.liggghts
@pytest.mark.slow
def test_a_ci_scale_cross_code_case(liggghts, tmp_path):
    """One small LIGGGHTS truth and one diagnosis, through `warpdem gap validate`: the shipped
    cross-code cases file cut to one parameter, one candidate and one case (cohesion in the
    truth), its three conditions run by LIGGGHTS, diagnosed by warpdem."""
    import subprocess
    import sys

    import yaml

    from pathlib import Path

    import warpdem

    data = yaml.safe_load((Path(warpdem.__file__).parent / "data" / "gap_cases_liggghts_ci.yaml").read_text())
    data.update(parameters=data["parameters"][:1], effects=[e for e in data["effects"] if e["name"] == "cohesion"],
                seeds=[1], truth_replicates=1, gn_steps=1, confirm_top=1,
                cases=[c for c in data["cases"] if c["name"] == "cohesion"])
    for d in data["design"]:
        d["observables"] = ["angle_of_repose", "pile_height"]
    cases = tmp_path / "cases.yaml"
    cases.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "warpdem", "gap", "validate", "--cases", str(cases), "--out", str(out),
                        "--jobs", "2"], capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, (r.stdout + r.stderr)[-4000:]
    doc = json.loads((out / "validation.json").read_text())
    assert doc["complete"] and doc["inputs"]["truth"] == "liggghts" and not doc["summary"]["failed_cases"]
    assert doc["inputs"]["truth_simulations"] == 3   # three conditions, one replicate each
    records = yaml.safe_load((out / "cohesion" / "measurements.yaml").read_text())["records"]
    assert len(records) == 6 and all("truth by LIGGGHTS" in rec["source"] for rec in records)
    case = doc["cases"][0]
    # cohesion in the truth raised its piles: the screen reads a positive cohesion strength
    assert case["screen"]["cohesion"]["strength"] > 0.0, case["screen"]
    assert re.search(r"\| cohesion \| cohesion \| 4e\+04 \|", (out / "validation.md").read_text())
