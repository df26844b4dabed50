"""The next experiment: which condition a lab could add would tell the undecided effects apart,
per unit of lab effort (spec gap-diagnosis.md, "Designing the next test").

A *condition set* declares, per experiment, the conditions a lab can change and what a run
there costs (warpdem/data/gap_conditions/*.yaml, or a list in a cases or base file):

    format: warpdem-gap-conditions
    version: 1
    candidates:
      - experiment: inclined_plate
        condition: {partner: steel}             # fixed for this entry
        vary: {drop_height: [0.05, 0.2, 0.6]}   # one candidate per combination
        observables: [restitution, landing_distance_s2]
        cv_percent: 3.0                         # the lab's sd of one reading, % of the value
        repeats: [10, 25, 50]                   # repeat counts a lab may choose
        cost: {setup_h: 0.5, per_repeat_h: 0.02}   # lab hours: setting up once, each repeat

For a diagnosis' current state (its base re-fit theta, its calibration rows and the candidate
effects not yet decided, each with a strength range) every candidate condition is simulated at
the base re-fit: the base point, one finite-difference step per parameter and each undecided
effect at both ends of its range (and of the other sign's, for an effect whose bounds allow
either sign, such as clump resolution: finer or coarser), at the diagnosis' seeds (differences taken seed by seed:
common random numbers). The calibration rows are simulated at the same points, so the current
state and every candidate are compared on one linearisation. An effect's *unmimicable
signature* is the norm of its record change that no parameter change reproduces (whitened,
projected off the span of the parameters' columns, each row counted with its normal-score
efficiency as the claim test counts it); a candidate adds the rows it would measure, and the
signature is recomputed with the parameters re-fitted on all rows together.

Ranking: a candidate's gain is, summed over the undecided effects, the signature it adds at the
low end of each effect's range, counted only up to the detection limit (a signature past the
limit is found; more of it buys nothing), in units of the limit, each sign of a two-signed
effect counted half; divided by its lab effort
(setup + repeats * per repeat). The top three form the lab protocol. A claimed effect whose
strength the records do not yet pin within +-30 % (its signature at the estimate less two
standard errors below SETTLED_SIGMA) is a target too, up to SETTLED_SIGMA: the conditions that
add to its signature are the ones that narrow its strength.

The maths (unmimicable_sigma, candidate_gain, rank_candidates) is pure NumPy, tested in
milliseconds (tests/test_gap_next.py); design_next decides what to simulate.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from warpdem.errors import ConfigError, check_range
from warpdem.gap import core
from warpdem.progress import format_duration

FORMAT = "warpdem-gap-conditions"
#: shipped condition sets (named in a cases or base file by their file stem)
CONDITION_SET_DIR = Path(__file__).resolve().parent.parent / "data" / "gap_conditions"
#: at most this many candidate conditions in one set (each is simulated)
MAX_CANDIDATES = 60
#: the protocol's length
TOP = 3
#: the default strength range of an undecided effect, as fractions of its typical strength: the
#: strengths at which the bench study's weak cases sat below the detection limit (0.75 typical)
DEFAULT_RANGE = (0.5, 1.0)

#: a claimed effect's strength counts as settled once its 95 % interval is within this fraction of
#: it (the twin studies' strength bar): with the parameters re-fitted its standard error is
#: 1 / (unmimicable signature per unit strength), so the signature at the strength must reach
#: SETTLED_SIGMA = z_0.975 / STRENGTH_PRECISION; read at the claim's estimate less two standard
#: errors, as identifiability is, since a claim near the noise reads its strength high
STRENGTH_PRECISION = 0.30
SETTLED_SIGMA = 1.959963984540054 / STRENGTH_PRECISION

#: an effect to which the best candidate of a set adds less than this fraction of its level is
#: named as beyond the set's reach in the protocol (the set holds no condition that shows it)
REACH_FRACTION = 0.1
#: a candidate whose records' variance is more than this share the scatter between runs (not
#: the lab's reading error) is named so in the protocol: more repeats add little there
SCATTER_SHARE = 0.5

_ENTRY_KEYS = {"experiment", "condition", "vary", "observables", "cv_percent", "repeats", "cost", "note",
               "repeat_is_a_run"}
#: the most repeats of a candidate whose every repeat is a run of its own (a twin study simulates each)
MAX_RUN_REPEATS = 100
_COST_KEYS = {"setup_h", "per_repeat_h"}


# ---------------------------------------------------------------- condition sets (data)

@dataclass
class Candidate:
    """One condition a lab could add: the experiment, its condition, what to measure there, the
    lab's cv of one reading, the repeat counts it may choose and the cost in lab hours.
    repeat_is_a_run: each repeat is a run of its own (a pile filled and lifted anew, not another
    throw or slide of one run), so the scatter between runs averages over the repeats too."""

    experiment: str
    condition: dict
    observables: list
    cv_percent: float
    repeats: list
    setup_h: float
    per_repeat_h: float
    note: str = ""
    repeat_is_a_run: bool = False

    @property
    def key(self) -> str:
        return f"{self.experiment}[" + ",".join(f"{k}={v}" for k, v in sorted(self.condition.items())) + "]"

    def effort(self, repeats: int) -> float:
        return self.setup_h + repeats * self.per_repeat_h


def _check_entry(where: str, e) -> list[Candidate]:
    from warpdem.experiments.conditions import check_condition, check_identifier, plain_value
    from warpdem.gap.simulator import SIMULATED_EXPERIMENTS
    from warpdem.measure.records import OBSERVABLES

    if not isinstance(e, dict):
        raise ConfigError(f"{where} = {_brief(e)}: expected a mapping with {sorted(_ENTRY_KEYS)}")
    unknown = sorted(str(k) for k in set(e) - _ENTRY_KEYS)
    if unknown:
        raise ConfigError(f"{where}: unknown field(s) {unknown}; allowed: {sorted(_ENTRY_KEYS)}")
    for k in ("experiment", "observables", "cv_percent", "repeats", "cost"):
        if e.get(k) is None:
            raise ConfigError(f"{where}.{k} is missing")
    exp = e["experiment"]
    if exp not in SIMULATED_EXPERIMENTS:
        raise ConfigError(f"{where}.experiment = {exp!r}; allowed: {list(SIMULATED_EXPERIMENTS)}")
    fixed = e.get("condition") or {}
    if not isinstance(fixed, dict):
        raise ConfigError(f"{where}.condition = {fixed!r}: expected a mapping")
    vary = e.get("vary") or {}
    if not isinstance(vary, dict):
        raise ConfigError(f"{where}.vary = {vary!r}: expected {{key: [values]}}")
    for k, vals in vary.items():
        check_identifier(f"{where}.vary key", k)
        if not isinstance(vals, list) or not vals:
            raise ConfigError(f"{where}.vary.{k} = {vals!r}: expected a non-empty list of values")
        for j, v in enumerate(vals):
            plain_value(f"{where}.vary.{k}[{j}]", v)
        if k in fixed:
            raise ConfigError(f"{where}.vary.{k}: {k!r} is also fixed in {where}.condition")
    obs = e["observables"]
    if not isinstance(obs, list) or not obs:
        raise ConfigError(f"{where}.observables = {obs!r}: expected a non-empty list")
    for j, o in enumerate(obs):
        if o not in OBSERVABLES[exp] or o == "height_profile":
            allowed = [x for x in OBSERVABLES[exp] if x != "height_profile"]
            raise ConfigError(f"{where}.observables[{j}] = {o!r}; allowed (scalar observables): {allowed}")
    cv = check_range(f"{where}.cv_percent", e["cv_percent"], 0.0, 100.0, low_open=True)
    reps = e["repeats"]
    if isinstance(reps, int) and not isinstance(reps, bool):
        reps = [reps]
    if not isinstance(reps, list) or not reps:
        raise ConfigError(f"{where}.repeats = {e['repeats']!r}: expected a whole number or a list of them")
    for j, n in enumerate(reps):
        if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= 1000:
            raise ConfigError(f"{where}.repeats[{j}] = {n!r}; allowed: a whole number in [1, 1000]")
    cost = e["cost"]
    if not isinstance(cost, dict) or set(cost) - _COST_KEYS or "per_repeat_h" not in cost:
        raise ConfigError(f"{where}.cost = {cost!r}: expected {{setup_h: hours >= 0, per_repeat_h: hours > 0}}")
    setup_h = check_range(f"{where}.cost.setup_h", cost.get("setup_h", 0.0), 0.0, 1.0e4)
    per_h = check_range(f"{where}.cost.per_repeat_h", cost["per_repeat_h"], 0.0, 1.0e3, low_open=True)
    note = e.get("note", "")
    if not isinstance(note, str) or len(note) > 300:
        raise ConfigError(f"{where}.note: expected a text of at most 300 characters")
    per_run = e.get("repeat_is_a_run", False)
    if not isinstance(per_run, bool):
        raise ConfigError(f"{where}.repeat_is_a_run = {_brief(per_run)}; allowed: true or false")
    if per_run and max(reps) > MAX_RUN_REPEATS:
        raise ConfigError(f"{where}.repeats = {reps!r}: each repeat is a run (repeat_is_a_run); allowed: "
                          f"at most {MAX_RUN_REPEATS}")
    keys = list(vary)
    out = []
    for combo in itertools.product(*(vary[k] for k in keys)):
        cond = dict(fixed) | dict(zip(keys, combo))
        cond = check_condition(exp, cond, where=f"{where}.condition")
        out.append(Candidate(exp, cond, list(obs), cv, sorted(set(reps)), setup_h, per_h, note, per_run))
    return out


def check_condition_set(data, name: str) -> list[Candidate]:
    """The candidates of a condition set: a mapping (format, version, candidates) or the list of
    entries itself. ConfigError names the set, the entry and the field."""
    if isinstance(data, dict):
        if data.get("format") != FORMAT:
            raise ConfigError(f"{name}: format = {data.get('format')!r}, expected {FORMAT!r}")
        if data.get("version", 1) != 1:
            raise ConfigError(f"{name}: version = {data.get('version')!r}; supported: [1]")
        unknown = sorted(str(k) for k in set(data) - {"format", "version", "description", "candidates"})
        if unknown:
            raise ConfigError(f"{name}: unknown field(s) {unknown}; allowed: ['candidates', 'description', "
                              "'format', 'version']")
        data = data.get("candidates")
    if not isinstance(data, list) or not data:
        raise ConfigError(f"{name}: candidates = {_brief(data)}: expected a non-empty list of entries")
    out: list[Candidate] = []
    for i, e in enumerate(data):
        out += _check_entry(f"{name}: candidates[{i}]", e)
    if len(out) > MAX_CANDIDATES:
        raise ConfigError(f"{name}: {len(out)} candidate conditions; allowed: at most {MAX_CANDIDATES} "
                          "(each is simulated)")
    seen = {}
    for c in out:
        if c.key in seen:
            raise ConfigError(f"{name}: the candidate {c.key} is declared twice")
        seen[c.key] = True
    return out


def truth_runs(repeat_is_a_run: bool, replicates: int, repeats: int) -> int:
    """The runs a twin study's truth averages for a record: its replicates, or where each lab
    repeat is a run of its own as many as the lab's repeats, if more."""
    return max(int(replicates), int(repeats)) if repeat_is_a_run else int(replicates)


