"""The diagnosis pipeline (spec gap-diagnosis.md): records + a simulator + candidate effects ->
noise, gap map, miscalibration vs structural gap, tension, effect ranking, verdict, and the top
effect added and re-calibrated by simulation, with the gap before/after on calibration and
held-out conditions. The maths is warpdem.gap.core; this module only decides what to simulate.

Every model value the diagnosis compares with a measurement is the mean over the replicate seeds
`setup.seeds` (the same statistic whose noise, sd_sim^2 / R, is in the whitening sigma), and every
difference (sensitivities, signatures, fit steps) is taken seed by seed against the base model at
that seed: common random numbers. With `noise_seeds` the base point is also run at those seeds,
and a model value becomes the R-seed mean plus the base point's offset (all-seed mean minus
R-seed mean), a control variate whose noise is the all-seed mean's and the differences'. A
condition whose replicates at the base model are identical is
deterministic (a single leaf sliding down a plate): it is simulated at the first seed only.
Twin-experiment truths use other seeds (warpdem.gap.validate checks they are disjoint).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from warpdem.errors import ConfigError, check_range
from warpdem.gap import core

#: the re-fitted strength and the screen's (profiled at the base parameters) further apart than
#: this many combined standard errors: the strength trades with theta beyond what the linearised
#: se says (bench: velocity restitution against the stem-steel restitution), reported as such
STRENGTH_DISAGREEMENT_SIGMA = 2.0

#: a polishing step (GapSetup.gn_polish_steps) that lowers chi2 by less than this ends the fit
GN_POLISH_DROP = 0.5

#: GapSetup.settle: what settling an unsettled strength runs (at least; a setup's own larger
#: values stand): a second start and polishing of this many GN steps, the strength profiled at
#: this many points a side, refined this many rounds
SETTLE_STEPS = 6
SETTLE_PROFILE_POINTS = 2
SETTLE_PROFILE_REFINE = 2

#: the strength's profile-likelihood interval (GapSetup.profile_points): the strengths where chi2,
#: theta re-fitted at each, stays within this of its minimum (chi2 with 1 dof at 95 %: for a model
#: linear in (theta, s) it is the re-fit's s +- 1.96 se exactly)
PROFILE_DCHI2 = 3.841458820694124
PROFILE_LEVEL = 0.95

#: a limit of the profile interval interpolated towards a point whose sqrt(chi2 - min) is over
#: this many times sqrt(PROFILE_DCHI2) is refined (GapSetup.profile_refine): so steep a rise past
#: the level is not the quadratic the interpolation is exact for, and the limit, and any lower chi2
#: between the points, may lie anywhere in the bracket (bench: velocity restitution's profile
#: jumped from chi2 9.7 to 38.4 across two se, where the truth itself read 11.7)
PROFILE_REFINE_OVERSHOOT = 1.5

#: a refined point is placed at the interpolated limit, but no nearer either end of its bracket than
#: this fraction of it (a safeguarded regula falsi: a far outer point would otherwise pull every new
#: point to within a sliver of the inner one)
PROFILE_REFINE_SAFEGUARD = 0.25


def profile_interval(points, bounds=(None, None)) -> dict:
    """The likelihood interval of a profile: points [(strength, chi2)] (the fit among them).
    Outward from the lowest chi2, each limit is where sqrt(chi2 - min) reaches
    sqrt(PROFILE_DCHI2), interpolated linearly between the two points that bracket it (exact for a
    quadratic profile). A side that never rises that far is open (None), unless its outermost
    point sits on the strength's bound, which then closes it."""
    pts = sorted((float(s), float(c)) for s, c in points if math.isfinite(c))
    if not pts:
        return {"interval": [None, None], "minimum_strength": None, "minimum_chi2": None}
    m = min(range(len(pts)), key=lambda i: pts[i][1])
    s_min, c_min = pts[m]
    level = math.sqrt(PROFILE_DCHI2)

    brackets = []

    def limit(order, bound):
        prev = (s_min, 0.0)
        for i in order:
            s_i, r_i = pts[i][0], math.sqrt(max(pts[i][1] - c_min, 0.0))
            if r_i >= level:
                (s_a, r_a) = prev
                brackets.append({"inside": s_a, "outside": s_i, "overshoot": r_i / level})
                return s_a + (s_i - s_a) * (level - r_a) / (r_i - r_a)
            prev = (s_i, r_i)
        brackets.append(None)
        if bound is not None and abs(prev[0] - bound) <= 1e-12 * max(abs(bound), 1.0):
            return float(bound)
        return None

    lo = limit(range(m - 1, -1, -1), bounds[0])
    hi = limit(range(m + 1, len(pts)), bounds[1])
    # per side (low, high): the two points the limit is interpolated between and how far past the
    # level the outer one rose (in units of sqrt(PROFILE_DCHI2)); None where the side is open
    return {"interval": [lo, hi], "minimum_strength": s_min, "minimum_chi2": c_min, "brackets": brackets}


def profile_refine_targets(points, bounds=(None, None)) -> list:
    """The strengths a refinement round (GapSetup.profile_refine) simulates next, from a profile's
    points [(strength, chi2)]: for each side of profile_interval whose limit is interpolated
    towards a point that rose over PROFILE_REFINE_OVERSHOOT times past the level, the limit,
    kept PROFILE_REFINE_SAFEGUARD of the bracket from either end. Empty when no limit needs it."""
    iv = profile_interval(points, bounds)
    out = []
    for lim, b in zip(iv["interval"], iv["brackets"]):
        if b is None or lim is None or b["overshoot"] <= PROFILE_REFINE_OVERSHOOT:
            continue
        t = (lim - b["inside"]) / (b["outside"] - b["inside"])
        t = min(max(t, PROFILE_REFINE_SAFEGUARD), 1.0 - PROFILE_REFINE_SAFEGUARD)
        out.append(b["inside"] + t * (b["outside"] - b["inside"]))
    return out


def _simulations(simulator) -> int:
    """Simulations the simulator has run or read back so far."""
    return int(getattr(simulator, "runs", 0) or 0) + int(getattr(simulator, "reused", 0) or 0)


def _unsettled(fit: dict, screened, profile: dict | None = None) -> str | None:
    """Why the fit's strength is not settled, or None: the screen's strength far from it (more
    than STRENGTH_DISAGREEMENT_SIGMA combined se) with no profile that settles it, or its last GN
    step still lowering chi2 by more than GN_POLISH_DROP."""
    hist = [h["chi2"] for h in fit.get("history", []) if h.get("chi2") is not None]
    if len(hist) >= 2 and hist[-2] - hist[-1] > GN_POLISH_DROP:
        return f"its last step lowered chi2 by {hist[-2] - hist[-1]:.3g} (> {GN_POLISH_DROP}): not converged"
    if profile is not None and profile.get("interval") is not None:
        return None   # the profile's interval, simulated, is what the strength is read with
    agree = strength_agreement(fit, screened)
    k = agree["added_strength_disagreement_sigma"]
    if k is not None and k > STRENGTH_DISAGREEMENT_SIGMA:
        return f"the re-fit's and the screen's strengths are {k:.1f} standard errors apart"
    return None


def _strength_meaning(simulator, effect: str, strength) -> dict | None:
    """The added effect's strength in a lab's terms, with the simulator's settings of the effect."""
    from warpdem.effects import strength_meaning
    from warpdem.safeconfig import parse_value

    raw = (getattr(simulator, "effect_settings", None) or {}).get(effect, {})
    settings = {k: parse_value(f"effect_settings.{effect}.{k}", v) for k, v in raw.items()}
    try:
        return strength_meaning(effect, strength, settings)
    except ConfigError:  # a strength outside what the statement allows (reported as it is)
        return None


def _as_base_fit(fit: dict, k_par: int) -> dict:
    """An effect's fit that ended with its strength at 0, as a fit of the base model: the same
    theta, residuals and deviance, the Jacobians without the strength's column."""
    out = {k: v for k, v in fit.items() if k not in ("start", "other_start")}
    out.update(effect=None, strength=None, strength_se=None, strength_correlation=None,
               _jfull=fit["_jfull"][:, :k_par], _jw_held=fit["_jw_held"][:, :k_par],
               history=[{**h, "x": h["x"][:k_par]} for h in fit["history"]])
    return out


def _better_start(first: dict, alt: dict, first_start: str, alt_start: str, log, name: str) -> dict:
    """Of two fits of the same model from two starts, the one with the lower deviance (the claim
    test's statistic), the other's start, deviance, chi2 and strength kept beside it."""
    keep, other = (alt, first) if alt["deviance"] < first["deviance"] else (first, alt)
    keep["start"] = alt_start if keep is alt else first_start
    keep["other_start"] = {"start": first_start if keep is alt else alt_start, "deviance": other["deviance"],
                           "chi2": other["chi2"], "strength": other["strength"],
                           "simulations": other["simulations"]}
    strengths = "" if first.get("strength") is None else \
        f" (strengths {first['strength']:.4g} and {alt['strength']:.4g})"
    log(f"gap: {name}: deviance {first['deviance']:.4g} from the {first_start}, {alt['deviance']:.4g} from the "
        f"{alt_start}{strengths}; kept the {keep['start']}'s")
    return keep


def strength_agreement(fit: dict | None, screened) -> dict:
    """The added effect's strength as the screen read it (linear, at the base parameters) beside
    the re-fit's, and how many combined standard errors apart they are. Far apart (more than
    STRENGTH_DISAGREEMENT_SIGMA), the re-fit's strength moved with theta along a direction the
    linearised se does not cover, and `added_strength_warning` says so."""
    out = {"added_strength_screen": None, "added_strength_screen_se": None,
           "added_strength_disagreement_sigma": None, "added_strength_warning": None}
    if fit is None or screened is None or fit.get("strength") is None:
        return out
    s_fit, se_fit = fit["strength"], fit.get("strength_se")
    s_scr, se_scr = screened.strength_estimate, screened.strength_se
    out["added_strength_screen"], out["added_strength_screen_se"] = s_scr, se_scr
    var = (se_fit or 0.0) ** 2 + (se_scr or 0.0) ** 2
    if s_scr is None or not var > 0:
        return out
    k = abs(s_fit - s_scr) / math.sqrt(var)
    out["added_strength_disagreement_sigma"] = k
    if k > STRENGTH_DISAGREEMENT_SIGMA:
        out["added_strength_warning"] = (
            f"the strength re-fitted with the base parameters ({s_fit:.3g}) and the screen's at the base "
            f"parameters ({s_scr:.3g}) are {k:.1f} standard errors apart: the strength trades with the "
            f"parameters more than its standard error says; read it as uncertain between the two")
    return out


