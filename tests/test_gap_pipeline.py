"""The diagnosis pipeline and `warpdem gap validate` end to end on the closed-form ToySimulator
(same interface as the real one): identification, null, mimicable, and the output files."""

import json

import numpy as np
import pytest
import yaml

from warpdem.errors import ConfigError
from warpdem.gap import cli

DESIGN = [{"experiment": "inclined_plate", "condition": {"drop_height": h},
           "observables": ["restitution", "landing_distance_s2"], "cv_percent": 3.0, "n_repeats": 25,
           "heldout": h == 0.8} for h in (0.02, 0.05, 0.2, 0.4, 0.8)]
CASES = {
    "format": "warpdem-gap-cases", "version": 1, "simulator": {"kind": "toy", "noise": 0.0},
    "parameters": [{"name": "e", "step": 0.02, "low": 0.05, "high": 0.95},
                   {"name": "mu", "step": 0.05, "low": 0.0, "high": 1.5}],
    "effects": [{"name": "velocity_restitution", "typical": 0.02, "low": 0.0, "high": 0.5},
                {"name": "cohesion", "typical": 0.02, "low": 0.0, "high": 1.0},
                {"name": "rolling_type", "typical": 1.0, "low": 0.0, "high": 1.0}],
    "seeds": [1, 2], "gn_steps": 3, "design": DESIGN,
    "cases": [
        {"name": "vr", "effect": "velocity_restitution", "strength": 0.05, "seed": 1},
        {"name": "coh", "effect": "cohesion", "strength": 0.03, "seed": 2},
        {"name": "null_a", "effect": "none", "seed": 3},
        {"name": "vr_mimic", "effect": "velocity_restitution", "strength": 0.05, "seed": 4,
         "expect": "not_identifiable",
         "heldout": [{"drop_height": h} for h in (0.02, 0.05, 0.4, 0.8)]},
    ]}


def test_validate_on_toy_simulator(tmp_path):
    path = tmp_path / "cases.yaml"
    path.write_text(yaml.safe_dump(CASES))
    assert cli.main(["validate", "--cases", str(path), "--out", str(tmp_path / "out")]) == 0
    doc = json.loads((tmp_path / "out" / "validation.json").read_text())
    by = {c["name"]: c for c in doc["cases"]}
    assert by["vr"]["verdict"] == "velocity_restitution" and by["coh"]["verdict"] == "cohesion"
    # toy noise-free simulator, measurement noise 0.6 %: strength within 15 %
    assert abs(by["vr"]["strength_error"]) < 0.15 and abs(by["coh"]["strength_error"]) < 0.15
    # and the strength's standard error describes that error: only the measurement noise moves the
    # fit here, so (read - truth) / se is about standard normal (|.| < 3 fails an se 10x too small)
    for name in ("vr", "coh"):
        assert by[name]["recovered_strength_se"] > 0 and abs(by[name]["strength_error_in_se"]) < 3.0, by[name]
    assert by["null_a"]["verdict"] == "none"
    assert by["vr_mimic"]["verdict"] != "velocity_restitution"
    assert by["vr_mimic"]["true_effect_identifiable"] is False
    diag = json.loads((tmp_path / "out" / "vr_mimic" / "diagnosis.json").read_text())
    vr = next(r for r in diag["ranking"] if r["effect"] == "velocity_restitution")
    # one drop height: its signature departs most from e's at the farthest drop height
    assert vr["separating_condition"] in ("inclined_plate[drop_height=0.02]", "inclined_plate[drop_height=0.8]")
    for key in ("gap_before", "structural_gap", "ranking", "added_effect", "gap_after", "gap_after_heldout",
                "verdict"):
        assert key in diag
    s = doc["summary"]
    assert by["vr"]["detectable"] and by["coh"]["detectable"] and s["below_detection_limit"] == []
    assert by["vr"]["unmimicable_sigma_at_strength"] > by["vr"]["detection_limit_sigma"] > 3.0
    assert s["identification_rate"] == 1.0 and s["false_alarm_rate"] == 0.0
    assert s["median_heldout_shrinkage"] > 0.7
    report = (tmp_path / "out" / "vr" / "report.md").read_text()
    diag_vr = json.loads((tmp_path / "out" / "vr" / "diagnosis.json").read_text())
    assert report.startswith("# Sim-to-real gap diagnosis")
    assert "Strength of velocity_restitution re-fitted by simulation" in report and "standard error" in report
    corr = diag_vr["added_strength_correlation"]
    # (None: a parameter these records do not move has no variance to correlate)
    assert set(corr) == {p["name"] for p in CASES["parameters"]}
    known = [v for v in corr.values() if v is not None]
    assert known and all(abs(v) <= 1 + 1e-9 for v in known)
    assert "It trades most with" in report
    # noise-free toy: the re-fit and the screen read the same strength, no warning
    assert diag_vr["added_strength_disagreement_sigma"] < 2.0 and diag_vr["added_strength_warning"] is None
    assert by["vr"]["strength_warned"] is False
    assert "no profile records" in report and not (tmp_path / "out" / "vr" / "residual_profiles.png").exists()
    assert (tmp_path / "out" / "vr" / "gap_map.png").stat().st_size > 1000
    assert doc["complete"] is True and doc["cases_done"] == doc["cases_total"] == 4


def test_a_study_stopped_half_way_keeps_the_cases_it_finished(tmp_path, monkeypatch):
    from warpdem.gap import validate

    real = validate.run_case

    def stops_at_the_third(setup, data, case, out_dir):
        if case["name"] == "null_a":
            raise KeyboardInterrupt
        return real(setup, data, case, out_dir)

    monkeypatch.setattr(validate, "run_case", stops_at_the_third)
    path = tmp_path / "cases.yaml"
    path.write_text(yaml.safe_dump(CASES))
    with pytest.raises(KeyboardInterrupt):
        cli.main(["validate", "--cases", str(path), "--out", str(tmp_path / "out")])
    doc = json.loads((tmp_path / "out" / "validation.json").read_text())
    assert doc["complete"] is False and doc["cases_done"] == 2 and doc["cases_total"] == 4
    assert [c["name"] for c in doc["cases"]] == ["vr", "coh"]
    assert "Partial: 2 of 4 cases" in (tmp_path / "out" / "validation.md").read_text()


def test_bad_cases_file_names_the_field(tmp_path):
    bad = dict(CASES, cases=[{"name": "x", "effect": "gravity_waves", "seed": 1, "strength": 1.0}])
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(bad))
    with pytest.raises(ConfigError, match=r"cases\[0\]\.effect = 'gravity_waves'"):
        from warpdem.gap.validate import load_cases
        load_cases(path)


def test_worker_processes_give_the_same_diagnosis(tmp_path):
    """--jobs 2 runs the independent simulations in two spawned workers: the same numbers as one
    process, every point simulated once (the cache), and the same count of simulations."""
    from warpdem.gap.diagnose import diagnose
    from warpdem.gap.validate import make_setup, twin_records

    data = dict(CASES, simulator={"kind": "toy", "noise": 0.01})
    out = {}
    for jobs in (1, 2):
        setup = make_setup(data, jobs=jobs)
        try:
            recs = twin_records(setup, DESIGN, CASES["cases"][0], np.random.default_rng(5))
            d = diagnose(recs, setup, heldout=[{"drop_height": 0.8}])
        finally:
            setup.simulator.close()
        d.pop("arrays")
        assert d["simulations"].pop("simulation_time_s") > 0   # the one field that may differ
        out[jobs] = (d, setup.simulator.runs, [r.value for r in recs])
    (d1, runs1, v1), (d2, runs2, v2) = out[1], out[2]
    assert v1 == v2 and runs1 == runs2
    assert json.dumps(d1, sort_keys=True, default=str) == json.dumps(d2, sort_keys=True, default=str)
    assert d1["verdict"] == "velocity_restitution"


@pytest.mark.parametrize("jobs", [0, -1, 2.5, True])
def test_bad_jobs_names_the_field(jobs):
    from warpdem.gap.simulator import ToySimulator

    with pytest.raises(ConfigError, match=r"jobs = .*allowed: an integer in \[1, "):
        ToySimulator(jobs=jobs)


def test_validate_again_into_the_same_directory_reuses_every_simulation(tmp_path):
    """DIR/simulations keeps each simulation's observables (atomically written JSON): a second
    run (an interrupted one resumed, say) simulates nothing and gives the same diagnosis."""
    path = tmp_path / "cases.yaml"
    data = dict(CASES, simulator={"kind": "toy", "noise": 0.01}, cases=CASES["cases"][:2])
    path.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    docs = []
    for _ in range(2):
        assert cli.main(["validate", "--cases", str(path), "--out", str(out)]) == 0
        docs.append(json.loads((out / "validation.json").read_text()))
    first, second = docs
    assert first["inputs"]["simulations"] > 0 and first["inputs"]["simulations_reused"] == 0
    assert second["inputs"]["simulations"] == 0
    assert second["inputs"]["simulations_reused"] == first["inputs"]["simulations"]
    assert len(list((out / "simulations").glob("*.json"))) == first["inputs"]["simulations"]
    for a, b in zip(first["cases"], second["cases"]):
        a.pop("wall_time_s"), b.pop("wall_time_s")
        assert a == b