def _brief(value, width: int = 80) -> str:
    """repr(value), cut to width characters: an error quotes a value, not a whole file."""
    text = repr(value)
    return text if len(text) <= width else text[:width - 3] + "..."


def shipped_condition_sets() -> list[str]:
    return sorted(p.stem for p in CONDITION_SET_DIR.glob("*.yaml"))


def condition_set_entries(spec: str, where: str = "--conditions", allow_path: bool = False) -> list:
    """The candidate entries of one or more condition sets, `name` or `name,name,...` (shipped
    sets or, allow_path, files), in that order; each set checked on its own first, then the
    union (a candidate declared by two sets, or more than MAX_CANDIDATES, is refused)."""
    from warpdem.yamlfile import load_yaml_file

    if not isinstance(spec, str) or not spec.strip():
        raise ConfigError(f"{where} = {spec!r}: expected the name of a condition set (or names, comma-"
                          f"separated); shipped: {shipped_condition_sets()}")
    entries = []
    for name in [n.strip() for n in spec.split(",")]:
        if name in shipped_condition_sets():
            path = CONDITION_SET_DIR / f"{name}.yaml"
        elif allow_path and name and Path(name).is_file():
            path = Path(name)
        else:
            which = "" if name == spec.strip() else f"{name!r} is "
            raise ConfigError(f"{where} = {spec!r}: {which}not a shipped condition set"
                              + (" nor a file" if allow_path else "") + f"; shipped: {shipped_condition_sets()}")
        doc = load_yaml_file(path, what="condition set")
        if not isinstance(doc, dict):
            raise ConfigError(f"{path}: the top level must be a mapping (format: {FORMAT}, version, "
                              f"candidates); got {type(doc).__name__}")
        check_condition_set(doc, str(path))
        entries += list(doc["candidates"])
    check_condition_set(entries, f"{where} = {spec}")
    return entries