#: the record observables each simulated experiment produces
SIMULATED = {"inclined_plate", "incline_sliding", "cylinder_lift"}
#: an effect's finite-difference strength is cut (up to 3 times) until its signature moves the
#: calibration records by at most ~2x this much (whitened norm): a secant across a larger change
#: misstates a nonlinear response (cohesion at 2e4 J/m^3 moves the bench records by ~140 sigma,
#: most of it the leaf sliding, and its secant predicts a tenth of the change at 2.6e3)
SIGNATURE_CAP = 10.0


@dataclass
class ParameterSpec:
    """A base parameter theta_j: name, config path, finite-difference step, allowed [low, high]."""

    name: str
    path: str | None
    step: float
    low: float
    high: float
    value: float | None = None   # base value; read from the simulator's config when None


@dataclass
class EffectSpec:
    """A candidate effect: name (conf/effect option), typical strength (its finite-difference
    step, one-sided from 0), allowed [low, high] of the strength."""

    name: str
    typical: float
    low: float = 0.0
    high: float | None = None


def ladder_extension(e: EffectSpec) -> list[float]:
    """The strengths simulated beyond the typical one for an effect's response curve: twice
    typical and, where the effect has a side of the other sign, minus typical (each within
    [low, high]; none where that adds nothing)."""
    out = []
    lo = -np.inf if e.low is None else e.low
    hi = np.inf if e.high is None else e.high
    far = float(np.clip(2.0 * e.typical, lo, hi))
    if abs(far) > abs(e.typical) * (1 + 1e-9):
        out.append(far)
    other = float(np.clip(-e.typical, lo, hi))
    if other * e.typical < 0:
        out.append(other)
    return out


@dataclass
class GapSetup:
    simulator: object
    parameters: list
    effects: list
    seeds: tuple = (1, 2)
    gn_steps: int = 3
    log: object = None
    #: the largest change of a parameter (or strength) in one re-calibration step, in units of its
    #: finite-difference step (or signature strength): a Jacobian from noisy simulations is only
    #: trusted that far
    gn_trust_radius: float = 5.0
    #: how many of the screen's top identifiable effects are re-fitted by simulation to decide
    confirm_top: int = 3
    #: more seeds, simulated at the base point only, for the simulation noise sd (the fits' means
    #: stay over `seeds`, common random numbers): three seeds misjudge a heavy-tailed reading's sd
    #: threefold (the bench's landing distance at 0.8 m), and that error is shared by every case
    noise_seeds: tuple = ()
    #: after the verdict, the added effect's re-fit (and the oracle's, in a twin study) goes on
    #: from where it ended by up to this many more steps, until a step lowers chi2 by less than
    #: GN_POLISH_DROP: the verdict compares equal step counts, but the strength, the theta and the
    #: gaps reported are the converged fit's (bench: velocity restitution's 3-step re-fit was
    #: still falling, chi2 17.7 -> 10.8, on its last step). 0: the reported fit is the verdict's
    gn_polish_steps: int = 0
    #: the added effect's strength profiled by simulation: up to this many strengths on each side
    #: of the re-fit (at 2, 4, 8, ... linearised se), theta re-fitted at each with the strength
    #: held (profile_steps GN steps), for a likelihood interval (PROFILE_DCHI2) that follows the valley
    #: along which the strength trades with theta, which the linearised se does not see. 0: none
    profile_points: int = 0
    #: after the verdict, the added effect (and the oracle) is re-fitted a second time, from the
    #: base parameters as given at the screen's strength, for this many GN steps, and the fit
    #: with the lower deviance is reported (bench: velocity restitution re-fitted from the base re-fit
    #: kept e_stem_steel near the base re-fit's 0.33 and ended at chi2 10.8, while the truth
    #: itself, e_stem_steel 0.44, gives 7.3). 0: no second start
    restart_steps: int = 0
    #: GN steps of theta at each profile point (None: gn_steps)
    profile_steps: int | None = None
    #: after the profile's grid, up to this many rounds that place a point at each interval limit
    #: interpolated across a bracket whose outer point rose more than PROFILE_REFINE_OVERSHOOT
    #: times past the level (regula falsi on sqrt(chi2 - min), theta re-fitted at each), so a limit
    #: is simulated, not read off a line across a curved profile; a lower chi2 found on the way is
    #: the profile's new minimum. 0: the grid's points only
    profile_refine: int = 0
    #: after the verdict (and any second start and polish), the added effect's fit, the oracle's
    #: and the base re-fit are read at every seed (seeds + noise_seeds, plain means: no control
    #: variate, whose base-point offset assumes the seeds' noise at a fitted point is the base
    #: point's; bench: correlation 0.74-0.86 at the velocity-restitution fits, so the offset pulled
    #: every case the same way) and re-fitted there by up to this many GN steps, until a step
    #: lowers chi2 by less than GN_POLISH_DROP; the gaps and strength reported are then the
    #: all-seed ones (a strength profile stays the control variate's, run before, unless
    #: profile_all_seeds). Each point costs 1 + len(noise_seeds) / len(seeds) times a fit's. 0: off
    all_seed_steps: int = 0
    #: with all_seed_steps: the strength profile runs after the all-seed re-fit, at all seeds too
    #: (its points then cost what the all-seed re-fit's do), instead of before it with the control
    #: variate
    profile_all_seeds: bool = False
    #: a twin study's truth made by another simulator (e.g. LIGGGHTS,
    #: warpdem.gap.liggghts_truth); None: the diagnosing simulator with the effect switched on
    truth_simulator: object = None
    #: settle the added effect's strength by simulation when it is not settled: the re-fit and
    #: the screen disagree (more than STRENGTH_DISAGREEMENT_SIGMA) or the re-fit's last step
    #: still lowered chi2 by more than GN_POLISH_DROP. Then a second start, polishing to
    #: convergence and the strength profiled (SETTLE_*) run, stage by stage while fewer than
    #: `settle_budget` simulations (None: no limit) have been spent on them; what the budget
    #: leaves undone is reported. `warpdem gap diagnose` settles by default
    settle: bool = False
    settle_budget: int | None = None
    #: the claim test's fits by simulation, each from two starts, the lower deviance kept: every
    #: candidate also from the base parameters as given at the screen's strength (its first start,
    #: the base re-fit, has already moved theta to absorb what it could of the effect: bench,
    #: cohesion 1.5e4 re-fitted from a base fit whose leaf friction had doubled), and the base
    #: also from the theta of each effect the test would claim, its strength dropped (a drop that
    #: the base parameters reach alone from there is the optimiser's, not the effect's: bench,
    #: velocity restitution claimed for a cohesion truth after moving e_stem_steel 0.47 -> 0.53).
    #: Each of those starts is re-linearised (a finite-difference Jacobian at its theta), so the
    #: fits do not go on with one carried across large early steps
    confirm_second_start: bool = True
    #: with noise_seeds: a claim is read again at the noise seeds alone, which no fit chose its
    #: point on (the base fit's and the claimed fit's theta and strength as they stand), and
    #: stands only if the deviance drop there also passes the claim test: a fit several
    #: parameter steps from the base can follow its seeds' runs, whose noise the whitening,
    #: estimated from small steps, does not cover (bench: the weak cases' velocity restitution
    #: claims held there, drops 14 and 27, so they were the records', not the seeds')
    confirm_fresh_seeds: bool = True
    #: twin studies: whether these tests can detect the true effect at its strength, by
    #: simulation: the base parameters re-fitted by this many GN steps to the effect's own
    #: simulated signature (from the truth's parameters, at the replicate seeds), and what they
    #: cannot reach is the signature's unmimicable part. The linear screen projects the signature
    #: on the Jacobian at the base point, which a parameter moved further (or curving) can beat
    #: (LIGGGHTS power study: type C rolling 4.7 sigma by the screen, while the frictions alone
    #: fit its records to the noise). 0: the linear screen's
    detectable_steps: int = 0

    def __post_init__(self):
        if not self.seeds:
            raise ConfigError("gap setup: seeds is empty; need >= 1 seed")
        check_range("gap setup gn_steps", self.gn_steps, 0, 20)
        check_range("gap setup gn_polish_steps", self.gn_polish_steps, 0, 20)
        check_range("gap setup profile_points", self.profile_points, 0, 6)
        check_range("gap setup profile_refine", self.profile_refine, 0, 6)
        if self.profile_refine and not self.profile_points:
            raise ConfigError(f"gap setup profile_refine = {self.profile_refine} needs profile_points >= 1 "
                              "(it refines the profile's grid); profile_points is 0")
        check_range("gap setup restart_steps", self.restart_steps, 0, 20)
        check_range("gap setup all_seed_steps", self.all_seed_steps, 0, 20)
        check_range("gap setup detectable_steps", self.detectable_steps, 0, 20)
        if self.profile_all_seeds and not self.all_seed_steps:
            raise ConfigError("gap setup profile_all_seeds = True needs all_seed_steps >= 1 (the profile "
                              "follows the all-seed re-fit); all_seed_steps is 0")
        if self.all_seed_steps and not self.noise_seeds:
            raise ConfigError(f"gap setup all_seed_steps = {self.all_seed_steps} needs noise_seeds (the seeds "
                              "beyond `seeds` to read the fits at); noise_seeds is empty")
        if self.profile_steps is not None:
            check_range("gap setup profile_steps", self.profile_steps, 0, 20)
        check_range("gap setup gn_trust_radius", self.gn_trust_radius, 0.0, None, low_open=True)
        check_range("gap setup confirm_top", self.confirm_top, 0, 10)
        both = sorted(set(self.seeds) & set(self.noise_seeds))
        if both:
            raise ConfigError(f"gap setup: noise_seeds {list(self.noise_seeds)} repeat seeds {both} of "
                              f"seeds {list(self.seeds)}; they must be other seeds")
        self.log = self.log or (lambda msg: None)


