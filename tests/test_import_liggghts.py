"""`warpdem import liggghts`: the card's LIGGGHTS fragment reads back as the card's own material
and interaction values (the exporter's conversions undone), the written configs compose and pass
`warpdem run --check`, a hand-written input with variables and continuation lines is read, and
a malformed file is one error line naming the line."""

from __future__ import annotations

import copy

import pytest
import yaml
from omegaconf import OmegaConf

from warpdem.calibrate.model import describe_model
from warpdem.calibrate.report import liggghts_fragment, liggghts_restitution
from warpdem.cli import main as warpdem_main
from warpdem.config import InteractionTable, MaterialSet
from warpdem.io.liggghts_input import read_input, to_warpdem, warpdem_restitution
from warpdem.paths import conf_dir

CONF = conf_dir()
DENSITIES = "998.91,885.36,7850"


def conf_config(damping: str, contact: str = "hertz_mindlin_rolling_a") -> dict:
    """table8 materials, study_optimum pairs and a shipped contact, read from conf/ (paper scale: no cap)."""
    # read as Hydra reads them (OmegaConf: `6.0e6` is a float, as PyYAML's YAML 1.1 would not have it)
    load = lambda group, name: OmegaConf.to_container(OmegaConf.load(CONF / group / f"{name}.yaml"))  # noqa: E731
    c = load("contact", contact)
    c["damping"] = damping
    return {"material": load("material", "table8"), "interaction": load("interaction", "study_optimum"),
            "contact": c, "scale": {"_target_": "warpdem.config.Scale", "name": "paper", "stiffness_cap": None}}


def card(cfg: dict) -> dict:
    cfg = copy.deepcopy(cfg)
    return {"calibration": {"target": 40.0, "response": "angle_of_repose", "app": "cylinder_lift",
                            "calibrated": {}, "provenance": {}},
            "model": describe_model(cfg), "material": cfg["material"], "interaction": cfg["interaction"]}


def import_files(capsys, infile, out, *extra) -> tuple[int, str, str]:
    code = warpdem_main(["import", "liggghts", str(infile), "--out", str(out), *extra])
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def loaded(out, name="imported"):
    return {s: yaml.safe_load((out / s / f"{name}.yaml").read_text()) for s in ("material", "interaction", "contact")}


def assert_same_values(cfg: dict, got: dict, rel: float):
    """Material and pair values as the engine's classes hold them (G, E, nu, density; e, mu, mu_r, k)."""
    plain = lambda d: {k: v for k, v in d.items() if k != "_target_"}  # noqa: E731
    want_m, got_m = MaterialSet(**plain(cfg["material"])).materials, MaterialSet(**plain(got["material"])).materials
    assert list(want_m) == list(got_m)
    for k, m in want_m.items():
        for f in ("density", "shear_modulus", "youngs_modulus", "poisson_ratio"):
            assert getattr(got_m[k], f) == pytest.approx(getattr(m, f), rel=rel), (k, f)
    want_p = InteractionTable(**plain(cfg["interaction"])).pairs
    got_p = InteractionTable(**plain(got["interaction"])).pairs
    assert set(want_p) == set(got_p)
    for k, p in want_p.items():
        for f in ("restitution", "static_friction", "rolling_friction", "cohesion_energy_density"):
            assert getattr(got_p[k], f) == pytest.approx(getattr(p, f), rel=rel, abs=0.0), (k, f)


@pytest.mark.parametrize("damping", ["edem", "restitution_exact"])
def test_card_to_fragment_to_import_gives_the_cards_values(tmp_path, capsys, damping):
    cfg = conf_config(damping)
    frag = tmp_path / "liggghts_materials.in"
    frag.write_text(liggghts_fragment(card(cfg)))
    code, out, err = import_files(capsys, frag, tmp_path / "cfg", "--density", DENSITIES)
    assert code == 0 and err == "", err
    got = loaded(tmp_path / "cfg")
    assert_same_values(cfg, got, rel=1e-12)
    assert got["contact"]["damping"] == damping
    assert {p: got["contact"][p]["_target_"] for p in ("normal", "tangential", "rolling", "cohesion")} == {
        p: cfg["contact"][p]["_target_"] for p in ("normal", "tangential", "rolling", "cohesion")}
    assert "1=stem, 2=leaf, 3=steel" in out and "halved" in out
    assert f"run with: warpdem run --config-dir {(tmp_path / 'cfg').resolve()} material=imported " \
           "interaction=imported contact=imported" in out