def load_condition_set(spec, where: str = "candidates", allow_path: bool = False) -> list[Candidate]:
    """The candidates a cases/base file's `candidates` (a list, or the name of a shipped set) or
    the command line's --conditions (a set's name, comma-separated names, or with allow_path
    files) declare."""
    if isinstance(spec, list):
        return check_condition_set(spec, where)
    if not isinstance(spec, str):
        raise ConfigError(f"{where} = {spec!r}: expected a list of candidate entries or the name of a "
                          f"condition set; shipped: {shipped_condition_sets()}")
    return check_condition_set(condition_set_entries(spec, where, allow_path), where)


def parse_effect_ranges(text: str | dict | None, effects) -> dict:
    """--effects' `name=lo:hi` items (or a cases file's next.ranges {name: [lo, hi]}) checked
    against the candidates' bounds: {name: (lo, hi)}; effects without a range get DEFAULT_RANGE
    times their typical strength."""
    given = given_ranges(text, effects)
    return {e.name: given.get(e.name) or tuple(sorted((DEFAULT_RANGE[0] * e.typical, DEFAULT_RANGE[1] * e.typical)))
            for e in effects}


def given_ranges(text: str | dict | None, effects) -> dict:
    """The strength ranges the user wrote (parse_effect_ranges' input), checked: {name: (lo, hi)}."""
    specs = {e.name: e for e in effects}
    given = {}
    if isinstance(text, dict):
        items = list(text.items())
    else:
        items = []
        for item in (text or "").split(","):
            item = item.strip()
            if not item or "=" not in item:
                continue
            name, rng = item.split("=", 1)
            if ":" not in rng:
                raise ConfigError(f"--effects {item!r}: a strength range is written name=low:high")
            items.append((name.strip(), rng.split(":", 1)))
    for name, pair in items:
        if name not in specs:
            raise ConfigError(f"strength range of {name!r}: not a candidate effect; allowed: {sorted(specs)}")
        if not isinstance(pair, (list, tuple)) or len(pair) != 2:
            raise ConfigError(f"strength range of {name} = {pair!r}: expected [low, high]")
        e = specs[name]
        lo_b = -math.inf if e.low is None else e.low
        hi_b = math.inf if e.high is None else e.high
        lo = check_range(f"strength range of {name}: low", _number(pair[0]), None, None)
        hi = check_range(f"strength range of {name}: high", _number(pair[1]), None, None)
        if not lo < hi or not lo_b <= lo or not hi <= hi_b or lo * hi <= 0:
            raise ConfigError(f"strength range of {name} = [{pair[0]}, {pair[1]}]; allowed: low < high, both of "
                              f"one sign (not 0), within the effect's bounds [{e.low}, {e.high}]")
        given[name] = (lo, hi)
    return given


def opposite_ranges(effects, given=()) -> dict:
    """{name: (lo, hi)}: the other sign's default range of each effect whose bounds allow both
    signs (clump resolution: finer or coarser) and whose range was not given (a given range is of
    one sign): -DEFAULT_RANGE times the typical strength, kept within the effect's bounds."""
    out = {}
    for e in effects:
        if e.name in given or e.low is None or e.high is None or not e.low < 0.0 < e.high:
            continue
        a, b = sorted((-DEFAULT_RANGE[0] * e.typical, -DEFAULT_RANGE[1] * e.typical))
        a, b = max(a, e.low), min(b, e.high)
        if a < b and a * b > 0:
            out[e.name] = (a, b)
    return out


def _number(v):
    if isinstance(v, str):
        try:
            return float(v)
        except ValueError:
            raise ConfigError(f"strength range value {v!r} is not a number") from None
    return v


# ---------------------------------------------------------------- the maths (pure NumPy)

def row_efficiency(dof) -> np.ndarray:
    """The claim test's weight of each row: (nu + 1) / (nu + 3) for a sigma with nu degrees of
    freedom (its normal score's efficiency under Student t), 1 for a known sigma."""
    nu = np.asarray(dof, float)
    fin = np.isfinite(nu)
    v = np.where(fin, nu, 0.0)
    return np.where(fin, (v + 1.0) / (v + 3.0), 1.0)


def unmimicable_sigma(jw, d, efficiency=None) -> float:
    """The part of the whitened record change d (n,) that no change of the parameters
    (whitened columns jw (n, p)) reproduces, as a norm with each row weighted by its efficiency:
    the noncentrality of the claim test once theta is re-fitted on these rows."""
    d = np.asarray(d, float)
    dp = core.orthogonal_part(d, core.column_space(np.asarray(jw, float).reshape(len(d), -1)))
    w = np.ones(len(d)) if efficiency is None else np.asarray(efficiency, float)
    return float(np.sqrt(np.sum(w * dp ** 2)))


def signature_cos(jw, d_a, d_b) -> float:
    """|cos| between two effects' unmimicable signatures on these rows (above core.AMBIGUITY_COS
    the tests cannot tell them apart)."""
    basis = core.column_space(jw)
    a, b = core.orthogonal_part(np.asarray(d_a, float), basis), core.orthogonal_part(np.asarray(d_b, float), basis)
    na, nb = np.linalg.norm(a), np.linalg.norm(b)
    return float(abs(a @ b) / (na * nb)) if na > 0 and nb > 0 else 0.0


def capped_gain(before: dict, after: dict, limit, weights: dict | None = None) -> float:
    """sum_k w_k (min(after_k, L_k) - min(before_k, L_k)) / L_k: the signature added towards each
    target k's level L_k (limit: one level for all, the detection limit of an undecided effect,
    or {k: L_k}: SETTLED_SIGMA for a claimed effect whose strength is not settled); w_k 1, or
    1/2 for each sign of an effect that may take either."""
    lim = limit if isinstance(limit, dict) else {k: limit for k in before}
    w = weights or {}
    return float(sum(w.get(k, 1.0) * (min(after[k], lim[k]) - min(before[k], lim[k])) / lim[k] for k in before))


