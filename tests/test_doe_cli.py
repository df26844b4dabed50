"""`warpdem doe analyze`: the JSON contract of the issue, on synthetic tables with known answers."""

import csv
import json
import subprocess
import sys

import numpy as np
import pytest

from warpdem.doe import cli
from warpdem.doe.designs import box_behnken, plackett_burman


def _write(path, names, x, y, response="angle"):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["run"] + names + [response])
        for i, (r, v) in enumerate(zip(x, y)):
            w.writerow([i + 1] + [f"{a:g}" for a in r] + [repr(float(v))])
    return path


def _run_main(capsys, argv):
    rc = cli.main(argv)
    out = capsys.readouterr()
    return rc, out


def test_box_behnken_json_contract(tmp_path, capsys):
    names = ["x3", "x5", "x8", "x9"]
    x = box_behnken(4, center=5)
    rng = np.random.default_rng(4)
    y = 40 + 2 * x[:, 0] + 3 * x[:, 2] + 0.6 * x[:, 0] * x[:, 2] - 0.8 * x[:, 0] ** 2 + rng.normal(0, 0.3, 29)
    f = _write(tmp_path / "bb.csv", names, x, y)
    rc, out = _run_main(capsys, ["analyze", str(f), "--design", "box-behnken", "--response", "angle",
                                 "--json", "--target", "40.12"])
    assert rc == 0, out.err
    d = json.loads(out.out)
    assert list(d["coefficients"])[:6] == ["1", "x3", "x5", "x8", "x9", "x3*x5"]
    assert "x3^2" in d["coefficients"] and len(d["coefficients"]) == 15
    assert set(d["terms"]) == set(d["coefficients"]) - {"1"}
    assert all(set(v) == {"ss", "df", "F", "p"} for v in d["terms"].values())
    for key in ("r2", "adj_r2", "pred_r2", "cv_percent"):
        assert isinstance(d[key], float)
    assert set(d["model"]) >= {"F", "p"} and d["model"]["p"] < 1e-6
    assert d["lack_of_fit"]["F"] > 0 and 0 <= d["lack_of_fit"]["p"] <= 1
    assert d["coefficients"]["x8"] == pytest.approx(3.0, abs=4 * 0.3 / np.sqrt(8))  # ~4 SE
    assert d["terms"]["x3*x8"]["p"] < 0.01 and d["terms"]["x5*x9"]["p"] > 0.001
    o = d["optimum"]
    assert o["predicted"] == pytest.approx(40.12, abs=1e-4) and o["unique"] is False
    assert "effects" not in d


def test_plackett_burman_json_has_effects_and_significant(tmp_path, capsys):
    names = [f"x{i}" for i in range(1, 15)]
    x = plackett_burman(14, center=1)
    y = 38 + 1.5 * x[:, 2] + 2.0 * x[:, 7] + np.random.default_rng(9).normal(0, 0.3, 21)
    f = _write(tmp_path / "pb.csv", names, x, y, response="AoR")
    rc, out = _run_main(capsys, ["analyze", str(f), "--design", "plackett-burman", "--response", "AoR", "--json"])
    assert rc == 0, out.err
    d = json.loads(out.out)
    assert set(d["effects"]) == set(names)
    assert d["significant"][:2] == ["x8", "x3"]
    assert d["effects"]["x8"] == pytest.approx(4.0, abs=4 * 2 * 0.3 / np.sqrt(20))
    assert d["lack_of_fit"] is None  # one centre run: no pure error
    assert d["curvature"]["n_centre"] == 1 and list(d["coefficients"])[:2] == ["1", "x1"]


def test_bad_level_is_reported_with_column_and_row(tmp_path, capsys):
    x = box_behnken(3, center=2)
    x[4, 1] = 0.5
    f = _write(tmp_path / "bad.csv", ["x1", "x2", "x3"], x, np.arange(x.shape[0], dtype=float))
    rc, out = _run_main(capsys, ["analyze", str(f), "--design", "box-behnken", "--response", "angle"])
    assert rc == 2 and "x2 in row 5 = 0.5" in out.err
    rc, out = _run_main(capsys, ["analyze", str(f), "--design", "box-behnken", "--response", "nope"])
    assert rc == 2 and "--response = 'nope'" in out.err


def test_warpdem_dispatcher_runs_doe_subcommand(tmp_path):
    x = box_behnken(3, center=3)
    y = 5 + x[:, 0] - 2 * x[:, 1] ** 2 + np.random.default_rng(1).normal(0, 0.1, x.shape[0])
    f = _write(tmp_path / "t.csv", ["x1", "x2", "x3"], x, y)
    r = subprocess.run([sys.executable, "-m", "warpdem.cli", "doe", "analyze", str(f), "--design",
                        "box-behnken", "--response", "angle", "--plots", str(tmp_path / "figs")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "x2^2" in r.stdout and "lack of fit" in r.stdout
    for name in ("pareto", "predicted_vs_actual", "residuals", "contour"):
        assert (tmp_path / "figs" / f"{name}.png").stat().st_size > 1000
