"""Data files are data: measurement conditions, cases files, CSV tables, YAML records and cache
entries are checked before use and never become code or paths outside the output folder; every
file warpdem writes is written atomically with the umask's mode; the viewer warns when it is
reachable from other machines."""

import io
import json
import logging
import os
import stat
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml

from warpdem.cli import main as warpdem
from warpdem.errors import ConfigError

ROOT = Path(__file__).resolve().parent.parent


# a cases file for the closed-form toy simulator (as tests/test_gap_pipeline.py's): runs in seconds
CASES = {
    "format": "warpdem-gap-cases", "version": 1, "simulator": {"kind": "toy", "noise": 0.0},
    "parameters": [{"name": "e", "step": 0.02, "low": 0.05, "high": 0.95}],
    "effects": [{"name": "velocity_restitution", "typical": 0.02, "low": 0.0, "high": 0.5}],
    "seeds": [1], "gn_steps": 1, "profile_points": 0,
    "design": [{"experiment": "inclined_plate", "condition": {"drop_height": h}, "observables": ["restitution"],
                "cv_percent": 3.0, "n_repeats": 25} for h in (0.05, 0.2, 0.4)],
    "cases": [{"name": "null_a", "effect": "none", "seed": 3}]}


def _record(condition, experiment="inclined_plate", observable="restitution", value=0.4):
    return {"id": "r1", "experiment": experiment, "observable": observable, "value": value,
            "cv_percent": 5.0, "n_repeats": 3, "source": "lab", "condition": condition}


def _measurements(path: Path, *records) -> Path:
    path.write_text(yaml.safe_dump({"format": "warpdem-measurements", "version": 1, "records": list(records)}))
    return path


def _no_traceback(err: str):
    assert "Traceback" not in err


# ---------------------------------------------------------------- 1. conditions are data

INJECTIONS = [
    # YAML mapping: Hydra would have parsed the pasted override as a dict with a _target_
    pytest.param({"_target_": "os.system", "command": "touch {marker}"}, id="mapping"),
    # the same as text: exactly what was pasted into `experiment.partner=...` before
    pytest.param("{{_target_: os.system, command: 'touch {marker}'}}", id="dict-text"),
    pytest.param("${{oc.env:HOME}}", id="interpolation"),
    pytest.param("steel,experiment.drop_height=9", id="second-override"),
    pytest.param("[{{_target_: os.makedirs, name: {marker}}}]", id="list-text"),
]


def _fill(value, marker):
    if isinstance(value, dict):
        return {k: _fill(v, marker) for k, v in value.items()}
    return value.format(marker=marker)