def settled_by_fit(diag: dict) -> bool:
    """Whether the claimed strength is settled by its fit's linearised standard error alone: for a
    linear response the signature at the estimate less two se is (|s| - 2 se) / se, so settled when
    that reaches SETTLED_SIGMA (no strength or no se: nothing to settle). The design's simulated
    signature decides the other cases."""
    s, se = diag.get("added_strength"), diag.get("added_strength_se")
    if s is None or not se or not math.isfinite(se):
        return True
    return (abs(s) - 2.0 * se) / se >= SETTLED_SIGMA


def claimed_strength_range(diag: dict, effect, low: float | None) -> tuple[float, float] | None:
    """(estimate less two standard errors, estimate) of the claimed effect's strength (the low end
    kept above the effect's bound and above a tenth of the estimate), or None where the diagnosis
    gives no strength with a standard error."""
    s, se = diag.get("added_strength"), diag.get("added_strength_se")
    if diag.get("added_effect") != effect or s is None or not se or not math.isfinite(se) or s == 0:
        return None
    lo = s - 2.0 * se * math.copysign(1.0, s)
    lo = max(lo, 0.1 * s) if s > 0 else min(lo, 0.1 * s)
    if low is not None and s > 0:
        lo = max(lo, low)
    return (float(lo), float(s))


def candidate_sigmas(jw_now, d_now: dict, eff_now, jw_new, d_new: dict, eff_new) -> dict:
    """{effect: unmimicable sigma} with the candidate's rows (whitened jw_new (m, p), changes
    d_new {effect: (m,)}) added to the current rows (jw_now (n, p), d_now {effect: (n,)})."""
    jw = np.vstack([np.asarray(jw_now, float), np.asarray(jw_new, float)])
    eff = np.r_[np.asarray(eff_now, float), np.asarray(eff_new, float)]
    return {k: unmimicable_sigma(jw, np.r_[np.asarray(d_now[k], float), np.asarray(d_new[k], float)], eff)
            for k in d_now}


def rank_candidates(scored: list[dict]) -> list[dict]:
    """scored: per (candidate, repeats) {'key', 'gain', 'effort', ...}; per candidate the repeats
    with the best gain per effort (ties: the larger gain, then fewer repeats), ranked by gain per
    effort, then gain. Candidates that add nothing (gain <= 0) are left out."""
    best = {}
    for s in scored:
        if not s["gain"] > 1e-12:
            continue
        s = dict(s, gain_per_effort=s["gain"] / s["effort"])
        cur = best.get(s["key"])
        if cur is None or (s["gain_per_effort"], s["gain"], -s["repeats"]) > (
                cur["gain_per_effort"], cur["gain"], -cur["repeats"]):
            best[s["key"]] = s
    return sorted(best.values(), key=lambda s: (s["gain_per_effort"], s["gain"]), reverse=True)


def candidates_by_gain(doc: dict) -> list[dict]:
    """Every candidate of a design at its best repeats, in the protocol's order (rank_candidates),
    then those that gain nothing, at their most repeats (which bring the effects closest). Each
    a `by_repeats` row of the design's table: {'key', 'repeats', 'gain', 'effort', 'sigma', ...}."""
    ranked = rank_candidates([row for entry in doc["candidates"] for row in entry["by_repeats"]])
    gaining = {r["key"] for r in ranked}
    return ranked + [max(entry["by_repeats"], key=lambda r: r["repeats"]) for entry in doc["candidates"]
                     if entry["by_repeats"] and entry["candidate"] not in gaining]


def weakest_sigma(state: dict, entry: dict, effect: str) -> float:
    """An effect's signature (a sigma entry {lo, hi[, lo_other, hi_other]}) at the low end of its
    range, the weaker sign's where it may take either (of the signs that change something)."""
    inert = state.get("inert", {}).get(effect, ())
    signs = [s for s, side in (("", "range"), ("_other", "other sign"))
             if f"lo{s}" in entry and side not in inert]
    return min(entry[f"lo{s}"] for s in signs) if signs else entry["lo"]


def write_design(doc: dict, out_dir, stem: str = "next", top_in_figure: int = 10) -> dict:
    """A design's files in out_dir: STEM.json, STEM.md (the lab protocol) and, where an effect is
    designed for, STEM.png (the sigma each candidate takes each effect to). Returns their paths."""
    from pathlib import Path

    from warpdem.experiments.base import finite_or_none, write_json_atomic
    from warpdem.fileio import atomic_write_text
    from warpdem.gap.report import plot_next_design

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {"json": out_dir / f"{stem}.json"}
    write_json_atomic(paths["json"], finite_or_none(doc))
    figure = None
    if doc["candidates"] and (doc["state"]["undecided"] or doc["state"].get("unsettled")):
        plot_next_design(doc, out_dir / f"{stem}.png", top=top_in_figure)
        figure = paths["figure"] = out_dir / f"{stem}.png"
    paths["report"] = out_dir / f"{stem}.md"
    atomic_write_text(paths["report"], protocol_markdown(doc, figure=figure.name if figure else None))
    return paths


# ---------------------------------------------------------------- what to simulate

def _read(obs: dict, observable: str, coordinate):
    v = obs.get(observable)
    if isinstance(v, tuple):
        return float(np.interp(coordinate, v[0], v[1], left=np.nan, right=np.nan))
    return np.nan if v is None else float(v)


NOTHING_LEFT = "no candidate in the set is left to offer"


def no_protocol_reason(state: dict, claimed: bool = False) -> str:
    """Why a design (its "state") has no protocol: nothing left in the set to offer, or nothing
    offered adds to an undecided effect (or settles a claim)."""
    if state.get("offered") == 0:
        return NOTHING_LEFT
    return "no candidate adds to an undecided effect" + (", or settles the claim" if claimed else "")