def test_restitution_inversion_without_the_fragments_comment(tmp_path):
    """Without the `Configured e` comment the e' of the table is inverted through the contact ODE:
    the card's e comes back to the 6 digits the fragment prints (the inversion itself is exact
    to the ODE tolerance: checked on an unrounded e')."""
    cfg = conf_config("restitution_exact")
    text = "\n".join(ln for ln in liggghts_fragment(card(cfg)).splitlines() if "Configured e" not in ln)
    (tmp_path / "f.in").write_text(text)
    res = to_warpdem(read_input(tmp_path / "f.in"), densities=[998.91, 885.36, 7850])
    for key, pair in cfg["interaction"].items():
        if isinstance(pair, dict):
            assert res["interaction"][key]["restitution"] == pytest.approx(pair["restitution"], rel=2e-5), key
            assert res["interaction"][key]["restitution"] != pair["restitution"]   # not taken from anywhere else
    for e in (0.2, 0.5, 0.8):
        assert warpdem_restitution(liggghts_restitution(e, "restitution_exact")) == pytest.approx(e, rel=1e-8)


def test_the_imported_configs_compose_and_pass_run_check(tmp_path, capsys):
    cfg = conf_config("restitution_exact", "hertz_mindlin_rolling_a_sjkr")
    cfg["interaction"]["stem_leaf"]["cohesion_energy_density"] = 1.5e4
    frag = tmp_path / "m.in"
    frag.write_text(liggghts_fragment(card(cfg)))
    out = tmp_path / "cfg"
    assert import_files(capsys, frag, out, "--density", DENSITIES)[0] == 0
    assert loaded(out)["interaction"]["stem_leaf"]["cohesion_energy_density"] == 1.5e4
    argv = ["run", "--check", "--config-dir", str(out), "material=imported", "interaction=imported", "contact=imported"]
    assert warpdem_main(argv) == 0
    assert "ok: the run config is valid" in capsys.readouterr().out
    # --check reads the imported files themselves: a broken one is refused
    bad = (out / "material" / "imported.yaml").read_text().replace("density: 885.36", "density: -1.0")
    (out / "material" / "imported.yaml").write_text(bad)
    assert warpdem_main(argv) == 2
    assert "material.leaf.density" in capsys.readouterr().err
    # an existing import is not replaced without --force
    code, _, err = import_files(capsys, frag, out, "--density", DENSITIES)
    assert code == 2 and "--force" in err


HAND_WRITTEN = """\
# a hand-written LIGGGHTS script
atom_style granular
units si
variable E1 equal 5e6     # particles
variable nu equal 0.3
variable mu equal 0.5
region reg block -1 1 -1 1 0 1 units box
create_box 2 reg
fix m1 all property/global youngsModulus peratomtype ${E1} 2e11
fix m2 all property/global poissonsRatio peratomtype ${nu} &
    0.28
fix m3 all property/global coefficientRestitution peratomtypepair 2 &
    0.6 0.7 &
    0.7 0.8
fix m4 all property/global coefficientFriction peratomtypepair 2 ${mu} 0.4 0.4 0.2
fix m5 all property/global coefficientRollingFriction peratomtypepair 2 0.1 0.05 0.05 0.0
fix m6 all property/global characteristicVelocity scalar 2.0
fix pts all particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius constant 0.002
set type 2 density 7800
pair_style gran model hertz tangential history rolling_friction cdt limitForce off
pair_coeff * *
fix floor all wall/gran model hertz tangential history rolling_friction cdt primitive type 2 zplane 0.0
timestep 1e-5
run 1000
variable t equal step*dt   # an expression: not read, and no error while nothing read uses it
print "at ${t} s: done # not a comment"
"""


def test_a_hand_written_input_with_variables_and_continuation(tmp_path, capsys):
    (tmp_path / "in.pile").write_text(HAND_WRITTEN)
    code, out, err = import_files(capsys, tmp_path / "in.pile", tmp_path / "cfg", "--types", "grain,steel")
    assert code == 0, err
    got = loaded(tmp_path / "cfg")
    grain, steel = got["material"]["grain"], got["material"]["steel"]
    assert grain["density"] == 2500.0 and steel["density"] == 7800.0
    assert grain["shear_modulus"] == pytest.approx(5e6 / 2.6, rel=1e-12)
    assert steel["shear_modulus"] == pytest.approx(2e11 / 2.56, rel=1e-12) and steel["poisson_ratio"] == 0.28
    inter = got["interaction"]
    assert inter["grain_grain"] == {"restitution": 0.6, "static_friction": 0.5, "rolling_friction": 0.05}
    assert inter["grain_steel"] == {"restitution": 0.7, "static_friction": 0.4, "rolling_friction": 0.05}
    assert inter["steel_steel"]["restitution"] == 0.8
    assert got["contact"]["damping"] == "edem"   # LIGGGHTS' formula: e kept
    assert got["contact"]["rolling"]["_target_"].endswith("RollingTypeA")
    assert "damping edem assumed" in out and "wall types from the types of its fix wall/gran" in out
    assert "limitForce off" in out and "characteristicVelocity" in out
    assert "other command(s) skipped" in out and "run x1" in out and "print x1" in out
    # default names; restitution_exact asked for converts each e
    code, out, _ = import_files(capsys, tmp_path / "in.pile", tmp_path / "cfg2", "--damping", "restitution_exact")
    got = loaded(tmp_path / "cfg2")
    assert set(got["material"]) == {"_target_", "name", "type1", "type2"}
    e = got["interaction"]["type1_type1"]["restitution"]
    assert e == pytest.approx(warpdem_restitution(0.6), rel=1e-15)
    assert e > 0.6   # LIGGGHTS' beta formula at e = 0.6 rebounds higher (about 0.632)
    # the exporter's conversion (through exact_beta's root finding) takes it back to LIGGGHTS' 0.6
    assert liggghts_restitution(e, "restitution_exact") == pytest.approx(0.6, rel=1e-7)


