"""The next-experiment design (warpdem.gap.next): its maths on known answers, condition sets as
checked data, the design on the closed-form toy simulator, the loop in `warpdem gap validate`
and the `warpdem gap next` command (all in seconds)."""

import json
import math
import re

import numpy as np
import pytest
import yaml

from warpdem.errors import ConfigError
from warpdem.gap import cli, core
from warpdem.gap import next as nx

# ---------------------------------------------------------------- the maths


def test_unmimicable_sigma_is_the_part_no_parameter_reproduces():
    jw = np.array([[1.0], [0.0], [0.0]])
    assert nx.unmimicable_sigma(jw, [3.0, 4.0, 0.0]) == pytest.approx(4.0)
    # a row weighted by its efficiency counts that much of its square
    assert nx.unmimicable_sigma(jw, [3.0, 4.0, 2.0], [1.0, 1.0, 0.25]) == pytest.approx(np.sqrt(16 + 1))
    # a signature the parameters can follow exactly is mimicable: nothing left
    assert nx.unmimicable_sigma(jw, [5.0, 0.0, 0.0]) == pytest.approx(0.0)


def test_a_new_row_where_the_parameter_and_the_effect_part_makes_the_effect_visible():
    # one row: e and the effect move it alike (mimicable); a second row where only the effect acts
    jw_now, d_now = np.array([[1.0]]), {"vr": np.array([1.0])}
    assert nx.unmimicable_sigma(jw_now, d_now["vr"]) == pytest.approx(0.0)
    after = nx.candidate_sigmas(jw_now, d_now, [1.0], np.array([[1.0]]), {"vr": np.array([3.0])}, [1.0])
    # residual of (1, 3) off span (1, 1): |1 - 3| / sqrt(2)
    assert after["vr"] == pytest.approx(2.0 / np.sqrt(2.0))
    # and the same row whose efficiency is 0.5 counts half as much of its square
    half = nx.candidate_sigmas(jw_now, d_now, [1.0], np.array([[1.0]]), {"vr": np.array([3.0])}, [0.5])
    assert 0.0 < half["vr"] < after["vr"]


def test_row_efficiency_is_that_of_a_t_normal_score():
    assert nx.row_efficiency([np.inf, 4.0, 24.0]).tolist() == pytest.approx([1.0, 5 / 7, 25 / 27])


def test_gain_counts_signature_only_up_to_the_detection_limit():
    lim = 4.0
    assert nx.capped_gain({"a": 1.0, "b": 3.0}, {"a": 2.0, "b": 9.0}, lim) == pytest.approx((1.0 + 1.0) / lim)
    assert nx.capped_gain({"a": 5.0}, {"a": 9.0}, lim) == 0.0
    # per effect levels: a claimed effect counts towards SETTLED_SIGMA, an undecided one the limit
    levels = {"a": lim, "b": nx.SETTLED_SIGMA}
    assert nx.capped_gain({"a": 1.0, "b": 3.0}, {"a": 2.0, "b": 9.0}, levels) == pytest.approx(
        1.0 / lim + (nx.SETTLED_SIGMA - 3.0) / nx.SETTLED_SIGMA)


def test_a_claimed_strength_is_settled_when_its_interval_is_within_30_percent():
    z = 1.959963984540054
    assert nx.SETTLED_SIGMA == pytest.approx(z / 0.3)
    # (s - 2 se) / se >= z / 0.3: s / se >= 8.53
    assert nx.settled_by_fit({"added_strength": 1.0, "added_strength_se": 1.0 / 8.6})
    assert not nx.settled_by_fit({"added_strength": 1.0, "added_strength_se": 1.0 / 8.4})
    assert not nx.settled_by_fit({"added_strength": -1.0, "added_strength_se": 1.0 / 8.4})
    assert nx.settled_by_fit({"added_strength": None, "added_strength_se": None})
    d = {"added_effect": "vr", "added_strength": 3.5e-5, "added_strength_se": 0.96e-5}
    assert nx.claimed_strength_range(d, "vr", 0.0) == pytest.approx((3.5e-5 - 1.92e-5, 3.5e-5))
    # the low end stays above a tenth of the estimate and the effect's bound
    wide = dict(d, added_strength_se=3.0e-5)
    assert nx.claimed_strength_range(wide, "vr", 0.0) == pytest.approx((3.5e-6, 3.5e-5))
    assert nx.claimed_strength_range(wide, "vr", 1.0e-5)[0] == pytest.approx(1.0e-5)
    assert nx.claimed_strength_range(d, "cohesion", 0.0) is None


def test_an_effect_of_either_sign_counts_each_sign_half():
    lim = 4.0
    before, after = {"a:lo": 1.0, "a:lo_other": 0.0}, {"a:lo": 1.0, "a:lo_other": 4.0}
    assert nx.capped_gain(before, after, lim, {"a:lo": 0.5, "a:lo_other": 0.5}) == pytest.approx(0.5)
    assert nx.capped_gain(before, after, lim) == pytest.approx(1.0)


def test_ranking_takes_each_candidates_best_repeats_per_effort_and_drops_what_adds_nothing():
    scored = [{"key": "h=0.6", "repeats": 10, "effort": 0.7, "gain": 0.4},
              {"key": "h=0.6", "repeats": 50, "effort": 1.5, "gain": 0.6},
              {"key": "h=0.02", "repeats": 25, "effort": 1.0, "gain": 0.5},
              {"key": "h=0.2", "repeats": 25, "effort": 1.0, "gain": 0.0}]
    ranked = nx.rank_candidates(scored)
    assert [r["key"] for r in ranked] == ["h=0.6", "h=0.02"]
    assert ranked[0]["repeats"] == 10 and ranked[0]["gain_per_effort"] == pytest.approx(0.4 / 0.7)


def test_signature_cos_says_when_two_effects_cannot_be_told_apart():
    jw = np.array([[1.0], [1.0], [1.0]])
    assert nx.signature_cos(jw, [0.0, 1.0, -1.0], [0.0, 2.0, -2.0]) == pytest.approx(1.0)
    assert nx.signature_cos(jw, [1.0, -1.0, 0.0], [1.0, 1.0, -2.0]) == pytest.approx(0.0, abs=1e-12)