def design_next(setup, diag: dict, candidates: list[Candidate], ranges: dict, heldout=(),
                sampling_replicates: int | None = None, top: int = TOP, log=None,
                other_sign: dict | None = None) -> dict:
    """The next-experiment design for diagnosis `diag` (diagnose()'s dict, with its rows' sigma)
    made with `setup`: which effects are undecided, each candidate simulated at the base re-fit,
    the ranking, and the top `top` as a lab protocol. ranges: {effect: (lo, hi)} strength ranges;
    other_sign: {effect: (lo, hi)} the other sign's range of an effect that may take either
    (opposite_ranges), designed for as well, each sign counted half in a candidate's gain.
    heldout: the diagnosis' held-out patterns (a candidate matching one is not offered: its
    records would be held out). sampling_replicates: in a twin study, the truth runs averaged
    per reading (their sampling noise is part of a record's uncertainty; None for a lab)."""
    from warpdem.gap.diagnose import _matches

    log = log or setup.log or (lambda msg: None)
    sim = setup.simulator
    names = [e.name for e in setup.effects]
    theta = dict(diag["fits"]["base"]["theta"])
    steps = {}
    for p in setup.parameters:
        steps[p.name] = p.step if theta[p.name] + p.step <= p.high else -p.step
    limit = core.detection_limit_sigma(len(names))
    verdict = diag["verdict"]
    claimed = [verdict] if isinstance(verdict, str) and verdict != "none" else []
    # each range from its weaker end ("lo", the one an effect must be found at) to its stronger
    ranges = {n: tuple(sorted(r, key=abs)) for n, r in ranges.items()}
    # the claim's own strengths, for how precisely the records pin it (none without a strength and se)
    own_range = {n: claimed_strength_range(diag, n, next(e.low for e in setup.effects if e.name == n))
                 for n in claimed}
    ranges.update({n: r for n, r in own_range.items() if r is not None})
    # the signs each effect is designed at: "" its range's, "_other" the other sign's (a claim
    # has its estimate's sign)
    other = {n: tuple(sorted(r, key=abs)) for n, r in (other_sign or {}).items() if n in names and n not in claimed}
    signs = {n: ("", "_other") if n in other else ("",) for n in names}
    seeds = tuple(setup.seeds)

    cal_rows = [r for r in diag["rows"] if not r["heldout"]]
    sigma_now = np.array([r["sigma"] for r in cal_rows])
    eff_now = row_efficiency([math.inf if r["dof"] is None else r["dof"] for r in cal_rows])
    have = {(r["experiment"], tuple(sorted(r["condition"].items())), r["observable"]) for r in diag["rows"]}
    offered, refused = [], []
    for c in candidates:
        if any(_matches(c.condition, h) for h in heldout):
            # its records would be held out, and those a held-out pattern keeps are checks of
            # the fit, not data to find an effect with
            refused.append({"candidate": c.key, "why": "matches a held-out pattern"})
            continue
        obs = [o for o in c.observables if (c.experiment, tuple(sorted(c.condition.items())), o) not in have]
        if not obs:
            refused.append({"candidate": c.key, "why": "every observable is already measured there"})
            continue
        offered.append((c, obs))

    # points: the base re-fit, a step per parameter, each effect at its range's ends
    points = [("base", theta, {})]
    points += [(f"step:{p.name}", {**theta, p.name: theta[p.name] + steps[p.name]}, {}) for p in setup.parameters]
    for name in names:
        for sign in signs[name]:
            for end, s in zip(("lo", "hi"), other[name] if sign else ranges[name]):
                points.append((f"{name}:{end}{sign}", theta, {name: float(s)}))
    conds = list(dict.fromkeys((r["experiment"], tuple(sorted(r["condition"].items()))) for r in cal_rows))
    conds += [(c.experiment, tuple(sorted(c.condition.items()))) for c, _ in offered]
    conds = list(dict.fromkeys(conds))
    noise_seeds = tuple(setup.noise_seeds)

    # which conditions are seed-independent (identical base replicates): one seed there
    try:
        if hasattr(sim, "prefetch"):
            sim.prefetch([(exp, dict(cond), theta, {}, s) for exp, cond in conds for s in seeds])
    except ConfigError:
        pass   # the condition that cannot run is named below
    n_cal_conds = len(dict.fromkeys((r["experiment"], tuple(sorted(r["condition"].items()))) for r in cal_rows))
    base_obs = {}
    for i, c in enumerate(conds):
        try:
            base_obs[c] = [sim.simulate(c[0], dict(c[1]), theta, {}, s) for s in seeds]
        except ConfigError as err:
            if i < n_cal_conds:
                raise
            # a candidate the base model cannot run there (a sample that does not fit the tube)
            key = f"{c[0]}[" + ",".join(f"{k}={v}" for k, v in c[1]) + "]"
            refused.append({"candidate": key, "why": f"cannot be simulated: {err}"})
            log(f"gap next: {key} cannot be simulated at the base re-fit ({err}); not offered")
    offered = [(c, obs) for c, obs in offered if (c.experiment, tuple(sorted(c.condition.items()))) in base_obs]
    conds = [c for c in conds if c in base_obs]
    seeds_of = {}
    for c, outs in base_obs.items():
        same = len(outs) > 1 and all(_same_obs(outs[0], o) for o in outs[1:])
        seeds_of[c] = (seeds[0],) if same else seeds
    extra = [(exp, dict(cond), th, st, s) for _, th, st in points[1:] for (exp, cond) in conds
             for s in seeds_of[(exp, cond)]]
    # the candidates' simulation noise from the noise seeds too (the calibration rows' sigma is
    # the diagnosis')
    extra += [(exp, dict(cond), theta, {}, s) for (exp, cond) in conds[n_cal_conds:]
              if len(seeds_of[(exp, cond)]) > 1 for s in noise_seeds]
    todo, eta = sim.time_to_run(extra) if hasattr(sim, "time_to_run") else (None, None)
    log(f"gap next: {len(offered)} candidate conditions ({len(refused)} not offered), simulated with the "
        f"{len(cal_rows)} calibration rows at the base re-fit: {len(points)} points"
        + ("" if todo is None else f", {todo} simulations to run")
        + ("" if not todo or eta is None else f" (about {format_duration(eta)} at this run's pace)"))
    lost_points = set()
    try:
        if hasattr(sim, "prefetch"):
            sim.prefetch(extra)
    except ConfigError:
        pass   # the point that cannot run is named below

    def at(cond, label, th, st):
        """(R, observables...) list of observation dicts at the condition's seeds."""
        try:
            return [sim.simulate(cond[0], dict(cond[1]), th, st, s) for s in seeds_of[cond]]
        except ConfigError as err:
            lost_points.add(label)
            log(f"gap next: {label} cannot be simulated at {cond[0]}{dict(cond[1])} ({err})")
            return None

    def vectors(cond, rows_):
        """{point label: (R, m) values} of rows_ [(observable, coordinate)] at the condition."""
        out = {}
        for label, th, st in points:
            obs = at(cond, label, th, st) if label != "base" else [base_obs[cond][seeds.index(s)]
                                                                  for s in seeds_of[cond]]
            if obs is None:
                continue
            out[label] = np.array([[_read(o, name, coord) for name, coord in rows_] for o in obs])
        return out

    # the current calibration rows at the base re-fit, per condition
    by_cond: dict = {}
    for k, r in enumerate(cal_rows):
        by_cond.setdefault((r["experiment"], tuple(sorted(r["condition"].items()))), []).append(k)
    jw_now = np.zeros((len(cal_rows), len(setup.parameters)))
    d_now = {f"{n}:{end}{sign}": np.zeros(len(cal_rows)) for n in names for sign in signs[n] for end in ("lo", "hi")}
    for cond, idx in by_cond.items():
        rows_ = [(cal_rows[k]["observable"], cal_rows[k]["coordinate"]) for k in idx]
        v = vectors(cond, rows_)
        base = v["base"]
        for j, p in enumerate(setup.parameters):
            if f"step:{p.name}" in v:
                jw_now[idx, j] = _mean_change(v[f"step:{p.name}"], base) / sigma_now[idx]
        for key in d_now:
            if key in v:
                d_now[key][idx] = _mean_change(v[key], base) / sigma_now[idx]
    # effects decided already: the one claimed, and those the records already rule out (signature
    # past the limit at the low end of the range, and not claimed)
    now = {key: unmimicable_sigma(jw_now, d, eff_now) for key, d in d_now.items()}

    # a sign of an effect whose range changes no simulation anywhere (every reading at every seed
    # the base re-fit's, bit for bit: coarser clumps where a shape is at its coarsest already)
    # cannot be found by any condition here; it is named, not designed for
    def changes_something(label, strengths) -> bool:
        for cond in conds:
            outs = at(cond, label, theta, strengths)
            if outs is None or not all(_same_obs(o, base_obs[cond][seeds.index(sd)])
                                       for o, sd in zip(outs, seeds_of[cond])):
                return True
        return False

    inert = {n: [sign for sign in signs[n]
                 if not any(changes_something(f"{n}:{end}{sign}", {n: float(x)})
                            for end, x in zip(("lo", "hi"), other[n] if sign else ranges[n]))]
             for n in names if n not in claimed}
    inert = {n: sides for n, sides in inert.items() if sides}
    live = {n: tuple(sign for sign in signs[n] if sign not in inert.get(n, ())) for n in names}

    def sigma_entry(sig: dict, n: str) -> dict:
        """{lo, hi[, lo_other, hi_other]}: effect n's signatures at its range's ends (and the other sign's)."""
        out = {"lo": sig[f"{n}:lo"], "hi": sig[f"{n}:hi"]}
        if "_other" in signs[n]:
            out.update(lo_other=sig[f"{n}:lo_other"], hi_other=sig[f"{n}:hi_other"])
        return out

    def weakest(entry: dict, n: str) -> float:
        """An effect's signature (a sigma_entry) at the low end of its range, the weaker sign's
        where it has two (of the signs that change something)."""
        return min(entry["lo" + sign] for sign in live[n])

    now_entry = {n: sigma_entry(now, n) for n in names}

    status = {}
    for n in names:
        if n in claimed:
            unsettled = own_range[n] is not None and now[f"{n}:lo"] < SETTLED_SIGMA
            status[n] = "identified, strength unsettled" if unsettled else "identified"
        elif n in [x.split(":")[0] for x in lost_points]:
            status[n] = "cannot be simulated at its range"
        elif not live[n]:
            status[n] = "changes no simulated record at its range"
        elif weakest(now_entry[n], n) >= limit:
            status[n] = "ruled out at its range"
        else:
            status[n] = "undecided"
    undecided = [n for n in names if status[n] == "undecided"]
    unsettled = [n for n in names if status[n] == "identified, strength unsettled"]
    # what a candidate serves: each undecided effect's signature up to the detection limit (at
    # each sign it may take, half each), and a claimed effect's up to where its strength is settled
    targets = {**{f"{n}:lo{sign}": limit for n in undecided for sign in live[n]},
               **{f"{n}:lo": SETTLED_SIGMA for n in unsettled}}
    weights = {f"{n}:lo{sign}": 1.0 / len(live[n]) for n in undecided for sign in live[n]}
    levels = {**{n: limit for n in undecided}, **{n: SETTLED_SIGMA for n in unsettled}}

    scored, table = [], []
    for c, obs in offered:
        cond = (c.experiment, tuple(sorted(c.condition.items())))
        rows_ = [(o, None) for o in obs]
        v = vectors(cond, rows_)
        base = v["base"]
        y = base.mean(axis=0)
        if not np.all(np.isfinite(y)):
            refused.append({"candidate": c.key, "why": "the simulation gives no reading of "
                            + ", ".join(o for o, ok in zip(obs, np.isfinite(y)) if not ok)})
            continue
        # the simulation's noise there: the sd over the base point's seeds (and noise seeds),
        # pooled with the parameter steps' (the same noise, a small step away)
        reps = [base] + [v[f"step:{p.name}"] for p in setup.parameters if f"step:{p.name}" in v]
        all_base = base
        if len(seeds_of[cond]) > 1 and noise_seeds:
            more = [sim.simulate(cond[0], dict(cond[1]), theta, {}, s) for s in noise_seeds]
            all_base = np.vstack([base, [[_read(o, n_, None) for n_, _ in rows_] for o in more]])
            reps = [all_base]
        sd_sim = core.pooled_noise(reps)
        r_sim = max(len(all_base), 1)
        sim_dof = float(max(sum(len(g) - 1 for g in reps), 0)) or math.inf
        var_sim = sd_sim ** 2 / r_sim
        entry = {"candidate": c.key, "experiment": c.experiment, "condition": c.condition, "observables": obs,
                 "base_reading": dict(zip(obs, y.tolist())), "simulation_sd": dict(zip(obs, sd_sim.tolist())),
                 "by_repeats": []}
        for n_rep in c.repeats:
            lab_sd = np.abs(y) * c.cv_percent / 100.0
            var_lab = lab_sd ** 2 / n_rep
            var_scatter = var_sim
            if sampling_replicates:   # a twin study's truth: the mean of its replicate runs
                runs = truth_runs(c.repeat_is_a_run, int(sampling_replicates), n_rep)
                var_truth = sd_sim ** 2 / runs
                if c.repeat_is_a_run:
                    var_lab = var_lab + var_truth   # one run per repeat: the repeats average it
                else:
                    var_scatter = var_scatter + var_truth
            sigma_c = np.sqrt(var_lab + var_scatter)
            if not np.all(sigma_c > 0):
                continue
            dof_c = core.welch_dof([var_lab, var_scatter], [np.full(len(y), n_rep - 1.0 if n_rep > 1 else math.inf),
                                                        np.full(len(y), sim_dof)])
            eff_c = row_efficiency(dof_c)
            jw_c = np.zeros((len(obs), len(setup.parameters)))
            for j, p in enumerate(setup.parameters):
                if f"step:{p.name}" in v:
                    jw_c[:, j] = _mean_change(v[f"step:{p.name}"], base) / sigma_c
            d_c = {key: (_mean_change(v[key], base) / sigma_c if key in v else np.zeros(len(obs))) for key in d_now}
            after = candidate_sigmas(jw_now, d_now, eff_now, jw_c, d_c, eff_c)
            gain = capped_gain({k: now[k] for k in targets}, {k: after[k] for k in targets}, targets, weights)
            told_apart = {}
            for a, b in itertools.combinations(undecided, 2):
                cos = signature_cos(np.vstack([jw_now, jw_c]), np.r_[d_now[f"{a}:lo"], d_c[f"{a}:lo"]],
                                    np.r_[d_now[f"{b}:lo"], d_c[f"{b}:lo"]])
                told_apart[f"{a}|{b}"] = cos
            row = {"key": c.key, "repeats": n_rep, "effort": c.effort(n_rep), "gain": gain,
                   "sigma": {n: sigma_entry(after, n) for n in names},
                   "signature_cos": told_apart, "sigma_of_records": sigma_c.tolist(),
                   "sigma_lab": np.sqrt(var_lab).tolist()}
            entry["by_repeats"].append(row)
            scored.append({**row, "_candidate": c, "_obs": obs})
        table.append(entry)
    ranked = rank_candidates(scored)
    # how far the best candidate in the set takes each target, whatever its cost: an effect no
    # candidate brings near its level needs a condition the set does not hold
    reach = {}
    for n, lvl in levels.items():
        best = max(scored, key=lambda s_: weakest(s_["sigma"][n], n), default=None)
        reach[n] = {"level": lvl, "sigma_now": weakest(now_entry[n], n),
                    "best_sigma": weakest(best["sigma"][n], n) if best else weakest(now_entry[n], n),
                    "best_candidate": best["key"] if best else None, "repeats": best["repeats"] if best else None}
    protocol = []
    for s in ranked[:top]:
        c = s["_candidate"]
        first = next((n for n in sorted(levels, key=lambda n: -weakest(s["sigma"][n], n) / levels[n])), None)
        protocol.append({"rank": len(protocol) + 1, "candidate": s["key"], "experiment": c.experiment,
                         "condition": c.condition, "measure": s["_obs"], "repeats": s["repeats"],
                         "cv_percent": c.cv_percent, "repeat_is_a_run": c.repeat_is_a_run,
                         "lab_effort_h": s["effort"], "gain": s["gain"],
                         "gain_per_hour": s["gain_per_effort"], "note": c.note,
                         "sigma_after": s["sigma"], "signature_cos": s["signature_cos"],
                         "sigma_of_records": dict(zip(s["_obs"], s["sigma_of_records"])),
                         "sigma_lab": dict(zip(s["_obs"], s["sigma_lab"])),
                         "best_served": first,
                         "reaches_limit": [n for n in undecided if weakest(s["sigma"][n], n) >= limit],
                         "settles": [n for n in unsettled if s["sigma"][n]["lo"] >= SETTLED_SIGMA]})
    return {"state": {"theta_base_refit": theta, "verdict": verdict, "detection_limit_sigma": limit,
                      "strength_ranges": {n: list(ranges[n]) for n in names},
                      "strength_ranges_other_sign": {n: list(r) for n, r in other.items()}, "status": status,
                      "inert": {n: ["other sign" if sign else "range" for sign in sides] for n, sides in inert.items()},
                      "undecided": undecided, "unsettled": unsettled, "settled_sigma": SETTLED_SIGMA,
                      "seeds": list(seeds),
                      "sigma_now": now_entry,
                      "calibration_rows": len(cal_rows), "offered": len(offered)},
            "protocol": protocol, "reach": reach, "candidates": table, "not_offered": refused,
            "simulations": {"runs": getattr(sim, "runs", None), "reused": getattr(sim, "reused", None)}}