def test_disk_cache_round_trips_profiles_and_missing_values(tmp_path):
    from warpdem.gap.simulator import ToySimulator

    sim = ToySimulator()
    sim.use_disk_cache(tmp_path)
    key = ("x", 1)
    out = {"a": 0.1 + 0.2, "b": float("nan"), "c": None,
           "p": (np.array([0.0, 1e-3]), np.array([2.5, 1.0 / 3.0]))}
    sim._to_disk(key, out)
    fresh = ToySimulator()
    fresh.use_disk_cache(tmp_path)
    assert fresh._from_disk(key) and not fresh._from_disk(("x", 2))
    back = fresh.cache[key]
    assert back["a"] == out["a"] and np.isnan(back["b"]) and np.isnan(back["c"])
    np.testing.assert_array_equal(back["p"][0], out["p"][0])
    np.testing.assert_array_equal(back["p"][1], out["p"][1])


def test_results_of_other_code_are_not_reused(tmp_path):
    from warpdem.gap.simulator import ToySimulator
    from warpdem.run_info import code_fingerprint

    assert code_fingerprint() == code_fingerprint() and len(code_fingerprint()) == 16
    sim = ToySimulator()
    sim.use_disk_cache(tmp_path)
    sim._to_disk(("x", 1), {"a": 1.0})
    other = ToySimulator()
    other.use_disk_cache(tmp_path)
    other._code = "another version of the code"
    assert not other._from_disk(("x", 1))


def test_a_reading_the_truth_cannot_give_is_left_out_not_fatal():
    """The study's e is undefined where the group means fit no 45 deg rebound (found on the bench
    cases: a stem's 0.8 m steel drop with 16 throws). The lab would have no such reading, so the
    twin data leave it out (named in the case's `truth_missing`) and the diagnosis runs on the
    rest; only a truth with no reading at all is an error."""
    from warpdem.gap.diagnose import diagnose
    from warpdem.gap.simulator import ToySimulator
    from warpdem.gap.validate import make_setup, run_case, twin_records

    class NoReadingAt005(ToySimulator):
        def compute(self, experiment, condition, theta, strengths, seed):
            out = super().compute(experiment, condition, theta, strengths, seed)
            if condition["drop_height"] == 0.05 and strengths:
                out["restitution"] = None   # the truth (with its effect) gives no e there
            return out

    setup = make_setup(CASES)
    setup.simulator = NoReadingAt005()
    missing = []
    recs = twin_records(setup, DESIGN, CASES["cases"][0], np.random.default_rng(5), missing)
    assert missing == ["inclined_plate restitution at {'drop_height': 0.05}"]
    assert len(recs) == 2 * len(DESIGN) - 1
    assert not any(r.observable == "restitution" and r.condition == {"drop_height": 0.05} for r in recs)
    d = diagnose(recs, setup, heldout=[{"drop_height": 0.8}])
    assert d["verdict"] == "velocity_restitution"
    rec, _ = run_case(setup, CASES, CASES["cases"][0], None)
    assert rec["truth_missing"] == missing and rec["verdict"] == "velocity_restitution"

    class NoReadingAtAll(ToySimulator):
        def compute(self, experiment, condition, theta, strengths, seed):
            return {k: None for k in super().compute(experiment, condition, theta, strengths, seed)}

    setup.simulator = NoReadingAtAll()
    with pytest.raises(ConfigError, match="case vr: the truth gives no reading at all"):
        twin_records(setup, DESIGN, CASES["cases"][0], np.random.default_rng(5))


def _null_false_alarms(truth_replicates, n_cases=10):
    from warpdem.gap.validate import make_setup, run_case

    data = dict(CASES, simulator={"kind": "toy", "noise": 0.02}, seeds=[1, 2, 3],
                truth_replicates=truth_replicates)
    setup = make_setup(data)
    return [run_case(setup, data, {"name": f"null_{k}", "effect": "none", "seed": 20 + k}, None)[0]["false_alarm"]
            for k in range(n_cases)]


def test_noisy_truth_is_averaged_and_its_sampling_noise_stated():
    """A truth run is itself a noisy sample (a stem's e from 16 throws has a sd ~20x the lab's
    sigma of the mean, found on the bench cases). Adding the stated measurement noise to one run
    and stating only that sigma makes pure noise look like structural gap: with simulation noise
    0.02 against a sigma of ~0.003, most null cases claim an effect. The truth is now the mean of
    `truth_replicates` runs and its stated uncertainty includes their sampling noise: the null
    cases say none (bar: >= 90 %)."""
    assert sum(_null_false_alarms(1)) >= 3          # the failure this guards against
    assert sum(_null_false_alarms(4)) <= 1


def test_truth_replicates_mean_and_uncertainty():
    from warpdem.gap.validate import make_setup, truth_seeds, twin_records

    data = dict(CASES, simulator={"kind": "toy", "noise": 0.02}, truth_replicates=5)
    setup = make_setup(data)
    case = CASES["cases"][0]
    recs = twin_records(setup, DESIGN, case, np.random.default_rng(5), replicates=5)
    seeds = truth_seeds(case, len(DESIGN), 5)
    assert len({s for row in seeds for s in row}) == 5 * len(DESIGN)
    for rec in recs:
        j = next(j for j, d in enumerate(DESIGN) if d["condition"] == rec.condition)
        runs = np.array([setup.simulator.compute("inclined_plate", DESIGN[j]["condition"], {},
                                                 {case["effect"]: case["strength"]}, s)[rec.observable]
                         for s in seeds[j]])
        stated = abs(rec.value) * 0.03 / 5.0          # cv 3 %, 25 repeats
        assert rec.uncertainty == pytest.approx(np.hypot(stated, runs.std(ddof=1) / np.sqrt(5)), rel=1e-12)
        assert abs(rec.value - runs.mean()) < 5 * stated   # the mean plus noise at the stated sigma


def test_seed_independent_conditions_are_simulated_at_one_seed():
    """Where the base model's replicates are identical (the noise-free toy; a single leaf sliding
    down a plate), every other point is simulated at the first seed only (its replicate mean is
    that seed's value)."""
    from warpdem.gap.diagnose import diagnose
    from warpdem.gap.validate import make_setup, twin_records

    setup = make_setup(CASES)
    recs = twin_records(setup, DESIGN, CASES["cases"][0], np.random.default_rng(5))
    d = diagnose(recs, setup, heldout=[{"drop_height": 0.8}])
    at_seed2 = [k for k in setup.simulator.cache if k[-1] == 2]
    assert len(at_seed2) == len(DESIGN)           # the replicates that showed it, nothing more
    assert d["verdict"] == "velocity_restitution"


def test_a_nonlinear_effect_is_differenced_at_a_strength_its_records_can_take(monkeypatch):
    """A saturating effect (e -= 0.1 (1 - exp(-s / 0.002)) at a 0.5 m/s^-scale: cohesion-like, a
    typical strength far past saturation) differenced at its typical strength gives a secant ten
    times too flat: the linear evidence that ranks the effects misjudges its strength ~9-fold (the
    re-calibration by simulation of this noise-free toy still finds it; on the bench stems it did
    not). The diagnosis cuts the step until the signature moves the records by at most
    ~2 SIGNATURE_CAP sigma: the evidence is then right within 30 %."""
    import math

    from warpdem.gap import diagnose as diag_mod
    from warpdem.gap.simulator import ToySimulator
    from warpdem.gap.validate import make_setup, run_case

    class Saturating(ToySimulator):
        def compute(self, experiment, condition, theta, strengths, seed):
            st = dict(strengths or {})
            s = st.pop("cohesion", 0.0)
            out = super().compute(experiment, condition, theta, st, seed)
            v = math.sqrt(2 * 9.81 * float(condition["drop_height"]))
            de = 0.1 * (1.0 - math.exp(-s / 0.002)) / v
            out["restitution"] -= de
            for k in ("landing_distance_s1", "landing_distance_s2"):
                out[k] *= 1.0 - de / (out["restitution"] + de)
            return out

    data = dict(CASES, cases=[{"name": "coh", "effect": "cohesion", "strength": 0.0005, "seed": 2}])
    errors = {}
    for cap in (float("inf"), diag_mod.SIGNATURE_CAP):
        monkeypatch.setattr(diag_mod, "SIGNATURE_CAP", cap)
        setup = make_setup(data)
        setup.simulator = Saturating()
        rec, d = run_case(setup, data, data["cases"][0], None)
        coh = next(r for r in d["ranking"] if r["effect"] == "cohesion")
        errors[cap] = (rec["verdict"], abs(rec["strength_error"]), coh["signature_strength"],
                       abs(coh["strength_estimate"] / 0.0005 - 1.0))
    flat, cut = errors[float("inf")], errors[diag_mod.SIGNATURE_CAP]
    assert flat[2] == 0.02 and cut[2] < 0.002          # the step was cut
    assert cut[0] == "cohesion" and cut[1] < 0.3
    assert cut[3] < 0.3 < flat[3]    # the linear evidence's strength: right only with the cut step