# ---------------------------------------------------------------- condition sets are data

ENTRY = {"experiment": "inclined_plate", "condition": {"partner": "steel"}, "vary": {"drop_height": [0.05, 0.6]},
         "observables": ["restitution"], "cv_percent": 3.0, "repeats": [10, 25],
         "cost": {"setup_h": 0.5, "per_repeat_h": 0.02}}


def test_a_condition_set_expands_its_vary_grid_and_states_each_runs_cost():
    cands = nx.check_condition_set([ENTRY], "set")
    assert [c.condition for c in cands] == [{"partner": "steel", "drop_height": 0.05},
                                            {"partner": "steel", "drop_height": 0.6}]
    assert cands[0].effort(25) == pytest.approx(0.5 + 25 * 0.02)
    assert cands[0].key == "inclined_plate[drop_height=0.05,partner=steel]"


@pytest.mark.parametrize("change, match", [
    ({"experiment": "wind_tunnel"}, r"candidates\[0\]\.experiment = 'wind_tunnel'"),
    ({"observables": ["height_profile"]}, r"observables\[0\] = 'height_profile'"),
    ({"vary": {"drop_height": [0.1, -1.0]}}, r"drop_height = -1.0 is outside the allowed range"),
    ({"vary": {"drop_height": ["${oc.env:HOME}"]}}, r"vary\.drop_height\[0\]"),
    ({"condition": {"partner": "steel; rm"}}, r"partner = 'steel; rm'"),
    ({"repeats": [0]}, r"repeats\[0\] = 0; allowed: a whole number in \[1, 1000\]"),
    ({"cost": {"per_repeat_h": 0}}, r"cost\.per_repeat_h"),
    ({"cost": {"setup": 1}}, r"cost = \{'setup': 1\}"),
    ({"cv_percent": float("nan")}, r"cv_percent"),
    ({"colour": "red"}, r"unknown field\(s\) \['colour'\]"),
])
def test_a_bad_condition_set_entry_names_the_field(change, match):
    with pytest.raises(ConfigError, match=match):
        nx.check_condition_set([dict(ENTRY, **change)], "set")


def test_a_condition_set_names_only_shipped_sets_unless_a_path_is_allowed(tmp_path):
    assert "inclined_plate_sphere_ci" in nx.shipped_condition_sets()
    f = tmp_path / "mine.yaml"
    f.write_text(yaml.safe_dump({"format": nx.FORMAT, "version": 1, "candidates": [ENTRY]}))
    # a cases file's `candidates: NAME` is not a path
    with pytest.raises(ConfigError, match=r"not a shipped condition set; shipped"):
        nx.load_condition_set(str(f))
    assert len(nx.load_condition_set(str(f), allow_path=True)) == 2
    with pytest.raises(ConfigError, match=r"declared twice"):
        nx.check_condition_set([ENTRY, ENTRY], "set")
    with pytest.raises(ConfigError, match=r"format = 'other'"):
        nx.check_condition_set({"format": "other", "candidates": [ENTRY]}, "set")


def test_a_file_that_is_not_a_condition_set_is_named_not_quoted(tmp_path):
    """Another file given as --conditions (a text file, a list): the error says what the top
    level must be and quotes nothing of the file."""
    text = tmp_path / "passwd"
    text.write_text("root:x:0:0:root:/root:/bin/bash " * 40)
    with pytest.raises(ConfigError, match=r"passwd: the top level must be a mapping \(format: "
                                          r"warpdem-gap-conditions, version, candidates\); got str$"):
        nx.load_condition_set(str(text), allow_path=True)
    listed = tmp_path / "list.yaml"
    listed.write_text(yaml.safe_dump([ENTRY]))
    with pytest.raises(ConfigError, match=r"list.yaml: the top level must be a mapping .*; got list$"):
        nx.load_condition_set(str(listed), allow_path=True)
    with pytest.raises(ConfigError) as err:
        nx.check_condition_set({"format": nx.FORMAT, "candidates": "x" * 500}, "set")
    assert len(str(err.value)) < 160 and "..." in str(err.value)


def test_shipped_condition_sets_load():
    for name in nx.shipped_condition_sets():
        assert nx.load_condition_set(name)


def test_condition_sets_named_together_are_their_union(tmp_path):
    bench, pile = nx.load_condition_set("stem_bench"), nx.load_condition_set("stem_pile")
    both = nx.load_condition_set("stem_bench, stem_pile")
    assert [c.key for c in both] == [c.key for c in bench] + [c.key for c in pile]
    assert pile[0].experiment == "cylinder_lift" and pile[0].condition == {"particle_count": 150}
    # the entries a cases file's next.candidates gets (gap validate --next-conditions)
    assert len(nx.condition_set_entries("stem_bench,stem_pile")) == 7
    with pytest.raises(ConfigError, match=r"declared twice"):
        nx.load_condition_set("stem_pile,stem_pile")
    with pytest.raises(ConfigError, match=r"'nope' is not a shipped condition set; shipped"):
        nx.load_condition_set("stem_bench,nope")
    f = tmp_path / "mine.yaml"
    f.write_text(yaml.safe_dump({"format": nx.FORMAT, "version": 1, "candidates": [ENTRY]}))
    assert len(nx.load_condition_set(f"stem_pile,{f}", allow_path=True)) == 3
    with pytest.raises(ConfigError, match=r"nor a file"):
        nx.load_condition_set(f"stem_pile,{tmp_path / 'missing.yaml'}", allow_path=True)