@pytest.mark.parametrize("edit,line,message", [
    (("0.4 0.4 0.2", "0.4 0.4"), 15, "coefficientFriction peratomtypepair 2 needs 4 values, got 3"),
    (("0.1 0.05 0.05 0.0", "0.1 0.05 abc 0.0"), 16, "coefficientRollingFriction value = 'abc' is not a number"),
    (("rolling_friction cdt limitForce", "rolling_friction epsd3 limitForce"), 20,
     "pair_style gran rolling_friction epsd3: no warpdem counterpart; allowed: off, cdt, epsd, epsd2"),
    (("model hertz tangential history rolling_friction cdt limitForce off",
      "model hooke tangential history"), 20, "pair_style gran model hooke: no warpdem counterpart"),
    (("${mu} 0.4", "${mux} 0.4"), 15, "${mux} is not defined"),
    (("variable mu equal 0.5", "variable mu equal 2*v_a"), 15, "only `variable NAME equal NUMBER` is read"),
    (("0.6 0.7 &", "0.6 0.9 &"), 12, "the table is not symmetric: types 1-2 = 0.9, 2-1 = 0.7"),
    (("create_box 2", "create_box 3"), 8, "create_box 3 atom types, but the property tables give 2"),
])
def test_a_bad_file_is_one_error_line_with_its_line_number(tmp_path, capsys, edit, line, message):
    assert edit[0] in HAND_WRITTEN
    f = tmp_path / "in.bad"
    f.write_text(HAND_WRITTEN.replace(edit[0], edit[1], 1))
    code, out, err = import_files(capsys, f, tmp_path / "cfg")
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"error: {f.resolve()}, line {line}: ") and message in err, err
    assert not (tmp_path / "cfg").exists()


def test_a_binary_file_and_bad_options_are_one_error_line(tmp_path, capsys):
    f = tmp_path / "in.bin"
    f.write_bytes(b"units si\natom_style granular\n\x00\x01\x02ELF")
    code, _, err = import_files(capsys, f, tmp_path / "cfg")
    assert code == 2 and err.count("\n") == 1
    assert err.startswith(f"error: {f.resolve()}, line 3: not a text file (byte 0x00")
    (tmp_path / "in.pile").write_text(HAND_WRITTEN)
    for extra, msg in ((["--types", "a,b,c"], "3 names for 2 atom types"), (["--types", "a,name"], "'name' is not a material name"),
                       (["--density", "1,x"], "'x' is not a number")):
        code, _, err = import_files(capsys, tmp_path / "in.pile", tmp_path / "cfg", *extra)
        assert code == 2 and msg in err and err.count("\n") == 1, err
    # a fragment without densities says how to give them
    (tmp_path / "f.in").write_text(liggghts_fragment(card(conf_config("edem"))))
    code, _, err = import_files(capsys, tmp_path / "f.in", tmp_path / "cfg")
    assert code == 2 and "no density for atom type(s) 1=stem, 2=leaf, 3=steel" in err and "--density" in err


def test_help_lists_import():
    import io
    from contextlib import redirect_stdout

    buf = io.StringIO()
    with redirect_stdout(buf):
        assert warpdem_main(["--help"]) == 0
    assert "  import     a LIGGGHTS input's materials and contact model as warpdem configs" in buf.getvalue()