def test_a_case_the_simulator_cannot_run_is_recorded_and_the_study_goes_on(tmp_path, monkeypatch):
    """Found on the bench cases: polydispersity 0.25 makes the largest stems too long for the
    plate's spacing, a ConfigError in the truth's simulation, which ended the whole study. Now
    the case is recorded with its error, left out of the rates, and the other cases run."""
    from warpdem.gap import validate
    from warpdem.gap.simulator import ToySimulator

    class RefusesBigCohesion(ToySimulator):
        def compute(self, experiment, condition, theta, strengths, seed):
            if (strengths or {}).get("cohesion", 0.0) > 0.025:
                raise ConfigError("scale.inclined_plate.spacing = 0.15 m is too small for this particle")
            return super().compute(experiment, condition, theta, strengths, seed)

    real_make = validate.make_setup

    def make_setup(*a, **k):
        setup = real_make(*a, **k)
        setup.simulator = RefusesBigCohesion()
        return setup

    monkeypatch.setattr(validate, "make_setup", make_setup)
    path = tmp_path / "cases.yaml"
    path.write_text(yaml.safe_dump(dict(CASES, cases=CASES["cases"][:3])))
    assert cli.main(["validate", "--cases", str(path), "--out", str(tmp_path / "out")]) == 0
    doc = json.loads((tmp_path / "out" / "validation.json").read_text())
    by = {c["name"]: c for c in doc["cases"]}
    assert "too small" in by["coh"]["error"] and by["vr"]["verdict"] == "velocity_restitution"
    assert by["null_a"]["verdict"] == "none"
    s = doc["summary"]
    assert s["failed_cases"] == [{"name": "coh", "error": by["coh"]["error"]}]
    assert s["cases"] == 2 and s["identifiable_cases"] == 1 and s["identification_rate"] == 1.0
    assert "could not run" in (tmp_path / "out" / "validation.md").read_text()


def test_a_threshold_effect_is_estimated_on_its_simulated_response_curve():
    """Cohesion-like threshold (nothing below s = 0.01, then e -= 2 (s - 0.01) / v), as the bench
    cohesion behaved: its signature at the typical 0.02 moves the records so far that the step is
    cut, to 0.0082, below the threshold, where the effect does nothing: a derivative there sees
    no effect at all (the bench's cohesion cases came out 'none', strength 0). The estimate on the
    simulated response ladder (0.0082, 0.02 and 2x typical) finds it, truth 0.03, within 10 %."""
    import math

    from warpdem.gap.simulator import ToySimulator
    from warpdem.gap.validate import make_setup, run_case

    class Threshold(ToySimulator):
        def compute(self, experiment, condition, theta, strengths, seed):
            st = dict(strengths or {})
            s = st.pop("cohesion", 0.0)
            out = super().compute(experiment, condition, theta, st, seed)
            de = 2.0 * max(s - 0.01, 0.0) / math.sqrt(2 * 9.81 * float(condition["drop_height"]))
            out["restitution"] -= de
            for k in ("landing_distance_s1", "landing_distance_s2"):
                out[k] *= 1.0 - de / (out["restitution"] + de)
            return out

    data = dict(CASES, cases=[{"name": "coh", "effect": "cohesion", "strength": 0.03, "seed": 2}])
    setup = make_setup(data)
    setup.simulator = Threshold()
    rec, d = run_case(setup, data, data["cases"][0], None)
    coh = next(r for r in d["ranking"] if r["effect"] == "cohesion")
    ladder = coh["response_ladder"]
    assert [k["strength"] for k in ladder] == [0.0082, 0.02, 0.04]
    assert ladder[0]["sigma"] == 0.0 and ladder[1]["sigma"] > 10.0     # below the threshold: nothing
    assert rec["verdict"] == "cohesion" and abs(coh["strength_estimate"] / 0.03 - 1.0) < 0.1
    assert abs(rec["recovered_strength"] / 0.03 - 1.0) < 0.1     # the re-calibration by simulation
    assert rec["detectable"] and rec["unmimicable_sigma_at_strength"] > rec["detection_limit_sigma"]


def test_ladder_extension_goes_to_twice_typical_and_the_other_side_within_bounds():
    from warpdem.gap.diagnose import EffectSpec, ladder_extension

    assert ladder_extension(EffectSpec("cohesion", 2e4, 0.0, 1e6)) == [4e4]
    assert ladder_extension(EffectSpec("rolling_type", 1.0, 0.0, 1.0)) == []        # typical is the top
    assert ladder_extension(EffectSpec("polydispersity", 0.15, 0.0, 0.2)) == [0.2]
    assert ladder_extension(EffectSpec("clump_resolution", 0.5, -0.4, 2.0)) == [1.0, -0.4]
    assert ladder_extension(EffectSpec("open", 1.0, 0.0, None)) == [2.0]


def test_a_strength_that_loses_readings_is_left_off_the_ladder():
    """At 2x typical the toy's s2 reading is lost (as the bench leaf stops sliding under strong
    cohesion); counted as "no change" it would bend the response curve back to zero. It is left
    off the ladder, the estimate stands on the other knots and goes no further than the last one
    with every reading (0.02): beyond it the curve is unknown."""
    from warpdem.gap.simulator import ToySimulator
    from warpdem.gap.validate import make_setup, run_case

    class LosesS2(ToySimulator):
        def compute(self, experiment, condition, theta, strengths, seed):
            out = super().compute(experiment, condition, theta, strengths, seed)
            if (strengths or {}).get("cohesion", 0.0) >= 0.035:
                out["landing_distance_s2"] = float("nan")
            return out

    data = dict(CASES, cases=[{"name": "coh", "effect": "cohesion", "strength": 0.018, "seed": 2}])
    setup = make_setup(data)
    setup.simulator = LosesS2()
    logs = []
    setup.log = logs.append
    rec, d = run_case(setup, data, data["cases"][0], None)
    coh = next(r for r in d["ranking"] if r["effect"] == "cohesion")
    assert 0.04 not in [k["strength"] for k in coh["response_ladder"]]
    assert any("cohesion at strength 0.04 loses" in m for m in logs)
    assert rec["verdict"] == "cohesion" and abs(coh["strength_estimate"] / 0.018 - 1.0) < 0.1
    # a truth past the last full knot is estimated at that knot, not on a guessed continuation
    data["cases"][0]["strength"] = 0.03
    rec, d = run_case(setup, data, data["cases"][0], None)
    assert next(r for r in d["ranking"] if r["effect"] == "cohesion")["strength_estimate"] == pytest.approx(0.02)


def test_the_verdict_is_confirmed_by_simulation_not_taken_from_the_linear_screen():
    """A toy 'cohesion' that copies velocity restitution's response at theta0 at the strengths the
    screen simulates (its ladder: typical and twice typical) and does nothing anywhere else: the
    linear screen cannot tell the two apart; re-fitted by simulation (from the base fit and from
    the base parameters at the screen's strength), only velocity restitution lowers the deviance."""
    import math

    from warpdem.gap.simulator import ToySimulator
    from warpdem.gap.validate import make_setup, run_case

    class Impostor(ToySimulator):
        def compute(self, experiment, condition, theta, strengths, seed):
            st = dict(strengths or {})
            s = st.pop("cohesion", 0.0)
            th = {**self.theta0, **(theta or {})}
            on_ladder = any(abs(s - k * 0.02) < 1e-12 for k in (1, 2))   # CASES' typical cohesion: 0.02
            if on_ladder and all(abs(th[k] - self.theta0[k]) < 1e-12 for k in th):
                st["velocity_restitution"] = st.get("velocity_restitution", 0.0) + s
            return super().compute(experiment, condition, theta, st, seed)

    data = dict(CASES, cases=[{"name": "vr", "effect": "velocity_restitution", "strength": 0.05, "seed": 1}])
    setup = make_setup(data)
    setup.simulator = Impostor()
    rec, d = run_case(setup, data, data["cases"][0], None)
    assert d["screen_verdict"] in ({"ambiguous": ["velocity_restitution", "cohesion"]},
                                   {"ambiguous": ["cohesion", "velocity_restitution"]})
    tests = d["confirmation"]
    assert tests["cohesion"]["deviance_drop"] < 1.0 < tests["velocity_restitution"]["deviance_drop"]
    assert rec["verdict"] == "velocity_restitution" and d["added_effect"] == "velocity_restitution"
    assert math.isfinite(d["gap_after"]) and d["gap_after"] < d["gap_base_recalibrated"]


def test_an_unconverged_base_refit_is_continued_before_effects_are_judged_against_it():
    """One Gauss-Newton step inside a small trust radius cannot reach a truth whose e is far from
    the base: each effect's re-fit, starting where the base fit ends, would be credited with the
    base's own unfinished descent; the base is continued by the same steps and judged there."""
    from warpdem.gap.validate import make_setup, run_case

    data = dict(CASES, gn_steps=1, gn_trust_radius=0.5,
                cases=[{"name": "null_far", "effect": "none", "seed": 3, "theta_true": {"e": 0.52}}])
    setup = make_setup(data)
    logs = []
    setup.log = logs.append
    rec, d = run_case(setup, data, data["cases"][0], None)
    assert any("base re-fit continued" in m for m in logs)
    base = d["fits"]["base"]
    assert len([h for h in base["history"] if h["accepted"]]) == 3      # start + 1 step + 1 more
    # without the continuation each effect's extra step on theta read as a drop of ~65
    assert all(t["deviance_drop"] < 1.0 for t in d["confirmation"].values())
    assert rec["verdict"] == "none"


