"""The shipped twin-experiment cases (warpdem/data/gap_cases_ci.yaml) through `warpdem gap validate`
with the real simulator at scale=ci, its simulations in two worker processes (--jobs 2, the path
users take on a multi-core machine): ~2-3 minutes on 2 cores, hence slow (but part of the suite)."""

import json
from pathlib import Path

import pytest

from warpdem.gap import cli

CASES = Path(__file__).resolve().parent.parent / "warpdem" / "data" / "gap_cases_ci.yaml"
# the spec's strength bar: recovered within +-30 % of the truth
STRENGTH_BAR = 0.3


@pytest.mark.slow
def test_shipped_ci_cases(tmp_path):
    assert cli.main(["validate", "--cases", str(CASES), "--out", str(tmp_path), "--scale", "ci",
                     "--jobs", "2"]) == 0
    doc = json.loads((tmp_path / "validation.json").read_text())
    by = {c["name"]: c for c in doc["cases"]}
    for name in ("velocity_restitution", "cohesion"):
        c = by[name]
        assert c["verdict"] == name and c["rank_of_true_effect"] == 1
        assert abs(c["strength_error"]) <= STRENGTH_BAR, c
        # the strength comes with its standard error, and the truth's distance in it
        assert c["recovered_strength_se"] > 0 and c["strength_error_in_se"] == pytest.approx(
            (c["recovered_strength"] - c["strength"]) / c["recovered_strength_se"])
        # adding the effect shrinks the held-out gap left by re-calibrating the base alone
        assert c["gap_after_heldout"] < c["gap_base_recalibrated_heldout"]
        # the truth simulated at the diagnosis seeds, as every fit is compared
        assert c["chi2_at_truth"] > 0 and c["oracle_chi2"] > 0
    assert by["null_case"]["verdict"] == "none"
    mimic = by["velocity_restitution_one_height"]
    assert mimic["true_effect_identifiable"] is False and mimic["verdict"] != "velocity_restitution"
    s = doc["summary"]
    assert s["identification_rate"] == 1.0 and s["false_alarm_rate"] == 0.0
    assert s["strength_within_0.3_rate"] == 1.0 and s["bars"]["strength_within_0.3_rate>=0.9"] is True
    assert doc["inputs"]["jobs"] == 2 and doc["inputs"]["simulations"] > 0
    assert (tmp_path / "validation.md").exists() and (tmp_path / "cohesion" / "measurements.yaml").exists()
    assert "within +-30 %" in (tmp_path / "validation.md").read_text()
