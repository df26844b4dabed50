"""The `warpdem` command line's shared flags: --json on gap, one JSON document on stdout."""

from __future__ import annotations

import json

import yaml


def test_gap_validate_json_is_the_only_stdout(tmp_path, capsys):
    from test_gap_pipeline import CASES

    from warpdem.cli import main

    path = tmp_path / "cases.yaml"
    path.write_text(yaml.safe_dump(dict(CASES, profile_points=0)))
    assert main(["gap", "validate", "--cases", str(path), "--out", str(tmp_path / "v"), "--only", "vr",
                 "--json"]) == 0
    out = capsys.readouterr().out
    doc = json.loads(out)  # stdout is one JSON document: log lines went to stderr
    assert doc["command"] == "gap validate"
    assert doc["summary"] == json.loads((tmp_path / "v" / "validation.json").read_text())["summary"]
    assert (tmp_path / "v" / "validation.md").is_file() and doc["report"] == str(tmp_path / "v" / "validation.md")


def test_top_level_help_lists_each_command_once(capsys):
    from warpdem.cli import SUMMARIES, main

    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    block = out.split("commands:\n")[1].split("\n\n")[0].splitlines()
    assert [line.split()[0] for line in block] == ["run", "calibrate", "doe", "lab", "measure", "gap", "view",
                                                      "import"]
    for line in block:
        name = line.split()[0]
        assert line.split(None, 1)[1] == SUMMARIES[name]  # one line each, the command's summary


def test_calibrate_help_lists_its_groups_and_examples(capsys):
    from warpdem.cli import main

    assert main(["calibrate", "--help"]) == 0
    out = capsys.readouterr().out
    from warpdem.paths import conf_dir

    for group, default in (("app", "toy"), ("launcher", "local")):
        options = sorted(p.stem for p in (conf_dir() / "calibrate" / group).glob("*.yaml"))
        assert default in options and len(options) >= 4
        listed = ", ".join(o + ("*" if o == default else "") for o in options)
        assert f"  {group:<10} {listed}\n" in out
    assert "warpdem calibrate app=toy target=40.12" in out


def test_a_sweep_is_checked_job_by_job_before_it_starts(tmp_path, capsys):
    """-m seed=1,nan: the second job's seed is refused before the sweep starts (no sweep folder)."""
    from warpdem.cli import main

    out = tmp_path / "sweep"
    assert main(["run", "-m", "--out", str(out), "experiment=inclined_plate", "seed=1,nan"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: seed = nan") and "Traceback" not in err
    assert not out.exists()
    assert main(["run", "-m", "--check", "experiment=inclined_plate", "seed=1,2"]) == 0
    assert "valid" in capsys.readouterr().out


def test_a_failure_at_run_time_is_exit_1_and_one_line(tmp_path, capsys, monkeypatch):
    """A valid config whose run fails (here: the simulation cannot start) is exit 1, not 2."""
    from warpdem.cli import main
    from warpdem.engine.simulation import Simulation

    def broken(self, *a, **k):
        raise RuntimeError("device lost")

    monkeypatch.setattr(Simulation, "__init__", broken)
    monkeypatch.delenv("HYDRA_FULL_ERROR", raising=False)
    assert main(["run", "--out", str(tmp_path / "run"), "experiment=inclined_plate", "progress=false"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("error: RuntimeError: device lost") and "--debug" in err
    assert "Traceback" not in err