@pytest.mark.parametrize("e_true", [0.36, 0.40])
def test_a_drop_the_base_parameters_reach_alone_from_the_effects_theta_is_not_claimed(e_true):
    """A null truth whose e lies below the base's, behind a small trust radius: per step an
    effect's fit moves e and a strength that also lowers e, so it gets further than the base in
    the same steps and reads as a deviance drop of 20-60 (claimed, ambiguous, with one start).
    Re-fitted from that fit's theta, the base parameters alone get at least as far: no claim."""
    from warpdem.gap.validate import make_setup, run_case

    verdicts = {}
    for second_start in (False, True):
        data = dict(CASES, gn_steps=1, gn_trust_radius=0.5, confirm_second_start=second_start,
                    cases=[{"name": "null_low", "effect": "none", "seed": 3, "theta_true": {"e": e_true}}])
        logs = []
        setup = make_setup(data)
        setup.log = logs.append
        rec, d = run_case(setup, data, data["cases"][0], None)
        verdicts[second_start] = (rec["verdict"], d)
    one_start, two_starts = verdicts[False][1], verdicts[True][1]
    assert verdicts[False][0] != "none"
    assert min(t["deviance_drop"] for t in one_start["confirmation"].values()) > 10.0
    assert verdicts[True][0] == "none"
    base = two_starts["fits"]["base"]
    assert base["start"].endswith("'s theta") and "deviance" in base["other_start"]
    assert base["deviance"] < one_start["fits"]["base"]["deviance"]
    assert any("the base re-fitted from" in m for m in logs)
    assert all(t["deviance_drop"] < 1.0 for t in two_starts["confirmation"].values())


def test_an_effects_fit_that_ends_at_strength_zero_counts_as_a_base_fit():
    """A null truth with e 0.56 against the base's 0.44: velocity restitution can only lower e,
    so its re-fit ends at strength 0, a fit of the base model along another path, that reaches a
    lower deviance than the base's own continuation. The null's deviance is the lowest the base
    model reached: that fit's drop is exactly 0, and no zero-strength fit is below the base."""
    from warpdem.gap.validate import make_setup, run_case

    data = dict(CASES, cases=[{"name": "null_far", "effect": "none", "seed": 3, "theta_true": {"e": 0.56}}])
    rec, d = run_case(make_setup(data), data, data["cases"][0], None)
    base = d["fits"]["base"]
    assert base["start"] == "velocity_restitution's fit at strength 0"
    assert base["effect"] is None and base["strength"] is None
    assert all(len(h["x"]) == 2 for h in base["history"])     # e and mu, the strength's column dropped
    tests = d["confirmation"]
    assert tests["velocity_restitution"]["strength"] == 0.0 and tests["velocity_restitution"]["deviance_drop"] == 0.0
    zero = [n for n, t in tests.items() if t["strength"] == 0.0]
    assert all(d["fits"][n]["deviance"] >= base["deviance"] for n in zero)
    assert rec["verdict"] == "none"


NOISE_SEEDS = list(range(4, 16))


def _noisy_toy_diagnosis(noise_seeds):
    """(setup, diagnosis) of the VR case on the toy with run noise 0.02, seeds 1-3 and noise_seeds."""
    from warpdem.gap.diagnose import diagnose
    from warpdem.gap.validate import make_setup, twin_records

    data = dict(CASES, simulator={"kind": "toy", "noise": 0.02}, seeds=[1, 2, 3], noise_seeds=noise_seeds,
                truth_replicates=3)
    setup = make_setup(data)
    recs = twin_records(setup, DESIGN, CASES["cases"][0], np.random.default_rng(5), replicates=3)
    return setup, diagnose(recs, setup, heldout=[{"drop_height": 0.8}])


def test_noise_seeds_estimate_the_simulation_sd_at_the_base_point_only():
    """noise_seeds: more seeds at the base point, for the simulation noise sd alone (three seeds
    put the bench's 0.8 m landing distance sd at a third of what 15 others gave, and every case
    shares that error). The sd is the base point's over all seeds (checked against the runs
    themselves, float64, to 1e-12), its dof R + R_noise - 1; nothing else runs at those seeds
    but the claim's check there (the base fit and the claimed fit, confirm_fresh_seeds)."""
    setup, d = _noisy_toy_diagnosis(NOISE_SEEDS)
    noise_seeds = NOISE_SEEDS
    rows = d["rows"]
    theta0 = setup.simulator.theta0
    for k, row in enumerate(rows):
        runs = [setup.simulator.compute("inclined_plate", row["condition"], theta0, {}, s)[row["observable"]]
                for s in [1, 2, 3] + noise_seeds]
        assert d["noise"]["sim_sd"][k] == pytest.approx(np.std(runs, ddof=1), rel=1e-12)
        assert d["noise"]["sim_sd_dof"][k] == 14
    extra = [key for key in setup.simulator.cache if key[-1] in noise_seeds]
    points = {(key[2], key[3]) for key in extra}
    fits = d["fits"]
    claimed = fits[d["added_effect"]]
    expected = {tuple(sorted(theta0.items())): (), tuple(sorted(fits["base"]["theta"].items())): (),
                tuple(sorted(claimed["theta"].items())): ((d["added_effect"], claimed["strength"]),)}
    assert points == {(k, v) for k, v in expected.items()}
    assert len(extra) == len(DESIGN) * len(noise_seeds) * len(points)
    assert "fresh_seeds" in d["confirmation"][d["added_effect"]]


def test_a_claim_that_rests_on_the_replicate_seeds_is_withdrawn_at_the_noise_seeds():
    """The truth reads 9 sigma high at 0.02 m (a quirk no candidate has), and on the replicate
    seeds 1-3 alone 'rolling_type' (no signature of its own in the toy) raises that reading by
    0.025 s: those seeds' runs happen to follow it, as a chaotic run's seeds can follow a
    parameter several steps from the base. Fitted there it is claimed; read at the noise seeds,
    which no fit chose its point on, it changes nothing, and the claim is withdrawn."""
    from warpdem.gap.diagnose import diagnose
    from warpdem.gap.simulator import ToySimulator
    from warpdem.gap.validate import TRUTH_SEED_BASE, make_setup, twin_records

    class SeedArtefact(ToySimulator):
        def compute(self, experiment, condition, theta, strengths, seed):
            out = super().compute(experiment, condition, theta, strengths, seed)
            if condition["drop_height"] == 0.02:
                if seed >= TRUTH_SEED_BASE:
                    out["restitution"] += 0.025
                elif seed in (1, 2, 3):
                    out["restitution"] += 0.025 * (strengths or {}).get("rolling_type", 0.0)
            return out

    verdicts = {}
    for fresh in (False, True):
        data = dict(CASES, seeds=[1, 2, 3], noise_seeds=NOISE_SEEDS, confirm_fresh_seeds=fresh)
        setup = make_setup(data)
        setup.simulator = SeedArtefact(noise=0.005)    # noisy runs: no condition is seed-independent
        null = {"name": "quirk", "effect": "none", "seed": 3}
        recs = twin_records(setup, DESIGN, null, np.random.default_rng(5))
        verdicts[fresh] = diagnose(recs, setup, heldout=[{"drop_height": 0.8}])
    claimed, checked = verdicts[False], verdicts[True]
    assert claimed["verdict"] == "rolling_type"
    assert claimed["confirmation"]["rolling_type"]["p_value"] < 0.005 / 3
    assert checked["verdict"] == "none" and checked["added_effect"] is None
    again = checked["confirmation"]["rolling_type"]["fresh_seeds"]
    assert again["passes"] is False and again["deviance_drop"] < 0.2 * claimed["confirmation"]["rolling_type"][
        "deviance_drop"]
    assert "noise seeds" in checked["verdict_reason"]


def test_noise_seeds_must_be_other_seeds():
    from warpdem.gap.validate import make_setup, twin_records

    with pytest.raises(ConfigError, match="noise_seeds .* repeat seeds \\[2\\]"):
        make_setup(dict(CASES, noise_seeds=[2, 7]))
    setup = make_setup(dict(CASES, noise_seeds=[100101]))
    case = {"name": "c", "effect": "none", "seed": 1}      # truth seeds 100100 + condition
    with pytest.raises(ConfigError, match="truth seeds \\[100101\\] are among"):
        twin_records(setup, DESIGN, case, np.random.default_rng(0))


