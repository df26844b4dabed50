"""The material card states the model it was calibrated with (scale, simulated moduli beside the
configured ones, the cap, the contact sub-models, the damping); its LIGGGHTS fragment carries the
simulated values and parses as LIGGGHTS input; a DOE factor the model cannot feel is refused
before any run, naming the factor."""

from __future__ import annotations

import copy
import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from warpdem.calibrate.model import check_factors, describe_model
from warpdem.calibrate.report import liggghts_fragment
from warpdem.doe.factors import FactorSpace
from warpdem.errors import ConfigError
from warpdem.paths import conf_dir

ROOT = Path(__file__).resolve().parents[1]
CONF = conf_dir()


def _model(name: str) -> str:
    return f"warpdem.engine.contact.models.{name}"


def app_config(scale="ci", cap=2.0e6, rolling="RollingTypeA", cohesion="NullCohesion", contact="hertz_mindlin_rolling_a"):
    """The parts of a resolved cylinder-lift job config that the card reads (values of conf/)."""
    pair = lambda e, mu, mur: {"restitution": e, "static_friction": mu, "rolling_friction": mur,  # noqa: E731
                               "cohesion_energy_density": 0.0}
    return {
        "material": {"_target_": "warpdem.config.MaterialSet", "name": "measured",
                     "stem": {"density": 987.91, "shear_modulus": 6.0e6, "poisson_ratio": 0.28},
                     "leaf": {"density": 785.36, "shear_modulus": 2.53e8, "poisson_ratio": 0.35},
                     "steel": {"density": 7850.0, "shear_modulus": 7.0e10, "poisson_ratio": 0.3}},
        "interaction": {"_target_": "warpdem.config.InteractionTable", "name": "study_mid",
                        "stem_stem": pair(0.32, 0.45, 0.175), "stem_leaf": pair(0.28, 0.5, 0.15),
                        "stem_steel": pair(0.44, 0.55, 0.15), "leaf_leaf": pair(0.3, 0.55, 0.15),
                        "leaf_steel": pair(0.3, 0.5, 0.15), "steel_steel": pair(0.5, 0.3, 0.0)},
        "contact": {"_target_": "warpdem.config.ContactConfig", "name": contact, "damping": "edem",
                    "normal": {"_target_": _model("HertzNormal")},
                    "tangential": {"_target_": _model("MindlinTangential")},
                    "rolling": {"_target_": _model(rolling)}, "cohesion": {"_target_": _model(cohesion)}},
        "scale": {"_target_": "warpdem.config.Scale", "name": scale, "stiffness_cap": cap},
    }


def space(*factors) -> FactorSpace:
    return FactorSpace.from_config([dict(f) for f in factors])


X2 = {"name": "x2", "path": "material.leaf.shear_modulus", "low": 6.0e6, "high": 5.0e8, "units": "Pa"}
X3 = {"name": "x3", "path": "interaction.stem_stem.static_friction", "low": 0.3, "high": 0.6}
COH = {"name": "c1", "path": "interaction.stem_stem.cohesion_energy_density", "low": 0.0, "high": 2.0e4}


def test_the_model_states_simulated_moduli_beside_the_configured_ones():
    m = describe_model(app_config())
    assert m["scale"] == "ci" and m["stiffness_cap"] == 2.0e6
    stem, leaf, steel = (m["simulated_moduli"][k] for k in ("stem", "leaf", "steel"))
    assert stem["capped"] and stem["shear_modulus"] == 2.0e6 and stem["configured_shear_modulus"] == 6.0e6
    assert stem["youngs_modulus"] == pytest.approx(2 * 2.0e6 * 1.28, rel=1e-12)
    assert stem["configured_youngs_modulus"] == pytest.approx(2 * 6.0e6 * 1.28, rel=1e-12)
    assert leaf["shear_modulus"] == 2.0e6 and leaf["configured_shear_modulus"] == 2.53e8
    assert not steel["capped"] and steel["shear_modulus"] == 7.0e10        # the walls are never capped
    assert {p: m["contact"][p]["model"] for p in ("normal", "tangential", "rolling", "cohesion")} == {
        "normal": "HertzNormal", "tangential": "MindlinTangential", "rolling": "RollingTypeA",
        "cohesion": "NullCohesion"}
    assert m["damping"]["model"] == "edem"
    uncapped = describe_model(app_config(scale="paper", cap=None))
    assert uncapped["stiffness_cap"] is None
    assert all(not v["capped"] and v["shear_modulus"] == v["configured_shear_modulus"]
               for v in uncapped["simulated_moduli"].values())