def test_a_run_with_the_imported_configs_equals_the_run_with_the_originals(tmp_path, capsys):
    """incline_sliding at scale=ci: the observables of material=table8 interaction=study_optimum
    contact=hertz_mindlin_rolling_a and of the same three read back from their LIGGGHTS fragment
    are identical (the imported values are the same floats)."""
    import json

    frag = tmp_path / "m.in"
    frag.write_text(liggghts_fragment(card(conf_config("restitution_exact"))))
    cfg = tmp_path / "cfg"
    assert import_files(capsys, frag, cfg, "--density", DENSITIES)[0] == 0
    common = ["experiment=incline_sliding", "scale=ci", "--json"]
    runs = {}
    for label, extra in (("conf", ["material=table8", "interaction=study_optimum", "contact=hertz_mindlin_rolling_a"]),
                         ("imported", ["--config-dir", str(cfg), "material=imported", "interaction=imported",
                                       "contact=imported"])):
        assert warpdem_main(["run", "--out", str(tmp_path / label), *common, *extra]) == 0
        runs[label] = json.loads((tmp_path / label / "result.json").read_text())
    capsys.readouterr()
    assert runs["conf"]["observables"] == runs["imported"]["observables"]
    assert runs["imported"]["observables"]["friction_input"] == 0.53   # study_optimum's stem-steel mu


def test_a_capped_fragment_imports_the_simulated_moduli_and_says_so(tmp_path, capsys):
    """At scale=ci the fragment carries the capped moduli (what LIGGGHTS would simulate); the
    import keeps them and names the cap; --json reports the same files and notes."""
    import json

    cfg = conf_config("edem")
    cfg["scale"] = {"_target_": "warpdem.config.Scale", "name": "ci", "stiffness_cap": 2.0e6}
    frag = tmp_path / "m.in"
    frag.write_text(liggghts_fragment(card(cfg)))
    code, out, _ = import_files(capsys, frag, tmp_path / "cfg", "--density", DENSITIES, "--json")
    assert code == 0
    doc = json.loads(out)
    assert doc["types"] == ["stem", "leaf", "steel"] and doc["walls"] == ["steel"]
    assert any("capped at 2e+06 Pa" in n and "scale=ci" in n for n in doc["notes"])
    mats = loaded(tmp_path / "cfg")["material"]
    assert mats["stem"]["shear_modulus"] == mats["leaf"]["shear_modulus"] == 2.0e6
    assert mats["steel"]["shear_modulus"] == 7.0e10          # the walls are never capped
    assert doc["files"]["material"] == str(tmp_path / "cfg" / "material" / "imported.yaml")


@pytest.mark.liggghts
def test_liggghts_reads_the_hand_written_tables_as_the_importer_does(tmp_path, capsys):
    """LIGGGHTS runs the hand-written input (continuations, variables, an expression variable in a
    print) and prints back every table value it stored; the importer read the same numbers."""
    import shutil
    import subprocess

    exe = shutil.which("liggghts") or shutil.which("lmp_auto")
    if exe is None:
        pytest.skip("liggghts binary not found (apt-get install liggghts, or run tools/install_test_deps.sh)")
    script = HAND_WRITTEN.replace("units si\n", "units si\nboundary f f f\nnewton off\ncommunicate single vel yes\n"
                                  "hard_particles yes\n")
    script = script.replace("set type 2", "create_atoms 1 single 0.0 0.0 0.5 units box\n"
                            "create_atoms 2 single 0.5 0.0 0.5 units box\n"
                            "set group all diameter 0.004 density 2500\nneighbor 0.002 bin\nset type 2")
    props = {"m1": ("youngsModulus", 2), "m2": ("poissonsRatio", 2), "m3": ("coefficientRestitution", 4),
             "m4": ("coefficientFriction", 4), "m5": ("coefficientRollingFriction", 4)}
    echo = []
    for fid, (prop, count) in props.items():
        refs = [f"f_{fid}[{i}]" for i in (1, 2)] if count == 2 else [f"f_{fid}[{i}][{j}]" for i in (1, 2) for j in (1, 2)]
        for k, ref in enumerate(refs):
            echo += [f"variable rt{fid}_{k} equal {ref}", f'print "RT {prop} {k} ${{rt{fid}_{k}}}"']
    (tmp_path / "in.pile").write_text(script.replace("run 1000\n", "run 10\n") + "\n".join(echo) + "\n")
    r = subprocess.run([exe, "-in", "in.pile", "-echo", "none", "-log", "log.pile"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=120)
    log = r.stdout + r.stderr
    assert r.returncode == 0 and "ERROR" not in log, log[-3000:]
    read = {}
    for line in log.splitlines():
        if line.startswith("RT "):
            _, prop, _, v = line.split()
            read.setdefault(prop, []).append(float(v))
    parsed = read_input(tmp_path / "in.pile")
    assert set(read) == {p for p, _ in props.values()}
    for prop, vals in read.items():
        assert parsed.properties[prop].values == pytest.approx(vals, rel=1e-12), prop
    assert parsed.wall_types == {2} and parsed.densities[1][0] == 2500.0 and parsed.densities[2][0] == 7800.0