def test_control_variate_prediction_and_its_noise():
    """With noise_seeds a model value is the 3-seed mean plus the base point's offset (all-seed
    mean minus 3-seed mean), and its noise the all-seed mean's plus the seed-by-seed differences'
    (checked against the runs themselves, float64)."""
    setup, d = _noisy_toy_diagnosis(NOISE_SEEDS)
    noise_seeds = NOISE_SEEDS
    sim, theta0 = setup.simulator, setup.simulator.theta0
    points = [{**theta0, p["name"]: theta0[p["name"]] + p["step"]} for p in CASES["parameters"]]
    for k, row in enumerate(d["rows"]):
        run = lambda th, st, s: sim.compute("inclined_plate", row["condition"], th, st, s)[row["observable"]]  # noqa: E731
        base = np.array([run(theta0, {}, s) for s in [1, 2, 3] + noise_seeds])
        assert d["noise"]["base_offset"][k] == pytest.approx(base.mean() - base[:3].mean(), abs=1e-12)
        assert row["sim_base"] == pytest.approx(base.mean(), rel=1e-12)
        diffs = [np.array([run(th, {}, s) for s in (1, 2, 3)]) - base[:3] for th in points]
        diffs += [np.array([run(theta0, {e["name"]: e["typical"]}, s) for s in (1, 2, 3)]) - base[:3]
                  for e in CASES["effects"]]
        var_delta = np.mean([x.var(ddof=1) for x in diffs])
        assert d["noise"]["difference_sd"][k] == pytest.approx(np.sqrt(var_delta), rel=1e-9, abs=1e-15)
        sigma = np.sqrt(row["sigma_real"] ** 2 + base.var(ddof=1) / base.size + var_delta / 3)
        assert row["z_before"] == pytest.approx((base.mean() - row["real"]) / sigma, rel=1e-9)


def test_control_variate_finds_what_three_seeds_miss():
    """Toy noise 0.02 per run against a lab sigma of ~0.004: velocity restitution at 0.03 named in
    1 of 6 cases from 3-seed means, in 4 of 6 with 20 noise seeds (the same simulations at the
    fitted points), and neither names anything in 6 null cases."""
    from warpdem.gap.validate import make_setup, run_case

    found, alarms = {}, {}
    for ns in ((), tuple(range(4, 24))):
        data = dict(CASES, simulator={"kind": "toy", "noise": 0.02}, seeds=[1, 2, 3], noise_seeds=list(ns),
                    truth_replicates=8)
        setup = make_setup(data)
        found[ns] = sum(run_case(setup, data, {"name": f"vr{k}", "effect": "velocity_restitution", "strength": 0.03,
                                               "seed": 30 + k}, None)[0]["verdict"] == "velocity_restitution"
                        for k in range(6))
        alarms[ns] = sum(run_case(setup, data, {"name": f"n{k}", "effect": "none", "seed": 50 + k}, None)[0]["false_alarm"]
                         for k in range(6))
    assert found[()] <= 1 and found[tuple(range(4, 24))] >= 4
    assert alarms == {(): 0, tuple(range(4, 24)): 0}


def test_the_added_effects_refit_is_polished_to_convergence():
    """gn_polish_steps: the verdict's re-fit (here none: gn_steps 0, the screen's start) goes on
    from where it ended until a step gains less than GN_POLISH_DROP in chi2; the strength and
    gaps reported are then the converged fit's, the same as a fit given the steps outright."""
    from warpdem.gap.validate import make_setup, run_case

    out = {}
    for steps, polish in ((0, 0), (0, 8), (2, 0)):
        data = dict(CASES, gn_steps=steps, gn_polish_steps=polish, cases=[CASES["cases"][0]])
        rec, d = run_case(make_setup(data), data, data["cases"][0], None)
        out[steps, polish] = (rec, d["fits"]["velocity_restitution"])
    (rec0, fit0), (rec_p, fit_p), (rec2, fit2) = out[0, 0], out[0, 8], out[2, 0]
    assert rec0["verdict"] == rec_p["verdict"] == rec2["verdict"] == "velocity_restitution"
    chi2 = lambda fit: min(h["chi2"] for h in fit["history"] if h["accepted"])  # noqa: E731
    assert fit0["polish_steps"] == 0 and fit_p["polish_steps"] >= 1
    assert chi2(fit_p) < 0.5 * chi2(fit0)                       # it was not converged, now it is
    assert fit_p["history"][0] == fit0["history"][0]            # one history, continued
    assert abs(fit_p["strength"] - fit2["strength"]) < 0.02 * fit2["strength"]
    assert chi2(fit_p) == pytest.approx(chi2(fit2), rel=0.05)


def test_gauss_newton_stops_once_a_step_gains_less_than_min_drop():
    from warpdem.gap import core

    design = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    truth = np.array([0.3, -0.2])
    f = lambda p: design @ p + 0.05 * (design @ p) ** 2  # noqa: E731
    y = f(truth)
    full = core.gauss_newton(f, np.zeros(2), design, y, np.full(3, 0.01), steps=10)
    early = core.gauss_newton(f, np.zeros(2), design, y, np.full(3, 0.01), steps=10, min_drop=1.0)
    drops = -np.diff([h["chi2"] for h in full["history"] if h["accepted"]])
    n_early = sum(h["accepted"] for h in early["history"]) - 1
    # it stopped at the first accepted step whose gain was below 1 (and not before)
    assert n_early == int(np.argmax(drops < 1.0)) + 1 < sum(h["accepted"] for h in full["history"]) - 1
    assert early["chi2"] < 1.0


def test_profile_interval_of_a_quadratic_profile_is_exact_and_open_where_it_never_rises():
    from warpdem.gap.diagnose import PROFILE_DCHI2, profile_interval

    s_hat, se, c0 = 2.0, 0.5, 7.0
    pts = [(s, c0 + ((s - s_hat) / se) ** 2) for s in (0.9, 1.5, 2.0, 2.4, 3.3)]
    iv = profile_interval(pts)
    half = se * np.sqrt(PROFILE_DCHI2)          # 1.96 se
    assert iv["interval"] == pytest.approx([s_hat - half, s_hat + half], rel=1e-12)
    assert iv["minimum_strength"] == s_hat and iv["minimum_chi2"] == c0
    # a side whose last point stays below the level is open; on the strength's bound it is closed
    flat = [(0.0, 8.0), (1.0, 7.5), (2.0, 7.0), (3.0, 20.0)]
    assert profile_interval(flat)["interval"][0] is None
    assert profile_interval(flat, bounds=(0.0, None))["interval"][0] == 0.0
    assert profile_interval(flat)["interval"][1] == pytest.approx(2.0 + np.sqrt(PROFILE_DCHI2 / 13.0))
    # the lowest point need not be the fit's: the interval is about the lowest
    assert profile_interval([(1.0, 5.0), (2.0, 7.0), (3.0, 30.0)])["minimum_strength"] == 1.0


def test_the_strength_profile_by_simulation_matches_the_linear_interval_on_a_linear_model():
    """profile_points: on the toy (its records linear in (e, s), noise-free simulation) theta
    re-fitted with the strength held gives chi2 rising as ((s - s_hat) / se)^2, so the profile's
    95 % interval is the re-fit's s +- 1.96 se; the twin record says whether it holds the truth."""
    from warpdem.gap.diagnose import PROFILE_DCHI2
    from warpdem.gap.validate import make_setup, run_case, summarize

    data = dict(CASES, profile_points=3, cases=[CASES["cases"][0]])
    rec, d = run_case(make_setup(data), data, data["cases"][0], None)
    prof = d["added_strength_profile"]
    s_hat, se = d["added_strength"], d["added_strength_se"]
    assert d["added_effect"] == "velocity_restitution" and se > 0
    fit = next(p for p in prof["points"] if p.get("fit"))
    others = [p for p in prof["points"] if not p.get("fit")]
    assert {np.sign(p["strength"] - s_hat) for p in others} == {-1.0, 1.0}
    for p in others:
        assert p["chi2"] - fit["chi2"] == pytest.approx(((p["strength"] - s_hat) / se) ** 2, rel=2e-3)
        assert p["simulations"] >= 2            # theta was re-fitted, not just evaluated
    half = 1.96 * se
    assert d["added_strength_interval"] == pytest.approx([s_hat - half, s_hat + half], rel=2e-3)
    assert prof["dchi2"] == PROFILE_DCHI2 and d["added_strength_interval_level"] == 0.95
    lo, hi = rec["strength_interval"]
    assert rec["truth_in_strength_interval"] == (lo <= rec["strength"] <= hi)
    assert summarize([rec])["strength_interval_coverage"] == float(rec["truth_in_strength_interval"])
    # off by default: no profile, no simulations for it
    rec0, d0 = run_case(make_setup(dict(data, profile_points=0)), data, data["cases"][0], None)
    assert d0["added_strength_profile"] is None and rec0["truth_in_strength_interval"] is None
    assert d0["added_strength"] == s_hat


