"""The next-experiment loop with the real simulator at scale=ci (warpdem/data/gap_cases_ci_next.yaml,
cut down to one case and two candidate effects): a weak velocity-dependent restitution that the
two drop heights of the file's design cannot see is found once the design's recommended height
is thrown on the truth. ~1 minute on one core, hence slow (but part of the suite)."""

import json
from pathlib import Path

import pytest
import yaml

from warpdem.gap import cli

CASES = Path(__file__).resolve().parent.parent / "warpdem" / "data" / "gap_cases_ci_next.yaml"


@pytest.mark.slow
def test_the_recommended_condition_finds_a_weak_effect_below_the_designs_limit(tmp_path):
    data = yaml.safe_load(CASES.read_text())
    data["effects"] = [e for e in data["effects"] if e["name"] in ("velocity_restitution", "cohesion")]
    data["cases"] = [c for c in data["cases"] if c["name"] == "vr_weak"]
    data["next"] = {"candidates": [{"experiment": "inclined_plate", "condition": {"partner": "steel"},
                                    "vary": {"drop_height": [0.02, 0.8]},
                                    "observables": ["restitution", "landing_distance_s2"], "cv_percent": 3.0,
                                    "repeats": [25], "cost": {"setup_h": 0.5, "per_repeat_h": 0.02}}],
                    "max_added": 2}
    path = tmp_path / "cases.yaml"
    path.write_text(yaml.safe_dump(data))
    assert cli.main(["validate", "--cases", str(path), "--out", str(tmp_path / "out"), "--jobs", "1"]) == 0
    doc = json.loads((tmp_path / "out" / "validation.json").read_text())
    c = doc["cases"][0]
    before, steps = c["next_design"]["before"], c["next_design"]["steps"]
    # below the detection limit with the two heights: not found
    assert before["verdict"] == "none" and before["detectable"] is False
    assert before["unmimicable_sigma_at_strength"] < before["detection_limit_sigma"]
    # found after at most two conditions the design recommended, at the right strength
    assert 1 <= len(steps) <= 2 and c["verdict"] == "velocity_restitution", c["next_design"]
    assert abs(c["strength_error"]) <= 0.3
    assert c["unmimicable_sigma_at_strength"] > before["unmimicable_sigma_at_strength"]
    # the prediction of the design, simulated at the candidate, is what the diagnosis then sees
    # there, within the linearisation (the truth's strength is 1.5x the range's low end)
    predicted = steps[0]["predicted_sigma"]["velocity_restitution"]
    assert 0.7 * predicted["lo"] < steps[0]["true_effect_unmimicable_sigma"] < 1.3 * predicted["hi"]
    nd = doc["summary"]["next_design"]
    assert nd["below_limit_identified_rate"] == 1.0 and nd["bars"]["below_limit_identified_rate>=0.5"] is True