def _mean_change(values, base) -> np.ndarray:
    """Seed-by-seed change from the base point, averaged (common random numbers); a reading lost
    at a seed counts as no change there."""
    d = np.asarray(values, float) - np.asarray(base, float)
    d = np.where(np.isfinite(d), d, 0.0)
    return d.mean(axis=0)


def _same_obs(a: dict, b: dict) -> bool:
    if set(a) != set(b):
        return False
    for k in a:
        x, y = a[k], b[k]
        if isinstance(x, tuple) or isinstance(y, tuple):
            if not (isinstance(x, tuple) and isinstance(y, tuple)):
                return False
            if not (np.array_equal(x[0], y[0]) and np.array_equal(x[1], y[1], equal_nan=True)):
                return False
        elif not (x == y or (_no_reading(x) and _no_reading(y))):
            return False
    return True


def _no_reading(x) -> bool:
    """None (a reading lost, as a cached simulation stores it) or NaN (as a fresh one gives it)."""
    return x is None or math.isnan(float(x))


def scatter_line(sigma: dict, lab: dict) -> str:
    """A protocol entry's line on what a record's sigma there is made of: the lab's reading
    error at the repeats chosen (where each repeat is a run of its own, with the scatter between
    those runs), the rest the scatter between runs that more lab repeats do not reduce (the
    simulation's seeds, and in a twin study the truth's replicates)."""
    parts = ", ".join(f"{o} {sigma[o]:.3g} (lab {lab[o]:.3g})" for o in sigma)
    line = f"- sigma of a record there: {parts}"
    if all(lab[o] ** 2 < SCATTER_SHARE * sigma[o] ** 2 for o in sigma):
        line += (f"; the scatter between runs is more than {SCATTER_SHARE:.0%} of each record's variance, so "
                 "more lab repeats add little: more simulated seeds (and truth replicates) would")
    return line