def test_profile_points_zero_on_the_command_line_drops_the_files_refinement():
    """A cases file with profile_refine 2: `--profile-points 0` turns the profile off and its
    refinement with it; `--profile-refine 2` beside it is the user's contradiction (refused by
    the setup)."""
    from argparse import Namespace

    from warpdem.gap.cli import FIT_OPTIONS, _apply_fit_options
    from warpdem.gap.validate import make_setup

    def apply(**given):
        data = {"profile_points": 3, "profile_refine": 2}
        _apply_fit_options(Namespace(**{name: given.get(name) for name in FIT_OPTIONS}), data)
        return data

    assert apply(profile_points=0) == {"profile_points": 0}
    assert apply(profile_points=0, profile_refine=2) == {"profile_points": 0, "profile_refine": 2}
    assert apply(profile_points=1) == {"profile_points": 1, "profile_refine": 2}
    assert apply() == {"profile_points": 3, "profile_refine": 2}
    with pytest.raises(ConfigError, match="profile_refine = 2 needs profile_points >= 1"):
        make_setup(dict(CASES, **apply(profile_points=0, profile_refine=2)))


def test_validate_only_runs_the_named_cases_and_names_an_unknown_one(tmp_path, capsys):
    path = tmp_path / "cases.yaml"
    path.write_text(yaml.safe_dump(CASES))
    assert cli.main(["validate", "--cases", str(path), "--out", str(tmp_path / "out"), "--only", "vr",
                     "--profile-points", "1", "--profile-refine", "2"]) == 0
    doc = json.loads((tmp_path / "out" / "validation.json").read_text())
    assert [c["name"] for c in doc["cases"]] == ["vr"] and doc["inputs"]["profile_points"] == 1
    assert doc["inputs"]["profile_refine"] == 2
    assert doc["cases"][0]["strength_interval"] is not None
    assert (tmp_path / "out" / "vr" / "strength_profile.png").stat().st_size > 0
    assert "likelihood interval" in (tmp_path / "out" / "vr" / "report.md").read_text()
    assert "profile-likelihood interval" in (tmp_path / "out" / "validation.md").read_text()
    assert cli.main(["validate", "--cases", str(path), "--out", str(tmp_path / "o2"), "--only", "vr,nope"]) == 2
    assert "nope" in capsys.readouterr().err


def test_chi2_at_the_truth_is_the_records_own_and_a_converged_refit_is_not_above_it(tmp_path):
    """The twin record's chi2_at_truth: the calibration rows' chi2 at (theta0, true strength),
    checked against the closed-form toy and the measurements directly; the oracle's converged
    re-fit (a linear model: GN's minimum is exact) cannot end above it."""
    import math

    from warpdem.gap.simulator import ToySimulator
    from warpdem.gap.validate import make_setup, run_case

    data = dict(CASES, cases=[CASES["cases"][0]])
    rec, d = run_case(make_setup(data), data, data["cases"][0], tmp_path)
    truth = ToySimulator()
    chi2 = 0.0
    for r in d["rows"]:
        if r["heldout"]:
            continue
        y = truth.compute("inclined_plate", r["condition"], {}, {"velocity_restitution": 0.05}, 1)[r["observable"]]
        chi2 += ((y - r["real"]) / r["sigma_real"]) ** 2   # noise-free simulation: sigma is the record's
    assert rec["chi2_at_truth"] == pytest.approx(chi2, rel=1e-9) and math.isfinite(chi2) and chi2 > 0
    assert rec["oracle_chi2"] <= rec["chi2_at_truth"] + 1e-9 and rec["refit_above_truth"] is False


def test_a_second_start_from_the_base_parameters_is_kept_when_it_fits_better():
    """restart_steps: the added effect re-fitted again from the base parameters as given (at the
    screen's strength); the lower chi2 of the two fits is reported, the other one's recorded.
    Here the verdict's fit takes no step (gn_steps 0) and the second start converges (the toy is
    linear), so the second is kept and matches a fit given the steps outright."""
    from warpdem.gap.validate import make_setup, run_case

    out = {}
    for steps, restart in ((0, 0), (0, 3), (3, 0)):
        data = dict(CASES, gn_steps=steps, restart_steps=restart, confirm_second_start=False,
                    cases=[CASES["cases"][0]])
        rec, d = run_case(make_setup(data), data, data["cases"][0], None)
        out[steps, restart] = (rec, d["fits"]["velocity_restitution"], d)
    (_, fit0, _), (rec_r, fit_r, d_r), (_, fit3, _) = out[0, 0], out[0, 3], out[3, 0]
    assert rec_r["verdict"] == "velocity_restitution"
    assert fit_r["start"] == "base parameters" and fit_r["other_start"]["start"] == "base re-fit"
    assert fit_r["other_start"]["chi2"] == pytest.approx(fit0["chi2"]) and fit_r["chi2"] < 0.5 * fit0["chi2"]
    assert fit_r["strength"] == pytest.approx(fit3["strength"], rel=0.02)
    assert d_r["added_strength"] == fit_r["strength"] and d_r["gap_after"] == pytest.approx(fit_r["gap"])
    # and off by default
    assert "start" not in fit0


def test_a_profile_point_that_fits_better_than_the_refit_is_reported():
    """The truth's e is 0.40 against the base's 0.44 and the verdict's re-fit takes no step
    (gn_steps 0: it stays at the base parameters), while each profile point re-fits theta
    (profile_steps 3): a profile point then has the lower chi2 and is reported, its gaps computed
    there, the re-fit kept beside it."""
    from warpdem.gap.validate import make_setup, run_case

    case = dict(CASES["cases"][0], theta_true={"e": 0.40})
    data = dict(CASES, gn_steps=0, profile_points=1, profile_steps=3, cases=[case])
    rec, d = run_case(make_setup(data), data, case, None)
    fit = d["fits"]["velocity_restitution"]
    pts = d["added_strength_profile"]["points"]
    best = min(pts, key=lambda p: p["chi2"])
    assert fit["start"] == "strength profile" and not best.get("fit")
    assert fit["refit"]["chi2"] > best["chi2"] == pytest.approx(fit["chi2"], rel=1e-9)
    assert d["added_strength"] == best["strength"] == rec["recovered_strength"]
    assert d["theta_after"] == best["theta"] and fit["theta"]["e"] < 0.43      # theta moved with it
    rows = [r for r in d["rows"] if not r["heldout"]]
    assert d["gap_after"] == pytest.approx(np.sqrt(np.mean([r["z_after"] ** 2 for r in rows])))
    assert d["oracle"]["strength"] == best["strength"]


def _all_seed_reader(setup, d):
    """read(theta, strengths) -> (calibration chi2, z (n,)): the toy's runs averaged over seeds 1-3
    and NOISE_SEEDS, against diagnosis d's records with sigma^2 = sigma_real^2 + sd^2 / 15."""
    sim, theta0, seeds = setup.simulator, setup.simulator.theta0, [1, 2, 3] + NOISE_SEEDS
    rows = d["rows"]
    cal = np.array([not r["heldout"] for r in rows])
    real = np.array([r["real"] for r in rows])
    sig = np.sqrt(np.array([r["sigma_real"] for r in rows]) ** 2 + np.array(d["noise"]["sim_sd"]) ** 2 / 15)

    def read(theta, strengths):
        y = np.array([np.mean([sim.compute("inclined_plate", r["condition"], {**theta0, **theta}, strengths, s)
                               [r["observable"]] for s in seeds]) for r in rows])
        z = (y - real) / sig
        return float(np.sum(z[cal] ** 2)), z

    return read, cal


def test_all_seed_steps_read_and_refit_the_fits_at_every_seed_without_the_control_variate():
    """all_seed_steps: the added effect's fit, the oracle's and the base re-fit are read at seeds
    1-3 and the 12 noise seeds (plain means, no control variate) and re-fitted there. The chi2 and
    gaps reported are then the all-seed means' against the records with sigma^2 = sigma_real^2 +
    sd^2 / 15 (checked against the runs themselves, float64, to 1e-9), the fit before is kept
    beside, and the truth is read both ways."""
    from warpdem.gap import core
    from warpdem.gap.validate import make_setup, run_case

    data = dict(CASES, simulator={"kind": "toy", "noise": 0.02}, seeds=[1, 2, 3], noise_seeds=NOISE_SEEDS,
                truth_replicates=3, all_seed_steps=3, cases=[CASES["cases"][0]])
    setup = make_setup(data)
    rec, d = run_case(setup, data, data["cases"][0], None)
    read, cal = _all_seed_reader(setup, d)
    rows = d["rows"]
    assert rec["verdict"] == "velocity_restitution" and d["fit_objective"] == "all seeds"
    fit, base = d["fits"]["velocity_restitution"], d["fits"]["base"]
    assert fit["objective"] == base["objective"] == "all seeds"
    chi2, z = read(fit["theta"], {"velocity_restitution": fit["strength"]})
    assert fit["chi2"] == pytest.approx(chi2, rel=1e-9) and d["added_strength"] == fit["strength"]
    assert d["gap_after"] == pytest.approx(core.rms(z[cal]), rel=1e-9)
    assert d["gap_after_heldout"] == pytest.approx(core.rms(z[~cal]), rel=1e-9)
    assert [r["z_after"] for r in rows] == pytest.approx(z.tolist(), rel=1e-9)
    chi2_b, _ = read(base["theta"], {})
    assert base["chi2"] == pytest.approx(chi2_b, rel=1e-9)
    # the control-variate fit it started from, read at all seeds, is the first all-seed point
    before = fit["before_all_seeds"]
    assert before["objective"] == "control variate"
    first = next(h for h in fit["history"] if h.get("objective") == "all seeds")
    assert first["chi2"] == pytest.approx(read(before["theta"], {"velocity_restitution": before["strength"]})[0],
                                          rel=1e-9)
    assert fit["chi2"] <= first["chi2"]
    chi2_t, _ = read({}, {"velocity_restitution": 0.05})
    assert d["oracle"]["chi2_at_truth"] == pytest.approx(chi2_t, rel=1e-9) == rec["chi2_at_truth"]
    assert d["oracle"]["chi2_at_truth_control_variate"] != d["oracle"]["chi2_at_truth"]