def test_strength_ranges_default_to_half_to_one_typical_and_are_checked():
    from warpdem.gap.diagnose import EffectSpec

    effects = [EffectSpec("velocity_restitution", 0.02, 0.0, 0.5), EffectSpec("cohesion", 0.02, 0.0, 1.0)]
    r = nx.parse_effect_ranges("velocity_restitution=0.01:0.03,cohesion", effects)
    assert r == {"velocity_restitution": (0.01, 0.03), "cohesion": pytest.approx((0.01, 0.02))}
    for bad, match in [("velocity_restitution=0.03:0.01", r"low < high"),
                       ("velocity_restitution=0:0.01", r"not 0"),
                       ("velocity_restitution=0.1:0.9", r"within the effect's bounds \[0.0, 0.5\]"),
                       ("gravity=1:2", r"'gravity': not a candidate effect"),
                       ("cohesion=a:b", r"'a' is not a number")]:
        with pytest.raises(ConfigError, match=match):
            nx.parse_effect_ranges(bad, effects)


# ---------------------------------------------------------------- the design on the toy simulator

TOY = {
    "format": "warpdem-gap-cases", "version": 1, "simulator": {"kind": "toy", "noise": 0.0},
    "parameters": [{"name": "e", "step": 0.02, "low": 0.05, "high": 0.95}],
    "effects": [{"name": "velocity_restitution", "typical": 0.02, "low": 0.0, "high": 0.5},
                {"name": "cohesion", "typical": 0.02, "low": 0.0, "high": 1.0}],
    "seeds": [1], "gn_steps": 3,
    "design": [{"experiment": "inclined_plate", "condition": {"drop_height": h},
                "observables": ["restitution"], "cv_percent": 3.0, "n_repeats": 25} for h in (0.1, 0.15)],
    "next": {"max_added": 2, "candidates": [
        {"experiment": "inclined_plate", "vary": {"drop_height": [0.01, 0.05, 0.15, 0.4, 1.0]},
         "observables": ["restitution"], "cv_percent": 3.0, "repeats": [10, 25],
         "cost": {"setup_h": 0.5, "per_repeat_h": 0.02}}]},
    "cases": [{"name": "vr", "effect": "velocity_restitution", "strength": 0.015, "seed": 1},
              {"name": "coh", "effect": "cohesion", "strength": 0.015, "seed": 2},
              {"name": "null", "effect": "none", "seed": 3},
              {"name": "vr_mimic", "effect": "velocity_restitution", "strength": 0.03, "seed": 4,
               "expect": "not_identifiable", "heldout": [{"drop_height": 0.15}]}]}


def _toy_diagnosis(cases=TOY, case_name="vr"):
    from warpdem.gap.diagnose import diagnose
    from warpdem.gap.validate import make_setup, twin_records

    setup = make_setup(cases)
    case = next(c for c in cases["cases"] if c["name"] == case_name)
    recs = twin_records(setup, cases["design"], case, np.random.default_rng(7))
    return setup, diagnose(recs, setup, heldout=case.get("heldout", ()))


def test_the_design_ranks_the_heights_that_separate_the_effects_from_the_restitution():
    setup, diag = _toy_diagnosis()
    cands = nx.load_condition_set(TOY["next"]["candidates"])
    ranges = nx.parse_effect_ranges(None, setup.effects)
    doc = nx.design_next(setup, diag, cands, ranges)
    st = doc["state"]
    assert diag["verdict"] == "none" and st["undecided"] == ["velocity_restitution", "cohesion"]
    # 0.15 m is measured already: not offered; the others are, each with its best repeats
    assert [r["candidate"] for r in doc["not_offered"]] == ["inclined_plate[drop_height=0.15]"]
    prot = doc["protocol"]
    assert len(prot) == 3 and prot[0]["gain_per_hour"] >= prot[1]["gain_per_hour"] >= prot[2]["gain_per_hour"]
    # cohesion (e - s / v) shows at the lowest drop, velocity restitution (e - s v^0.4) at the
    # highest: those two extremes lead, the middle heights add less
    assert {p["condition"]["drop_height"] for p in prot[:2]} == {0.01, 1.0}
    for p in prot:
        for n in st["undecided"]:
            assert p["sigma_after"][n]["lo"] >= st["sigma_now"][n]["lo"] - 1e-9
            # the signature grows with the strength (both ends simulated)
            assert p["sigma_after"][n]["hi"] > p["sigma_after"][n]["lo"]
    # the figures are the maths' on what was simulated: recomputed from the table's rows
    by = {c["candidate"]: c for c in doc["candidates"]}
    assert set(by) == {"inclined_plate[drop_height=0.01]", "inclined_plate[drop_height=0.05]",
                       "inclined_plate[drop_height=0.4]", "inclined_plate[drop_height=1.0]"}
    assert doc["state"]["detection_limit_sigma"] == pytest.approx(core.detection_limit_sigma(2))
    md = nx.protocol_markdown(doc)
    assert md.startswith("# The next experiment") and "## 1. inclined_plate at drop_height = " in md
    assert "repeats" in md and "lab effort" in md
    # how far the set can take each effect: the best candidate's sigma, whatever its cost
    for n in st["undecided"]:
        r = doc["reach"][n]
        assert r["best_sigma"] == pytest.approx(max(row["sigma"][n]["lo"] for c in doc["candidates"]
                                                    for row in c["by_repeats"]))
        assert r["best_sigma"] >= max(p["sigma_after"][n]["lo"] for p in prot) - 1e-12
    assert "Beyond this condition set" not in md
    # a record's sigma there, split: the toy simulates without noise, so it is the lab's alone
    # (cv / sqrt(repeats) of the reading) and more repeats are what helps
    for p in prot:
        reading = by[p["candidate"]]["base_reading"]["restitution"]
        lab = abs(reading) * p["cv_percent"] / 100.0 / math.sqrt(p["repeats"])
        assert p["sigma_lab"]["restitution"] == pytest.approx(lab)
        assert p["sigma_of_records"]["restitution"] == pytest.approx(lab)
    assert f"- sigma of a record there: restitution {prot[0]['sigma_of_records']['restitution']:.3g} (lab " in md
    assert "more lab repeats add little" not in md


