import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

from warpdem.cli import main as warpdem_main
from warpdem.measure.cli import main
from warpdem.measure.records import load_records, select

EXAMPLES = Path(__file__).resolve().parent.parent / "warpdem" / "data" / "examples"
G = 9.81


def _rows(name):
    lines = [ln for ln in (EXAMPLES / name).read_text().splitlines() if not ln.startswith("#")]
    return list(csv.DictReader(lines))


def _e_reference(h0, h1, h2, s1, s2):
    """Independent: fit h = a s + b s^2 through both readings; b = g/(2 vx^2), a = vy/vx,
    and the normal rebound speed of a 45 deg plate is (vx - vy) / sqrt 2 vs v0 / sqrt 2."""
    a, b = np.linalg.solve([[s1, s1 ** 2], [s2, s2 ** 2]], [h1, h2])
    vx = math.sqrt(G / (2 * b))
    return (vx - a * vx) / math.sqrt(2 * G * h0)


def _run_json(capsys, argv):
    assert main(argv + ["--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_restitution_pairs_with_band(capsys, tmp_path):
    out = tmp_path / "rec.yaml"
    res = _run_json(capsys, ["restitution", str(EXAMPLES / "restitution_pairs.csv"), "--length-unit", "mm",
                             "--band", "40", "--out", str(out)])
    for group in res["results"]:
        rows = [r for r in _rows("restitution_pairs.csv") if r["partner"] == group["group"]
                and abs(float(r["lateral"])) <= 40]
        e = [_e_reference(*(float(r[k]) / 1000 for k in ("h0", "h1", "h2", "s1", "s2"))) for r in rows]
        assert group["n"] == len(rows) and group["n_discarded"] == 2
        assert group["mean"] == pytest.approx(np.mean(e), rel=1e-9)
        assert group["sd"] == pytest.approx(np.std(e, ddof=1), rel=1e-9)
        assert group["cv_percent"] == pytest.approx(100 * np.std(e, ddof=1) / np.mean(e), rel=1e-9)
    recs = load_records(out)
    (steel,) = select(recs, "inclined_plate", "restitution", partner="steel")
    assert steel.value == pytest.approx(res["results"][0]["mean"], rel=1e-12)
    assert steel.condition == {"partner": "steel", "h0": 0.3, "h1": 0.1, "h2": 0.3, "plate_angle": 45}
    assert steel.uncertainty == pytest.approx(res["results"][0]["sem"], rel=1e-12)
    assert len(select(recs, "inclined_plate", "landing_distance_s1")) == 2


def test_restitution_mean_of_groups(capsys):
    res = _run_json(capsys, ["restitution", str(EXAMPLES / "restitution_groups.csv")])
    (g,) = res["results"]
    rows = _rows("restitution_groups.csv")
    s1 = np.mean([float(r["s"]) for r in rows if float(r["height_level"]) == 0.1])
    s2 = np.mean([float(r["s"]) for r in rows if float(r["height_level"]) == 0.3])
    assert g["method"] == "mean_of_groups" and g["n"] == 24
    assert g["e"] == pytest.approx(_e_reference(0.3, 0.1, 0.3, s1, s2), rel=1e-9)
    assert g["ci95"][0] < g["e"] < g["ci95"][1]


def test_friction_and_density_text_and_records(capsys, tmp_path):
    out = tmp_path / "rec.yaml"
    assert warpdem_main(["lab", "friction", str(EXAMPLES / "friction_angles.csv"), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "friction [stem_steel]: mu = " in text and "95 % CI" in text
    mu = np.tan(np.radians([float(r["angle_deg"]) for r in _rows("friction_angles.csv") if r["partner"] == "steel"]))
    (rec,) = select(load_records(out), "incline_sliding", "friction", partner="steel")
    assert rec.value == pytest.approx(mu.mean(), rel=1e-12) and rec.n_repeats == mu.size
    assert rec.cv_percent == pytest.approx(100 * mu.std(ddof=1) / mu.mean(), rel=1e-12)
    # append density records to the same file
    assert main(["density", str(EXAMPLES / "density_samples.csv"), "--mass-unit", "g", "--volume-unit", "ml",
                 "--out", str(out), "--append"]) == 0
    recs = load_records(out)
    rows = [r for r in _rows("density_samples.csv") if r["material"] == "leaf"]
    rho = np.array([float(r["mass"]) * 1e-3 / (float(r["volume"]) * 1e-6) for r in rows])
    (leaf,) = select(recs, "density", "particle_density", material="leaf")
    assert leaf.value == pytest.approx(rho.mean(), rel=1e-12)
    assert len(select(recs, "incline_sliding")) == 4     # the friction records survived the append


def test_bad_input_exit_2_with_message(capsys, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("partner,h0,h1,h2,s1,s2\nsteel,0.3,0.1,0.3,0.2,abc\n")
    assert main(["restitution", str(bad)]) == 2
    assert "line 2, column 's2' = 'abc' is not a number" in capsys.readouterr().err
    bad.write_text("h0,s\n0.3,0.2\n")
    assert main(["restitution", str(bad)]) == 2
    assert "column(s) ['height_level'] missing" in capsys.readouterr().err
    bad.write_text("h0,height_level,s\n0.3,0.1,0.2\n0.3,0.2,0.3\n0.3,0.3,0.4\n")
    assert main(["restitution", str(bad)]) == 2
    assert "height_level has 3 distinct values" in capsys.readouterr().err
    bad.write_text("h0,h1,h2,s1,s2\n0.3,0.1,0.3,0.35,0.3\n")
    assert main(["restitution", str(bad)]) == 2
    assert "throw 0" in capsys.readouterr().err
    bad.write_text("angle_deg\n95\n")
    assert main(["friction", str(bad)]) == 2
    assert "= 95.0: outside the allowed range; allowed: (0.0, 90.0)" in capsys.readouterr().err


def test_restitution_on_a_plate_at_another_angle_and_a_stated_tilt_rate(capsys, tmp_path):
    from warpdem.measure.restitution import forward_landing_distances

    e, angle = np.array([0.3, 0.35, 0.4]), 30.0
    s1, s2 = forward_landing_distances(e, 0.3, 0.1, 0.3, tangential_ratio=0.7, plate_angle=angle)
    table = tmp_path / "throws.csv"
    table.write_text("h0,h1,h2,s1,s2\n" + "".join(f"0.3,0.1,0.3,{float(a)!r},{float(b)!r}\n" for a, b in zip(s1, s2)))
    out = tmp_path / "rec.yaml"
    res = _run_json(capsys, ["restitution", str(table), "--plate-angle", "30", "--out", str(out)])
    assert res["results"][0]["mean"] == pytest.approx(e.mean(), rel=1e-9)
    (rec,) = select(load_records(out), "inclined_plate", "restitution")
    assert rec.condition == {"h0": 0.3, "h1": 0.1, "h2": 0.3, "plate_angle": 30.0}
    # the same readings taken for the study's 45 deg plate give another e
    assert abs(_run_json(capsys, ["restitution", str(table)])["results"][0]["mean"] - e.mean()) > 0.05
    for bad in ("10", "85", "nan"):
        assert main(["restitution", str(table), "--plate-angle", bad]) == 2
        assert "--plate-angle = " in capsys.readouterr().err
    # the friction test records the tilt rate it was run at
    assert main(["friction", str(EXAMPLES / "friction_angles.csv"), "--tilt-rate", "2", "--out", str(out)]) == 0
    capsys.readouterr()
    assert {r.condition.get("tilt_rate") for r in select(load_records(out), "incline_sliding")} == {2.0}
    assert main(["friction", str(EXAMPLES / "friction_angles.csv"), "--tilt-rate", "0"]) == 2
    assert "--tilt-rate = 0.0: outside the allowed range; allowed: (0.0, 90.0]" in capsys.readouterr().err