def test_all_seed_steps_need_noise_seeds():
    from warpdem.gap.validate import make_setup

    with pytest.raises(ConfigError, match="all_seed_steps = 2 needs noise_seeds"):
        make_setup(dict(CASES, all_seed_steps=2))
    with pytest.raises(ConfigError, match="all_seed_steps"):
        make_setup(dict(CASES, noise_seeds=[9], all_seed_steps=21))


def test_the_all_seed_refit_starts_where_the_control_variate_profile_left_the_fit():
    """With profile_points and all_seed_steps the profile is read with the control variate (its
    objective recorded) and may move the fit to one of its points; the all-seed re-fit then starts
    from that point, and the profile's origin stays recorded."""
    from warpdem.gap.validate import make_setup, run_case

    case = dict(CASES["cases"][0], theta_true={"e": 0.40})
    data = dict(CASES, simulator={"kind": "toy", "noise": 0.002}, seeds=[1, 2, 3], noise_seeds=NOISE_SEEDS,
                gn_steps=0, profile_points=1, profile_steps=3, all_seed_steps=2, cases=[case])
    rec, d = run_case(make_setup(data), data, case, None)
    fit, prof = d["fits"]["velocity_restitution"], d["added_strength_profile"]
    best = min(prof["points"], key=lambda p: p["chi2"])
    assert prof["objective"] == "control variate" and fit["objective"] == "all seeds"
    assert fit["start"] == "strength profile" and "refit" in fit
    assert fit["before_all_seeds"]["strength"] == best["strength"] and fit["before_all_seeds"]["theta"] == best["theta"]
    assert d["added_strength"] == fit["strength"] == rec["recovered_strength"]


def test_profile_all_seeds_profiles_the_all_seed_refit_at_every_seed():
    """profile_all_seeds: the strength profile follows the all-seed re-fit and reads each of its
    points at all 15 seeds (each point's chi2 checked against the runs themselves, float64)."""
    from warpdem.gap.validate import make_setup, run_case

    data = dict(CASES, simulator={"kind": "toy", "noise": 0.02}, seeds=[1, 2, 3], noise_seeds=NOISE_SEEDS,
                truth_replicates=3, all_seed_steps=2, profile_points=1, profile_all_seeds=True,
                cases=[CASES["cases"][0]])
    setup = make_setup(data)
    rec, d = run_case(setup, data, data["cases"][0], None)
    read, _ = _all_seed_reader(setup, d)
    prof = d["added_strength_profile"]
    assert prof["objective"] == "all seeds" and len(prof["points"]) == 3
    for p in prof["points"]:
        assert p["chi2"] == pytest.approx(read(p["theta"], {"velocity_restitution": p["strength"]})[0], rel=1e-9)
    lo, hi = d["added_strength_interval"]
    assert lo < d["added_strength"] < hi and rec["strength_interval"] == [lo, hi]
    with pytest.raises(ConfigError, match="profile_all_seeds = True needs all_seed_steps"):
        make_setup(dict(CASES, noise_seeds=[9], profile_all_seeds=True))


def test_profile_refinement_simulates_the_limits_that_a_steep_profile_interpolates():
    """profile_refine_targets on a profile quartic below its minimum, quadratic above: the grid's
    low limit, interpolated across a rise 2.3x past the level, is 0.34 off the exact root; the
    safeguarded regula falsi closes on it within 0.005 in three rounds and then stops. A
    quadratic profile (where the interpolation is exact) asks for nothing."""
    from warpdem.gap.diagnose import PROFILE_DCHI2, PROFILE_REFINE_SAFEGUARD, profile_interval, profile_refine_targets

    def chi2(s):
        return 5.0 + 4.0 * (2.0 - s) ** 4 if s < 2.0 else 5.0 + ((s - 2.0) / 0.5) ** 2

    exact = [2.0 - (PROFILE_DCHI2 / 4.0) ** 0.25, 2.0 + 0.5 * np.sqrt(PROFILE_DCHI2)]
    pts = [(s, chi2(s)) for s in (0.5, 2.0, 2.5, 3.0)]
    grid = profile_interval(pts)["interval"]
    assert abs(grid[0] - exact[0]) > 0.3 and grid[1] == pytest.approx(exact[1], rel=1e-12)
    for _ in range(6):
        iv = profile_interval(pts)
        targets = profile_refine_targets(pts)
        if not targets:
            break
        (b,) = [b for b in iv["brackets"] if b is not None and b["overshoot"] > 1.5]
        for s in targets:          # inside the bracket, never nearer its ends than the safeguard
            t = (s - b["inside"]) / (b["outside"] - b["inside"])
            assert PROFILE_REFINE_SAFEGUARD - 1e-12 <= t <= 1.0 - PROFILE_REFINE_SAFEGUARD + 1e-12
        pts += [(s, chi2(s)) for s in targets]
    assert profile_refine_targets(pts) == [] and len(pts) == 4 + 3
    refined = profile_interval(pts)["interval"]
    assert abs(refined[0] - exact[0]) < 0.005 and refined[1] == pytest.approx(exact[1], rel=1e-12)
    quad = [(s, 5.0 + ((s - 2.0) / 0.5) ** 2) for s in (1.0, 2.0, 3.0)]
    assert profile_refine_targets(quad) == []


def test_the_refined_profile_points_are_simulated_and_a_lower_one_is_reported():
    """profile_refine on the toy, where the verdict's fit took no step (gn_steps 0, truth e 0.40):
    the fit's own point sits far above the valley that the profile points (theta re-fitted) trace,
    so the grid's limit is interpolated across a rise ~30x past the level. Each refined point is
    re-fitted by simulation, lies on the converged fit's exact quadratic profile, is placed where
    profile_refine_targets put it, and the lowest is reported: nearer the converged strength."""
    from warpdem.gap.diagnose import profile_refine_targets
    from warpdem.gap.validate import make_setup, run_case

    case = dict(CASES["cases"][0], theta_true={"e": 0.40})
    runs = {}
    for refine in (0, 3):
        data = dict(CASES, gn_steps=0, profile_points=1, profile_steps=3, profile_refine=refine, cases=[case])
        runs[refine] = run_case(make_setup(data), data, case, None)[1]
    data = dict(CASES, gn_steps=6, cases=[case])
    conv = run_case(make_setup(data), data, case, None)[1]
    s_star, se_star = conv["added_strength"], conv["added_strength_se"]
    c_star = conv["fits"]["velocity_restitution"]["chi2"]
    pts0 = runs[0]["added_strength_profile"]["points"]
    pts3 = runs[3]["added_strength_profile"]["points"]
    refined = [p for p in pts3 if p.get("refined")]
    assert not any(p.get("refined") for p in pts0) and len(refined) == 3
    assert {(p["strength"], p["chi2"]) for p in pts0} <= {(p["strength"], p["chi2"]) for p in pts3}
    grid = [(p["strength"], p["chi2"]) for p in pts0]
    for p in sorted(refined, key=lambda p: abs(p["strength"] - grid[0][0])):
        (target,) = profile_refine_targets(grid)
        assert p["strength"] == pytest.approx(target, rel=1e-12) and p["simulations"] >= 2
        assert p["chi2"] == pytest.approx(c_star + ((p["strength"] - s_star) / se_star) ** 2, rel=2e-3)
        grid.append((p["strength"], p["chi2"]))
    assert runs[3]["added_strength"] == min(refined, key=lambda p: p["chi2"])["strength"]
    assert abs(runs[3]["added_strength"] - s_star) < 0.5 * abs(runs[0]["added_strength"] - s_star)
    with pytest.raises(ConfigError, match="profile_refine = 2 needs profile_points"):
        make_setup(dict(CASES, profile_refine=2))
    with pytest.raises(ConfigError, match="profile_refine"):
        make_setup(dict(CASES, profile_points=1, profile_refine=9))


@pytest.mark.parametrize("name", ["gap_cases_bench.yaml", "gap_cases_bench_resolvable.yaml"])
def test_the_bench_cases_files_switch_on_the_post_verdict_fits(name):
    """The bench files run what the README's figures were read with: the second start, the all-seed
    re-fit, the strength profiled at all seeds and its limits refined (each a field of the file)."""
    from importlib.resources import files

    from warpdem.gap.validate import make_setup

    setup = make_setup(yaml.safe_load(files("warpdem.data").joinpath(name).read_text()))
    assert (setup.restart_steps, setup.all_seed_steps, setup.profile_points, setup.profile_refine,
            setup.profile_all_seeds) == (6, 3, 2, 2, True)