@dataclass
class Objective:
    """What a fit compares with the records: mean(theta, strengths) -> y (n,), a mean over
    `seeds`, against target (n,) with whitening sigma (n,) and the rows' t dof (n,)."""

    name: str
    mean: object
    target: np.ndarray
    sigma: np.ndarray
    dof: np.ndarray
    seeds: tuple


@dataclass
class Row:
    """One number the model must reproduce: a scalar record, or one point of a profile."""

    record: int
    experiment: str
    condition: dict
    observable: str
    value: float
    sigma: float
    coordinate: float | None = None
    heldout: bool = False
    #: degrees of freedom of sigma (inf: known exactly): n_repeats - 1, or what the caller states
    dof: float = math.inf

    @property
    def condition_key(self) -> str:
        return f"{self.experiment}[" + ",".join(f"{k}={v}" for k, v in sorted(self.condition.items())) + "]"

    @property
    def label(self) -> str:
        c = "" if self.coordinate is None else f"@{self.coordinate:g}"
        return f"{self.condition_key}:{self.observable}{c}"


def _matches(cond: dict, pattern: dict) -> bool:
    return all(cond.get(k) == v for k, v in pattern.items())


def build_rows(records, heldout=(), uncertainty_dof=None) -> tuple[list[Row], list[dict]]:
    """Rows to fit (measured records of simulated experiments, with an uncertainty), and notes on
    the records left out of the residuals (ranges, properties, no uncertainty). uncertainty_dof:
    optional, per record, the degrees of freedom of its uncertainty; by default n_repeats - 1
    (the sd behind it was estimated from those repeats), inf where the repeats are not stated."""
    rows, skipped = [], []
    for i, rec in enumerate(records):
        if uncertainty_dof is not None and uncertainty_dof[i] is not None:
            nu = float(uncertainty_dof[i])
        else:
            nu = float(rec.n_repeats - 1) if rec.n_repeats and rec.n_repeats > 1 else math.inf
        if rec.experiment not in SIMULATED:
            continue
        if rec.kind != "measured":
            skipped.append({"record": rec.id or i, "why": f"kind {rec.kind}: a range, checked, not fitted"})
            continue
        value, sd = rec.mean_and_sd()
        if sd is None:
            skipped.append({"record": rec.id or i, "why": "no uncertainty stated"})
            continue
        held = any(_matches(rec.condition, h) for h in heldout)
        if rec.is_profile:
            sds = np.broadcast_to(np.asarray(sd, float), value.shape)
            for c, v, s in zip(rec.coordinate, value, sds):
                rows.append(Row(i, rec.experiment, rec.condition, rec.observable, float(v), float(s), float(c), held,
                                nu))
        else:
            rows.append(Row(i, rec.experiment, rec.condition, rec.observable, float(value), float(sd), None, held, nu))
    bad = [r.label for r in rows if not r.sigma > 0]
    if bad:
        raise ConfigError(f"records with uncertainty 0 cannot be standardised: {bad[:5]}")
    return rows, skipped


class Evaluator:
    """y (n,) for all rows at (theta, strengths, seed): one simulation per distinct condition."""

    def __init__(self, setup: GapSetup, rows: list[Row]):
        self.setup = setup
        self.rows = rows
        self.conditions = list(dict.fromkeys((r.experiment, tuple(sorted(r.condition.items()))) for r in rows))
        #: conditions found seed-independent (identical replicates): simulated at seeds[0] only
        self.deterministic: set = set()

    def _seed(self, condition, seed: int) -> int:
        return self.setup.seeds[0] if condition in self.deterministic else seed

    def prefetch(self, points):
        """Let the simulator run every condition of the (theta, strengths, seed) points at once
        (in parallel where it has workers); __call__ then reads them from its cache."""
        prefetch = getattr(self.setup.simulator, "prefetch", None)
        if prefetch is not None:
            prefetch([(exp, dict(cond), theta, strengths, self._seed((exp, cond), seed))
                      for theta, strengths, seed in points for exp, cond in self.conditions])

    def __call__(self, theta: dict, strengths: dict, seed: int) -> np.ndarray:
        self.prefetch([(theta, strengths, seed)])
        sims = {}
        for exp, cond in self.conditions:
            sims[(exp, cond)] = self.setup.simulator.simulate(exp, dict(cond), theta, strengths,
                                                              self._seed((exp, cond), seed))
        y = np.empty(len(self.rows))
        for k, r in enumerate(self.rows):
            v = sims[(r.experiment, tuple(sorted(r.condition.items())))].get(r.observable)
            if isinstance(v, tuple):   # profile: interpolate at the record's coordinate
                v = float(np.interp(r.coordinate, v[0], v[1], left=np.nan, right=np.nan))
            y[k] = np.nan if v is None else float(v)
        return y


def provenance_check(records, setup: GapSetup) -> list[dict]:
    """Parameters the base model uses that differ from their own measurement in the records."""
    sim = setup.simulator
    out = []
    for i, rec in enumerate(records):
        path = None
        if rec.experiment == "density" and rec.observable == "particle_density":
            path = f"material.{rec.condition.get('material')}.density"
        elif rec.experiment == "compression" and rec.observable in ("shear_modulus", "poisson_ratio"):
            path = f"material.{rec.condition.get('material')}.{rec.observable}"
        if path is None or rec.kind != "measured" or rec.is_profile:
            continue
        used = sim.used_value(path)
        if used is None:
            continue
        used = float(used)
        measured, sd = rec.mean_and_sd()
        rel = (used - measured) / measured
        if abs(rel) > 1e-4:
            out.append({"record": rec.id or i, "path": path, "used": used, "measured": float(measured),
                        "relative_difference": rel,
                        "difference_in_sd": None if not sd else (used - measured) / sd,
                        "note": "candidate cause: the simulation does not use its own measured value"})
    return out


def confirm_verdict(base_fit: dict, effect_fits: dict, ranking, n_cal: int, m: int) -> dict:
    """The verdict on re-fits by simulation: for each effect fitted, the drop of the normal-score
    deviance from the base fit (both by simulation, on the calibration rows) is a likelihood-
    ratio statistic with one degree of freedom; claimed at STRUCTURAL_ALPHA / m (m: the screen's
    identifiable candidates, Bonferroni) with a positive BIC score, the largest drop first;
    'ambiguous' when the runner-up also passes, scores within AMBIGUITY_DBIC and the screen found
    their signatures indistinguishable."""
    from scipy import stats

    alpha = core.STRUCTURAL_ALPHA / max(m, 1)
    tests = {}
    for name, fit in effect_fits.items():
        drop = base_fit["deviance"] - fit["deviance"]
        tests[name] = {"deviance_drop": drop, "p_value": float(stats.chi2.sf(max(drop, 0.0), 1)),
                       "score": drop - math.log(max(n_cal, 2)), "strength": fit["strength"],
                       "strength_se": fit.get("strength_se"), "gap": fit["gap"]}
    good = sorted((n for n, t in tests.items() if t["p_value"] < alpha and t["score"] > 0),
                  key=lambda n: tests[n]["deviance_drop"], reverse=True)
    if not good:
        return {"verdict": "none", "candidates": [], "tests": tests,
                "why": (f"no re-fit by simulation lowers the deviance significantly (p < {alpha:.3g}): "
                        + ", ".join(f"{n} {t['deviance_drop']:.3g} (p = {t['p_value']:.3g})" for n, t in tests.items())
                        if tests else "no identifiable candidate to re-fit")}
    top = good[0]
    ev_top = next((e for e in ranking if e.effect == top), None)
    close = [n for n in good[1:] if tests[top]["score"] - tests[n]["score"] < core.AMBIGUITY_DBIC
             and ev_top is not None and any(d["effect"] == n for d in ev_top.indistinguishable_from)]
    if close:
        return {"verdict": "ambiguous", "candidates": [top] + close, "tests": tests,
                "why": "re-fits by simulation equally good and signatures indistinguishable"}
    t = tests[top]
    return {"verdict": top, "candidates": [top], "tests": tests,
            "why": f"re-fitted by simulation it lowers the deviance by {t['deviance_drop']:.3g} "
                   f"(p = {t['p_value']:.3g} < {alpha:.3g}), gap {base_fit['gap']:.3g} -> {t['gap']:.3g}"}


def check_conditions(records, simulator, heldout=(), uncertainty_dof=None) -> None:
    """ConfigError unless the simulator can set every condition of the records the diagnosis
    simulates (checked against the experiment's condition schema before the first simulation)."""
    check = getattr(simulator, "check_condition", None)
    if check is None:
        return
    rows, _ = build_rows(records, heldout, uncertainty_dof)
    for experiment, items in dict.fromkeys((r.experiment, tuple(sorted(r.condition.items()))) for r in rows):
        check(experiment, dict(items))