def test_the_design_figure_shows_each_candidate_in_the_protocols_order_at_the_sigma_it_reaches(tmp_path):
    setup, diag = _toy_diagnosis()
    doc = nx.design_next(setup, diag, nx.load_condition_set(TOY["next"]["candidates"]),
                         nx.parse_effect_ranges(None, setup.effects))
    paths = nx.write_design(doc, tmp_path, stem="next_1")
    assert paths["figure"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "![the sigma each candidate would take each effect to](next_1.png)" in paths["report"].read_text()
    assert json.loads(paths["json"].read_text())["protocol"][0]["candidate"] == doc["protocol"][0]["candidate"]
    from warpdem.gap.report import plot_next_design

    drawn = plot_next_design(doc, tmp_path / "again.png")
    # every candidate, best first: the protocol's three lead, at the repeats the protocol chose
    assert len(drawn["candidates"]) == len(doc["candidates"]) == 4
    prot = doc["protocol"]
    assert drawn["candidates"][:3] == [p["candidate"] for p in prot]
    assert drawn["repeats"][:3] == [p["repeats"] for p in prot]
    st = doc["state"]
    assert drawn["effects"] == st["undecided"]
    for n in st["undecided"]:
        assert drawn["level"][n] == st["detection_limit_sigma"]
        assert drawn["sigma_now"][n] == st["sigma_now"][n]["lo"]
        assert drawn["sigma_after"][n][:3] == [p["sigma_after"][n]["lo"] for p in prot]
    # a design with nothing to design for writes no figure, and its report shows none
    doc_none = {**doc, "state": {**st, "undecided": [], "unsettled": []}, "protocol": []}
    paths = nx.write_design(doc_none, tmp_path / "none")
    assert "figure" not in paths and not (tmp_path / "none" / "next.png").exists()
    assert ".png" not in paths["report"].read_text()


def test_the_protocol_says_where_the_scatter_between_runs_outweighs_the_lab():
    line = nx.scatter_line({"angle_of_repose": 3.48, "pile_height": 0.0023}, {"angle_of_repose": 0.75,
                                                                              "pile_height": 0.00094})
    assert line.startswith("- sigma of a record there: angle_of_repose 3.48 (lab 0.75), pile_height 0.0023")
    assert "more lab repeats add little: more simulated seeds (and truth replicates) would" in line
    # where the lab's reading error is half the variance or more, repeats help: nothing said
    assert "add little" not in nx.scatter_line({"restitution": 0.01}, {"restitution": 0.0071})
    assert "add little" not in nx.scatter_line({"a": 2.0, "b": 1.0}, {"a": 0.1, "b": 0.9})


def _toy_with(monkeypatch, **effects):
    """The toy simulator with more effects: {name: de(s, v)}, the change of restitution at strength
    s and impact speed v."""
    import math

    from warpdem.gap.simulator import ToySimulator

    compute = ToySimulator.compute

    def with_effects(self, experiment, condition, theta, strengths, seed):
        strengths = dict(strengths or {})
        mine = {n: strengths.pop(n) for n in effects if n in strengths}
        out = compute(self, experiment, condition, theta, strengths, seed)
        v = math.sqrt(2 * 9.81 * float(condition["drop_height"]))
        out["restitution"] += sum(effects[n](x, v) for n, x in mine.items())
        return out

    monkeypatch.setattr(ToySimulator, "compute", with_effects)


def test_an_effect_no_candidate_shows_is_named_beyond_the_set(monkeypatch):
    # the toy's polydispersity here shifts e by a constant: e0 follows it at every drop height
    _toy_with(monkeypatch, polydispersity=lambda x, v: -0.1 * x)
    toy = {**TOY, "effects": TOY["effects"] + [{"name": "polydispersity", "typical": 0.1, "low": 0.0, "high": 0.5}]}
    setup, diag = _toy_diagnosis(toy, "null")
    doc = nx.design_next(setup, diag, nx.load_condition_set(toy["next"]["candidates"]),
                         nx.parse_effect_ranges(None, setup.effects))
    assert "polydispersity" in doc["state"]["undecided"]
    assert doc["reach"]["polydispersity"]["best_sigma"] == pytest.approx(0.0, abs=1e-6)
    md = nx.protocol_markdown(doc)
    beyond = md.split("## Beyond this condition set", 1)[1].split("\n## ", 1)[0]
    assert "- polydispersity: 0.00 sigma now, at most 0.00" in beyond
    assert "velocity_restitution" not in beyond and "cohesion" not in beyond


def test_a_lost_reading_is_the_same_fresh_or_read_back():
    # a fresh simulation gives NaN where a reading is lost, a cached one None: the same reading
    assert nx._same_obs({"e": float("nan"), "s": 0.1}, {"e": None, "s": 0.1})
    assert not nx._same_obs({"e": None, "s": 0.1}, {"e": 0.3, "s": 0.1})
    assert not nx._same_obs({"e": 0.3}, {"e": 0.3, "s": 0.1})


def test_an_effect_that_changes_no_simulation_is_named_not_designed_for(monkeypatch):
    # the toy's rolling type changes nothing, and its coarser clumps neither (finer ones do)
    _toy_with(monkeypatch, clump_resolution=lambda x, v: 0.1 * max(x, 0.0) * v)
    toy = {**TOY, "effects": TOY["effects"] + [{"name": "rolling_type", "typical": 1.0, "low": 0.0, "high": 1.0},
                                               {"name": "clump_resolution", "typical": 0.2, "low": -0.5, "high": 2.0}]}
    setup, diag = _toy_diagnosis(toy, "null")
    doc = nx.design_next(setup, diag, nx.load_condition_set(toy["next"]["candidates"]),
                         nx.parse_effect_ranges(None, setup.effects), other_sign=nx.opposite_ranges(setup.effects))
    st = doc["state"]
    assert st["status"]["rolling_type"] == "changes no simulated record at its range"
    assert st["inert"] == {"rolling_type": ["range"], "clump_resolution": ["other sign"]}
    assert "rolling_type" not in st["undecided"] and "clump_resolution" in st["undecided"]
    # the gain counts clump resolution's finer side whole: the coarser one can gain nothing
    lim = st["detection_limit_sigma"]
    for p in doc["protocol"]:
        expect = sum((min(p["sigma_after"][n]["lo"], lim) - min(st["sigma_now"][n]["lo"], lim)) / lim
                     for n in st["undecided"])
        assert p["gain"] == pytest.approx(expect, rel=1e-9)
    md = nx.protocol_markdown(doc)
    assert "rolling_type at 0.5 to 1 changes no simulated record" in md
    assert "clump_resolution at -0.1 to -0.2 changes no simulated record" in md
    assert "| clump_resolution (other sign) | -0.1 - -0.2 | changes no simulated record |" in md


def test_an_effect_that_may_take_either_sign_is_designed_for_at_both(monkeypatch):
    from warpdem.gap.diagnose import EffectSpec

    # clump resolution's bounds allow finer (> 0) and coarser (< 0) clumps; the toy's coarser
    # clumps lose restitution in proportion to the impact speed, its finer ones gain with v^2
    _toy_with(monkeypatch, clump_resolution=lambda x, v: 0.1 * min(x, 0.0) * v + 0.01 * max(x, 0.0) * v * v)
    spec = {"name": "clump_resolution", "typical": 0.2, "low": -0.5, "high": 2.0}
    toy = {**TOY, "effects": TOY["effects"] + [spec]}
    setup, diag = _toy_diagnosis(toy, "null")
    effects = [EffectSpec("clump_resolution", 0.2, -0.5, 2.0), EffectSpec("cohesion", 0.02, 0.0, 1.0)]
    assert nx.opposite_ranges(effects) == {"clump_resolution": pytest.approx((-0.2, -0.1))}
    assert nx.opposite_ranges(effects, given={"clump_resolution": (0.1, 0.2)}) == {}
    cands = nx.load_condition_set(toy["next"]["candidates"])
    ranges = nx.parse_effect_ranges(None, setup.effects)
    one_sign = nx.design_next(setup, diag, cands, ranges)
    both = nx.design_next(setup, diag, cands, ranges, other_sign=nx.opposite_ranges(setup.effects))
    assert "lo_other" not in one_sign["state"]["sigma_now"]["clump_resolution"]
    st = both["state"]
    # from the weaker end to the stronger, as every range
    assert st["strength_ranges_other_sign"] == {"clump_resolution": pytest.approx([-0.1, -0.2])}
    assert "clump_resolution" in st["undecided"]
    # at the other sign the signature is the closed form's: a change of e by 0.1 s v at each
    # height, whitened by the record's sigma, beyond what a constant shift of e0 reproduces
    rows = [r for r in diag["rows"] if not r["heldout"]]
    v = np.sqrt(2 * 9.81 * np.array([r["condition"]["drop_height"] for r in rows]))
    sig = np.array([r["sigma"] for r in rows])
    eff = nx.row_efficiency([np.inf if r["dof"] is None else r["dof"] for r in rows])
    for end, s_ in (("lo", -0.1), ("hi", -0.2)):
        expect = nx.unmimicable_sigma((1.0 / sig)[:, None], 0.1 * s_ * v / sig, eff)
        assert st["sigma_now"]["clump_resolution"][end + "_other"] == pytest.approx(expect, rel=1e-6)
    # a candidate's gain counts each sign of clump resolution half, the one-signed effects whole
    lim = st["detection_limit_sigma"]

    def towards(a, b):
        return (min(b, lim) - min(a, lim)) / lim

    for p in both["protocol"]:
        now, aft = st["sigma_now"], p["sigma_after"]
        expect = sum(towards(now[n]["lo"], aft[n]["lo"]) for n in st["undecided"] if n != "clump_resolution")
        expect += 0.5 * (towards(now["clump_resolution"]["lo"], aft["clump_resolution"]["lo"])
                         + towards(now["clump_resolution"]["lo_other"], aft["clump_resolution"]["lo_other"]))
        assert p["gain"] == pytest.approx(expect, rel=1e-9)
    assert any(p["sigma_after"]["clump_resolution"]["lo_other"] > st["sigma_now"]["clump_resolution"]["lo_other"]
               for p in both["protocol"])
    md = nx.protocol_markdown(both)
    assert "| clump_resolution (other sign) | -0.1 - -0.2 |" in md


def test_an_effect_the_records_already_exclude_is_ruled_out_not_designed_for():
    setup, diag = _toy_diagnosis()
    cands = nx.load_condition_set(TOY["next"]["candidates"])
    # at 20x typical velocity restitution would move these two heights far past the limit
    ranges = nx.parse_effect_ranges("velocity_restitution=0.3:0.4", setup.effects)
    doc = nx.design_next(setup, diag, cands, ranges)
    assert doc["state"]["status"]["velocity_restitution"] == "ruled out at its range"
    assert doc["state"]["undecided"] == ["cohesion"]


def test_a_condition_a_held_out_pattern_matches_is_not_offered():
    setup, diag = _toy_diagnosis(case_name="vr_mimic")
    cands = nx.load_condition_set(TOY["next"]["candidates"])
    ranges = nx.parse_effect_ranges(None, setup.effects)
    doc = nx.design_next(setup, diag, cands, ranges, heldout=[{"drop_height": 0.15}, {"drop_height": 1.0}])
    assert {"candidate": "inclined_plate[drop_height=1.0]", "why": "matches a held-out pattern"} in doc["not_offered"]
    assert "inclined_plate[drop_height=1.0]" not in [c["candidate"] for c in doc["candidates"]]
    # the held-out records' condition, measured already, is not offered either
    assert "inclined_plate[drop_height=0.15]" in [r["candidate"] for r in doc["not_offered"]]


def test_a_set_with_every_candidate_measured_or_held_out_says_it_has_none_left():
    setup, diag = _toy_diagnosis(case_name="vr_mimic")
    cands = nx.load_condition_set([dict(TOY["next"]["candidates"][0], vary={"drop_height": [0.1, 0.15, 1.0]})])
    ranges = nx.parse_effect_ranges(None, setup.effects)
    doc = nx.design_next(setup, diag, cands, ranges, heldout=[{"drop_height": 0.15}, {"drop_height": 1.0}])
    assert doc["protocol"] == [] and doc["state"]["offered"] == 0 and len(doc["not_offered"]) == 3
    assert doc["state"]["undecided"]   # something is left to find, but not with this set
    md = nx.protocol_markdown(doc)
    assert "No candidate in the set is left to offer" in md and "adds to an undecided" not in md


def test_the_loop_stops_when_the_set_has_no_candidate_left(tmp_path):
    cand = dict(TOY["next"]["candidates"][0], vary={"drop_height": [1.0]})
    cases = dict(TOY, next={"max_added": 2, "candidates": [cand]}, cases=[TOY["cases"][2]])
    path = tmp_path / "cases.yaml"
    path.write_text(yaml.safe_dump(cases))
    assert cli.main(["validate", "--cases", str(path), "--out", str(tmp_path / "out")]) == 0
    nd = json.loads((tmp_path / "out" / "validation.json").read_text())["cases"][0]["next_design"]
    assert nd["conditions_added"] == 1 and nd["stopped"] == nx.NOTHING_LEFT



# ---------------------------------------------------------------- the loop and the command


def test_the_loop_in_a_twin_study_finds_what_the_design_could_not_see(tmp_path):
    path = tmp_path / "cases.yaml"
    path.write_text(yaml.safe_dump(TOY))
    assert cli.main(["validate", "--cases", str(path), "--out", str(tmp_path / "out")]) == 0
    doc = json.loads((tmp_path / "out" / "validation.json").read_text())
    by = {c["name"]: c for c in doc["cases"]}
    for name in ("vr", "coh"):
        nd = by[name]["next_design"]
        # below the limit with the two heights, found after one or two added conditions (the
        # loop goes on after a claim whose strength is not yet settled, while the budget lasts)
        assert nd["before"]["detectable"] is False and nd["before"]["verdict"] == "none"
        assert 1 <= nd["conditions_added"] <= 2
        assert nd["stopped"] in ("identified", "budget spent, strength unsettled")
        assert by[name]["verdict"] == by[name]["effect"] and abs(by[name]["strength_error"]) <= 0.3
        assert nd["steps"][-1]["verdict"] == by[name]["effect"]
    # a claim whose strength is not settled gets the condition that narrows it: cohesion, claimed
    # after the first added condition, is a target of the second design, and its se falls
    coh = by["coh"]["next_design"]["steps"]
    assert coh[0]["verdict"] == "cohesion" and coh[1]["unsettled"] == ["cohesion"]
    assert coh[1]["strength_se"] < coh[0]["strength_se"]
    second = json.loads((tmp_path / "out" / "coh" / "next_2.json").read_text())
    assert second["state"]["status"]["cohesion"] == "identified, strength unsettled"
    assert second["protocol"][0]["sigma_after"]["cohesion"]["lo"] > second["state"]["sigma_now"]["cohesion"]["lo"]
    # the null case may add conditions, but no claim comes of them
    assert by["null"]["verdict"] == "none" and by["null"]["next_design"]["stopped"] == "budget spent"
    # the mimic case is resolved by what the design recommended
    assert by["vr_mimic"]["next_design"]["before"]["true_effect_identifiable"] is False
    assert by["vr_mimic"]["verdict"] == "velocity_restitution" and by["vr_mimic"]["mimic_reported_correctly"] is True
    s = doc["summary"]["next_design"]
    assert s["below_limit_cases"] == 2 and s["below_limit_identified_rate"] == 1.0
    assert all(s["bars"][k] for k in ("below_limit_identified_rate>=0.5", "no_false_alarm_added",
                                      "mimic_resolved_by_recommendation"))
    # the records added are in the case's measurements, seeds after the design's
    recs = yaml.safe_load((tmp_path / "out" / "vr" / "measurements.yaml").read_text())["records"]
    assert len(recs) == 2 + by["vr"]["next_design"]["conditions_added"]
    # each design the loop made is kept in the case's folder, the one after the budget too
    assert (tmp_path / "out" / "null" / "next_3.md").read_text().startswith("# The next experiment")
    first = json.loads((tmp_path / "out" / "vr" / "next_1.json").read_text())
    assert first["protocol"][0]["candidate"] == by["vr"]["next_design"]["steps"][0]["added"]
    md = (tmp_path / "out" / "validation.md").read_text()
    assert "## The next experiment, measured on the truth" in md and "| vr | velocity_restitution" in md
    # --next-budget 0 switches the loop off: the verdicts are the design's alone
    assert cli.main(["validate", "--cases", str(path), "--out", str(tmp_path / "off"), "--only", "vr",
                     "--next-budget", "0"]) == 0
    off = json.loads((tmp_path / "off" / "validation.json").read_text())
    assert off["cases"][0]["verdict"] == "none" and "next_design" not in off["cases"][0]


def test_a_case_found_with_the_design_adds_nothing(tmp_path):
    cases = dict(TOY, design=[dict(d, condition={"drop_height": h}) for d, h in
                              zip(TOY["design"] * 3, (0.01, 0.1, 1.0))],
                 cases=[{"name": "vr_strong", "effect": "velocity_restitution", "strength": 0.05, "seed": 5}])
    path = tmp_path / "cases.yaml"
    path.write_text(yaml.safe_dump(cases))
    assert cli.main(["validate", "--cases", str(path), "--out", str(tmp_path / "out")]) == 0
    c = json.loads((tmp_path / "out" / "validation.json").read_text())["cases"][0]
    assert c["verdict"] == "velocity_restitution" and c["next_design"]["steps"] == []
    assert c["next_design"]["stopped"] == "identified"


def test_gap_next_command_writes_the_protocol(tmp_path, capsys):
    from warpdem.gap.validate import make_setup, twin_records
    from warpdem.measure.records import save_records

    base = tmp_path / "base.yaml"
    # the base file's range of cohesion stands beside the one --effects gives velocity restitution
    base.write_text(yaml.safe_dump({**{k: v for k, v in TOY.items() if k not in ("design", "cases")},
                                    "next": {**TOY["next"], "ranges": {"cohesion": [0.005, 0.01]}}}))
    setup = make_setup(TOY)
    recs = twin_records(setup, TOY["design"], TOY["cases"][0], np.random.default_rng(3))
    save_records(tmp_path / "m.yaml", recs)
    out = tmp_path / "next"
    assert cli.main(["next", "--measurements", str(tmp_path / "m.yaml"), "--base", str(base),
                     "--effects", "velocity_restitution=0.01:0.02,cohesion", "--out", str(out), "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    doc = json.loads((out / "next.json").read_text())
    assert printed["protocol"][0]["candidate"] == doc["protocol"][0]["candidate"]
    assert doc["state"]["strength_ranges"]["velocity_restitution"] == [0.01, 0.02]
    assert doc["state"]["strength_ranges"]["cohesion"] == [0.005, 0.01]
    assert len(doc["protocol"]) == 3 and doc["metadata"]["seed"] == 1 and "git_revision" in doc["metadata"]
    assert (out / "next.md").read_text().startswith("# The next experiment")
    # run again: every simulation is read back
    assert cli.main(["next", "--measurements", str(tmp_path / "m.yaml"), "--base", str(base),
                     "--out", str(out)]) == 0
    assert json.loads((out / "next.json").read_text())["inputs"]["simulations"] == 0


@pytest.mark.parametrize("extra, match", [
    (["--effects", "velocity_restitution=2:1"], r"strength range of velocity_restitution"),
    (["--conditions", "no_such_set"], r"--conditions = 'no_such_set': not a shipped condition set nor a file"),
    (["--top", "0"], r"--top = 0"),
    (["--effects", "gravity"], r"'gravity' is not an effect"),
])
def test_gap_next_refuses_bad_input_before_any_work(tmp_path, capsys, extra, match):
    import re

    base = tmp_path / "base.yaml"
    base.write_text(yaml.safe_dump({k: v for k, v in TOY.items() if k not in ("design", "cases")}))
    m = tmp_path / "m.yaml"
    m.write_text(yaml.safe_dump({"format": "warpdem-measurements", "version": 1, "records": [
        {"id": "r", "experiment": "inclined_plate", "observable": "restitution", "value": 0.4, "cv_percent": 3.0,
         "n_repeats": 25, "source": "lab", "condition": {"drop_height": 0.1}}]}))
    assert cli.main(["next", "--measurements", str(m), "--base", str(base), "--out", str(tmp_path / "o")]
                    + extra) == 2
    err = capsys.readouterr().err
    assert re.search(match, err) and "Traceback" not in err and not (tmp_path / "o").exists()


def test_a_bad_next_section_in_a_cases_file_names_the_field(tmp_path, capsys):
    from warpdem.gap.validate import load_cases

    for nxt, match in [({"candidates": "nope"}, r"next\.candidates = 'nope'"),
                       ({"candidates": "inclined_plate_sphere_ci", "max_added": 9}, r"next\.max_added = 9"),
                       ({"candidates": "inclined_plate_sphere_ci", "ranges": {"cohesion": [1]}},
                        r"next\.ranges\.cohesion"),
                       ({"max_added": 1}, r"next\.candidates is missing")]:
        path = tmp_path / "c.yaml"
        path.write_text(yaml.safe_dump(dict(TOY, next=nxt)))
        with pytest.raises(ConfigError, match=match):
            load_cases(path)
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump({k: v for k, v in TOY.items() if k != "next"}))
    assert cli.main(["validate", "--cases", str(path), "--out", str(tmp_path / "o"), "--next-budget", "1"]) == 2
    assert "has no `next` section (the condition set the design picks from); allowed: name a set with " \
           "--next-conditions SET (shipped: ['inclined_plate_sphere_ci'," in capsys.readouterr().err


def test_next_conditions_runs_the_loop_on_a_cases_file_without_a_next_section(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump({k: v for k, v in TOY.items() if k != "next"}))
    sets = tmp_path / "set.yaml"
    sets.write_text(yaml.safe_dump({"format": nx.FORMAT, "version": 1, "candidates": TOY["next"]["candidates"]}))
    assert cli.main(["validate", "--cases", str(path), "--out", str(tmp_path / "o"), "--only", "coh",
                     "--next-conditions", str(sets), "--next-budget", "1"]) == 0
    c = json.loads((tmp_path / "o" / "validation.json").read_text())["cases"][0]
    assert c["next_design"]["max_added"] == 1 and c["next_design"]["conditions_added"] == 1
    assert c["next_design"]["steps"][0]["added"] == "inclined_plate[drop_height=0.01]"


def test_a_noisy_candidate_carries_its_simulation_noise_into_the_sigma_it_would_reach():
    noisy = dict(TOY, simulator={"kind": "toy", "noise": 0.01}, seeds=[1, 2], noise_seeds=[3, 4, 5])
    setup, diag = _toy_diagnosis(noisy)
    cands = nx.load_condition_set(TOY["next"]["candidates"])
    ranges = nx.parse_effect_ranges(None, setup.effects)
    quiet = nx.design_next(*_toy_diagnosis()[:2], cands, ranges)
    doc = nx.design_next(setup, diag, cands, ranges)
    by = {c["candidate"]: c for c in doc["candidates"]}
    top = by["inclined_plate[drop_height=1.0]"]
    # the sd over the five seeds at the base re-fit, not zero; and the record's sigma above the lab's alone
    assert top["simulation_sd"]["restitution"] > 0.002
    row = next(r for r in top["by_repeats"] if r["repeats"] == 25)
    lab = abs(top["base_reading"]["restitution"]) * 0.03 / 5
    assert row["sigma_of_records"][0] > lab * 1.05
    # so the same condition promises less than on the noise-free simulator
    q = next(r for r in next(c for c in quiet["candidates"] if c["candidate"] == top["candidate"])["by_repeats"]
             if r["repeats"] == 25)
    assert row["sigma"]["velocity_restitution"]["hi"] < q["sigma"]["velocity_restitution"]["hi"]


def test_a_candidate_the_simulator_cannot_run_is_not_offered_and_the_others_are(monkeypatch):
    setup, diag = _toy_diagnosis()
    real = setup.simulator.compute

    def no_high_drops(experiment, condition, theta, strengths, seed):
        if condition["drop_height"] > 0.5:
            raise ConfigError("drop_height: the particle leaves the plate")
        return real(experiment, condition, theta, strengths, seed)

    monkeypatch.setattr(setup.simulator, "compute", no_high_drops)
    cands = nx.load_condition_set(TOY["next"]["candidates"])
    doc = nx.design_next(setup, diag, cands, nx.parse_effect_ranges(None, setup.effects))
    assert any(r["candidate"] == "inclined_plate[drop_height=1.0]" and "leaves the plate" in r["why"]
               for r in doc["not_offered"])
    assert doc["protocol"] and all(p["condition"]["drop_height"] < 0.5 for p in doc["protocol"])


def test_where_each_repeat_is_a_run_the_repeats_average_the_truths_scatter_too():
    """A pile is repeated by making another pile: in a twin study the truth is the mean of as many
    runs as the lab's repeats (at least its replicates), and that scatter is the lab's part of a
    record's sigma, which more repeats reduce. Closed form on the noisy toy."""
    assert nx.truth_runs(True, 5, 20) == 20 and nx.truth_runs(True, 5, 3) == 5 and nx.truth_runs(False, 5, 20) == 5
    noisy = dict(TOY, simulator={"kind": "toy", "noise": 0.01}, seeds=[1, 2], noise_seeds=[3, 4, 5])
    setup, diag = _toy_diagnosis(noisy)
    ranges = nx.parse_effect_ranges(None, setup.effects)
    entry = dict(TOY["next"]["candidates"][0], vary={"drop_height": [1.0]})
    docs = {per_run: nx.design_next(setup, diag, nx.load_condition_set([dict(entry, repeat_is_a_run=per_run)]),
                                    ranges, sampling_replicates=3) for per_run in (False, True)}
    for per_run, doc in docs.items():
        (cand,) = doc["candidates"]
        sd, y = cand["simulation_sd"]["restitution"], cand["base_reading"]["restitution"]
        assert sd > 0.002
        for row in cand["by_repeats"]:
            n = row["repeats"]
            reading = (abs(y) * 0.03) ** 2 / n
            truth = sd ** 2 / (max(3, n) if per_run else 3)
            lab = reading + truth if per_run else reading
            assert row["sigma_lab"][0] == pytest.approx(math.sqrt(lab), rel=1e-9)
            assert row["sigma_of_records"][0] == pytest.approx(math.sqrt(reading + truth + sd ** 2 / 5), rel=1e-9)
        assert doc["protocol"][0]["repeat_is_a_run"] is per_run
    with pytest.raises(ConfigError, match=r"repeat_is_a_run = 'yes'; allowed: true or false"):
        nx.load_condition_set([dict(entry, repeat_is_a_run="yes")])
    with pytest.raises(ConfigError, match=r"each repeat is a run \(repeat_is_a_run\); allowed: at most 100"):
        nx.load_condition_set([dict(entry, repeat_is_a_run=True, repeats=[10, 200])])


def test_the_loop_makes_one_truth_run_per_repeat_where_each_repeat_is_a_run(tmp_path):
    from warpdem.gap.validate import truth_seeds

    cand = dict(TOY["next"]["candidates"][0], repeat_is_a_run=True, repeats=[10])
    cases = dict(TOY, simulator={"kind": "toy", "noise": 0.01}, truth_replicates=2,
                 next={"max_added": 1, "candidates": [cand]}, cases=[TOY["cases"][0]])
    # a design row may state its own count too
    cases["design"] = [dict(cases["design"][0], truth_replicates=4), cases["design"][1]]
    path = tmp_path / "cases.yaml"
    path.write_text(yaml.safe_dump(cases))
    assert cli.main(["validate", "--cases", str(path), "--out", str(tmp_path / "out")]) == 0
    recs = yaml.safe_load((tmp_path / "out" / "vr" / "measurements.yaml").read_text())["records"]
    seeds = [yaml.safe_load(r["source"].split("truth seeds ")[1]) for r in recs]
    assert [len(s) for s in seeds] == [4, 2, 10]
    assert seeds[0][:2] == truth_seeds(TOY["cases"][0], 2, 2)[0]   # the first replicates' seeds kept
    assert seeds[2] == truth_seeds(TOY["cases"][0], 1, 10, first=2)[0]
    bad = dict(cases, design=[dict(cases["design"][0], truth_replicates=0)])
    path.write_text(yaml.safe_dump(bad))
    with pytest.raises(ConfigError, match=r"design\[0\].truth_replicates = 0; allowed: an integer in \[1, 100\]"):
        from warpdem.gap.validate import load_cases
        load_cases(str(path))


def test_a_design_says_how_many_simulations_it_has_to_run_and_how_long_they_would_take():
    from warpdem.gap.simulator import ToySimulator

    sim = ToySimulator()
    req = [("inclined_plate", {"drop_height": h}, {"e": 0.4}, {}, 1) for h in (0.1, 0.2, 0.3)]
    sim.simulate(*req[0])
    sim.wall_by_experiment["inclined_plate"] = [4, 10.0]   # 2.5 s a run, as if timed
    assert sim.time_to_run(req + req[1:]) == (2, pytest.approx(5.0))   # distinct, uncached only
    sim.jobs = 2
    assert sim.time_to_run(req)[1] == pytest.approx(2.5)
    assert sim.time_to_run([("incline_sliding", {}, {}, {}, 1)]) == (1, None)   # no run of it yet
    lines = []
    setup, diag = _toy_diagnosis()
    setup.log = lines.append
    nx.design_next(setup, diag, nx.load_condition_set(TOY["next"]["candidates"]),
                   nx.parse_effect_ranges(None, setup.effects))
    (line,) = [x for x in lines if "candidate conditions" in x]
    assert re.search(r"points, \d+ simulations to run \(about .+ at this run's pace\)$", line), line