def test_the_command_line_switches_off_what_the_cases_file_switches_on(tmp_path):
    path = tmp_path / "cases.yaml"
    path.write_text(yaml.safe_dump(dict(CASES, noise_seeds=NOISE_SEEDS, restart_steps=2, all_seed_steps=1,
                                        profile_points=1, profile_refine=1, profile_all_seeds=True)))
    assert cli.main(["validate", "--cases", str(path), "--out", str(tmp_path / "out"), "--only", "null_a",
                     "--restart-steps", "0", "--all-seed-steps", "0", "--profile-points", "0",
                     "--profile-refine", "0", "--no-profile-all-seeds"]) == 0
    inputs = json.loads((tmp_path / "out" / "validation.json").read_text())["inputs"]
    assert (inputs["restart_steps"], inputs["all_seed_steps"], inputs["profile_points"], inputs["profile_refine"],
            inputs["profile_all_seeds"]) == (0, 0, 0, 0, False)


def test_diagnose_command_on_a_twin_cases_measurements(tmp_path):
    """`gap diagnose` on the measurements a twin case wrote names the same effect, with the
    command line's post-verdict options applied over the base file's."""
    path = tmp_path / "cases.yaml"
    path.write_text(yaml.safe_dump(dict(CASES, profile_points=0)))
    assert cli.main(["validate", "--cases", str(path), "--out", str(tmp_path / "v"), "--only", "vr"]) == 0
    assert cli.main(["diagnose", "--measurements", str(tmp_path / "v" / "vr" / "measurements.yaml"),
                     "--base", str(path), "--out", str(tmp_path / "d"), "--profile-points", "1"]) == 0
    d = json.loads((tmp_path / "d" / "diagnosis.json").read_text())
    assert d["verdict"] == "velocity_restitution"
    assert d["added_strength_interval"] is not None   # profiled: the command line's profile_points = 1


def test_diagnose_settles_an_unsettled_strength_within_its_budget(tmp_path):
    """`gap diagnose` settles by default: a verdict's re-fit stopped after one GN step, still
    falling, gets a second start, polishing and a profile by simulation; a budget of one
    simulation stops after the first stage and the report says what was left undone; with
    --no-settle nothing more runs."""
    path = tmp_path / "cases.yaml"
    path.write_text(yaml.safe_dump(dict(CASES, profile_points=0, gn_steps=1)))
    assert cli.main(["validate", "--cases", str(path), "--out", str(tmp_path / "v"), "--only", "vr"]) == 0
    meas = str(tmp_path / "v" / "vr" / "measurements.yaml")
    runs = {}
    for name, extra in (("settled", []), ("budget", ["--budget", "1"]), ("off", ["--no-settle"])):
        assert cli.main(["diagnose", "--measurements", meas, "--base", str(path), "--out",
                         str(tmp_path / name), *extra]) == 0
        runs[name] = json.loads((tmp_path / name / "diagnosis.json").read_text())
    st = runs["settled"]["added_strength_settling"]
    assert runs["settled"]["verdict"] == "velocity_restitution"
    assert "not converged" in st["needed"] and st["stages"] == ["second start", "polish", "profile"]
    assert st["settled"] and runs["settled"]["added_strength_interval"] is not None
    assert runs["settled"]["simulations"]["runs"] > runs["off"]["simulations"]["runs"]
    b = runs["budget"]["added_strength_settling"]
    assert b["stages"] == ["second start"] and b["skipped"] == ["polish", "profile"] and not b["settled"]
    assert "left undone: the budget was spent" in (tmp_path / "budget" / "report.md").read_text()
    assert runs["off"]["added_strength_settling"] is None and runs["off"]["added_strength_interval"] is None


class _MuCurve:
    """A toy whose friction mu bends the restitution's drop-height curve (x^(2 mu), x = h / 0.8)
    and whose rolling_type effect is mu moved by 0.4 s: at s = 1 the parameters mimic it exactly,
    by a move (0.55 -> 0.95) too far and too curved for the Jacobian at the base point to see."""

    @staticmethod
    def make():
        from warpdem.gap.simulator import ToySimulator

        class MuCurve(ToySimulator):
            def compute(self, experiment, condition, theta, strengths, seed):
                st = dict(strengths or {})
                s = st.pop("rolling_type", 0.0)
                mu = {**self.theta0, **(theta or {})}["mu"]
                out = super().compute(experiment, condition, theta, st, seed)
                x = float(condition["drop_height"]) / 0.8
                de = 0.5 * (x ** (2 * (mu + 0.4 * s)) - x ** (2 * self.theta0["mu"]))
                out["restitution"] -= de
                for k in ("landing_distance_s1", "landing_distance_s2"):
                    out[k] *= 1.0 - de / (out["restitution"] + de)
                return out

        return MuCurve()


def test_detectable_by_simulation_sees_a_mimicry_the_linear_screen_misses():
    """detectable_steps: the base parameters re-fitted by simulation to the effect's own
    signature. On the curved toy the linear screen leaves 5.6 sigma unmimicable (above the ~4.1
    limit: 'detectable'), while the re-fit reaches mu = 0.95 and leaves nothing (noise-free toy:
    < 0.05 sigma), so the case is below the limit; its verdict is none."""
    from warpdem.gap.validate import make_setup, run_case

    recs = {}
    for steps in (0, 4):
        data = dict(CASES, detectable_steps=steps,
                    cases=[{"name": "rt", "effect": "rolling_type", "strength": 1.0, "seed": 2}])
        setup = make_setup(data)
        setup.simulator = _MuCurve.make()
        recs[steps], diag = run_case(setup, data, data["cases"][0], None)
    linear, by_sim = recs[0], recs[4]
    assert linear["detectable_by"] == "linear screen" and linear["detectable"]
    assert linear["unmimicable_sigma_at_strength"] > linear["detection_limit_sigma"]
    assert by_sim["detectable_by"] == "simulation" and not by_sim["detectable"]
    assert by_sim["unmimicable_sigma_linear"] == pytest.approx(linear["unmimicable_sigma_at_strength"])
    assert by_sim["unmimicable_sigma_at_strength"] < 0.05
    assert diag["oracle"]["signature_mimicked_by"]["theta"]["mu"] == pytest.approx(0.95, abs=0.005)
    assert by_sim["verdict"] == "none"


def test_detectable_by_simulation_agrees_with_the_screen_on_a_linear_model(tmp_path):
    """On the plain toy the records are linear in e and in velocity restitution's strength, so
    the re-fit by simulation reaches the linear projection: the two figures agree (1e-6), and
    the validation table marks the figure as the simulation's."""
    data = dict(CASES, detectable_steps=3)
    path = tmp_path / "cases.yaml"
    path.write_text(yaml.safe_dump(data))
    assert cli.main(["validate", "--cases", str(path), "--out", str(tmp_path / "out"), "--only", "vr"]) == 0
    doc = json.loads((tmp_path / "out" / "validation.json").read_text())
    (vr,) = doc["cases"]
    assert vr["detectable_by"] == "simulation" and vr["detectable"]
    assert vr["unmimicable_sigma_at_strength"] == pytest.approx(vr["unmimicable_sigma_linear"], rel=1e-6)
    assert " sim [" in (tmp_path / "out" / "validation.md").read_text()


def test_detectable_steps_out_of_range_names_the_field(tmp_path):
    from warpdem.gap.validate import load_cases

    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(dict(CASES, detectable_steps=-1)))
    with pytest.raises(ConfigError, match=r"detectable_steps = -1"):
        load_cases(path)


SLOW_WORKER = '''
import os, sys, threading, time
from warpdem.gap.simulator import ToySimulator


class Slow(ToySimulator):
    def compute(self, *request):
        open(os.path.join(os.environ["PID_DIR"], str(os.getpid())), "w").close()
        time.sleep(120)
        return super().compute(*request)


if __name__ == "__main__":
    sim = Slow(jobs=2)
    reqs = [("inclined_plate", {"drop_height": h}, {"e": 0.5, "mu": 0.5}, {}, 1) for h in (0.1, 0.2, 0.3, 0.4)]
    threading.Thread(target=sim.prefetch, args=(reqs,), daemon=True).start()
    while len(os.listdir(os.environ["PID_DIR"])) < 2:
        time.sleep(0.1)
    os._exit(0)   # gone without shutting the pool down, as a killed process is
'''


def test_workers_stop_when_the_process_that_started_them_is_killed(tmp_path):
    import os
    import subprocess
    import sys
    import time

    script = tmp_path / "slow.py"
    script.write_text(SLOW_WORKER)
    pids = tmp_path / "pids"
    pids.mkdir()
    subprocess.run([sys.executable, str(script)], env={**os.environ, "PID_DIR": str(pids)}, check=True, timeout=300)
    workers = [int(p) for p in os.listdir(pids)]
    assert len(workers) == 2

    def alive(pid):
        try:
            state = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[0]
        except FileNotFoundError:
            return False
        return state != "Z"

    deadline = time.monotonic() + 30   # each worker checks its parent once a second; it sleeps 120 s
    while any(alive(p) for p in workers) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not any(alive(p) for p in workers)