def protocol_markdown(doc: dict, figure: str | None = None) -> str:
    """The lab protocol as Markdown: what to measure next, how often, and what it would show;
    `figure`, a file beside it, is shown under the effects' table (plot_next_design's)."""
    st = doc["state"]
    lim = st["detection_limit_sigma"]
    lines = ["# The next experiment", "",
             f"Diagnosis verdict: **{st['verdict']}**. Detection limit {lim:.2f} sigma (the unmimicable "
             "signature an effect needs for the claim test to find it with 90 % power).", "",
             "| effect | strength range | status | unmimicable sigma now (low - high end) |", "|---|---|---|---|"]
    other = st.get("strength_ranges_other_sign", {})
    for n, (lo, hi) in st["strength_ranges"].items():
        s = st["sigma_now"][n]
        lines.append(f"| {n} | {lo:.3g} - {hi:.3g} | {st['status'][n]} | {s['lo']:.2f} - {s['hi']:.2f} |")
        if n in other:
            side = ("changes no simulated record" if "other sign" in st.get("inert", {}).get(n, ())
                    else st["status"][n])
            lines.append(f"| {n} (other sign) | {other[n][0]:.3g} - {other[n][1]:.3g} | {side} | "
                         f"{s['lo_other']:.2f} - {s['hi_other']:.2f} |")
    lines += [""]
    if figure:
        lines += [f"![the sigma each candidate would take each effect to]({figure})", ""]
    for n, sides in st.get("inert", {}).items():
        for side in sides:
            lo, hi = other[n] if side == "other sign" else st["strength_ranges"][n]
            lines += [f"{n} at {lo:.3g} to {hi:.3g} changes no simulated record: every reading at every seed is "
                      "the base re-fit's, at the calibration conditions and at every candidate (the model "
                      "at this scale is the same there), so no condition here can show it.", ""]
    if not doc["protocol"]:
        if not (st["undecided"] or st.get("unsettled")):
            lines += ["No effect is undecided: nothing to design.", ""]
        elif st.get("offered") == 0:
            lines += [f"{NOTHING_LEFT.capitalize()}: each is measured already, held out or cannot be "
                      "simulated (below). A further condition needs a larger set (`--conditions`).", ""]
        else:
            lines += ["No candidate condition adds to an undecided effect's signature.", ""]
    for n in st.get("unsettled", []):
        lines += [f"The claimed {n}'s strength is not settled: its signature at {st['strength_ranges'][n][0]:.3g} "
                  f"(the estimate less two standard errors) is {st['sigma_now'][n]['lo']:.2f} sigma; "
                  f"{st['settled_sigma']:.2f} pins it within +-{STRENGTH_PRECISION:.0%} at 95 %.", ""]
    for p in doc["protocol"]:
        cond = ", ".join(f"{k} = {v}" for k, v in sorted(p["condition"].items()))
        lines += [f"## {p['rank']}. {p['experiment']} at {cond}", "",
                  f"- measure: {', '.join(p['measure'])}, {p['repeats']} repeats (cv {p['cv_percent']:g} % each); "
                  f"lab effort {p['lab_effort_h']:.3g} h",
                  f"- gain {p['gain']:.3g} (signature added towards each target's level, in levels), "
                  f"{p['gain_per_hour']:.3g} per lab hour" + (f"; {p['note']}" if p["note"] else "")]
        for n in st["undecided"] + st.get("unsettled", []):
            a, b = st["sigma_now"][n], p["sigma_after"][n]
            lines.append(f"- {n}: {a['lo']:.2f} -> **{b['lo']:.2f}** sigma at {st['strength_ranges'][n][0]:.3g}, "
                         f"{a['hi']:.2f} -> {b['hi']:.2f} at {st['strength_ranges'][n][1]:.3g}"
                         + (f"; {a['lo_other']:.2f} -> **{b['lo_other']:.2f}** at {other[n][0]:.3g}, "
                            f"{a['hi_other']:.2f} -> {b['hi_other']:.2f} at {other[n][1]:.3g}" if n in other else "")
                         + (" (reaches the limit)" if n in p["reaches_limit"] else "")
                         + (" (settles its strength)" if n in p.get("settles", []) else ""))
        if "sigma_of_records" in p:
            lines.append(scatter_line(p["sigma_of_records"], p["sigma_lab"]))
        close = [k.replace("|", " and ") for k, c in p["signature_cos"].items() if c > core.AMBIGUITY_COS]
        if close:
            lines.append(f"- still hard to tell apart there: {', '.join(close)} (|cos| > {core.AMBIGUITY_COS})")
        lines.append("")
    short = {n: r for n, r in doc.get("reach", {}).items()
             if r["best_sigma"] - r["sigma_now"] < REACH_FRACTION * r["level"]}
    if short:
        lines += ["## Beyond this condition set", "",
                  f"No candidate here, at any repeats, adds {REACH_FRACTION:.0%} of their level to these effects' "
                  "signature (the detection limit; for a claim, the signature that settles its strength): the "
                  "conditions that would show them are not in the set.", ""]
        for n, r in short.items():
            lines.append(f"- {n}: {r['sigma_now']:.2f} sigma now, at most {r['best_sigma']:.2f} "
                         + (f"({r['best_candidate']}, {r['repeats']} repeats)" if r["best_candidate"] else "(no candidate)")
                         + f" against {r['level']:.2f}")
        lines.append("")
    if doc["not_offered"]:
        lines += ["Not offered: " + "; ".join(f"{r['candidate']} ({r['why']})" for r in doc["not_offered"]), ""]
    return "\n".join(lines)