def diagnose(records, setup: GapSetup, heldout=(), add_effect: str | None = "auto",
             oracle_effect: str | None = None, oracle_strength: float | None = None,
             uncertainty_dof=None, oracle_theta: dict | None = None) -> dict:
    """The whole diagnosis. heldout: condition patterns (dicts) whose records are not used to fit.
    add_effect: 'auto' (the verdict's effect, or the top candidate when ambiguous), an effect name,
    or None. oracle_effect: also re-calibrate with this effect (twin studies: the true one);
    oracle_strength: its true strength, to report how far it moves the records beyond what the
    base parameters can mimic (whether these tests can detect it at all), and chi2 at the truth
    (oracle_theta: the true parameters that differ from the base's; by default none do). uncertainty_dof: per
    record, the degrees of freedom of its uncertainty (build_rows; default from n_repeats).
    Returns the diagnosis dict (diagnosis.json) with numpy arrays under 'arrays' for the report."""
    log = setup.log
    rows, skipped = build_rows(records, heldout, uncertainty_dof)
    if not rows:
        raise ConfigError("no measured records of simulated experiments with an uncertainty to diagnose")
    cal = np.array([not r.heldout for r in rows])
    if not cal.any():
        raise ConfigError("every record is held out; nothing left to calibrate on")
    check_conditions(records, setup.simulator, heldout, uncertainty_dof)
    ev = Evaluator(setup, rows)
    theta0 = {}
    for p in setup.parameters:
        v = p.value if p.value is not None else setup.simulator.used_value(p.path)
        if v is None:
            raise ConfigError(f"parameter {p.name}: no base value (path {p.path!r} not in the config)")
        theta0[p.name] = float(v)
    seed0 = setup.seeds[0]
    provenance = provenance_check(records, setup)
    y_real = np.array([r.value for r in rows])

    log(f"gap: {len(rows)} rows ({int(cal.sum())} calibration, {int((~cal).sum())} held out) at "
        f"{len(ev.conditions)} conditions; replicates at seeds {list(setup.seeds)}")
    # every point before the fits is known now: replicates, one step per parameter, one typical
    # strength per effect (all independent, so a simulator with workers runs them at once); the
    # replicates first, as they tell which conditions need only one seed
    steps = {p.name: (p.step if theta0[p.name] + p.step <= p.high else -p.step) for p in setup.parameters}
    jac_points = [({**theta0, p.name: theta0[p.name] + steps[p.name]}, {}) for p in setup.parameters]
    effect_points = [(theta0, {e.name: e.typical}) for e in setup.effects]
    ev.prefetch([(theta0, {}, s) for s in setup.seeds])
    reps = np.array([ev(theta0, {}, s) for s in setup.seeds])
    if len(setup.seeds) > 1:
        for c in ev.conditions:
            idx = [k for k, r in enumerate(rows) if (r.experiment, tuple(sorted(r.condition.items()))) == c]
            block = reps[:, idx]
            if np.array_equal(block, np.broadcast_to(block[0], block.shape), equal_nan=True):
                ev.deterministic.add(c)
        if ev.deterministic:
            log(f"gap: seed-independent conditions (identical replicates), simulated at seed {seed0} only: "
                f"{sorted(f'{e}{dict(c)}' for e, c in ev.deterministic)}")
    ev.prefetch([(th, st, s) for th, st in jac_points + effect_points for s in setup.seeds]
                + [(theta0, {}, s) for s in setup.noise_seeds])
    finite = np.all(np.isfinite(reps), axis=0)
    if not finite.all():
        lost = [rows[k].label for k in np.flatnonzero(~finite)]
        log(f"gap: dropping rows the simulation cannot produce: {lost}")
        skipped += [{"record": lab, "why": "simulation gave no value"} for lab in lost]
        keep = np.flatnonzero(finite)
        rows = [rows[k] for k in keep]
        reps, y_real, cal = reps[:, keep], y_real[keep], cal[keep]
        ev.rows = rows
    y0, _ = core.replicate_noise(reps)

    def vec(theta, strengths, rep: int = 0):
        """y at replicate seed setup.seeds[rep]; a lost reading counts as no change from the
        base model at that seed."""
        y = ev(theta, strengths, setup.seeds[rep])
        return np.where(np.isfinite(y), y, reps[rep])

    def lost_rows(theta, strengths) -> list[str]:
        """Calibration rows a simulation at (theta, strengths) cannot give at some seed (the leaf
        does not slide under strong cohesion): mean_vec counts them as unchanged."""
        ys = np.array([ev(theta, strengths, s) for s in setup.seeds])
        return [rows[k].label for k in np.flatnonzero(cal & ~np.all(np.isfinite(ys), axis=0))]

    def mean_vec(theta, strengths):
        """y averaged over the replicate seeds: the statistic compared with the measurements."""
        ev.prefetch([(theta, strengths, s) for s in setup.seeds])
        return np.mean([vec(theta, strengths, k) for k in range(len(setup.seeds))], axis=0)

    # --- sensitivities by simulation: seed-by-seed differences (common random numbers), averaged
    jac = np.zeros((len(rows), len(setup.parameters)))
    spread = [reps]
    for j, (p, (th, _)) in enumerate(zip(setup.parameters, jac_points)):
        at_seeds = np.array([vec(th, {}, k) for k in range(len(setup.seeds))])
        spread.append(at_seeds)
        jac[:, j] = (at_seeds.mean(axis=0) - y0) / steps[p.name]
    # simulation noise pooled over the base point and its finite-difference neighbours (each a
    # small step away, so the same noise). Its degrees of freedom are counted as R - 1 all the
    # same: the neighbours run at the same seeds (common random numbers), so their deviations
    # largely repeat the base point's (the bench's seeds 1-3 give s1 at 0.8 m a sd of 0.004 against
    # 0.012 over 15 other seeds); the rows' t models carry that uncertainty.
    # With noise_seeds the sd is the base point's over every seed instead, R + R_noise - 1 dof
    n_rep = len(setup.seeds)
    s_real2 = np.array([r.sigma for r in rows]) ** 2
    if setup.noise_seeds:
        # control variate: a model value is its R-seed mean, corrected by the base point's offset
        # (its mean over every seed minus its R-seed mean). Differences from the base at the
        # same seed are precise (bench: 0.0006 sd of a VR change at 0.5 m against 0.0095 for a
        # run), so the prediction's noise is the all-seed mean's plus the differences', not the
        # R-seed mean's: y(theta, s) = mean_R(theta, s) - mean_R(base) + mean_all(base)
        noise_reps = np.vstack([reps, [ev(theta0, {}, s) for s in setup.noise_seeds]])
        counts = np.sum(np.isfinite(noise_reps), axis=0)
        y0_all = np.nanmean(noise_reps, axis=0)
        ss = np.nansum((noise_reps - y0_all) ** 2, axis=0)
        sd_sim = np.sqrt(ss / np.maximum(counts - 1, 1))
        noise_dof = np.maximum(counts - 1, 0).astype(float)
        # the differences' own noise, seed to seed, at the finite-difference and typical-strength
        # points (pooled; a point further away decorrelates more, the re-fits' steps stay close)
        deltas = [np.array([vec(th, {}, k) for k in range(n_rep)]) - reps for th, _ in jac_points]
        deltas += [np.array([vec(theta0, st, k) for k in range(n_rep)]) - reps for _, st in effect_points]
        var_delta = np.mean([d.var(axis=0, ddof=1) for d in deltas], axis=0) if n_rep > 1 else np.zeros(len(rows))
        delta_dof = float(len(deltas) * (n_rep - 1))
        # the prediction's variance in parts, each with its degrees of freedom (Welch below)
        parts = [(sd_sim ** 2 / np.maximum(counts, 1), noise_dof),
                 (var_delta / n_rep, np.full(len(rows), delta_dof))]
        offset = np.where(np.isfinite(y0_all), y0_all - y0, 0.0)
    else:
        sd_sim = core.pooled_noise(spread)
        noise_dof = np.full(len(rows), float(n_rep - 1))
        var_delta = np.zeros(len(rows))
        parts = [(sd_sim ** 2 / n_rep, noise_dof)]
        offset = np.zeros(len(rows))
    var_pred = sum(v for v, _ in parts)
    dof = core.welch_dof([s_real2] + [v for v, _ in parts],
                         [np.array([r.dof for r in rows])] + [np.where(d > 0, d, np.inf) for _, d in parts])
    sigma = np.sqrt(s_real2 + var_pred)
    # every comparison with the records is of an R-seed mean against the records less the offset
    y_target = y_real - offset
    z0 = (y0 - y_target) / sigma
    obj_fit = Objective("control variate" if setup.noise_seeds else "replicate seeds", mean_vec, y_target,
                        sigma, dof, tuple(setup.seeds))
    objectives = {obj_fit.name: obj_fit}
    if setup.noise_seeds:
        seeds_all = tuple(setup.seeds) + tuple(setup.noise_seeds)

        def all_seed_mean(theta, strengths):
            """y averaged over every seed, no control variate; a lost reading counts as the base
            model's at that seed (as in vec)."""
            ev.prefetch([(theta, strengths, s) for s in seeds_all])
            ys = np.array([ev(theta, strengths, s) for s in seeds_all])
            ys = np.where(np.isfinite(ys), ys, noise_reps)
            ok = np.isfinite(ys)
            n_ok = ok.sum(axis=0)
            m = np.where(ok, ys, 0.0).sum(axis=0) / np.maximum(n_ok, 1)
            return np.where(n_ok > 0, m, y0_all)

        # the all-seed mean's own noise is sd^2 / (R + R_noise): the base point's sd, as the
        # control variate's first part, without the differences' part
        var_all = sd_sim ** 2 / np.maximum(counts, 1)
        dof_all = core.welch_dof([s_real2, var_all], [np.array([r.dof for r in rows]),
                                                      np.where(noise_dof > 0, noise_dof, np.inf)])
        objectives["all seeds"] = Objective("all seeds", all_seed_mean, y_real, np.sqrt(s_real2 + var_all),
                                            dof_all, seeds_all)
    gsig = np.zeros((len(rows), len(setup.effects)))
    fd_strength = {}
    ladder = {}            # effect -> {strength: replicate-mean record change (n,)}: its response curve
    for k, e in enumerate(setup.effects):
        s_fd = e.typical
        ladder[e.name] = {s_fd: mean_vec(theta0, {e.name: s_fd}) - y0}
        col = ladder[e.name][s_fd] / s_fd
        for _ in range(3):
            moved = float(np.linalg.norm(col[cal] / sigma[cal])) * abs(s_fd)
            if moved <= 2.0 * SIGNATURE_CAP:
                break
            s_fd = float(f"{s_fd * SIGNATURE_CAP / moved:.2g}")
            log(f"gap: {e.name} at {e.typical:g} moves the records by {moved:.3g} sigma; "
                f"its signature again at strength {s_fd:g}")
            ladder[e.name][s_fd] = mean_vec(theta0, {e.name: s_fd}) - y0
            col = ladder[e.name][s_fd] / s_fd
        fd_strength[e.name] = s_fd
        gsig[:, k] = col
    # the response beyond typical (and below zero where the effect has a negative side): a
    # strength is estimated on the simulated curve, not on a derivative at zero (cohesion and
    # clump resolution are far from linear over their range); a strength the simulator cannot
    # run (polydispersity too wide for the plate spacing) is left off the ladder
    extra = []
    for e in setup.effects:
        for s_x in ladder_extension(e):
            extra.append((e, s_x))
    try:
        ev.prefetch([(theta0, {e.name: s_x}, s) for e, s_x in extra for s in setup.seeds])
    except ConfigError:
        pass   # the failing point is named below, the others are cached
    for e, s_x in extra:
        try:
            ladder[e.name][s_x] = mean_vec(theta0, {e.name: s_x}) - y0
        except ConfigError as err:
            log(f"gap: {e.name} at strength {s_x:g} cannot be simulated, left off its ladder: {err}")
    # a strength where a reading is lost is a censored point, not one of no change: off the
    # ladder (found on the bench: at 4e4 J/m^3 the leaf does not slide, and the curve through
    # "no change" there turned cohesion's response over and let it mimic velocity restitution)
    # and nothing is estimated past the last strength with every reading on that side: the
    # curve is unknown beyond it (a linear continuation to the censored strength is a guess)
    strength_bounds = {}
    for e in setup.effects:
        lo_e, hi_e = e.low, e.high
        for s_k in sorted(ladder[e.name]):
            lost = lost_rows(theta0, {e.name: s_k})
            if lost and len(ladder[e.name]) > 1:
                log(f"gap: {e.name} at strength {s_k:g} loses {lost}; left off its response ladder")
                del ladder[e.name][s_k]
                good = [k for k in ladder[e.name] if (k > 0) == (s_k > 0)]
                edge = (max(good) if s_k > 0 else min(good)) if good else 0.0
                if s_k > 0:
                    hi_e = edge if hi_e is None else min(hi_e, edge)
                else:
                    lo_e = edge if lo_e is None else max(lo_e, edge)
        strength_bounds[e.name] = (lo_e, hi_e)
    scales = np.array([p.step for p in setup.parameters])
    jw = jac * scales / sigma[:, None]          # per finite-difference step of each parameter
    gw = gsig / sigma[:, None]                  # per unit strength
    names = [e.name for e in setup.effects]
    typical = [e.typical for e in setup.effects]
    decomp = core.decompose(z0[cal], jw[cal])
    groups = [r.experiment for r in rows]
    tens = core.tension(z0[cal], jw[cal], np.asarray(groups)[cal])
    labels = [r.condition_key for r in rows]
    def ladder_arrays(name):
        """(strengths (L,), record changes (n, L)) of an effect's ladder, in strength order."""
        knots = sorted(ladder[name])
        return np.array(knots), np.column_stack([ladder[name][s_k] for s_k in knots])

    ladders = []
    for e in setup.effects:
        knots, changes = ladder_arrays(e.name)
        ladders.append((knots, changes / sigma[:, None]))
    ranking = core.effect_evidence(z0[cal], jw[cal], gw[cal], names, typical,
                                   bounds=[strength_bounds[e.name] for e in setup.effects],
                                   separation_rows=(jw, gw, labels, cal),
                                   ladders=[(s, d[cal]) for s, d in ladders], dof=dof[cal])
    verdict = core.verdict(decomp, ranking)
    basis_cal = core.column_space(jw[cal])
    ladder_summary = {name: [{"strength": float(s_k), "sigma": float(np.linalg.norm(d[cal, k])),
                              "unmimicable_sigma": float(np.linalg.norm(core.orthogonal_part(d[cal, k], basis_cal)))}
                             for k, s_k in enumerate(s_l)] for name, (s_l, d) in zip(names, ladders)}
    log(f"gap: before {decomp.gap:.3g}, structural {decomp.structural_gap:.3g} (p = {decomp.structural_p:.3g}); "
        f"verdict {verdict['verdict']}")

    def heldout_structural_gap(z, jw_all, obj=obj_fit):
        """The held-out rows' structural gap at residuals z: a held-out prediction carries the
        fitted parameters' own uncertainty (jw_all: the whitened Jacobian over every row), as a
        right model re-fitted on noisy data still misses an unseen condition by that much (bench
        null cases: e_stem_stem re-fitted 0.32 -> 0.23 moved the 0.5 m stem plate by ~1 sigma)."""
        if not (~cal).any():
            return None
        var_fit = core.prediction_variance(jw_all[cal], jw_all[~cal])
        return core.structural_excess(z[~cal] / np.sqrt(1.0 + var_fit), obj.dof[~cal])

    def jacobian_at(theta: dict) -> np.ndarray:
        """d y / d theta (n, k) by finite differences at theta, seed by seed against theta at the
        same seed (common random numbers), one parameter step each, as the one at theta0."""
        st = {p.name: (p.step if theta[p.name] + p.step <= p.high else -p.step) for p in setup.parameters}
        pts = [theta] + [{**theta, p.name: theta[p.name] + st[p.name]} for p in setup.parameters]
        ev.prefetch([(th, {}, sd) for th in pts for sd in setup.seeds])
        y_at = mean_vec(theta, {})
        return np.column_stack([(mean_vec(th, {}) - y_at) / st[p.name] for p, th in zip(setup.parameters, pts[1:])])

    def recalibrate(effect: str | None, start: dict | None = None, polish: dict | None = None,
                    steps: int | None = None, obj: Objective = obj_fit, theta_jac: np.ndarray | None = None):
        """GN over theta (and the effect's strength) on the calibration rows, by simulation;
        from theta0, or from the theta of `start` (a fit's result); or, with `polish` (this
        effect's fit), on from where that fit ended, with its last Jacobian, until converged.
        steps: GN steps (default gn_steps; gn_polish_steps with `polish`). obj: what the fit
        compares with the records (the all-seed polish passes objectives["all seeds"]).
        theta_jac: the theta columns of the starting Jacobian (default: theta0's)."""
        espec = next((e for e in setup.effects if e.name == effect), None)
        k_par = len(setup.parameters)
        x_scale = np.r_[scales, [fd_strength[effect]] if espec else []]
        lo = np.r_[[p.low for p in setup.parameters], [espec.low] if espec else []]
        hi = np.r_[[p.high for p in setup.parameters],
                   [espec.high if espec and espec.high is not None else np.inf] if espec else []]
        # start where the profile puts the strength, with the response's slope there
        s0 = 0.0
        if espec:
            s0 = float(np.clip(next(e.strength_estimate for e in ranking if e.effect == effect), lo[-1], hi[-1]))
        th_start = (polish or start or {}).get("theta") or theta0
        if polish is not None and espec:
            s0 = float(polish["strength"])
        x0 = np.r_[[th_start[p.name] for p in setup.parameters], [s0] if espec else []]
        j_theta = jac if theta_jac is None else theta_jac
        jfull = j_theta
        if polish is not None:
            jfull = polish["_jfull"]
        elif espec:
            slope = core.response_slope(*ladder_arrays(effect), s0)
            jfull = np.column_stack([j_theta, slope])
        seen = {}

        def simulate_scaled(u):
            # the replicate mean, as gap_before: the fit does not chase one seed's noise
            x = u * x_scale
            th = {p.name: float(x[j]) for j, p in enumerate(setup.parameters)}
            st = {effect: float(x[k_par])} if espec else {}
            y = obj.mean(th, st)
            seen[tuple(np.round(u, 12))] = y
            return y[cal]

        if espec and polish is None:
            # the profile may put the strength where the simulator cannot go (bench: polydispersity
            # whose widest stems no longer fit the plate spacing): start nearer zero
            x0 = core.runnable_start(simulate_scaled, x0 / x_scale, k_par, log=log) * x_scale
            if x0[-1] != s0:
                jfull = np.column_stack([j_theta, core.response_slope(*ladder_arrays(effect), x0[-1])])
        if steps is None:
            steps = setup.gn_polish_steps if polish is not None else setup.gn_steps
        res = core.gauss_newton(simulate_scaled, x0 / x_scale, jfull[cal] * x_scale, obj.target[cal], obj.sigma[cal],
                                bounds=(lo / x_scale, hi / x_scale), steps=steps,
                                trust_radius=setup.gn_trust_radius, log=log,
                                min_drop=GN_POLISH_DROP if polish is not None else 0.0)
        # the Jacobian as the simulated steps left it (Broyden), for a polish to go on with (the
        # held-out variance below keeps the finite-difference one, as before polishing existed)
        j_after = np.array(jfull, float, copy=True)
        j_after[cal] = res["jac_whitened"] * obj.sigma[cal][:, None] / x_scale[None, :]
        y_mean = seen[tuple(np.round(res["x"], 12))]
        x = res["x"] * x_scale
        theta = {p.name: float(x[j]) for j, p in enumerate(setup.parameters)}
        z = (y_mean - obj.target) / obj.sigma
        jw_held = jfull * x_scale / obj.sigma[:, None]
        held = heldout_structural_gap(z, jw_held, obj)
        # the strength's standard error from the fit's last Jacobian (linearised; the simulated
        # response is noisy and curved, so read it as a scale, not an exact interval)
        se = float(np.sqrt(max(res["covariance"][k_par, k_par], 0.0)) * x_scale[k_par]) if espec else None
        # and how it trades with each base parameter (a strength the data cannot tell from a
        # parameter correlates with it near +-1)
        corr = None
        if espec:
            cov = res["covariance"]
            d = np.sqrt(np.clip(np.diag(cov), 0.0, None))
            corr = {p.name: float(cov[k_par, j] / (d[k_par] * d[j])) if d[k_par] > 0 and d[j] > 0 else None
                    for j, p in enumerate(setup.parameters)}
        history = [{**h, "x": (np.asarray(h["x"]) * x_scale).tolist()} for h in res["history"]]
        n_sims = res["simulations"]
        if polish is not None:
            same = polish.get("objective", obj_fit.name) == obj.name
            if not same:
                history = [{**h, "objective": obj.name} for h in history]
            history = polish["history"] + history[1 if same else 0:]
            n_sims += polish["simulations"]
        fit = {"effect": effect, "theta": theta, "strength": float(x[k_par]) if espec else None,
                "strength_se": se, "strength_correlation": corr, "_jfull": j_after, "_jw_held": jw_held,
                "polish_steps": (len(res["history"]) - 1) if polish is not None else 0,
                "gap": core.rms(z[cal]), "chi2": float(res["chi2"]),
                "deviance": float(np.sum(core.score_deviance(z[cal], obj.dof[cal]))),
                "gap_heldout": core.rms(z[~cal]) if (~cal).any() else None,
                "structural_gap_heldout": held,
                "simulations": n_sims, "history": history, "z": z, "objective": obj.name}
        if polish is not None:
            for key in ("start", "other_start", "refit", "before_all_seeds"):
                if key in polish:
                    fit[key] = polish[key]
            if polish.get("objective", obj_fit.name) != obj.name:
                # the fit as it stood under the other objective, kept beside (its chi2 is on that scale)
                fit["before_all_seeds"] = {"objective": polish.get("objective", obj_fit.name),
                                           "strength": polish["strength"], "chi2": polish["chi2"],
                                           "theta": polish["theta"], "gap": polish["gap"],
                                           "gap_heldout": polish["gap_heldout"],
                                           "structural_gap_heldout": polish["structural_gap_heldout"]}
        return fit

    def signature_mimicked(theta: dict, effect: str, strength: float) -> dict:
        """The base parameters re-fitted by simulation (setup.detectable_steps GN steps, from
        theta) to the records the model gives at theta with `effect` at `strength`, at the same
        seeds (common random numbers): the fit's residuals z are what the parameters cannot mimic."""
        target = obj_fit.mean(theta, {effect: strength})
        obj_sig = Objective(f"{effect} at {strength:g}", obj_fit.mean, target, obj_fit.sigma, obj_fit.dof,
                            obj_fit.seeds)
        log(f"gap: the base parameters re-fitted to {effect}'s own signature at {strength:g} (whether the tests "
            f"can detect it, by simulation; {setup.detectable_steps} steps)")
        return recalibrate(None, start={"theta": theta}, obj=obj_sig, steps=setup.detectable_steps)

    def profile_point(fit: dict, s_held: float) -> dict:
        """theta re-fitted by simulation on the calibration rows with the fit's effect held at
        s_held: from the fit's theta, with its Jacobian's theta columns, profile_steps steps
        (gn_steps when None)."""
        effect, k_par = fit["effect"], len(setup.parameters)
        obj = objectives[fit["objective"]]
        lo = np.array([p.low for p in setup.parameters]) / scales
        hi = np.array([p.high for p in setup.parameters]) / scales

        def simulate_scaled(u):
            x = u * scales
            return obj.mean({p.name: float(x[j]) for j, p in enumerate(setup.parameters)},
                            {effect: float(s_held)})[cal]

        u0 = np.array([fit["theta"][p.name] for p in setup.parameters]) / scales
        res = core.gauss_newton(simulate_scaled, u0, fit["_jfull"][cal, :k_par] * scales, obj.target[cal],
                                obj.sigma[cal], bounds=(lo, hi),
                                steps=setup.gn_steps if setup.profile_steps is None else setup.profile_steps,
                                trust_radius=setup.gn_trust_radius, log=log)
        x = res["x"] * scales
        return {"strength": float(s_held), "chi2": float(res["chi2"]),
                "theta": {p.name: float(x[j]) for j, p in enumerate(setup.parameters)},
                "simulations": res["simulations"]}

    def fit_at_point(fit: dict, theta: dict, strength: float) -> dict:
        """`fit` moved to (theta, strength), a point already simulated (a profile's): its
        residuals, gaps and held-out structural gap there (the prediction variance from the
        Jacobian the fit's own held-out gap used); the strength's se and correlations stay the fit's (linearised there)."""
        effect = fit["effect"]
        obj = objectives[fit["objective"]]
        y = obj.mean(theta, {effect: float(strength)})
        z = (y - obj.target) / obj.sigma
        held = heldout_structural_gap(z, fit["_jw_held"], obj)
        moved = {k: v for k, v in fit.items() if k not in ("z",)}
        moved.update({"theta": dict(theta), "strength": float(strength), "z": z,
                      "gap": core.rms(z[cal]), "chi2": float(np.sum(z[cal] ** 2)),
                      "deviance": float(np.sum(core.score_deviance(z[cal], obj.dof[cal]))),
                      "gap_heldout": core.rms(z[~cal]) if (~cal).any() else None,
                      "structural_gap_heldout": held, "start": "strength profile",
                      "refit": {"strength": fit["strength"], "chi2": fit["chi2"], "theta": fit["theta"],
                                "start": fit.get("start")}})
        return moved

    def strength_profile(fit: dict) -> dict:
        """The fit's strength profiled (GapSetup.profile_points): held at s +- 2, 4, 8, ... se
        on each side (within the effect's bounds) until chi2 has risen PROFILE_DCHI2 above the
        lowest seen, theta re-fitted at each; the likelihood interval from those points."""
        espec = next(e for e in setup.effects if e.name == fit["effect"])
        s_hat, se = fit["strength"], fit["strength_se"]
        lo_s = -np.inf if espec.low is None else espec.low
        hi_s = np.inf if espec.high is None else espec.high
        if not se or not math.isfinite(se):
            se = abs(fd_strength[espec.name])
        points = [{"strength": s_hat, "chi2": fit["chi2"], "theta": fit["theta"], "simulations": 0, "fit": True}]
        for side in (-1.0, 1.0):
            for k in range(setup.profile_points):
                s_k = float(np.clip(s_hat + side * 2.0 ** (k + 1) * se, lo_s, hi_s))
                if any(abs(s_k - p["strength"]) <= 1e-12 * max(abs(s_k), 1e-30) for p in points):
                    break    # at the bound already
                log(f"gap: profiling {espec.name}: strength held at {s_k:.4g}, theta re-fitted")
                try:
                    points.append(profile_point(fit, s_k))
                except ConfigError as err:
                    log(f"gap: {espec.name} at {s_k:.4g} cannot be simulated; the profile stops there ({err})")
                    break
                c_min = min(p["chi2"] for p in points)
                if points[-1]["chi2"] - c_min >= PROFILE_DCHI2:
                    break
        for rnd in range(setup.profile_refine):
            wanted = [s_k for s_k in profile_refine_targets([(p["strength"], p["chi2"]) for p in points],
                                                            (espec.low, espec.high))
                      if not any(abs(s_k - p["strength"]) <= 1e-9 * max(abs(s_k), 1e-30) for p in points)]
            if not wanted:
                break
            for s_k in wanted:
                log(f"gap: refining {espec.name}'s profile (round {rnd + 1}): strength held at the "
                    f"interpolated limit {s_k:.4g}, theta re-fitted")
                try:
                    points.append({**profile_point(fit, s_k), "refined": True})
                except ConfigError as err:
                    log(f"gap: {espec.name} at {s_k:.4g} cannot be simulated; not refined there ({err})")
        iv = profile_interval([(p["strength"], p["chi2"]) for p in points], (espec.low, espec.high))
        log(f"gap: {espec.name} profile: {PROFILE_LEVEL:.0%} interval {iv['interval']} "
            f"(re-fit {s_hat:.4g} +- {se:.3g} linearised)")
        return {**iv, "level": PROFILE_LEVEL, "dchi2": PROFILE_DCHI2, "objective": fit["objective"],
                "points": sorted(points, key=lambda p: p["strength"]),
                "simulations": int(sum(p["simulations"] for p in points))}

    def confirm_on_fresh_seeds(verdict: dict, base_fit: dict, tested: dict, m: int) -> dict:
        """The claim read again on seeds it was not fitted on (GapSetup.confirm_fresh_seeds): the
        base fit and each claimed fit at the noise seeds alone, as they stand, the records'
        sigma with those seeds' mean's noise. The fits chose their points on the replicate
        seeds, whose noise a point several steps from the base can follow; on other seeds that
        noise is new, so only a drop the effect makes stays. The claim stands if the drop there
        also passes the test (p < STRUCTURAL_ALPHA / m)."""
        from scipy import stats

        fresh = tuple(setup.noise_seeds)
        alpha = core.STRUCTURAL_ALPHA / max(m, 1)
        lost_at = noise_reps[len(setup.seeds):]
        sig_f = np.sqrt(s_real2 + sd_sim ** 2 / len(fresh))
        dof_f = core.welch_dof([s_real2, sd_sim ** 2 / len(fresh)],
                               [np.array([r.dof for r in rows]), np.where(noise_dof > 0, noise_dof, np.inf)])

        def deviance(fit):
            st = {fit["effect"]: float(fit["strength"])} if fit.get("effect") else {}
            ev.prefetch([(fit["theta"], st, s_) for s_ in fresh])
            ys = np.array([ev(fit["theta"], st, s_) for s_ in fresh])
            y = np.where(np.isfinite(ys), ys, lost_at).mean(axis=0)
            z = (y - y_real) / sig_f
            return float(np.sum(core.score_deviance(z[cal], dof_f[cal])))

        log(f"gap: the claim read again at the noise seeds {list(fresh)} (not fitted on)")
        d_base = deviance(base_fit)
        kept, checks = [], {}
        for c in verdict["candidates"]:
            drop = d_base - deviance(tested[c])
            p = float(stats.chi2.sf(max(drop, 0.0), 1))
            checks[c] = {"deviance_drop": drop, "p_value": p, "passes": p < alpha}
            verdict["tests"][c]["fresh_seeds"] = checks[c]
            log(f"gap: {c} at the noise seeds: deviance drop {drop:.3g} (p = {p:.3g}, needs < {alpha:.3g})")
            if p < alpha:
                kept.append(c)
        if kept == verdict["candidates"]:
            return verdict
        if not kept:
            return {"verdict": "none", "candidates": [], "tests": verdict["tests"],
                    "why": "the claim is not confirmed at the noise seeds it was not fitted on: "
                           + ", ".join(f"{c} deviance drop {t['deviance_drop']:.3g} (p = {t['p_value']:.3g})"
                                       for c, t in checks.items()) + f"; before: {verdict['why']}"}
        return {"verdict": kept[0], "candidates": kept[:1], "tests": verdict["tests"],
                "why": f"{kept[0]} alone is confirmed at the noise seeds; " + verdict["why"]}

    log("gap: re-calibrating the base parameters alone (by simulation)")
    base_fit = recalibrate(None)

    fits = {"base": base_fit}
    screen = verdict
    if add_effect == "auto":
        # the linear screen is only as good as the linearisation about theta0 (a base model 30
        # sigma off, an effect mimicked by a 20-step theta move are outside it): the top
        # identifiable candidates are re-fitted by simulation, from the base fit, and the verdict
        # is the likelihood-ratio test of each against the base fit on what simulation gives
        ident = [e.effect for e in ranking if e.identifiable]
        if ident[:setup.confirm_top]:
            # each effect's re-fit starts where the base re-fit ended and takes gn_steps more; the
            # base is judged after the same steps from there, so that no effect is credited with
            # the base's own unfinished descent (bench: a cohesion case's base fit left the leaf
            # friction 8 sigma off, and velocity restitution "won" by fitting the friction)
            start = base_fit
            # re-linearised where the base re-fit ended (GapSetup.confirm_second_start): a
            # Jacobian carried by Broyden updates across large early steps (a base 30 sigma off
            # on one test) can leave the rest of theta unfinished (bench: the cohesion truth's
            # base fit left the stem plate 2.5 sigma off while fitting the leaf friction)
            j_start = None
            if setup.confirm_second_start:
                log("gap: the base re-fit re-linearised where it ended (a parameter step each)")
                j_start = jacobian_at(start["theta"])
            log("gap: the base re-fit continued by as many steps as each effect's re-fit")
            base_fit = recalibrate(None, start=start, theta_jac=j_start)
            base_fit["simulations"] += start["simulations"]
            base_fit["history"] = start["history"] + base_fit["history"][1:]
            fits["base"] = base_fit
        for c in ident[:setup.confirm_top]:
            log(f"gap: confirming {c} by simulation: re-calibrating (theta, s) from the base fit")
            fits[c] = recalibrate(c, start=start, theta_jac=j_start)
            if setup.confirm_second_start:
                log(f"gap: confirming {c} by simulation: re-calibrating (theta, s) from the base parameters "
                    "as given, at the screen's strength")
                fits[c] = _better_start(fits[c], recalibrate(c), "base re-fit", "base parameters", log, c)
        tested = {c: fits[c] for c in ident[:setup.confirm_top]}
        if setup.confirm_second_start:
            # a candidate's fit that ends with its strength at 0 is a fit of the base model: the
            # null's deviance is the lowest the base model reached anywhere in the test (bench:
            # polydispersity held at 0 from the base fit ended at deviance 8.5, the base's own
            # continuation at 17, and velocity restitution's 3.2 read as a drop of 14)
            for c, fit in tested.items():
                if fit.get("strength") == 0.0:
                    base_fit = fits["base"] = _better_start(base_fit, _as_base_fit(fit, len(setup.parameters)),
                                                            base_fit.get("start", "base parameters"),
                                                            f"{c}'s fit at strength 0", log, "base")
        verdict = confirm_verdict(base_fit, tested, ranking, n_cal=int(cal.sum()), m=max(len(ident), 1))
        tried = set()
        while setup.confirm_second_start and verdict["verdict"] != "none":
            # the null given the same chance: the base re-fitted from the theta of each effect the
            # test would claim; a lower base deviance there is judged again, until every claimed
            # effect's theta has been a start for the base
            todo = [c for c in verdict["candidates"] if c not in tried]
            if not todo:
                break
            improved = False
            for c in todo:
                tried.add(c)
                log(f"gap: the base re-fitted from {c}'s theta, its strength dropped (re-linearised there)")
                alt = recalibrate(None, start=fits[c], theta_jac=jacobian_at(fits[c]["theta"]))
                kept = _better_start(base_fit, alt, base_fit.get("start", "base parameters"), f"{c}'s theta", log,
                                     "base")
                improved = improved or kept is alt
                base_fit = fits["base"] = kept
            if not improved:
                break
            verdict = confirm_verdict(base_fit, tested, ranking, n_cal=int(cal.sum()), m=max(len(ident), 1))
        if setup.confirm_fresh_seeds and setup.noise_seeds and verdict["verdict"] != "none":
            verdict = confirm_on_fresh_seeds(verdict, base_fit, tested, m=max(len(ident), 1))
        added = verdict["candidates"][0] if verdict["verdict"] != "none" else None
        log(f"gap: verdict by simulation {verdict['verdict']} ({verdict['why']})")
    else:
        added = None
        if add_effect:
            if add_effect not in names:
                raise ConfigError(f"add_effect = {add_effect!r} is not a candidate; allowed: {names}")
            added = add_effect
        if added:
            log(f"gap: adding {added} and re-calibrating (theta, s) by simulation")
            fits[added] = recalibrate(added, start=base_fit)
    if oracle_effect and oracle_effect not in fits:
        log(f"gap: oracle re-calibration with {oracle_effect}")
        fits[oracle_effect] = recalibrate(oracle_effect, start=base_fit)
    settling = None
    if setup.settle and added:
        why = _unsettled(fits[added], next((e for e in ranking if e.effect == added), None))
        settling = {"needed": why, "budget": setup.settle_budget, "stages": [], "skipped": []}
        if why:
            log(f"gap: the {added} strength is not settled ({why}): settling it by simulation"
                + (f" within {setup.settle_budget} simulations" if setup.settle_budget else ""))
            settling["runs_at_start"] = _simulations(setup.simulator)
            setup = dataclasses.replace(setup, restart_steps=max(setup.restart_steps, SETTLE_STEPS),
                                        gn_polish_steps=max(setup.gn_polish_steps, SETTLE_STEPS),
                                        profile_points=max(setup.profile_points, SETTLE_PROFILE_POINTS),
                                        profile_refine=max(setup.profile_refine, SETTLE_PROFILE_REFINE))

    def within_budget(stage: str) -> bool:
        """False (the stage recorded as skipped) once the settling has spent its budget."""
        if settling is None or not settling["needed"]:
            return True
        spent = _simulations(setup.simulator) - settling["runs_at_start"]
        if setup.settle_budget is not None and spent >= setup.settle_budget:
            settling["skipped"].append(stage)
            log(f"gap: settling budget spent ({spent} of {setup.settle_budget} simulations): {stage} not run")
            return False
        settling["stages"].append(stage)
        return True

    if setup.restart_steps and within_budget("second start"):
        # a second start (GapSetup.restart_steps): the effect added to the base parameters as
        # given, at the screen's strength, re-fitted from there; the lower deviance of the two
        # fits is kept (the verdict's fit starts from the base re-fit, whose theta has already
        # absorbed what it could of the effect, and can stay in that valley)
        for name in dict.fromkeys(n for n in (added, oracle_effect) if n):
            log(f"gap: re-fitting {name} from the base parameters as given ({setup.restart_steps} steps)")
            fits[name] = _better_start(fits[name], recalibrate(name, steps=setup.restart_steps),
                                       fits[name].get("start", "base re-fit"), "base parameters", log, name)
    if setup.gn_polish_steps and within_budget("polish"):
        for name in dict.fromkeys(n for n in (added, oracle_effect) if n):
            log(f"gap: polishing the {name} re-fit (up to {setup.gn_polish_steps} more steps, to convergence)")
            fits[name] = recalibrate(name, polish=fits[name])
    def profile_added():
        """The added strength's profile (GapSetup.profile_points) on the objective of its fit,
        and that fit moved to a profile point that fits better."""
        prof = strength_profile(fits[added])
        best = min(prof["points"], key=lambda p: p["chi2"])
        if not best.get("fit") and best["chi2"] < fits[added]["chi2"]:
            # the profile found a lower chi2 than the re-fit (bench: cohesion re-fitted to 6.1e4 at
            # chi2 19.5, held at 7.5e4 with theta re-fitted 2.5): by the fit's own criterion that
            # point is the better fit, so it is reported, the re-fit's kept beside it
            log(f"gap: the profile's {best['strength']:.4g} (chi2 {best['chi2']:.4g}) fits better than the "
                f"re-fit's {fits[added]['strength']:.4g} (chi2 {fits[added]['chi2']:.4g}); reported instead")
            fits[added] = fit_at_point(fits[added], best["theta"], best["strength"])
        return prof

    profile = None
    if added and setup.profile_points and not setup.profile_all_seeds and within_budget("profile"):
        profile = profile_added()
    if setup.all_seed_steps:
        # every fit that is reported, the base re-fit included (the shrinkage compares the two),
        # read at all seeds without the control variate and re-fitted there; after the profile,
        # which is read with the control variate (at all seeds it costs 1 + R_noise / R times as
        # much: profile_all_seeds) and may have moved the fit to one of its points
        obj_all = objectives["all seeds"]
        for name in dict.fromkeys(n for n in ("base", added, oracle_effect) if n):
            before = fits[name]
            log(f"gap: the {name} fit read at all {len(obj_all.seeds)} seeds (no control variate) and re-fitted "
                f"there (up to {setup.all_seed_steps} steps, to convergence)")
            fits[name] = recalibrate(None if name == "base" else name, polish=before, obj=obj_all,
                                     steps=setup.all_seed_steps)
            log(f"gap: {name}: strength {before['strength']} -> {fits[name]['strength']}, "
                f"chi2 at all seeds {fits[name]['history'][len(before['history'])]['chi2']:.4g} -> {fits[name]['chi2']:.4g}")
        base_fit = fits["base"]
    if added and setup.profile_points and setup.profile_all_seeds and within_budget("profile"):
        profile = profile_added()
    if settling is not None and settling["needed"]:
        settling["simulations"] = _simulations(setup.simulator) - settling.pop("runs_at_start")
        left = _unsettled(fits[added], next((e for e in ranking if e.effect == added), None), profile)
        settling["settled"] = not left and not settling["skipped"]
        settling["still"] = left
    after = fits[added] if added else base_fit
    ev_added = next((e for e in ranking if e.effect == added), None)
    predicted = None
    if ev_added is not None:
        left = max(decomp.structural_chi2 - ev_added.delta_chi2, 0.0)
        predicted = math.sqrt(left / max(int(cal.sum()), 1))
    shrink_h = shrink_raw = None
    if after.get("gap_heldout") is not None and base_fit["gap_heldout"]:
        shrink_raw = 1.0 - after["gap_heldout"] / base_fit["gap_heldout"]
    if after.get("structural_gap_heldout") is not None and base_fit["structural_gap_heldout"]:
        # the structural (beyond-noise) held-out gap: what an added effect can remove
        shrink_h = 1.0 - after["structural_gap_heldout"] / base_fit["structural_gap_heldout"]
    out = {
        "gap_before": decomp.gap,
        "gap_before_heldout": core.rms(z0[~cal]) if (~cal).any() else None,
        "miscalibration": decomp.miscalibration,
        "structural_gap": decomp.structural_gap,
        "structural_p_value": decomp.structural_p,
        "gap_base_recalibrated": base_fit["gap"],
        "gap_base_recalibrated_heldout": base_fit["gap_heldout"],
        "ranking": [{"effect": e.effect, "score": e.score, "explained_fraction": e.explained_fraction,
                     "identifiable": e.identifiable, "strength_estimate": e.strength_estimate,
                     "strength_se": e.strength_se, "delta_chi2": e.delta_chi2,
                     "lr_p_value": e.lr_p_value, "unmimicable_fraction": e.unmimicable_fraction,
                     "signature_norm_at_typical": e.signature_norm,
                     "signature_strength": fd_strength[e.effect],
                     "response_ladder": ladder_summary[e.effect], "reason": e.reason,
                     "separating_condition": e.separating_condition,
                     "separation_per_unit_strength": e.separation,
                     "indistinguishable_from": e.indistinguishable_from} for e in ranking],
        "verdict": verdict["verdict"] if verdict["verdict"] != "ambiguous" else
        {"ambiguous": verdict["candidates"]},
        "verdict_reason": verdict["why"],
        "screen_verdict": screen["verdict"] if screen["verdict"] != "ambiguous" else {"ambiguous": screen["candidates"]},
        "screen_verdict_reason": screen["why"],
        "confirmation": verdict.get("tests", {}),
        "added_effect": added,
        "added_strength": fits[added]["strength"] if added else None,
        "added_strength_se": fits[added]["strength_se"] if added else None,
        "added_strength_meaning": _strength_meaning(setup.simulator, added, fits[added]["strength"]) if added else None,
        "added_strength_settling": settling,
        "added_strength_correlation": fits[added]["strength_correlation"] if added else None,
        **strength_agreement(fits.get(added) if added else None, ev_added),
        "added_strength_interval": profile["interval"] if profile else None,
        "added_strength_interval_level": PROFILE_LEVEL if profile else None,
        "added_strength_profile": profile,
        "gap_after": after["gap"],
        "gap_after_heldout": after["gap_heldout"],
        "gap_after_predicted": predicted,
        "heldout_structural_shrinkage": shrink_h,
        "heldout_gap_shrinkage": shrink_raw,
        "structural_gap_base_recalibrated_heldout": base_fit["structural_gap_heldout"],
        "structural_gap_after_heldout": after["structural_gap_heldout"],
        "theta_base": theta0,
        "theta_after": after["theta"],
        "tension": tens,
        "provenance": provenance,
        "fit_objective": after.get("objective", obj_fit.name),
        "noise": {"replicate_seeds": list(setup.seeds), "noise_seeds": list(setup.noise_seeds),
                  "sim_sd": sd_sim.tolist(), "sim_sd_dof": noise_dof.tolist(),
                  "difference_sd": np.sqrt(var_delta).tolist(), "base_offset": offset.tolist(),
                  "sim_sd_over_real_sigma_max": float(np.max(sd_sim / np.array([r.sigma for r in rows])))},
        "fits": {k: {kk: vv for kk, vv in v.items() if kk not in ("z", "_jfull", "_jw_held")}
                 for k, v in fits.items()},
        "rows": [{"label": r.label, "experiment": r.experiment, "condition": r.condition,
                  "observable": r.observable, "coordinate": r.coordinate, "heldout": r.heldout,
                  "real": r.value, "sigma_real": r.sigma, "sigma_real_dof": r.dof if math.isfinite(r.dof) else None,
                  "dof": float(dof[k]) if math.isfinite(dof[k]) else None, "sigma": float(sigma[k]), "sim_base": float(y0[k] + offset[k]), "z_before": float(z0[k]),
                  "z_base_recalibrated": float(base_fit["z"][k]), "z_after": float(after["z"][k])}
                 for k, r in enumerate(rows)],
        "skipped_records": skipped,
        "simulations": {"runs": getattr(setup.simulator, "runs", None),
                        "reused": getattr(setup.simulator, "reused", None),
                        "simulation_time_s": getattr(setup.simulator, "wall_time", None)},
    }
    if oracle_effect:
        o = fits[oracle_effect]
        out["oracle"] = {"effect": oracle_effect, "strength": o["strength"], "strength_se": o["strength_se"],
                         "gap": o["gap"],
                         "gap_heldout": o["gap_heldout"], "structural_gap_heldout": o["structural_gap_heldout"]}
        if oracle_strength is not None:
            # on the simulated response curve (clamped to where it was simulated, 2x the ladder)
            s_l, d_l = ladders[names.index(oracle_effect)]
            s_at = float(np.clip(oracle_strength, min(s_l.min(), 0) * 2, max(s_l.max(), 0) * 2))
            d_perp = core.orthogonal_part(core.response_at(s_l, d_l[cal], s_at), core.column_space(jw[cal]))
            # the claim test's noncentrality: each row counts with the efficiency (nu + 1) /
            # (nu + 3) of its normal score under Student t (1 for a known sigma)
            nu = dof[cal]
            eff = np.where(np.isfinite(nu), (np.where(np.isfinite(nu), nu, 0.0) + 1.0)
                           / (np.where(np.isfinite(nu), nu, 0.0) + 3.0), 1.0)
            out["oracle"]["unmimicable_sigma_at_strength"] = float(np.sqrt(np.sum(eff * d_perp ** 2)))
            out["oracle"]["unmimicable_sigma_at_strength_known_sigma"] = float(np.linalg.norm(d_perp))
            if setup.detectable_steps:
                truth_theta = {**theta0, **(oracle_theta or {})}
                try:
                    sig = signature_mimicked(truth_theta, oracle_effect, float(oracle_strength))
                except ConfigError as err:
                    log(f"gap: the truth's signature cannot be simulated at {oracle_strength:g} ({err}); "
                        "detectability by the linear screen only")
                else:
                    out["oracle"]["unmimicable_sigma_by_simulation"] = float(np.sqrt(np.sum(eff * sig["z"][cal] ** 2)))
                    out["oracle"]["signature_mimicked_by"] = {k: sig[k] for k in ("theta", "chi2", "simulations")}
                    log(f"gap: {oracle_effect} at {oracle_strength:g}: unmimicable {out['oracle']['unmimicable_sigma_by_simulation']:.3g} "
                        f"sigma by simulation, {out['oracle']['unmimicable_sigma_at_strength']:.3g} by the linear screen")
            # the truth itself, simulated at the replicate seeds and compared with the records as
            # every fit is: a re-fit that ends above this chi2 missed a lower point (the fit's
            # fault); one that ends below it found what the data and the simulation noise prefer
            # (read as the oracle's fit is: at all seeds after the all-seed polish)
            truth = ({**theta0, **(oracle_theta or {})}, {oracle_effect: float(oracle_strength)})
            obj_o = objectives[o["objective"]]
            reads = [(obj_o, "")]
            if obj_o is not obj_fit:     # and as the fits before the all-seed polish read it
                reads.append((obj_fit, "_" + obj_fit.name.replace(" ", "_")))
            for obj_t, suffix in reads:
                try:
                    y_true = obj_t.mean(*truth)
                except ConfigError as err:
                    log(f"gap: the truth cannot be simulated at the seeds {list(obj_t.seeds)} ({err})")
                    continue
                z_t = (y_true - obj_t.target) / obj_t.sigma
                out["oracle"]["chi2_at_truth" + suffix] = float(np.sum(z_t[cal] ** 2))
                out["oracle"]["gap_at_truth" + suffix] = core.rms(z_t[cal])
                out["oracle"]["gap_heldout_at_truth" + suffix] = core.rms(z_t[~cal]) if (~cal).any() else None
            out["oracle"]["chi2"] = o["chi2"]
    out["arrays"] = {"z_before": z0, "z_base": base_fit["z"], "z_after": after["z"], "cal": cal,
                     "labels": [r.label for r in rows]}
    return out