def test_a_factor_the_cap_makes_inert_is_refused_naming_factor_cap_and_a_scale_that_keeps_it():
    with pytest.raises(ConfigError) as e:
        check_factors(space(X2, X3), [], app_config(), CONF)
    msg = str(e.value)
    assert "factor x2 (material.leaf.shear_modulus" in msg and "scale=ci" in msg
    assert "stiffness_cap = 2e+06 Pa" in msg and "scale=paper" in msg and "x3" not in msg
    # omitted, it is a note (with the value the runs keep), not an error; without a cap it acts
    model, notes = check_factors(space(X2, X3), ["x2"], app_config(), CONF)
    assert len(notes) == 1 and "x2" in notes[0] and "253000000" in notes[0]
    model, notes = check_factors(space(X2, X3), [], app_config(scale="paper", cap=None), CONF)
    assert notes == []


def test_a_factor_the_cap_only_shortens_is_a_note():
    x = {"name": "g", "path": "material.stem.shear_modulus", "low": 1.0e6, "high": 6.0e6, "units": "Pa"}
    _, notes = check_factors(space(x), [], app_config(), CONF)
    assert len(notes) == 1 and "high level 6e+06 simulates 2e+06 Pa" in notes[0]


def test_a_cohesion_factor_under_the_null_cohesion_model_is_refused_before_any_run():
    with pytest.raises(ConfigError) as e:
        check_factors(space(COH, X3), [], app_config(), CONF)
    msg = str(e.value)
    assert msg.startswith("factor c1 (interaction.stem_stem.cohesion_energy_density) cannot act")
    assert "contact.cohesion = NullCohesion" in msg and "contact=hertz_mindlin_rolling_a_sjkr" in msg
    check_factors(space(COH, X3), [], app_config(cohesion="SJKRCohesion"), CONF)   # SJKR reads it


@pytest.mark.parametrize("path,part,model", [
    ("interaction.stem_stem.rolling_friction", "rolling", "NullRolling"),
    ("contact.rolling.damping_ratio", "rolling", "RollingTypeA"),
])
def test_other_parameters_no_sub_model_reads(path, part, model):
    cfg = app_config(**{part: model})
    with pytest.raises(ConfigError, match=rf"factor f \({re.escape(path)}\) cannot act.*contact.{part} = {model}"):
        check_factors(space({"name": "f", "path": path, "low": 0.1, "high": 0.3}), [], cfg, CONF)


def test_the_chain_refuses_an_inert_factor_before_its_first_run(tmp_path):
    """The shipped cylinder_lift app at scale=ci with the leaf shear modulus put back in."""
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "warpdem.calibrate.cli", "app=cylinder_lift", "app.omit_factors=[]",
                        f"out_dir={out}", f"hydra.run.dir={tmp_path / 'hydra'}"],
                       capture_output=True, text=True, timeout=300, cwd=ROOT)
    text = r.stdout + r.stderr
    assert r.returncode == 2, text[-2000:]          # a config error: exit 2, one error line
    assert "factor x2 (material.leaf.shear_modulus" in text and "scale=paper" in text
    assert "Traceback" not in text and "simulations" not in text    # no empty progress line either
    assert not (out / "01_screening").exists()


# -- the LIGGGHTS fragment ------------------------------------------------------------------------
FIX = re.compile(r"^fix\s+(\S+)\s+all\s+property/global\s+(\w+)\s+(peratomtypepair\s+(\d+)|peratomtype)\s+(.*?)\s*(#.*)?$")