@pytest.mark.parametrize("payload", INJECTIONS)
def test_an_injected_condition_is_refused_and_nothing_runs(tmp_path, capsys, payload):
    marker = tmp_path / "PWNED"
    meas = _measurements(tmp_path / "m.yaml", _record({"partner": _fill(payload, marker)}))
    out = tmp_path / "out"
    assert warpdem(["gap", "diagnose", "--measurements", str(meas), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    _no_traceback(err)
    assert "records[0] (id 'r1').condition.partner" in err and "plain name" in err
    assert not marker.exists() and not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.yaml"]


def test_an_injected_override_in_a_base_file_is_refused_before_anything_runs(tmp_path, capsys):
    marker = tmp_path / "PWNED"
    base = yaml.safe_load((ROOT / "warpdem" / "data" / "gap_cases_ci.yaml").read_text())
    base.pop("cases", None)
    base["simulator"]["overrides"] = [f"+experiment.hook={{_target_: os.system, command: 'touch {marker}'}}"]
    (tmp_path / "base.yaml").write_text(yaml.safe_dump(base))
    meas = _measurements(tmp_path / "m.yaml", _record({"partner": "steel", "drop_height": 0.2}))
    assert warpdem(["gap", "diagnose", "--measurements", str(meas), "--base", str(tmp_path / "base.yaml"),
                    "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    _no_traceback(err)
    assert "simulator.overrides[0]" in err
    assert not marker.exists() and not (tmp_path / "out").exists()


def test_a_condition_outside_its_schema_names_key_value_and_range(tmp_path):
    from warpdem.measure.records import load_records

    cases = [({"lift_speed": -1.0}, "cylinder_lift", "angle_of_repose", "condition.lift_speed = -1.0",
              "(0.0, 5.0] m/s"),
             ({"lift_speed": float("inf")}, "cylinder_lift", "angle_of_repose", "condition.lift_speed", "finite"),
             ({"lift_speed": True}, "cylinder_lift", "angle_of_repose", "condition.lift_speed = True",
              "finite number"),
             ({"colour": "red"}, "inclined_plate", "restitution", "'colour' is not a condition",
              "allowed: ['body', 'drop_height'"),
             ({"body": "root"}, "inclined_plate", "restitution", "condition.body = 'root'", "['stem', 'leaf']"),
             ({"partner": "null"}, "inclined_plate", "restitution", "condition.partner = 'null'", "plain name")]
    for cond, exp, obs, field, allowed in cases:
        path = _measurements(tmp_path / "m.yaml", _record(cond, exp, obs, value=0.4 if obs == "restitution" else 35.0))
        with pytest.raises(ConfigError) as info:
            load_records(path)
        assert field in str(info.value) and allowed in str(info.value), (cond, str(info.value))


def test_checked_conditions_become_overrides_of_checked_values_only():
    from warpdem.gap.simulator import HydraSimulator

    sim = HydraSimulator(scale="ci")
    assert sim.condition_overrides("inclined_plate", {"partner": "leaf", "drop_height": 0.3, "body": "stem",
                                                      "plate_angle": 45}) == [
        "experiment.particle=long_stem", "experiment.drop_height=0.3", "experiment.partner=leaf",
        "experiment.plate_angle=45.0"]
    assert sim.condition_overrides("cylinder_lift", {"lift_speed": "1e-2", "base": "steel"}) == [
        "experiment.lift_speed=0.01"]
    # a pile of one body: the sample's particle list (after the cases file's, so it wins)
    assert sim.condition_overrides("cylinder_lift", {"body": "leaf", "particle_count": 60}) == [
        "++scale.cylinder_lift.sample_mass=null", "experiment.particles=[broken_leaf]",
        "++scale.cylinder_lift.particle_count=60"]
    # the simulator itself refuses what the record reader refuses (a caller that skips it)
    for cond in ({"partner": {"_target_": "os.system"}}, {"partner": "a=b"}, {"partner": "x y"},
                 {"partner": "${oc.env:HOME}"}):
        with pytest.raises(ConfigError, match="condition.partner"):
            sim.condition_overrides("inclined_plate", cond)
    # a lab-only condition the simulator cannot set names what to give instead
    with pytest.raises(ConfigError, match="condition.h0 .* cannot be simulated.*give drop_height instead"):
        sim.condition_overrides("inclined_plate", {"h0": 0.2})


@pytest.mark.parametrize("text", [
    "experiment.partner={_target_: os.system}", "experiment.partner=${oc.env:HOME}",
    "experiment.partner='steel'", "hydra.run.dir=/tmp/x", "+experiment._target_=os.system",
    "experiment.partner=os.system(1)", "experiment.depths=[[1]]", "experiment.x=nan"])
def test_an_override_from_a_file_outside_the_grammar_is_refused(text):
    from warpdem.safeconfig import canonical_override

    with pytest.raises(ConfigError, match=r"simulator\.overrides\[0\]"):
        canonical_override("simulator.overrides[0]", text)


def test_an_override_in_the_grammar_is_rewritten_from_its_parsed_values():
    from warpdem.safeconfig import canonical_override

    assert canonical_override("o", "experiment.depths=[0.1, 0.2]") == "experiment.depths=[0.1,0.2]"
    assert canonical_override("o", "+effect@effects.cohesion=cohesion") == "+effect@effects.cohesion=cohesion"
    assert canonical_override("o", "scale.cylinder_lift.n_particles=300") == "scale.cylinder_lift.n_particles=300"
    assert canonical_override("o", "experiment.retire_finished=true") == "experiment.retire_finished=true"


def test_a_composed_config_may_build_only_warpdems_classes():
    from hydra import compose, initialize_config_dir

    from warpdem.app import CONF_DIR
    from warpdem.safeconfig import build_experiment, check_targets

    with initialize_config_dir(CONF_DIR, version_base="1.3"):
        good = compose("config", overrides=["experiment=inclined_plate", "scale=ci"])
        bad = compose("config", overrides=["experiment=inclined_plate", "scale=ci",
                                           "+experiment.hook={_target_: os.system, command: 'true'}"])
    check_targets(good)
    with pytest.raises(ConfigError, match=r"experiment\.hook\._target_ = 'os\.system'"):
        check_targets(bad)
    exp = build_experiment(good.experiment)
    assert type(exp).__name__ == "InclinedPlate"
    with pytest.raises(ConfigError, match="experiment._target_ = 'os.system'"):
        build_experiment({"_target_": "os.system", "command": "true"})


# ---------------------------------------------------------------- 2. names that become paths

@pytest.mark.parametrize("name", ["../../X", "{tmp}/abs", "a/b", "a\\b", "..", ".hidden", "a\x00b", "", "x" * 129,
                                  "a b"])
def test_unsafe_case_names_are_refused(tmp_path, capsys, name):
    name = name.replace("{tmp}", str(tmp_path))   # an absolute path inside what the test can see
    cases = dict(CASES, cases=[{"name": "ok", "effect": "none", "seed": 1},
                               {"name": name, "effect": "none", "seed": 2}])
    path = tmp_path / "sub" / "cases.yaml"
    path.parent.mkdir()
    path.write_text(yaml.safe_dump(cases))
    out = tmp_path / "sub" / "out"
    assert warpdem(["gap", "validate", "--cases", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    _no_traceback(err)
    assert "cases[1].name" in err and "cannot be used as a file or folder name" in err
    # refused while reading the file: no case ran, nothing written anywhere
    assert not out.exists() and sorted(p.name for p in tmp_path.rglob("*")) == ["cases.yaml", "sub"]


def test_the_same_cases_file_with_safe_names_runs_and_writes_only_inside_out(tmp_path):
    """The control for the refusals above: with safe names the study runs, in --out only."""
    path = tmp_path / "sub" / "cases.yaml"
    path.parent.mkdir()
    path.write_text(yaml.safe_dump(dict(CASES, cases=[{"name": "ok", "effect": "none", "seed": 1},
                                                      {"name": "ok-2.b", "effect": "none", "seed": 2}])))
    out = tmp_path / "sub" / "out"
    assert warpdem(["gap", "validate", "--cases", str(path), "--out", str(out)]) == 0
    assert {p.name for p in out.iterdir()} >= {"ok", "ok-2.b", "validation.json"}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sub"]
    assert sorted(p.name for p in (tmp_path / "sub").iterdir()) == ["cases.yaml", "out"]


def test_safe_case_names_stay_inside_the_output_folder(tmp_path):
    from warpdem.fileio import check_path_name, path_inside

    for ok in ("vr", "null_1", "case-2.b", "A9"):
        assert check_path_name("n", ok) == ok
        assert path_inside(tmp_path, ok) == tmp_path / ok
    # a symlink planted in the output folder that leads out of it is refused too
    (tmp_path / "out").mkdir()
    (tmp_path / "elsewhere").mkdir()
    (tmp_path / "out" / "link").symlink_to(tmp_path / "elsewhere")
    with pytest.raises(ConfigError, match="outside the output folder"):
        path_inside(tmp_path / "out", "link", field="cases[0].name")


def test_record_ids_are_safe_names(tmp_path):
    from warpdem.measure.records import load_records

    rec = _record({"partner": "steel"})
    rec["id"] = "../evil"
    with pytest.raises(ConfigError, match=r"records\[0\].*\.id = '\.\./evil' cannot be used"):
        load_records(_measurements(tmp_path / "m.yaml", rec))


# ---------------------------------------------------------------- 3. CSV and YAML input files

DOE = "# coded 2^2 table\nx1,x2,y\n-1,-1,1.0\n1,-1,2.0\n-1,1,3.0\n1,1,4.5\n"


def _doe(tmp_path, text: str | bytes, capsys):
    path = tmp_path / "t.csv"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    rc = warpdem(["doe", "analyze", str(path), "--design", "box-behnken", "--response", "y"])
    err = capsys.readouterr().err
    _no_traceback(err)
    return rc, err, str(path)


@pytest.mark.parametrize("text, where", [
    # a repeated factor column was silently dropped by DictReader (a wrong ANOVA)
    ("x1,x2,x1,y\n-1,-1,1,1\n", "line 1: header column 3 'x1' repeats column 1"),
    ("# comment\n\nx1,x2,y\n-1,-1,1,2\n", "line 4: 4 cells, the header has 3; extra cell(s) ['2']"),
    ("x1,x2,y\n-1,-1,1\n1,-1\n", "line 3: 2 cells, the header has 3; column 'y' is missing"),
    ("x1,,y\n-1,-1,1\n", "line 1: header column 2 has no name"),
    (b"x1,x2,y\n-1,-1,1\n\x89PNG\x00\x01", "line 3: not a text file (byte 0x89 at offset 16)"),
    (b"x1,x2,y\n-1,\x00,1\n", "line 2: not a text file (byte 0x00 at offset 11)"),
    ("# c\nx1,x2,y\n-1,-1,1\n1,-1,abc\n", "line 4, column 'y', row 2 = 'abc' is not a number"),
    ("x1,x2,y\n-1,-1,nan\n", "line 2, column 'y', row 1 = 'nan' is not a finite number"),
    ('x1,x2,y\n-1,-1,"1\n', "line 2: not valid CSV"),
    ("", "has no header row"),
    ("x1,x2,y\n", "the table has a header but no rows"),
])
def test_a_bad_doe_table_names_file_line_and_column(tmp_path, capsys, text, where):
    rc, err, path = _doe(tmp_path, text, capsys)
    assert rc == 2 and path in err and where in err, err


def test_a_good_doe_table_with_bom_comments_and_crlf_reads(tmp_path, capsys):
    text = "\ufeff" + DOE.replace("\n", "\r\n")
    path = tmp_path / "t.csv"
    path.write_text(text, newline="")
    from warpdem.doe.table import read_csv_rows

    rows = read_csv_rows(path)
    assert [r.line for r in rows] == [3, 4, 5, 6] and rows[3] == {"x1": "1", "x2": "1", "y": "4.5"}
    assert warpdem(["doe", "analyze", str(path), "--design", "plackett-burman", "--response", "y",
                    "--json"]) == 0
    assert "x1" in capsys.readouterr().out


def test_lab_errors_count_comment_lines(tmp_path, capsys):
    path = tmp_path / "f.csv"
    path.write_text("# lab notes\n# operator A\nbody,partner,angle_deg\nstem,steel,24.5\n\nstem,steel,x\n")
    assert warpdem(["lab", "friction", str(path)]) == 2
    err = capsys.readouterr().err
    _no_traceback(err)
    assert f"{path}: line 6, column 'angle_deg' = 'x' is not a number" in err


@pytest.mark.parametrize("text, where", [
    ("body,partner,Body,angle_deg\nstem,steel,leaf,20\n", "line 1: header column 3 'body' repeats column 1"),
    ("# n\nbody,partner,angle_deg\nstem,steel,20,9\n", "line 3: 4 cells, the header has 3"),
    ("body,partner,angle_deg\nstem,../x,20\n", "line 2, column 'partner' = '../x'"),
])
def test_bad_lab_tables_are_refused(tmp_path, capsys, text, where):
    path = tmp_path / "f.csv"
    path.write_text(text)
    assert warpdem(["lab", "friction", str(path)]) == 2
    err = capsys.readouterr().err
    _no_traceback(err)
    assert where in err, err


def test_lab_refuses_a_binary_file(tmp_path, capsys):
    path = tmp_path / "f.csv"
    path.write_bytes(bytes(range(256)))
    assert warpdem(["lab", "friction", str(path)]) == 2
    err = capsys.readouterr().err
    _no_traceback(err)
    assert "line 1: not a text file (byte 0x" in err


@pytest.mark.parametrize("text, where", [
    ("format: warpdem-measurements\nversion: 1\nversion: 2\nrecords: []\n",
     "key 'version' is given twice (first at line 2)"),
    ("format: warpdem-measurements\nrecords:\n  - id: a\n    id: b\n", "key 'id' is given twice"),
    ("format: warpdem-measurements\nrecords: [\n", "is not valid YAML at line 3"),
    ("!!python/object/apply:os.system ['true']\n", "is not valid YAML at line 1, column 1"),
])
def test_bad_measurement_yaml_names_file_and_line(tmp_path, text, where):
    from warpdem.measure.records import load_records

    path = tmp_path / "m.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as info:
        load_records(path)
    assert str(path) in str(info.value) and where in str(info.value), str(info.value)


def test_binary_measurements_are_refused(tmp_path):
    from warpdem.measure.records import load_records

    path = tmp_path / "m.yaml"
    path.write_bytes(b"format: x\n\xff\xfe\x00")
    with pytest.raises(ConfigError, match=r"m\.yaml, line 2: not a text file \(byte 0xff at offset 10\)"):
        load_records(path)
    path.write_bytes(b"format: x\nrecords: \xe9\n")
    with pytest.raises(ConfigError, match=r"m\.yaml, line 2: not a text file \(byte 0x[0-9a-f]{2} at offset 19\)"):
        load_records(path)


# ---------------------------------------------------------------- 4. the simulation cache

def _cached_toy(tmp_path):
    from warpdem.gap.simulator import ToySimulator

    sim = ToySimulator()
    sim.use_disk_cache(tmp_path)
    key = ("k", 1)
    sim._to_disk(key, {"a": 0.5, "p": (np.array([0.0, 1.0]), np.array([2.0, 3.0]))})
    path = sim._disk_path(key)
    return key, path, json.loads(path.read_text())


def _reload(tmp_path, key):
    from warpdem.gap.simulator import ToySimulator

    sim = ToySimulator()
    sim.use_disk_cache(tmp_path)
    return sim._from_disk(key), sim


def test_a_cache_entry_round_trips(tmp_path):
    key, _, _ = _cached_toy(tmp_path)
    ok, sim = _reload(tmp_path, key)
    assert ok and sim.cache[key]["a"] == 0.5 and sim.reused == 1


@pytest.mark.parametrize("tamper, why", [
    (lambda d: d["scalars"].update(a=0.75), "does not match its checksum"),          # edited value
    (lambda d: d.update(key="('k', 2)"), "does not match its checksum"),
    (lambda d: d.pop("_sha256"), None),   # no checksum: an older warpdem's file, replaced quietly
])
def test_a_tampered_cache_entry_is_reported_and_recomputed(tmp_path, capsys, monkeypatch, tamper, why):
    # logging as a warpdem command leaves it (no handler): an in-process Hydra app earlier in the
    # session may have bound a handler to a captured stream that is closed by now
    monkeypatch.setattr(logging.root, "handlers", [])
    key, path, doc = _cached_toy(tmp_path)
    tamper(doc)
    path.write_text(json.dumps(doc))
    ok, _ = _reload(tmp_path, key)
    assert not ok
    err = capsys.readouterr().err
    if why is None:
        assert err == ""
    else:
        assert f"warpdem: warning: ignoring cache file {str(path)!r}: its content {why}" in err


@pytest.mark.parametrize("change, why", [
    (lambda d: d.update(scalars={"a": [1, 2]}), "scalars.a = [1, 2] is not a finite number"),
    (lambda d: d.update(profiles={"p": [[0.0, 1.0], [2.0]]}), "profiles.p has 2 coordinates and 1 values"),
    (lambda d: d.update(profiles={"p": "x"}), "profiles.p must be [coordinates, values]"),
    (lambda d: d.update(scalars={"__class__": 1.0}), "observable name '__class__' is not a plain name"),
    (lambda d: d.update(key="('k', 2)"), "it holds another simulation"),
    (lambda d: d.update(extra=1), "fields ['code', 'extra', 'key', 'profiles', 'scalars']"),
])
def test_a_wrong_shaped_cache_entry_is_reported_and_recomputed(tmp_path, capsys, change, why):
    """Even with a valid checksum (the entry re-sealed), content of the wrong shape is not used."""
    from warpdem.diskcache import CHECKSUM_KEY, seal

    key, path, doc = _cached_toy(tmp_path)
    doc.pop(CHECKSUM_KEY)
    change(doc)
    path.write_text(json.dumps(seal(doc)))
    ok, _ = _reload(tmp_path, key)
    assert not ok
    assert f"ignoring cache file {str(path)!r}: {why}" in capsys.readouterr().err


def test_a_truncated_cache_entry_is_simulated_again_and_replaced(tmp_path, capsys):
    key, path, doc = _cached_toy(tmp_path)
    path.write_text(path.read_text()[:20])
    from warpdem.gap.simulator import ToySimulator

    sim = ToySimulator()
    sim.use_disk_cache(tmp_path)
    assert not sim._from_disk(key)
    assert "unreadable" in capsys.readouterr().err
    sim._to_disk(key, {"a": 0.5, "p": (np.array([0.0, 1.0]), np.array([2.0, 3.0]))})
    ok, again = _reload(tmp_path, key)
    assert ok and again.cache[key]["a"] == 0.5


# ---------------------------------------------------------------- 5. one atomic writer

def _mode(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


@pytest.mark.parametrize("umask", [0o022, 0o027, 0o077])
def test_every_writer_gives_the_umasks_mode(tmp_path, umask):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from warpdem.doe.table import write_csv_atomic
    from warpdem.experiments.base import write_json_atomic
    from warpdem.fileio import atomic_save_figure, atomic_write_bytes, atomic_write_text, default_file_mode
    from warpdem.gap.report import _write
    from warpdem.measure.records import Record, save_records

    old = os.umask(umask)
    try:
        assert default_file_mode() == 0o666 & ~umask
        written = [atomic_write_text(tmp_path / "a.txt", "x"), atomic_write_bytes(tmp_path / "b.bin", b"x"),
                   write_csv_atomic(tmp_path / "c.csv", [{"x": 1}])]
        write_json_atomic(tmp_path / "d.json", {"x": 1})
        _write(tmp_path / "e.md", "x")
        save_records(tmp_path / "f.yaml", [Record("inclined_plate", {"partner": "steel"}, "restitution", "lab",
                                                  value=0.4)], provenance={})
        fig = plt.figure()
        atomic_save_figure(fig, tmp_path / "g.png")
        plt.close(fig)
        written += [tmp_path / n for n in ("d.json", "e.md", "f.yaml", "g.png")]
        # a file that already existed with another mode gets the umask's too (a new file each time)
        (tmp_path / "h.txt").write_text("old")
        os.chmod(tmp_path / "h.txt", 0o600)
        written.append(atomic_write_text(tmp_path / "h.txt", "new"))
    finally:
        os.umask(old)
    assert {p.name: oct(_mode(p)) for p in written} == {p.name: oct(0o666 & ~umask) for p in written}
    assert (tmp_path / "h.txt").read_text() == "new"
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_a_failed_write_leaves_the_old_file_and_no_temp_file(tmp_path):
    from warpdem.fileio import atomic_open

    target = tmp_path / "r.json"
    target.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_open(target) as fh:
            fh.write("half")
            raise RuntimeError("killed")
    assert target.read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == ["r.json"]


def test_the_umask_is_read_without_changing_it():
    from warpdem.fileio import current_umask

    old = os.umask(0o027)
    try:
        assert current_umask() == 0o027 and current_umask() == 0o027
    finally:
        os.umask(old)


def test_only_fileio_makes_temp_files_and_renames_them():
    """One atomic writer: no other module of the package writes a temp file and renames it.
    The two os.replace calls elsewhere move an existing file aside (a stale checkpoint, a
    results file of an earlier run); they write nothing."""
    out = subprocess.run(["grep", "-rn", "--include=*.py", "-e", "mkstemp", "-e", "NamedTemporaryFile",
                          "-e", "os.replace", str(ROOT / "warpdem")], capture_output=True, text=True).stdout
    hits = sorted({Path(line.split(":", 1)[0]).relative_to(ROOT).as_posix() for line in out.splitlines()})
    moves_aside = {"warpdem/engine/simulation.py", "warpdem/experiments/cylinder_lift.py"}
    assert set(hits) - moves_aside == {"warpdem/fileio.py"}, hits
    for rel in moves_aside & set(hits):
        lines = [ln for ln in out.splitlines() if ln.startswith(str(ROOT / rel)) and "os.replace" in ln]
        assert len(lines) == 1 and "mkstemp" not in "".join(lines), lines


# ---------------------------------------------------------------- 6. the viewer's address

@pytest.mark.parametrize("host, warns", [
    ("127.0.0.1", False), ("localhost", False), ("::1", False), ("[::1]", False), ("127.0.1.1", False),
    ("0.0.0.0", True), ("", True), ("::", True), ("192.168.1.10", True), ("myhost.example.org", True)])
def test_the_viewer_warns_when_it_is_reachable_from_other_machines(host, warns):
    from warpdem.viewer.exposure import warn_if_exposed

    stream = io.StringIO()
    assert warn_if_exposed(host, "warpdem view", stream=stream) is warns
    text = stream.getvalue()
    assert (("no authentication" in text) and (repr(host) in text) and "--host 127.0.0.1" in text) is warns
    assert (text == "") is not warns


class _NotServed(Exception):
    pass


def _refuse_to_serve(*args, **kwargs):
    raise _NotServed  # the test stops each viewer where it would open its port


@pytest.mark.parametrize("host, warns", [("0.0.0.0", True), ("127.0.0.1", False)])
def test_both_viewers_warn_before_they_serve(tmp_path, capsys, monkeypatch, host, warns):
    viser = pytest.importorskip("viser")
    from warpdem.io.synthetic import synthetic_static, write_synthetic_run
    from warpdem.viewer.live import LiveViewer
    from warpdem.viewer.replay import ReplayViewer

    monkeypatch.setattr(viser, "ViserServer", _refuse_to_serve)
    with pytest.raises(_NotServed):
        LiveViewer(synthetic_static(3), port=0, host=host, verbose=False)
    assert ("warpdem viewer: warning: serving on host = '0.0.0.0'" in capsys.readouterr().err) is warns
    path = tmp_path / "results.h5"
    write_synthetic_run(path, n_clumps=3, n_frames=2)
    with pytest.raises(_NotServed):
        ReplayViewer(path, port=0, host=host, verbose=False)
    assert ("warpdem view: warning: serving on host = '0.0.0.0'" in capsys.readouterr().err) is warns


def test_a_bad_sweep_spec_names_file_line_and_column(tmp_path):
    from warpdem.doe.sweep import load_spec_file

    path = tmp_path / "spec.yaml"
    path.write_text("factors:\n  - name: a\n    low: 1\n    low: 2\n")
    with pytest.raises(ConfigError, match=r"spec\.yaml is not valid YAML at line 4, column 5: key 'low' is given twice"):
        load_spec_file(path)
    path.write_text("design: {type: box-behnken\n")
    with pytest.raises(ConfigError, match=r"spec\.yaml is not valid YAML at line 2"):
        load_spec_file(path)
    path.write_text("- a\n- b\n")
    with pytest.raises(ConfigError, match="must hold a mapping, got list"):
        load_spec_file(path)


SWEEP_FACTORS = [{"name": "a", "path": "interaction.stem_steel.restitution", "low": 0.2, "high": 0.6}]


@pytest.mark.parametrize("extra, field", [
    ({"fixed": {"+experiment.hook": "{_target_: os.system, command: 'true'}"}}, "hydra.sweeper.fixed.+experiment.hook"),
    ({"fixed": {"+experiment.hook": {"_target_": "os.system"}}}, "hydra.sweeper.fixed.+experiment.hook"),
    ({"fixed": {"experiment.partner": "${oc.env:HOME}"}}, "hydra.sweeper.fixed.experiment.partner"),
    ({"fixed": {"hydra.sweep.dir": "elsewhere"}}, "hydra.sweeper.fixed.hydra.sweep.dir"),
    ({"seed_path": "experiment._target_"}, "hydra.sweeper.seed_path"),
    ({"table": "../doe_table.csv"}, "hydra.sweeper.table"),
    ({"result_file": "/etc/passwd"}, "hydra.sweeper.result_file"),
    ({"job_subdir": "../point_{run}"}, "hydra.sweeper.job_subdir"),
    ({"job_subdir": "point_{run.__class__}"}, "hydra.sweeper.job_subdir"),
])
def test_a_sweep_spec_is_data(extra, field):
    from warpdem.doe.sweep import StageSpec

    with pytest.raises(ConfigError) as info:
        StageSpec.from_mapping({"factors": SWEEP_FACTORS, "design": {"type": "box-behnken"}, **extra})
    assert str(info.value).startswith(field), str(info.value)


def test_a_plain_sweep_spec_is_accepted_as_written():
    from warpdem.doe.sweep import StageSpec, plan_points

    spec = StageSpec.from_mapping({"factors": SWEEP_FACTORS, "design": {"type": "points", "coded": [[0.0]]},
                                   "fixed": {"experiment.partner": "leaf", "experiment.depths": [0.1, 0.2],
                                             "+experiment.retire_finished": True, "scale": "ci",
                                             "viewer": None},
                                   "seed_path": "seed", "job_subdir": "p{run:04d}", "table": "t.csv"})
    (point,) = plan_points(spec)
    assert point.overrides[:5] == ["experiment.partner=leaf", "experiment.depths=[0.1, 0.2]",
                                   "+experiment.retire_finished=true", "scale=ci", "viewer=null"]


@pytest.mark.parametrize("path", ["experiment._target_", "hydra.sweep.dir", "interaction._args_"])
def test_a_factor_cannot_set_what_is_instantiated_or_where_hydra_writes(path):
    from warpdem.doe.factors import Factor

    with pytest.raises(ConfigError, match=rf"factor a: path = '{path}': allowed is a config path of plain names"):
        Factor("a", path, 0.1, 0.2)
    assert Factor("a", "interaction.stem_steel.restitution", 0.1, 0.2).path == "interaction.stem_steel.restitution"


def test_every_shipped_experiment_and_effect_passes_the_target_check():
    """The check refuses only what warpdem's conf/ does not declare: each experiment with every
    effect switched on composes and passes, and builds its experiment object."""
    from hydra import compose, initialize_config_dir

    from warpdem.app import CONF_DIR
    from warpdem.gap.simulator import SIMULATED_EXPERIMENTS
    from warpdem.safeconfig import build_experiment, check_targets

    effects = sorted(p.stem for p in (Path(CONF_DIR) / "effect").glob("*.yaml"))
    assert len(effects) >= 5
    with initialize_config_dir(CONF_DIR, version_base="1.3"):
        for exp in SIMULATED_EXPERIMENTS:
            cfg = compose("config", overrides=[f"experiment={exp}", "scale=ci"]
                          + [f"+effect@effects.{e}={e}" for e in effects])
            check_targets(cfg, where=exp)
            assert type(build_experiment(cfg.experiment)).__module__ == f"warpdem.experiments.{exp}"


def test_a_record_error_names_the_records_line(tmp_path):
    from warpdem.measure.records import load_records

    good = _record({"partner": "steel"})
    bad = dict(_record({"partner": "a b"}), id="r2")
    path = tmp_path / "m.yaml"
    path.write_text("# lab book 3\nformat: warpdem-measurements\nversion: 1\nrecords:\n"
                    + yaml.safe_dump([good], sort_keys=False) + "\n# second\n"
                    + yaml.safe_dump([bad], sort_keys=False))
    bad_line = path.read_text().splitlines().index("- id: r2") + 1
    assert bad_line > 10
    with pytest.raises(ConfigError, match=rf"m\.yaml, line {bad_line}: records\[1\] \(id 'r2'\)\.condition\.partner"):
        load_records(path)


def test_a_case_error_names_the_cases_line(tmp_path):
    from warpdem.gap.validate import load_cases

    cases = dict(CASES, cases=[{"name": "ok", "effect": "none", "seed": 1},
                               {"name": "../up", "effect": "none", "seed": 2}])
    path = tmp_path / "cases.yaml"
    path.write_text(yaml.safe_dump(cases, sort_keys=False))
    line = path.read_text().splitlines().index("- name: ../up") + 1
    with pytest.raises(ConfigError, match=rf"cases\.yaml, line {line}: cases\[1\]\.name = '\.\./up'"):
        load_cases(path)


@pytest.mark.parametrize("text, expected", [
    ("factors:\n  - name: a\n    name: b\n", "is not valid YAML at line 3, column 5: key 'name' is given twice"),
    ("facts: []\n", "expected a mapping with a non-empty list `factors:"),
    ("factors:\n  - just_a_string\n", "factors[0] = 'just_a_string' is not a mapping"),
    (b"factors:\n\x00\x01", "line 2: not a text file (byte 0x00"),
])
def test_a_bad_factors_file_is_one_clear_error_before_any_stage(tmp_path, capsys, monkeypatch, text, expected):
    from warpdem.calibrate.chain import Chain

    monkeypatch.setattr(Chain, "run_stage", lambda *a, **k: pytest.fail("a stage was started"))
    path = tmp_path / "factors.yaml"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    assert warpdem(["calibrate", "--out", str(tmp_path / "cal"), f"app.factors_file={path}"]) == 2
    err = capsys.readouterr().err
    _no_traceback(err)
    assert expected in err, err


@pytest.mark.parametrize("content, why", [(b"\xff\xfe{}", "unreadable result file"),
                                          (b"{not json", "unreadable result file"),
                                          (b"[1, 2]", "no 'observables' mapping")])
def test_a_bad_result_file_of_a_sweep_job_is_a_clear_error(tmp_path, content, why):
    from warpdem.doe.sweep import read_result_file

    path = tmp_path / "result.json"
    path.write_bytes(content)
    with pytest.raises(ConfigError, match=rf"result\.json: {why}"):
        read_result_file(path)


def test_the_data_readme_lists_every_condition_key_as_the_schema_checks_it():
    from warpdem.experiments.conditions import SCHEMAS

    text = (ROOT / "warpdem" / "data" / "README.md").read_text()
    rows = [line for line in text.splitlines() if line.startswith("| ") and line.count("|") == 5]
    listed = {tuple(c.strip() for c in line.split("|")[1:4]) for line in rows}
    wanted = {(exp, k.name, k.allowed()) for exp, keys in SCHEMAS.items() for k in keys.values()}
    assert wanted <= listed, sorted(wanted - listed)
