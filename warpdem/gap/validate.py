"""The twin-experiment study: "real" data made by the full simulator *with* an effect (other seeds,
measurement noise at the stated sigma), diagnosed by a model that lacks it.

Cases file (YAML):

    format: warpdem-gap-cases
    version: 1
    simulator: {kind: hydra, scale: ci, overrides: [...], experiment_overrides: {...},
                effect_settings: {effect: {key: value}}}      # or {kind: toy, noise: 0.0}
                # overrides: for every experiment, but experiment.KEY=... only where the
                # experiment's config has KEY; experiment_overrides: {experiment: [...]} after them
    truth: {kind: liggghts, timeout_s: 1800}   # optional: the truth run by LIGGGHTS 3.8 from the
                                               # same configs (warpdem.gap.liggghts_truth)
    parameters: [{name, path, step, low, high}]                # base theta (recalibrated)
    effects: [{name, typical, low, high}]                      # candidates (all withheld from base)
    seeds: [1, 2]                                              # the diagnosis' seeds
    noise_seeds: []          # more seeds at the base point only, for the simulation noise sd
    truth_replicates: 1      # truth runs averaged per condition (>= 2 where a run is noisy)
    gn_steps: 3
    confirm_top: 3           # the screen's top identifiable effects re-fitted by simulation for the verdict
    confirm_second_start: true   # those fits from two starts each, and the base from each claimed fit's theta
    confirm_fresh_seeds: true    # with noise_seeds: a claim read again there, where no fit chose its point
    gn_trust_radius: 5.0     # largest re-calibration step, in finite-difference steps
    design:                                                    # the "lab" conditions
      - {experiment: inclined_plate, condition: {drop_height: 0.05}, observables: [restitution],
         cv_percent: 3.0, n_repeats: 25, heldout: false}
    cases:
      - {name: vr, effect: velocity_restitution, strength: 3.0e-5, seed: 11,
         expect: identifiable,                # identifiable | not_identifiable | none
         heldout: [{drop_height: 0.8}],       # optional: replaces the design's held-out flags
         theta_true: {e: 0.46}}               # optional: truth's theta (default: base)

Per case the truth runs at seeds 100000 + 100 seed + k (+ 10000 r for its replicate r), never
one of the diagnosis' seeds. A "lab" reading is the mean of the truth replicates plus measurement
noise at the stated sigma; its stated uncertainty is that sigma combined with the replicates'
own sampling noise (sd / sqrt(R)), as a lab's uncertainty includes its own sampling. With one
replicate the sampling noise is unknown and left out: right only for deterministic simulations.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from warpdem.errors import ConfigError, check_range
from warpdem.gap import core
from warpdem.gap.diagnose import EffectSpec, GapSetup, ParameterSpec, diagnose
from warpdem.gap.simulator import HydraSimulator, ToySimulator
from warpdem.measure.records import Record, save_records

FORMAT = "warpdem-gap-cases"
EXPECT = ("identifiable", "not_identifiable", "none")
TRUTH_SEED_BASE = 100000
#: seed offset between truth replicates (case seeds are < 100, design conditions < 100)
TRUTH_REPLICATE_STRIDE = 10000
#: a design row's own truth_replicates (a pile: one truth run per lab repeat) at most
MAX_ROW_TRUTH_REPLICATES = 100


def case_expect(case: dict) -> str:
    """What a case expects of the diagnosis: its `expect`, by default identifiable for an effect
    and none for a null case."""
    return case.get("expect", "identifiable" if case["effect"] != "none" else "none")


_TOP_KEYS = {"format", "version", "description", "simulator", "parameters", "effects", "seeds", "noise_seeds",
             "truth_replicates", "gn_steps", "gn_polish_steps", "confirm_top", "gn_trust_radius", "profile_points",
             "profile_refine", "profile_steps", "restart_steps", "all_seed_steps", "profile_all_seeds", "design",
             "detectable_steps",
             "cases", "truth", "next", "confirm_second_start",
             "confirm_fresh_seeds"}
_TRUTH_KINDS = ("warpdem", "liggghts")
_SIM_KEYS = {"kind", "scale", "overrides", "experiment_overrides", "effect_settings", "noise"}
_INT_KEYS = ("gn_steps", "gn_polish_steps", "confirm_top", "profile_points", "profile_refine", "profile_steps",
             "restart_steps", "all_seed_steps", "truth_replicates", "detectable_steps")


def _mapping(where, v, keys=None, required=()):
    if not isinstance(v, dict):
        raise ConfigError(f"{where} = {v!r}: expected a mapping")
    if keys is not None:
        unknown = sorted(str(k) for k in set(v) - set(keys))
        if unknown:
            raise ConfigError(f"{where}: unknown field(s) {unknown}; allowed: {sorted(keys)}")
    for k in required:
        if k not in v or v[k] is None:
            raise ConfigError(f"{where}.{k} is missing")
    return v


def _list(where, v, nonempty=True):
    if not isinstance(v, list) or (nonempty and not v):
        raise ConfigError(f"{where} = {v!r}: expected a{' non-empty' if nonempty else ''} list")
    return v


def _int(where, v, low=0, high=None):
    if isinstance(v, bool) or not isinstance(v, int) or v < low or (high is not None and v > high):
        raise ConfigError(f"{where} = {v!r}; allowed: an integer in [{low}, {'inf' if high is None else high}]")
    return v


def _finite(where, v, low=None, high=None, low_open=False):
    x = check_range(where, v, low, high, low_open=low_open)
    if not math.isfinite(x):
        raise ConfigError(f"{where} = {v!r} is not a finite number")
    return x


def check_gap_data(data, name: str, cases: bool) -> dict:
    """The parsed cases (cases=True) or base file, its shape checked: each section the right
    type, names plain, numbers finite, every design condition checked against its
    experiment's schema, case names safe as folder names and unique. ConfigError names the
    file and the field."""
    from warpdem.experiments.conditions import check_condition, check_identifier, plain_value
    from warpdem.fileio import check_path_name
    from warpdem.gap.simulator import SIMULATED_EXPERIMENTS
    from warpdem.measure.records import OBSERVABLES
    from warpdem.safeconfig import check_config_path

    if not isinstance(data, dict):
        raise ConfigError(f"{name}: the top level must be a mapping (format, simulator, parameters, ...); "
                          f"got {type(data).__name__}")
    if cases or "format" in data:
        if data.get("format") != FORMAT:
            raise ConfigError(f"{name}: format = {data.get('format')!r}, expected {FORMAT!r}")
    if data.get("version", 1) != 1:
        raise ConfigError(f"{name}: version = {data.get('version')!r}; supported: [1]")
    _mapping(name, data, _TOP_KEYS)
    need = ("simulator", "parameters", "effects") + (("design", "cases") if cases else ())
    for key in need:
        if not data.get(key):
            raise ConfigError(f"{name}: {key} is missing or empty")
    sim = _mapping(f"{name}: simulator", data["simulator"], _SIM_KEYS)
    kind = sim.get("kind", "hydra")
    if kind not in ("hydra", "toy"):
        raise ConfigError(f"{name}: simulator.kind = {kind!r}; allowed: hydra, toy")
    if data.get("truth") is not None:
        truth = _mapping(f"{name}: truth", data["truth"], {"kind", "timeout_s"}, ("kind",))
        if truth["kind"] not in _TRUTH_KINDS:
            raise ConfigError(f"{name}: truth.kind = {truth['kind']!r}; allowed: {list(_TRUTH_KINDS)}")
        if truth["kind"] == "liggghts" and kind != "hydra":
            raise ConfigError(f"{name}: truth.kind = 'liggghts' needs simulator.kind = 'hydra' (the truth runs "
                              f"the same configs); simulator.kind is {kind!r}")
        if truth.get("timeout_s") is not None:
            _finite(f"{name}: truth.timeout_s", truth["timeout_s"], 0.0, None, low_open=True)
    for i, p in enumerate(_list(f"{name}: parameters", data["parameters"])):
        w = f"{name}: parameters[{i}]"
        _mapping(w, p, {"name", "path", "step", "low", "high", "value"}, ("name", "step", "low", "high"))
        check_identifier(f"{w}.name", p["name"])
        if kind == "hydra":
            if p.get("path") is None:
                raise ConfigError(f"{w}.path is missing")
            check_config_path(f"{w}.path", p["path"])
        lo, hi = _finite(f"{w}.low", p["low"]), _finite(f"{w}.high", p["high"])
        if not lo <= hi:
            raise ConfigError(f"{w}: low = {lo!r} > high = {hi!r}")
        _finite(f"{w}.step", p["step"], 0.0, None, low_open=True)
        if p.get("value") is not None:
            _finite(f"{w}.value", p["value"])
    pnames = [p["name"] for p in data["parameters"]]
    for i, e in enumerate(_list(f"{name}: effects", data["effects"])):
        w = f"{name}: effects[{i}]"
        _mapping(w, e, {"name", "typical", "low", "high"}, ("name", "typical"))
        check_identifier(f"{w}.name", e["name"])
        _finite(f"{w}.typical", e["typical"])
        for k in ("low", "high"):
            if e.get(k) is not None:
                _finite(f"{w}.{k}", e[k])
    for key in ("seeds", "noise_seeds"):
        if key in data:
            for j, v in enumerate(_list(f"{name}: {key}", data[key], nonempty=key == "seeds")):
                _int(f"{name}: {key}[{j}]", v)
    for key in _INT_KEYS:
        if data.get(key) is not None:
            _int(f"{name}: {key}", data[key])
    if data.get("gn_trust_radius") is not None:
        _finite(f"{name}: gn_trust_radius", data["gn_trust_radius"], 0.0, None, low_open=True)
    for key in ("profile_all_seeds", "confirm_second_start", "confirm_fresh_seeds"):
        if data.get(key) is not None and not isinstance(data[key], bool):
            raise ConfigError(f"{name}: {key} = {data[key]!r}; allowed: true or false")
    for i, d in enumerate(_list(f"{name}: design", data["design"]) if "design" in data else []):
        w = f"{name}: design[{i}]"
        _mapping(w, d, {"experiment", "condition", "observables", "cv_percent", "n_repeats", "heldout",
                        "truth_replicates"},
                 ("experiment", "condition", "observables", "cv_percent", "n_repeats"))
        if d["experiment"] not in SIMULATED_EXPERIMENTS:
            raise ConfigError(f"{w}.experiment = {d['experiment']!r}; allowed: {list(SIMULATED_EXPERIMENTS)}")
        check_condition(d["experiment"], d["condition"], where=f"{w}.condition")
        for j, o in enumerate(_list(f"{w}.observables", d["observables"])):
            if o not in OBSERVABLES[d["experiment"]]:
                raise ConfigError(f"{w}.observables[{j}] = {o!r}; allowed: {list(OBSERVABLES[d['experiment']])}")
        _finite(f"{w}.cv_percent", d["cv_percent"], 0.0, None)
        _int(f"{w}.n_repeats", d["n_repeats"], 1)
        if d.get("truth_replicates") is not None:
            _int(f"{w}.truth_replicates", d["truth_replicates"], 1, MAX_ROW_TRUTH_REPLICATES)
        if not isinstance(d.get("heldout", False), bool):
            raise ConfigError(f"{w}.heldout = {d['heldout']!r}; allowed: true or false")
    if data.get("next") is not None:
        check_next_section(data["next"], f"{name}: next", [e["name"] for e in data["effects"]])
    seen = {}
    for i, c in enumerate(_list(f"{name}: cases", data["cases"]) if "cases" in data else []):
        w = f"{name}: cases[{i}]"
        _mapping(w, c, {"name", "effect", "strength", "seed", "expect", "heldout", "theta_true"})
        for key in ("name", "effect", "seed"):
            if key not in c:
                raise ConfigError(f"{w}.{key} is missing")
        check_path_name(f"{w}.name", c["name"])   # the case's output folder
        if c["name"] in seen:
            raise ConfigError(f"{w}.name = {c['name']!r} repeats cases[{seen[c['name']]}]")
        seen[c["name"]] = i
        for j, h in enumerate(_list(f"{w}.heldout", c["heldout"], nonempty=False) if "heldout" in c else []):
            for k, v in _mapping(f"{w}.heldout[{j}]", h).items():
                check_identifier(f"{w}.heldout[{j}] key", k)
                plain_value(f"{w}.heldout[{j}].{k}", v)
        for k, v in _mapping(f"{w}.theta_true", c["theta_true"]).items() if c.get("theta_true") is not None else ():
            if k not in pnames:
                raise ConfigError(f"{w}.theta_true.{k}: not a parameter; allowed: {pnames}")
            _finite(f"{w}.theta_true.{k}", v)
    return data


#: the most conditions the next-experiment loop may add to one case
MAX_ADDED = 5
_NEXT_KEYS = {"candidates", "max_added", "ranges"}


def check_next_section(nxt, where: str, effect_names: list) -> dict:
    """A cases or base file's `next` section: the condition set the next-experiment design picks
    from (a list of entries or a shipped set's name), how many conditions a twin case may add
    (max_added, default 2) and optional strength ranges {effect: [low, high]}."""
    from warpdem.gap.next import load_condition_set

    _mapping(where, nxt, _NEXT_KEYS, ("candidates",))
    load_condition_set(nxt["candidates"], where=f"{where}.candidates")
    if nxt.get("max_added") is not None:
        _int(f"{where}.max_added", nxt["max_added"], 0, MAX_ADDED)
    for k, v in _mapping(f"{where}.ranges", nxt["ranges"]).items() if nxt.get("ranges") is not None else ():
        if k not in effect_names:
            raise ConfigError(f"{where}.ranges.{k}: not a candidate effect; allowed: {effect_names}")
        pair = _list(f"{where}.ranges.{k}", v)
        if len(pair) != 2:
            raise ConfigError(f"{where}.ranges.{k} = {v!r}: expected [low, high]")
        for j, x in enumerate(pair):
            _finite(f"{where}.ranges.{k}[{j}]", x)
    return nxt


def load_cases(path) -> dict:
    """The checked content of a cases file; ConfigError names the file, the line of the item
    (case, design point, parameter, effect) and the field."""
    from warpdem.yamlfile import with_item_line

    try:
        return _load_cases(Path(path))
    except ConfigError as exc:
        raise with_item_line(exc, str(path), path) from None


def load_base(path) -> dict:
    """The checked content of a base file (a cases file's sections but cases and design)."""
    from warpdem.yamlfile import load_yaml_file, with_item_line

    try:
        return check_gap_data(load_yaml_file(path, what="base file"), str(path), cases=False)
    except ConfigError as exc:
        raise with_item_line(exc, str(path), path) from None


def _load_cases(path: Path) -> dict:
    from warpdem.yamlfile import load_yaml_file

    data = load_yaml_file(path, what="cases file")
    check_gap_data(data, str(path), cases=True)
    reps = data.get("truth_replicates", 1)
    if not isinstance(reps, int) or isinstance(reps, bool) or not 1 <= reps <= 20:
        raise ConfigError(f"{path}: truth_replicates = {reps!r}; allowed: an integer in [1, 20]")
    added = int((data.get("next") or {}).get("max_added", 2)) if data.get("next") else 0
    if len(data["design"]) + added > 99:
        raise ConfigError(f"{path}: design has {len(data['design'])} conditions (and next.max_added {added}); "
                          "allowed: at most 99 together")
    for i, c in enumerate(data["cases"]):
        names = [e["name"] for e in data["effects"]]
        if c["effect"] != "none" and c["effect"] not in names:
            raise ConfigError(f"{path}: cases[{i}].effect = {c['effect']!r}; allowed: none or {names}")
        if case_expect(c) not in EXPECT:
            raise ConfigError(f"{path}: cases[{i}].expect = {c.get('expect')!r}; allowed: {list(EXPECT)}")
        check_range(f"{path}: cases[{i}].seed", c["seed"], 0, 99)
        if c["effect"] != "none":
            if check_range(f"{path}: cases[{i}].strength", c.get("strength")) == 0.0:
                raise ConfigError(f"{path}: cases[{i}].strength = 0 with effect {c['effect']!r}: "
                                  "a case with an effect needs a non-zero strength (use effect: none)")
    return data


def make_setup(data: dict, scale: str | None = None, log=None, jobs: int = 1) -> GapSetup:
    """The GapSetup of a cases (or base) file; jobs: worker processes for the simulations."""
    s = dict(data["simulator"])
    kind = s.pop("kind", "hydra")
    if kind == "toy":
        sim = ToySimulator(noise=float(s.get("noise", 0.0)), jobs=jobs)
    elif kind == "hydra":
        if scale:
            s["scale"] = scale
        params = {p["name"]: p["path"] for p in data["parameters"]}
        sim = HydraSimulator(scale=s.get("scale", "ci"), parameters=params, overrides=s.get("overrides", []),
                             experiment_overrides=s.get("experiment_overrides"),
                             effect_settings=s.get("effect_settings"), log=log, jobs=jobs)
    else:
        raise ConfigError(f"simulator.kind = {kind!r}; allowed: hydra, toy")
    params = [ParameterSpec(p["name"], p.get("path"), float(p["step"]), float(p["low"]), float(p["high"]),
                            p.get("value")) for p in data["parameters"]]
    if kind == "toy":
        for p in params:
            p.value = sim.theta0[p.name] if p.value is None else p.value
    truth_sim = None
    if (data.get("truth") or {}).get("kind") == "liggghts":
        from warpdem.gap.liggghts_truth import LiggghtsTruthSimulator

        truth_sim = LiggghtsTruthSimulator(scale=sim.scale, parameters=sim.parameters, overrides=s.get("overrides", []),
                                           experiment_overrides=s.get("experiment_overrides"),
                                           effect_settings=s.get("effect_settings"), log=log, jobs=jobs,
                                           timeout_s=float(data["truth"].get("timeout_s", 1800.0)))
    effects = [EffectSpec(e["name"], float(e["typical"]), float(e.get("low", 0.0)),
                          None if e.get("high") is None else float(e["high"])) for e in data["effects"]]
    return GapSetup(simulator=sim, parameters=params, effects=effects, seeds=tuple(data.get("seeds", (1, 2))),
                    gn_steps=int(data.get("gn_steps", 3)),
                    gn_polish_steps=int(data.get("gn_polish_steps", 0)),
                    profile_points=int(data.get("profile_points", 0)),
                    profile_refine=int(data.get("profile_refine", 0)),
                    restart_steps=int(data.get("restart_steps", 0)),
                    all_seed_steps=int(data.get("all_seed_steps", 0)),
                    detectable_steps=int(data.get("detectable_steps", 0)),
                    profile_all_seeds=bool(data.get("profile_all_seeds", False)),
                    profile_steps=None if data.get("profile_steps") is None else int(data["profile_steps"]),
                    gn_trust_radius=float(data.get("gn_trust_radius", 5.0)),
                    confirm_top=int(data.get("confirm_top", 3)),
                    confirm_second_start=bool(data.get("confirm_second_start", True)),
                    confirm_fresh_seeds=bool(data.get("confirm_fresh_seeds", True)),
                    noise_seeds=tuple(int(x) for x in data.get("noise_seeds", ())), log=log,
                    truth_simulator=truth_sim)


def truth_seeds(case: dict, n_conditions: int, replicates, first: int = 0) -> list[list[int]]:
    """seeds[j][r]: the truth's seed for design condition first + j, replicate r (a condition
    the next-experiment loop adds is numbered after the design's); replicates: one count for
    every condition or a list of one per condition."""
    counts = [replicates] * n_conditions if isinstance(replicates, int) else list(replicates)
    return [[TRUTH_SEED_BASE + 100 * int(case["seed"]) + j + TRUTH_REPLICATE_STRIDE * r
             for r in range(counts[j - first])] for j in range(first, first + n_conditions)]


def twin_records(setup: GapSetup, design: list, case: dict, rng: np.random.Generator,
                 missing: list | None = None, replicates: int = 1, dofs: list | None = None,
                 first_index: int = 0) -> list[Record]:
    """The case's "real" measurements: full simulator with the effect at the truth seeds, the mean
    of `replicates` runs per condition plus noise at the stated sigma; the records' uncertainty
    is that sigma combined with the replicates' sampling noise (sd / sqrt(replicates)); a design
    row's own `truth_replicates` (a pile, one run per lab repeat) replaces the count there. A reading
    the truth cannot give at some replicate (the study's e where its formula is undefined) is
    left out, as the lab would have none, and named in `missing`. `dofs`, when a list, receives
    each record's uncertainty degrees of freedom (Welch: n_repeats - 1 for the stated part,
    replicates - 1 for the sampling part)."""
    theta = {p.name: (p.value if p.value is not None else setup.simulator.used_value(p.path))
             for p in setup.parameters}
    theta.update(case.get("theta_true") or {})
    strengths = {} if case["effect"] == "none" else {case["effect"]: float(case["strength"])}
    truth = setup.truth_simulator or setup.simulator
    seeds = truth_seeds(case, len(design), [int(d.get("truth_replicates") or replicates) for d in design],
                        first=first_index)
    clash = sorted(set(s for row in seeds for s in row) & (set(setup.seeds) | set(setup.noise_seeds)))
    if clash:
        raise ConfigError(f"truth seeds {clash} are among the diagnosis' seeds {setup.seeds} "
                          f"or noise seeds {setup.noise_seeds}")
    prefetch = getattr(truth, "prefetch", None)
    if prefetch is not None:
        prefetch([(d["experiment"], dict(d["condition"]), theta, strengths, seed)
                  for d, row in zip(design, seeds) for seed in row])
    recs = []
    missing = [] if missing is None else missing
    for j, (d, row) in enumerate(zip(design, seeds)):
        runs = [truth.simulate(d["experiment"], dict(d["condition"]), theta, strengths, seed) for seed in row]
        for name in d["observables"]:
            vals = np.array([np.nan if o.get(name) is None else float(o.get(name)) for o in runs])
            if not np.all(np.isfinite(vals)):
                # the lab would have no such reading either (e.g. the study's e where the group
                # means fit no 45 deg rebound): not a measurement; the other readings stay
                missing.append(f"{d['experiment']} {name} at {d['condition']}")
                continue
            v = float(vals.mean())
            cv, n = float(d["cv_percent"]), int(d["n_repeats"])
            sigma = abs(v) * cv / 100.0 / math.sqrt(n)
            sampling = float(vals.std(ddof=1)) / math.sqrt(len(vals)) if len(vals) > 1 else 0.0
            value = float(v + rng.normal(0.0, sigma))
            sd = abs(value) * cv / 100.0
            if dofs is not None:
                dofs.append(float(core.welch_dof([(sd / math.sqrt(n)) ** 2, sampling ** 2],
                                                 [n - 1 if n > 1 else np.inf,
                                                  max(len(vals) - 1, 1)])))
            recs.append(Record(experiment=d["experiment"], condition=dict(d["condition"]), observable=name,
                               source=f"twin experiment, case {case['name']}: {case['effect']} "
                                      f"{case.get('strength', 0)}; truth seeds {row}"
                                      + ("; truth by LIGGGHTS" if setup.truth_simulator is not None else ""),
                               value=value, cv_percent=cv, n_repeats=n, sd=sd,
                               uncertainty=math.hypot(sd / math.sqrt(n), sampling),
                               id=f"{d['experiment']}_{first_index + j}_{name}"))
    if missing:
        log = getattr(setup, "log", None) or (lambda msg: None)
        log(f"gap: case {case['name']}: the truth gives no reading for {missing}; left out of its data")
    if not recs:
        raise ConfigError(f"case {case['name']}: the truth gives no reading at all ({missing})")
    return recs


def run_case(setup: GapSetup, data: dict, case: dict, out_dir: Path | None) -> tuple[dict, dict]:
    rng = np.random.default_rng(TRUTH_SEED_BASE + int(case["seed"]))
    missing: list = []
    dofs: list = []
    recs = twin_records(setup, data["design"], case, rng, missing, replicates=int(data.get("truth_replicates", 1)),
                        dofs=dofs)
    if out_dir is not None:
        save_records(out_dir / "measurements.yaml", recs, description=f"twin case {case['name']}")
    if "heldout" in case:
        heldout = [dict(h) for h in case["heldout"]]
    else:
        heldout = [dict(d["condition"]) for d in data["design"] if d.get("heldout")]
    true = case["effect"]

    def run_diagnosis():
        return diagnose(recs, setup, heldout=heldout, oracle_effect=None if true == "none" else true,
                        oracle_strength=None if true == "none" else float(case["strength"]), uncertainty_dof=dofs,
                        oracle_theta=case.get("theta_true"))

    diag = run_diagnosis()
    rec = case_record(diag, case, missing)
    nxt = data.get("next")
    max_added = int(nxt.get("max_added", 2)) if nxt else 0
    if max_added:
        # the next-experiment loop: the design's recommendation measured on the truth, the
        # record added, the diagnosis run again, until an effect is claimed with its strength
        # settled (next.SETTLED_SIGMA), every candidate is ruled out, nothing helps or the budget
        # of added conditions is spent
        from warpdem.gap.next import (design_next, given_ranges, load_condition_set, no_protocol_reason,
                                      opposite_ranges, parse_effect_ranges, settled_by_fit, truth_runs)

        log = setup.log or (lambda msg: None)
        candidates = load_condition_set(nxt["candidates"], where="next.candidates")
        ranges = parse_effect_ranges(nxt.get("ranges") or {}, setup.effects)
        other_sign = opposite_ranges(setup.effects, given_ranges(nxt.get("ranges") or {}, setup.effects))
        steps = []
        before = {k: rec.get(k) for k in ("verdict", "added_effect", "recovered_strength", "strength_error",
                                           "detectable", "unmimicable_sigma_at_strength", "detection_limit_sigma",
                                           "true_effect_identifiable", "rank_of_true_effect")}
        stop = None
        for i in range(max_added + 1):
            claimed = diag["verdict"] != "none" and not isinstance(diag["verdict"], dict)
            if claimed and settled_by_fit(diag):
                stop = "identified"
                break
            design = design_next(setup, diag, candidates, ranges, heldout=heldout,
                                 sampling_replicates=int(data.get("truth_replicates", 1)), log=log,
                                 other_sign=other_sign)
            if claimed and not design["state"]["unsettled"]:
                stop = "identified"
                break
            if out_dir is not None:   # each design, the last (after the budget) included
                from warpdem.gap.next import write_design

                write_design(design, out_dir, stem=f"next_{i + 1}")
            if not design["state"]["undecided"] and not design["state"]["unsettled"]:
                stop = "ruled out"
                break
            if not design["protocol"]:
                stop = no_protocol_reason(design["state"], claimed)
                break
            if i == max_added:
                stop = "budget spent" + (", strength unsettled" if claimed else "")
                break
            pick = design["protocol"][0]
            entry = {"experiment": pick["experiment"], "condition": dict(pick["condition"]),
                     "observables": list(pick["measure"]), "cv_percent": pick["cv_percent"],
                     "n_repeats": int(pick["repeats"]),
                     "truth_replicates": truth_runs(pick.get("repeat_is_a_run", False),
                                                    int(data.get("truth_replicates", 1)), int(pick["repeats"]))}
            log(f"gap next: case {case['name']}: adding {pick['candidate']} ({pick['repeats']} repeats)")
            recs = recs + twin_records(setup, [entry], case, rng, missing,
                                       replicates=int(data.get("truth_replicates", 1)), dofs=dofs,
                                       first_index=len(data["design"]) + i)
            diag = run_diagnosis()
            step_rec = case_record(diag, case, missing)
            steps.append({"added": pick["candidate"], "experiment": pick["experiment"],
                          "condition": pick["condition"], "observables": pick["measure"],
                          "repeats": pick["repeats"], "lab_effort_h": pick["lab_effort_h"],
                          "predicted_sigma": pick["sigma_after"], "undecided": design["state"]["undecided"],
                          "unsettled": design["state"]["unsettled"],
                          "verdict": diag["verdict"], "added_effect": diag["added_effect"],
                          "strength": diag["added_strength"], "strength_se": diag["added_strength_se"],
                          "true_effect_strength": step_rec.get("recovered_strength"),
                          "true_effect_unmimicable_sigma": step_rec.get("unmimicable_sigma_at_strength")})
            rec = step_rec
        # what the cases file's design shows (the main bars' detectable and mimic verdicts are
        # the design's, today's); the loop's outcome is reported beside (summarize: next_design)
        if true != "none":
            rec["detectable"] = before["detectable"]
        rec["mimic_reported_correctly"] = (not before["true_effect_identifiable"] and before["verdict"] != true) \
            if rec["expect"] == "not_identifiable" else None
        rec["next_design"] = {"before": before, "steps": steps, "conditions_added": len(steps),
                              "stopped": stop, "max_added": max_added}
        if out_dir is not None and steps:
            save_records(out_dir / "measurements.yaml", recs,
                         description=f"twin case {case['name']}, {len(steps)} condition(s) added by the design")
    return rec, diag


def case_record(diag: dict, case: dict, missing: list) -> dict:
    """A twin case's row of the validation table from its diagnosis."""
    true = case["effect"]
    names = [r["effect"] for r in diag["ranking"]]
    ident_names = [r["effect"] for r in diag["ranking"] if r["identifiable"]]
    expect = case_expect(case)
    v = diag["verdict"]
    rec = {"name": case["name"], "effect": true, "strength": case.get("strength", 0.0),
           "seed": case["seed"], "expect": expect, "verdict": v, "added_effect": diag["added_effect"],
           "rank_of_true_effect": (names.index(true) + 1) if true in names else None,
           "true_effect_identifiable": next((r["identifiable"] for r in diag["ranking"] if r["effect"] == true), None),
           "gap_before": diag["gap_before"], "structural_gap": diag["structural_gap"],
           "gap_base_recalibrated": diag["gap_base_recalibrated"],
           "gap_base_recalibrated_heldout": diag["gap_base_recalibrated_heldout"],
           "gap_after": diag["gap_after"], "gap_after_heldout": diag["gap_after_heldout"],
           "heldout_structural_shrinkage": diag["heldout_structural_shrinkage"],
           "heldout_gap_shrinkage": diag["heldout_gap_shrinkage"],
           "structural_gap_base_recalibrated_heldout": diag["structural_gap_base_recalibrated_heldout"],
           "structural_gap_after_heldout": diag["structural_gap_after_heldout"],
           "truth_missing": missing,
           # the screen of every candidate, for the background between simulators (summarize)
           "first_ranked": names[0] if names else None,
           "screen": {r["effect"]: {"strength": r["strength_estimate"], "se": r["strength_se"], "score": r["score"],
                                    "identifiable": r["identifiable"]} for r in diag["ranking"]}}
    if true != "none":
        if diag["added_effect"] == true:
            s_hat, se = diag["added_strength"], diag.get("added_strength_se")
        else:   # what the linear evidence says about the true effect
            r_true = next(r for r in diag["ranking"] if r["effect"] == true)
            s_hat, se = r_true["strength_estimate"], r_true["strength_se"]
        rec["recovered_strength"] = s_hat
        rec["recovered_strength_se"] = se
        rec["strength_error"] = (s_hat - float(case["strength"])) / abs(float(case["strength"]))
        # how far the truth lies from the estimate in its own standard errors: an error the
        # data cannot resolve (|.| < 2) is not the diagnosis's fault
        rec["strength_error_in_se"] = (s_hat - float(case["strength"])) / se if se else None
        rec["strength_disagreement_sigma"] = diag.get("added_strength_disagreement_sigma") \
            if diag["added_effect"] == true else None
        rec["strength_warned"] = bool(diag.get("added_strength_warning")) if diag["added_effect"] == true else None
        # the profile-likelihood interval (profile_points > 0) and whether it holds the truth (a
        # side left open holds everything beyond its last point)
        iv = diag.get("added_strength_interval") if diag["added_effect"] == true else None
        rec["strength_interval"] = iv
        rec["truth_in_strength_interval"] = None if iv is None else bool(
            (iv[0] is None or iv[0] <= float(case["strength"])) and (iv[1] is None or float(case["strength"]) <= iv[1]))
        o = diag["oracle"]
        rec["oracle_strength"] = o["strength"]
        rec["oracle_strength_se"] = o.get("strength_se")
        rec["oracle_gap"] = o["gap"]
        rec["oracle_gap_heldout"] = o["gap_heldout"]
        # chi2 of the calibration rows at the truth and at the oracle's re-fit: a re-fit above the
        # truth's chi2 stopped short of the data's minimum (an optimisation failure, not noise)
        rec["chi2_at_truth"] = o.get("chi2_at_truth")
        rec["oracle_chi2"] = o.get("chi2")
        rec["refit_above_truth"] = (o["chi2"] > o["chi2_at_truth"]) if o.get("chi2_at_truth") is not None else None
        base_h = diag["structural_gap_base_recalibrated_heldout"]
        if o["structural_gap_heldout"] is not None and base_h:
            rec["oracle_heldout_shrinkage"] = 1.0 - o["structural_gap_heldout"] / base_h
    if true != "none":
        # detectable: these tests would find the effect at this strength with >= 90 % power (a
        # property of the effect, the strength and the design, the same for every case's data)
        # (by simulation where the cases file asks for it: detectable_steps)
        linear = diag["oracle"]["unmimicable_sigma_at_strength"]
        by_sim = diag["oracle"].get("unmimicable_sigma_by_simulation")
        moved = linear if by_sim is None else by_sim
        limit = core.detection_limit_sigma(sum(r["identifiable"] for r in diag["ranking"]))
        rec["unmimicable_sigma_at_strength"] = moved
        rec["unmimicable_sigma_linear"] = linear
        rec["detectable_by"] = "linear screen" if by_sim is None else "simulation"
        rec["detection_limit_sigma"] = limit
        rec["detectable"] = bool(moved >= limit)
    rec["identified"] = (v == true) if expect == "identifiable" else None
    rec["false_alarm"] = (v != "none") if expect == "none" else None
    # a mimicable effect must not be claimed confidently: reported not identifiable, verdict not it
    rec["mimic_reported_correctly"] = (not rec["true_effect_identifiable"] and v != true) \
        if expect == "not_identifiable" else None
    rec["rank_among_identifiable"] = (ident_names.index(true) + 1) if true in ident_names else None
    return rec


def background(cases: list[dict]) -> dict | None:
    """What the null cases' truth differs by from the diagnosing model with no effect in it (the
    background between two codes, or a model's own seed-to-seed scatter): the structural gap the
    base re-fit leaves, which candidate the screen ranks first and how often, and each
    candidate's screen strength (mean, sd). Per case with an effect: whether its named effect's
    strength stands out against that background (z = (s - mean) / sqrt(se^2 + sd^2) >= 2), not
    only against noise. None without a null case."""
    null = [c for c in cases if c.get("expect") == "none" and "error" not in c and c.get("screen")]
    if not null:
        return None
    from collections import Counter

    def vals(key):
        return [float(c[key]) for c in null if c.get(key) is not None and math.isfinite(float(c[key]))]

    first = Counter(c["first_ranked"] for c in null if c.get("first_ranked"))
    strengths = {}
    for effect in sorted({e for c in null for e in c["screen"]}):
        v = [c["screen"][effect]["strength"] for c in null
             if effect in c["screen"] and c["screen"][effect]["strength"] is not None]
        se = [c["screen"][effect]["se"] for c in null if effect in c["screen"] and c["screen"][effect]["se"]]
        if v:
            sd = float(np.std(v, ddof=1)) if len(v) > 1 else (float(se[0]) if se else 0.0)
            strengths[effect] = {"mean": float(np.mean(v)), "sd": sd, "values": v}
    stand = []
    for c in cases:
        if c.get("expect") == "none" or "error" in c or c.get("recovered_strength") is None:
            continue
        bg = strengths.get(c["effect"])
        if bg is None:
            continue
        se = float(c.get("recovered_strength_se") or 0.0)
        spread = math.hypot(se, bg["sd"])
        z = (float(c["recovered_strength"]) - bg["mean"]) / spread if spread > 0 else None
        stand.append({"name": c["name"], "effect": c["effect"], "recovered_strength": c["recovered_strength"],
                      "background_strength": bg["mean"], "z": z, "stands_out": None if z is None else bool(z >= 2.0)})
    resembles = first.most_common(1)[0][0] if first else None
    return {"null_cases": len(null),
            "median_structural_gap": float(np.median(vals("structural_gap"))) if vals("structural_gap") else None,
            "median_gap_base_recalibrated": float(np.median(vals("gap_base_recalibrated")))
            if vals("gap_base_recalibrated") else None,
            "first_ranked": dict(first), "resembles": resembles,
            "resembles_strength": strengths.get(resembles, {}).get("mean") if resembles else None,
            "strengths": strengths, "cases_against_background": stand}


def next_design_summary(cases: list[dict]) -> dict | None:
    """The next-experiment loop against its bars: of the cases below the detection limit with the
    cases file's design, the share identified with the right effect and a strength within +-30 %
    after at most two added conditions; no false alarm added in the null cases; the cases found
    with the design unchanged (the loop adds nothing to them); the mimic cases resolved by the
    conditions the design recommended. None when no case ran the loop."""
    looped = [c for c in cases if "error" not in c and c.get("next_design")]
    if not looped:
        return None

    def ok(c):
        return (c["verdict"] == c["effect"] and c.get("strength_error") is not None
                and abs(c["strength_error"]) <= 0.3 and c["next_design"]["conditions_added"] <= 2)

    below = [c for c in looped if c["expect"] == "identifiable" and not c["next_design"]["before"]["detectable"]]
    found = [c for c in looped if c["expect"] == "identifiable" and c["next_design"]["before"]["verdict"] == c["effect"]]
    null = [c for c in looped if c["expect"] == "none"]
    mimic = [c for c in looped if c["expect"] == "not_identifiable"]
    rows = [{"name": c["name"], "effect": c["effect"], "strength": c["strength"],
             "verdict_before": c["next_design"]["before"]["verdict"],
             "conditions_added": [s["added"] for s in c["next_design"]["steps"]],
             "verdicts": [s["verdict"] for s in c["next_design"]["steps"]],
             "strengths": [s["true_effect_strength"] for s in c["next_design"]["steps"]],
             "verdict": c["verdict"], "strength_error": c.get("strength_error"),
             "stopped": c["next_design"]["stopped"]} for c in looped]
    rate = sum(ok(c) for c in below) / len(below) if below else None
    false_added = [c["name"] for c in null if c["verdict"] != "none"
                   and c["next_design"]["before"]["verdict"] == "none"]
    changed = [c["name"] for c in found if c["next_design"]["steps"]]
    resolved = [c["name"] for c in mimic if c["verdict"] == c["effect"] and c["next_design"]["steps"]]
    return {"cases": rows, "below_limit_cases": len(below), "below_limit_identified": sum(ok(c) for c in below),
            "below_limit_identified_rate": rate, "null_cases": len(null), "null_false_alarms_added": false_added,
            "found_cases": len(found), "found_cases_changed": changed,
            "mimic_cases": len(mimic), "mimic_resolved": resolved,
            "bars": {"below_limit_identified_rate>=0.5": None if rate is None else rate >= 0.5,
                     "no_false_alarm_added": None if not null else not false_added,
                     "found_cases_unchanged": None if not found else not changed,
                     "mimic_resolved_by_recommendation": None if not mimic else len(resolved) == len(mimic)}}


def summarize(cases: list[dict]) -> dict:
    bg = background(cases)
    nxt = next_design_summary(cases)
    failed = [c for c in cases if "error" in c]
    cases = [c for c in cases if "error" not in c]
    expected = [c for c in cases if c["expect"] == "identifiable"]
    # the bars count the cases whose effect these tests can see at its strength (detectable);
    # the others are reported beside, with their verdicts
    ident = [c for c in expected if c.get("detectable", True)]
    below = [c for c in expected if not c.get("detectable", True)]
    null = [c for c in cases if c["expect"] == "none"]
    mimic = [c for c in cases if c["expect"] == "not_identifiable"]

    def med(vals):
        vals = [v for v in vals if v is not None and math.isfinite(v)]
        return float(np.median(vals)) if vals else None

    return {
        "cases": len(cases),
        "failed_cases": [{"name": c["name"], "error": c["error"]} for c in failed],
        "identifiable_cases": len(ident),
        "identification_rate": (sum(c["identified"] for c in ident) / len(ident)) if ident else None,
        "below_detection_limit": [{"name": c["name"], "verdict": c["verdict"],
                                   "unmimicable_sigma_at_strength": c.get("unmimicable_sigma_at_strength"),
                                   "detection_limit_sigma": c.get("detection_limit_sigma")} for c in below],
        "identification_rate_all_cases": (sum(c["identified"] for c in expected) / len(expected)) if expected else None,
        "null_cases": len(null),
        "false_alarm_rate": (sum(c["false_alarm"] for c in null) / len(null)) if null else None,
        "mimic_cases": len(mimic),
        "mimic_reported_not_identifiable_rate": (sum(c["mimic_reported_correctly"] for c in mimic) / len(mimic))
        if mimic else None,
        "median_abs_strength_error": med([abs(c["strength_error"]) for c in ident if "strength_error" in c]),
        # the spec's "strength within +-30 %", case by case
        "strength_within_0.3_rate": (sum(abs(c["strength_error"]) <= 0.3 for c in ident if "strength_error" in c)
                                     / len(ident)) if ident else None,
        "strength_within_2se_rate": (sum(abs(c["strength_error_in_se"]) <= 2.0 for c in ident
                                         if c.get("strength_error_in_se") is not None)
                                     / len(ident)) if ident else None,
        # the profile intervals' coverage (cases with one): the share that holds the true strength
        "strength_interval_coverage": (sum(c["truth_in_strength_interval"] for c in ident
                                           if c.get("truth_in_strength_interval") is not None)
                                       / n_iv) if (n_iv := sum(c.get("truth_in_strength_interval") is not None
                                                               for c in ident)) else None,
        "strength_interval_cases": sum(c.get("truth_in_strength_interval") is not None for c in ident),
        "median_heldout_shrinkage": med([c["heldout_structural_shrinkage"] for c in ident]),
        # identifiable cases whose oracle re-fit ended above the truth's own chi2
        "refit_above_truth": [c["name"] for c in ident if c.get("refit_above_truth")],
        "median_heldout_gap_shrinkage": med([c["heldout_gap_shrinkage"] for c in ident]),
        "median_oracle_heldout_shrinkage": med([c.get("oracle_heldout_shrinkage") for c in ident]),
        "background": bg,
        "next_design": nxt,
        "bars": {"identification_rate>=0.9": None, "false_alarm_rate<=0.1": None,
                 "median_abs_strength_error<=0.3": None, "strength_within_0.3_rate>=0.9": None,
                 "median_heldout_shrinkage>=0.7": None},
    }


def check_bars(summary: dict) -> dict:
    s = summary
    bars = {
        "identification_rate>=0.9": None if s["identification_rate"] is None else s["identification_rate"] >= 0.9,
        "false_alarm_rate<=0.1": None if s["false_alarm_rate"] is None else s["false_alarm_rate"] <= 0.1,
        "median_abs_strength_error<=0.3": None if s["median_abs_strength_error"] is None
        else s["median_abs_strength_error"] <= 0.3,
        "strength_within_0.3_rate>=0.9": None if s.get("strength_within_0.3_rate") is None
        else s["strength_within_0.3_rate"] >= 0.9,
        "median_heldout_shrinkage>=0.7": None if s["median_heldout_shrinkage"] is None
        else s["median_heldout_shrinkage"] >= 0.7,
        "mimic_reported_not_identifiable": None if s["mimic_reported_not_identifiable_rate"] is None
        else s["mimic_reported_not_identifiable_rate"] == 1.0,
    }
    s["bars"] = bars
    return s