def parse_fragment(text: str) -> dict[str, list[float]]:
    props = {}
    for line in text.splitlines():
        m = FIX.match(line)
        if m:
            props[m.group(2)] = [float(v) for v in m.group(5).split()]
    return props


def fix_ids(text: str) -> dict[str, tuple[str, int | None]]:
    """property -> (fix id, n for a peratomtypepair matrix else None)."""
    return {m.group(2): (m.group(1), int(m.group(4)) if m.group(4) else None)
            for m in map(FIX.match, text.splitlines()) if m}


def card_for(cfg: dict) -> dict:
    cfg = copy.deepcopy(cfg)
    return {"calibration": {"target": 40.12, "response": "angle_of_repose", "app": "cylinder_lift",
                            "calibrated": {"interaction.stem_stem.static_friction": 0.45}, "provenance": {}},
            "model": describe_model(cfg), "material": cfg["material"], "interaction": cfg["interaction"]}


def test_the_fragment_carries_the_simulated_moduli_and_the_pair_tables():
    cfg = app_config(cohesion="SJKRCohesion", contact="hertz_mindlin_rolling_a_sjkr")
    cfg["interaction"]["stem_leaf"]["cohesion_energy_density"] = 1.5e4
    text = liggghts_fragment(card_for(cfg))
    props = parse_fragment(text)
    mats = ["stem", "leaf", "steel"]
    nus = [0.28, 0.35, 0.3]
    g_sim = [2.0e6, 2.0e6, 7.0e10]
    assert props["youngsModulus"] == pytest.approx([2 * g * (1 + nu) for g, nu in zip(g_sim, nus)], rel=1e-6)
    assert props["poissonsRatio"] == pytest.approx(nus)
    n = len(mats)
    inter = cfg["interaction"]

    def pair(a, b, key):
        return inter.get(f"{a}_{b}", inter.get(f"{b}_{a}"))[key]

    for prop, key in (("coefficientFriction", "static_friction"), ("coefficientRestitution", "restitution"),
                      ("cohesionEnergyDensity", "cohesion_energy_density")):
        assert props[prop] == pytest.approx([pair(a, b, key) for a in mats for b in mats], rel=1e-6), prop
    # cdt's lever is R_eff: particle-particle values doubled, particle-wall kept
    want = [pair(a, b, "rolling_friction") * (1 if "steel" in (a, b) else 2) for a in mats for b in mats]
    assert props["coefficientRollingFriction"] == pytest.approx(want, rel=1e-6)
    assert len(props["coefficientFriction"]) == n * n
    style = "gran model hertz tangential history cohesion sjkr rolling_friction cdt"   # LIGGGHTS' order
    assert f"pair_style {style} limitForce on" in text
    assert "MODULI CAPPED" in text and "scale=ci" in text and "G = 2.53e+08" in text
    # LIGGGHTS refuses E outside [5e6, 1e9] Pa in SI units unless told: steel needs hard_particles,
    # the capped stem (E = 5.12 MPa) does not need soft_particles; E = 4 MPa does
    assert "hard_particles yes" in text and "soft_particles yes" not in text
    cfg["scale"]["stiffness_cap"] = 1.5e6
    assert "soft_particles yes" in liggghts_fragment(card_for(cfg))


def test_the_fragment_of_an_uncapped_rolling_c_model():
    cfg = app_config(scale="paper", cap=None, rolling="RollingTypeC", contact="hertz_mindlin_rolling_c")
    cfg["contact"]["rolling"]["damping_ratio"] = 0.3
    text = liggghts_fragment(card_for(cfg))
    props = parse_fragment(text)
    assert props["youngsModulus"][1] == pytest.approx(2 * 2.53e8 * 1.35, rel=1e-6)
    assert "MODULI CAPPED" not in text and "no stiffness cap" in text
    assert "pair_style gran model hertz tangential history rolling_friction epsd limitForce on" in text
    assert props["coefficientRollingViscousDamping"] == pytest.approx([0.3] * 9)
    assert "cohesionEnergyDensity" not in props


def _liggghts():
    return shutil.which("liggghts") or shutil.which("lmp_auto")


@pytest.mark.liggghts
@pytest.mark.parametrize("cohesion", ["NullCohesion", "SJKRCohesion"])
def test_liggghts_reads_the_fragment(tmp_path, cohesion):
    exe = _liggghts()
    if exe is None:
        pytest.skip("liggghts binary not found (apt-get install liggghts, or run tools/install_test_deps.sh)")
    cfg = app_config(cohesion=cohesion)
    fragment = liggghts_fragment(card_for(cfg))
    (tmp_path / "materials.in").write_text(fragment)
    # LIGGGHTS prints back every value it stored (fix property/global as vector / matrix) ...
    echo = []
    for prop, (fid, n) in fix_ids(fragment).items():
        refs = ([f"f_{fid}[{i}][{j}]" for i in range(1, n + 1) for j in range(1, n + 1)] if n
                else [f"f_{fid}[{i}]" for i in range(1, 4)])
        for k, ref in enumerate(refs):
            echo += [f"variable rt{fid}_{k} equal {ref}", f'print "RT {prop} {k} ${{rt{fid}_{k}}}"']
    # ... then two spheres on a steel floor take a few steps through the fragment's pair style
    (tmp_path / "in.test").write_text("\n".join([
        "atom_style granular", "atom_modify map array", "boundary f f f", "newton off",
        "communicate single vel yes", "units si",
        "region box block -0.05 0.05 -0.05 0.05 0.0 0.1 units box", "create_box 3 box",
        "create_atoms 1 single 0.0 0.0 0.006 units box", "create_atoms 2 single 0.0 0.0 0.0159 units box",
        "set group all diameter 0.01 density 1000", "neighbor 0.002 bin", "neigh_modify delay 0",
        "include materials.in", *echo,
        "timestep 1e-6", "fix gravi all gravity 9.81 vector 0.0 0.0 -1.0",
        "fix floor all wall/gran model hertz tangential history"
        + (" cohesion sjkr" if cohesion == "SJKRCohesion" else "") + " rolling_friction cdt primitive type 3 zplane 0.0 limitForce on",
        "fix integr all nve/sphere", "thermo 10", "run 20", ""]))
    r = subprocess.run([exe, "-in", "in.test", "-echo", "none", "-log", "log.test"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=120)
    log = r.stdout + r.stderr
    assert r.returncode == 0 and "ERROR" not in log, log[-3000:]
    assert "Loop time" in log, log[-3000:]
    read = {}
    for line in log.splitlines():
        if line.startswith("RT "):
            _, prop, k, v = line.split()
            read.setdefault(prop, []).append(float(v))
    written = parse_fragment(fragment)
    assert set(read) == set(written) and (cohesion == "SJKRCohesion") == ("cohesionEnergyDensity" in read)
    for prop, vals in written.items():
        assert read[prop] == pytest.approx(vals, rel=1e-12), prop
    sim = describe_model(cfg)["simulated_moduli"]
    assert read["youngsModulus"] == pytest.approx([sim[m]["youngs_modulus"] for m in ("stem", "leaf", "steel")],
                                                  rel=1e-6)


@pytest.mark.parametrize("e", [0.2, 0.5, 0.8])
def test_the_restitution_written_for_liggghts_gives_warpdems_rebound(e):
    """warpdem's restitution_exact damping rebounds a binary Hertz collision at exactly e; the
    fragment's e' put through LIGGGHTS' beta(e') = ln e' / sqrt(ln^2 e' + pi^2) must give the same
    dashpot. Checked on the scaled contact ODE X'' = -X^1.5 - gamma X^0.25 X' (gamma = sqrt(5)
    |beta|, the force clamped at zero: the spheres part when it reaches zero), float64, to 1e-5."""
    from scipy.integrate import solve_ivp

    from warpdem.calibrate.report import liggghts_restitution

    e_l = liggghts_restitution(e, "restitution_exact")
    assert liggghts_restitution(e, "edem") == e and e_l < e   # LIGGGHTS' formula alone rebounds higher
    beta = math.log(e_l) / math.sqrt(math.log(e_l) ** 2 + math.pi ** 2)
    gamma = math.sqrt(5.0) * abs(beta)

    def rhs(t, y):
        x = max(y[0], 0.0)
        return [y[1], -x ** 1.5 - gamma * x ** 0.25 * y[1]]

    def parted(t, y):   # the compressive force reaches zero on the way out
        x = max(y[0], 0.0)
        return x ** 1.5 + gamma * x ** 0.25 * y[1] if y[1] < 0 else 1.0
    parted.terminal, parted.direction = True, -1
    sol = solve_ivp(rhs, (0.0, 50.0), [0.0, 1.0], events=parted, rtol=1e-11, atol=1e-13, method="DOP853")
    assert sol.t_events[0].size == 1
    assert -sol.y_events[0][0][1] == pytest.approx(e, abs=1e-5)


def test_a_factor_on_a_material_or_pair_the_experiment_never_brings_into_contact_is_refused():
    cfg = app_config(scale="paper", cap=None)
    cfg["shapes"] = {"sphere": {"kind": "sphere", "material": "stem"}, "broken_leaf": {"kind": "leaf", "material": "leaf"}}
    cfg["experiment"] = {"_target_": "warpdem.experiments.cylinder_lift.CylinderLift", "particles": ["sphere"],
                         "wall_material": "steel"}
    x4 = {"name": "x4", "path": "interaction.stem_leaf.static_friction", "low": 0.2, "high": 0.8}
    x5 = {"name": "x5", "path": "interaction.stem_steel.static_friction", "low": 0.3, "high": 0.8}
    ss = {"name": "ss", "path": "interaction.steel_steel.static_friction", "low": 0.2, "high": 0.4}
    check_factors(space(X3, x5), [], cfg, CONF)                       # stem-stem and stem-wall act
    for f, why in ((x4, "no stem-leaf contact happens"), (X2, "no body is made of leaf"),
                   (ss, "no steel-steel contact happens (walls never touch walls)")):
        with pytest.raises(ConfigError) as e:
            check_factors(space(X3, f), [], cfg, CONF)
        msg = str(e.value)
        assert msg.startswith(f"factor {f['name']} ({f['path']}) cannot act: {why}: in CylinderLift the particles "
                              "are of ['stem'] and the walls of ['steel']"), msg
        assert f"app.omit_factors=[{f['name']}]" in msg
    _, notes = check_factors(space(X3, x4), ["x4"], cfg, CONF)
    assert notes == ["factor x4 (interaction.stem_leaf.static_friction) is not screened (app.omit_factors): "
                     "no stem-leaf contact happens; the runs keep the app config's value, 0.5"]
    cfg["experiment"]["particles"] = ["sphere", "broken_leaf"]
    check_factors(space(X3, x4, X2), [], cfg, CONF)                   # with leaves in the pile they act


def test_the_chains_last_lines_name_the_report_the_card_its_model_and_the_view_command(tmp_path):
    from types import SimpleNamespace

    from warpdem.calibrate.report import closing_lines

    job = tmp_path / "04_verification" / "point_000"
    job.mkdir(parents=True)
    (job / "results.h5").write_bytes(b"")
    res = {"stages": {"verification": SimpleNamespace(rows=[{"job_dir": str(job)}])},
           "simulated_model": describe_model(app_config())}
    paths = {k: tmp_path / n for k, n in (("report", "report.md"), ("card", "material_card.yaml"),
                                          ("liggghts", "liggghts_materials.in"))}
    lines = closing_lines(res, paths)
    assert lines[0].startswith(f"[calibrate] report: {tmp_path / 'report.md'} ")
    assert lines[1] == (f"[calibrate] material card: {tmp_path / 'material_card.yaml'}; LIGGGHTS input fragment: "
                        f"{tmp_path / 'liggghts_materials.in'} (scale ci; leaf, stem shear moduli simulated at "
                        "the 2e+06 Pa cap)")
    assert lines[-1] == f"[calibrate] view the verification run: warpdem view {job / 'results.h5'}"
