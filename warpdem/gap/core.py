"""The gap-diagnosis mathematics, pure NumPy/SciPy (no Warp): tested in milliseconds on synthetic
linear and quadratic "simulators" with known answers (tests/test_gap_core.py).

Notation (n records, p base parameters theta, m candidate effects):
  y_real (n,), sigma_real (n,)  measured values and the sd of each (of the mean)
  y_sim (n,), sigma_sim (n,)     simulated values at the base theta and their noise sd
  z = (y_sim - y_real) / sqrt(sigma_real^2 + sigma_sim^2)          standardised residuals (n,)
  J (n, p) = dy/dtheta, G (n, m) = dy/ds by simulation; whitened by the same sigma: Jw, Gw.
The residual the model must remove is r = -z (whitened real - sim). Its projection on span(Jw)
is the miscalibration (re-tuning theta removes it, to first order); the remainder is the
structural gap. An effect's signature Gw[:, k] splits the same way; only its part orthogonal to
span(Jw) (what theta cannot mimic) can explain structural gap.

Gap figures are RMS standardised residuals, sqrt(mean z^2): 1 is the noise floor of a model that
is right. Shrinkage = 1 - gap_after / gap_before.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import special, stats

from warpdem.errors import ConfigError

#: singular values of Jw below RANK_RTOL * largest (and below ABS_RANK_TOL) do not count
RANK_RTOL = 1e-6
#: a theta direction moving the whitened residual by less than this per unit of its scale is inert
ABS_RANK_TOL = 1e-3
#: an effect is identifiable when the part of its signature theta cannot mimic, at its typical
#: strength (or at the data's estimate where that is larger), moves the records by at least this
#: much (whitened norm, sigma units)
IDENTIFY_THRESHOLD = 2.0
#: an effect at its typical strength moving the records by less than this (whitened norm) has
#: no visible signature in these tests
VISIBILITY_THRESHOLD = 1.0
#: an effect is claimed only when adding it is significant at this level, shared among the
#: candidates (Bonferroni); the omnibus structural-gap test is reported at the same level
STRUCTURAL_ALPHA = 0.01
#: two effects whose unmimicable signatures have |cos| above this cannot be told apart
AMBIGUITY_COS = 0.95
#: ... unless their penalised scores differ by more than this (BIC units)
AMBIGUITY_DBIC = 2.0


def standardised_residuals(y_sim, y_real, sigma_real, sigma_sim=None) -> np.ndarray:
    """z (n,) = (y_sim - y_real) / sqrt(sigma_real^2 + sigma_sim^2)."""
    y_sim, y_real, s_r = (np.asarray(a, float) for a in (y_sim, y_real, sigma_real))
    s_s = np.zeros_like(s_r) if sigma_sim is None else np.asarray(sigma_sim, float)
    scale = np.sqrt(s_r ** 2 + s_s ** 2)
    if np.any(scale <= 0) or not np.all(np.isfinite(scale)):
        bad = int(np.flatnonzero(~(scale > 0))[0])
        raise ValueError(f"sigma of record {bad} is {scale[bad]!r}; every record needs sigma_real > 0 "
                         "or simulation noise > 0")
    return (y_sim - y_real) / scale


def rms(z) -> float:
    z = np.asarray(z, float)
    return float(np.sqrt(np.mean(z ** 2))) if z.size else float("nan")


def excess_over_noise(z) -> float:
    """The part of an RMS standardised residual beyond the noise floor: sqrt(max(mean z^2 - 1, 0)).
    For a model that is right E[z^2] = 1, so this is the structural gap of records no parameter was
    fitted to (held-out conditions); a shrinkage of the raw RMS could never pass ~1 - 1/gap."""
    z = np.asarray(z, float)
    return float(np.sqrt(max(np.mean(z ** 2) - 1.0, 0.0))) if z.size else float("nan")


def structural_excess(z, nu) -> float:
    """excess_over_noise of residuals whose sigmas have nu (n,) degrees of freedom, on their
    normal scores: a t residual's floor is E[z^2] = nu / (nu - 2), not 1 (nu = 5: 1.67, an
    excess of 0.82 from noise alone, found in every bench null case's held-out gap)."""
    return excess_over_noise(normal_score(z, nu))


def prediction_variance(jw_fit, jw_new) -> np.ndarray:
    """Variance (m,), in sigma^2 units, that fitting x on whitened rows jw_fit (n, k) adds to the
    prediction of rows jw_new (m, k): diag(J_new (J_fit^T J_fit)^+ J_new^T), the least-squares
    estimate's covariance carried to conditions no fit saw (a direction the fit cannot see adds
    nothing: the pseudo-inverse's minimum-norm convention)."""
    jf = np.asarray(jw_fit, float)
    jn = np.asarray(jw_new, float).reshape(-1, jf.shape[1])
    cov = np.linalg.pinv(jf.T @ jf, rcond=RANK_RTOL, hermitian=True)
    return np.einsum("ij,jk,ik->i", jn, cov, jn)


def replicate_noise(y_reps) -> tuple[np.ndarray, np.ndarray]:
    """Mean (n,) and single-run sd (n,) over seeded replicates y_reps (R, n); sd 0 for R = 1."""
    y = np.asarray(y_reps, float)
    if y.ndim != 2 or y.shape[0] < 1:
        raise ValueError(f"replicates must be (R, n) with R >= 1, got shape {y.shape}")
    sd = y.std(axis=0, ddof=1) if y.shape[0] > 1 else np.zeros(y.shape[1])
    return y.mean(axis=0), sd


def pooled_noise(groups) -> np.ndarray:
    """Single-run sd (n,) pooled over groups of replicates, each (R_g, n) (one group per simulated
    point, all with the same noise): sqrt(sum_g (R_g - 1) s_g^2 / sum_g (R_g - 1))."""
    ss, dof = 0.0, 0
    for g in groups:
        g = np.asarray(g, float)
        if g.ndim != 2:
            raise ValueError(f"each group of replicates must be (R, n), got shape {g.shape}")
        if g.shape[0] > 1:
            ss = ss + g.var(axis=0, ddof=1) * (g.shape[0] - 1)
            dof += g.shape[0] - 1
    if dof == 0:
        return np.zeros(np.asarray(groups[0]).shape[1])
    return np.sqrt(ss / dof)


def column_space(jw: np.ndarray) -> np.ndarray:
    """Orthonormal basis U (n, rank) of span(Jw), inert directions dropped."""
    jw = np.asarray(jw, float)
    if jw.size == 0 or jw.shape[1] == 0:
        return np.zeros((jw.shape[0], 0))
    u, sv, _ = np.linalg.svd(jw, full_matrices=False)
    keep = (sv > RANK_RTOL * sv.max()) & (sv > ABS_RANK_TOL) if sv.size else np.zeros(0, bool)
    return u[:, keep]


def orthogonal_part(vec: np.ndarray, basis: np.ndarray) -> np.ndarray:
    """vec minus its projection on span(basis); vec (n,) or (n, k)."""
    return vec - basis @ (basis.T @ vec)


@dataclass
class Decomposition:
    """z split into miscalibration (on span Jw) and structural gap (the rest). Gaps are RMS."""

    gap: float
    miscalibration: float
    structural_gap: float
    structural_chi2: float
    structural_dof: int
    structural_p: float
    rank: int
    structural_residual: np.ndarray  # (n,) whitened, of r = -z

    def to_dict(self) -> dict:
        return {k: v for k, v in self.__dict__.items() if k != "structural_residual"} | {
            "structural_residual": self.structural_residual.tolist()}


def decompose(z, jw) -> Decomposition:
    z = np.asarray(z, float)
    basis = column_space(jw)
    r = -z
    r_perp = orthogonal_part(r, basis)
    n, rank = len(z), basis.shape[1]
    dof = max(n - rank, 1)
    chi2 = float(r_perp @ r_perp)
    return Decomposition(gap=rms(z), miscalibration=rms(r - r_perp), structural_gap=rms(r_perp),
                         structural_chi2=chi2, structural_dof=dof,
                         structural_p=float(stats.chi2.sf(chi2, dof)), rank=rank,
                         structural_residual=r_perp)


def linear_theta_fit(z, jw) -> np.ndarray:
    """Least-squares theta step (p,) (in the units of J's columns) that best removes -z."""
    jw = np.asarray(jw, float)
    if jw.shape[1] == 0:
        return np.zeros(0)
    u, sv, vt = np.linalg.svd(jw, full_matrices=False)
    keep = (sv > RANK_RTOL * sv.max()) & (sv > ABS_RANK_TOL)
    inv = np.where(keep, 1.0 / np.where(keep, sv, 1.0), 0.0)
    return vt.T @ (inv * (u.T @ -np.asarray(z, float)))


def tension(z, jw, groups) -> dict:
    """The theta each group of records (an experiment) wants alone and whether one theta satisfies
    all: chi2_joint_min - sum_g chi2_g_min, a chi2 with (G - 1) * rank dof under no tension."""
    z = np.asarray(z, float)
    groups = np.asarray(groups)
    names = list(dict.fromkeys(groups.tolist()))
    out = {"per_experiment": {}, "groups": names}

    def chi2_min(idx):
        b = column_space(jw[idx])
        res = orthogonal_part(-z[idx], b)
        return float(res @ res), b.shape[1]

    total, rank_sum = 0.0, 0
    for g in names:
        idx = np.flatnonzero(groups == g)
        c, rk = chi2_min(idx)
        total += c
        rank_sum += rk
        out["per_experiment"][g] = {"theta_step": linear_theta_fit(z[idx], jw[idx]).tolist(),
                                    "chi2_min": c, "records": int(len(idx)), "rank": rk}
    joint, rank_joint = chi2_min(np.arange(len(z)))
    dof = max(rank_sum - rank_joint, 0)
    stat = joint - total
    out.update(joint_theta_step=linear_theta_fit(z, jw).tolist(), joint_chi2_min=joint,
               statistic=stat, dof=dof,
               p_value=float(stats.chi2.sf(stat, dof)) if dof > 0 else None,
               tension=bool(dof > 0 and stats.chi2.sf(stat, dof) < STRUCTURAL_ALPHA))
    return out


@dataclass
class StrengthProfile:
    """The structural chi2 of one effect profiled over its strength, theta re-fitted (linearly)
    at each strength, with the effect's response taken from simulations at a ladder of
    strengths rather than from one derivative at zero. s_hat: the best strength; delta_chi2:
    chi2(0) - chi2(s_hat) (>= 0); slope (n,): the whitened response per unit strength of the
    segment holding s_hat (the local signature); knots: the strengths the response is known at."""

    s_hat: float
    delta_chi2: float
    chi2_zero: float
    slope: np.ndarray
    knots: np.ndarray


def _ladder(strengths, changes):
    s = np.asarray(strengths, float).ravel()
    d = np.asarray(changes, float).reshape(-1, len(s))
    if np.any(s == 0) or len(np.unique(s)) != len(s):
        raise ValueError(f"ladder strengths must be distinct and non-zero; got {s.tolist()}")
    order = np.argsort(s)
    s, d = s[order], d[:, order]
    # the base model is the knot at zero: no change
    k0 = int(np.searchsorted(s, 0.0))
    return np.insert(s, k0, 0.0), np.insert(d, k0, 0.0, axis=1)


def response_at(strengths, changes, s, extrapolate: float = 2.0) -> np.ndarray:
    """The whitened record change (n,) at strength s: piecewise linear through (0, 0) and the
    ladder (strengths (L,), changes (n, L)), continued along the outermost segment on each side
    up to `extrapolate` times the outermost knot (and no further: ValueError)."""
    knots, d = _ladder(strengths, changes)
    s = float(s)
    if not knots[0] * extrapolate <= s <= knots[-1] * extrapolate:   # knots[0] <= 0 <= knots[-1]
        raise ValueError(f"strength {s:g} is beyond {extrapolate:g}x the ladder {knots.tolist()}")
    j = int(np.clip(np.searchsorted(knots, s) - 1, 0, len(knots) - 2))
    a, b = knots[j], knots[j + 1]
    return d[:, j] + (s - a) * (d[:, j + 1] - d[:, j]) / (b - a)


def response_slope(strengths, changes, s) -> np.ndarray:
    """The record change per unit strength (n,) of the ladder segment holding s (at a knot: the
    segment beyond it, away from zero)."""
    knots, d = _ladder(strengths, changes)
    s = float(s)
    j = int(np.searchsorted(knots, s, side="right" if s >= 0 else "left")) - 1
    j = int(np.clip(j, 0, len(knots) - 2))
    return (d[:, j + 1] - d[:, j]) / (knots[j + 1] - knots[j])


def _search_range(knots, bounds, extrapolate: float) -> tuple[float, float]:
    """Where a strength is searched: `extrapolate` times the outermost knot on each side (zero on
    a side without knots), within the bounds (lo, hi; None: open)."""
    lo_b, hi_b = bounds
    lo = knots[0] * extrapolate if knots[0] < 0 else 0.0
    hi = knots[-1] * extrapolate if knots[-1] > 0 else 0.0
    return max(lo, -np.inf if lo_b is None else float(lo_b)), min(hi, np.inf if hi_b is None else float(hi_b))


def profile_strength(z, jw, strengths, changes, bounds=(None, None), extrapolate: float = 2.0) -> StrengthProfile:
    """Minimise chi2(s) = ||P_perp (z + d(s))||^2 over the strength s, P_perp the projection off
    span(Jw) (theta profiled out to first order: the base parameters are near their optimum, the
    effect need not be), d(s) the piecewise-linear response of response_at. On each segment d is
    linear in s, so chi2 is a quadratic there and its minimum exact: no grid, no tolerance.

    z (n,), jw (n, p) whitened; strengths (L,), changes (n, L) whitened (d(s_k) / sigma);
    bounds (lo, hi) of the strength (None: open); the search stays within `extrapolate` times the
    outermost knot on each side (a strength beyond what was simulated is a guess)."""
    z = np.asarray(z, float)
    knots, d = _ladder(strengths, changes)
    basis = column_space(jw)
    zp = orthogonal_part(z, basis)
    dp = orthogonal_part(d, basis)
    lo, hi = _search_range(knots, bounds, extrapolate)
    chi2_zero = float(zp @ zp)
    best = (chi2_zero, 0.0, 0)
    edges = np.r_[lo, knots[(knots > lo) & (knots < hi)], hi] if hi > lo else np.array([0.0, 0.0])
    for a, b in zip(edges[:-1], edges[1:]):
        if b <= a:
            continue
        j = int(np.clip(np.searchsorted(knots, 0.5 * (a + b)) - 1, 0, len(knots) - 2))
        g = (dp[:, j + 1] - dp[:, j]) / (knots[j + 1] - knots[j])
        base = zp + dp[:, j] - knots[j] * g          # chi2(s) = ||base + s g||^2 on this segment
        gg = float(g @ g)
        s_star = float(np.clip(-(base @ g) / gg, a, b)) if gg > 0 else a
        chi2 = float(np.sum((base + s_star * g) ** 2))
        if chi2 < best[0]:
            best = (chi2, s_star, j)
    chi2, s_hat, j = best
    if s_hat == 0.0:   # the local signature at zero: the segment on the side the data lean to
        j = int(np.clip(np.searchsorted(knots, 0.0) - (1 if lo < 0 and hi <= 0 else 0), 0, len(knots) - 2))
    slope = (d[:, j + 1] - d[:, j]) / (knots[j + 1] - knots[j])
    return StrengthProfile(s_hat=s_hat, delta_chi2=max(chi2_zero - chi2, 0.0), chi2_zero=chi2_zero,
                           slope=slope, knots=knots[knots != 0])


def welch_dof(variances, dofs) -> np.ndarray:
    """Welch-Satterthwaite degrees of freedom of a sum of variance estimates, per row:
    (sum v)^2 / sum(v^2 / nu). variances, dofs: sequences of (n,) arrays (or scalars), one per
    component; a component known exactly (nu = inf) or zero adds nothing to the denominator;
    inf where every component is exact."""
    v = [np.asarray(a, float) for a in variances]
    nu = [np.asarray(a, float) for a in dofs]
    total = sum(v)
    den = sum(np.where(np.isfinite(n_) & (v_ > 0), v_ ** 2 / np.where(np.isfinite(n_), n_, 1.0), 0.0)
              for v_, n_ in zip(v, nu))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(den > 0, total ** 2 / np.where(den > 0, den, 1.0), np.inf)


def normal_score(r, nu) -> np.ndarray:
    """The standard-normal value with the same tail probability as r under Student t with nu
    degrees of freedom (r itself where nu = inf): a residual whose sd is estimated from a few
    repeats, put on the scale the chi2 tests assume. Sign-preserving, |score| <= |r|."""
    r = np.asarray(r, float)
    nu = np.broadcast_to(np.asarray(nu, float), r.shape)
    fin = np.isfinite(nu)
    out = r.copy()
    if fin.any():   # scipy.special, not scipy.stats: the profile calls this ~10^4 times
        out[fin] = -np.sign(r[fin]) * special.ndtri(special.stdtr(nu[fin], -np.abs(r[fin])))
    return out


def score_deviance(r, nu) -> np.ndarray:
    """Per-row deviance normal_score(r, nu)^2: r^2 for a known sigma; under the null each row is
    then chi2_1 exactly, however few repeats its sigma rests on."""
    return normal_score(r, nu) ** 2


def _score_weight(r, nu) -> np.ndarray:
    """IRLS weight rho'(r) / (2 r) of rho = normal_score^2: q q' / r with q' = f_t(r) / phi(q)."""
    r = np.asarray(r, float)
    nu = np.broadcast_to(np.asarray(nu, float), r.shape)
    w = np.ones_like(r)
    fin = np.isfinite(nu)
    if fin.any():
        rf, nf = r[fin], nu[fin]
        q = normal_score(rf, nf)
        log_ft = (special.gammaln(0.5 * (nf + 1)) - special.gammaln(0.5 * nf) - 0.5 * np.log(nf * np.pi)
                  - 0.5 * (nf + 1) * np.log1p(rf ** 2 / nf))
        dq = np.exp(log_ft + 0.5 * q ** 2 + 0.5 * np.log(2 * np.pi))      # f_t(r) / phi(q)
        small = np.abs(rf) < 1e-8
        ratio = np.where(small, dq, q / np.where(small, 1.0, rf))
        w[fin] = ratio * dq
    return w


def robust_theta_fit(z, jw, nu, iterations: int = 100) -> tuple[np.ndarray, float]:
    """min over theta steps a of sum score_deviance(z + Jw a, nu), by iteratively reweighted
    least squares (a majorise-minimise scheme: the weight rho'(r) / 2r falls with |r|, so each
    step lowers the deviance; a step that would not is refused). Returns (a in the orthonormal
    basis of span(Jw), the deviance)."""
    z = np.asarray(z, float)
    nu = np.broadcast_to(np.asarray(nu, float), z.shape)
    basis = column_space(jw)
    a = -(basis.T @ z)                                     # the Gaussian solution to start
    dev = float(np.sum(score_deviance(z + basis @ a, nu)))
    if basis.shape[1] == 0 or np.all(np.isinf(nu)):
        return a, dev
    for _ in range(iterations):
        r = z + basis @ a
        bw = basis * _score_weight(r, nu)[:, None]
        a_new = np.linalg.solve(basis.T @ bw, -(bw.T @ z))
        dev_new = float(np.sum(score_deviance(z + basis @ a_new, nu)))
        if not dev_new < dev - 1e-10 * max(dev, 1.0):
            if dev_new < dev:
                a, dev = a_new, dev_new
            break
        a, dev = a_new, dev_new
    return a, dev


def robust_profile(z, jw, nu, strengths, changes, bounds=(None, None), extrapolate: float = 2.0,
                   per_segment: int = 24) -> tuple[float, float, float]:
    """profile_strength with each row's sigma estimated on nu (n,) degrees of freedom:
    D(s) = min_theta sum score_deviance(z + d(s) + Jw a, nu); a reading several sigma off on an
    sd from a few repeats counts with the tail probability Student t gives it, so one such reading
    cannot make an effect significant on its own. The deviance is not quadratic in
    s: D is evaluated at `per_segment` points per ladder segment and refined by golden section
    around the best. Returns (s_hat, D(0) - D(s_hat) >= 0, D(0))."""
    z = np.asarray(z, float)
    knots, d = _ladder(strengths, changes)
    lo, hi = _search_range(knots, bounds, extrapolate)

    def dev(s):
        return robust_theta_fit(z + response_at(strengths, changes, s, extrapolate), jw, nu)[1]

    d0 = dev(0.0)
    if not hi > lo:
        return 0.0, 0.0, d0
    edges = np.r_[lo, knots[(knots > lo) & (knots < hi)], hi]
    grid = np.unique(np.concatenate([np.linspace(a, b, per_segment + 1) for a, b in zip(edges[:-1], edges[1:])]))
    vals = np.array([dev(s) for s in grid])
    k = int(np.argmin(vals))
    a, b = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
    gr = (math.sqrt(5.0) - 1.0) / 2.0
    c, e = b - gr * (b - a), a + gr * (b - a)
    fc, fe = dev(c), dev(e)
    for _ in range(40):
        if fc < fe:
            b, e, fe = e, c, fc
            c = b - gr * (b - a)
            fc = dev(c)
        else:
            a, c, fc = c, e, fe
            e = a + gr * (b - a)
            fe = dev(e)
    cands = [(vals[k], grid[k]), (fc, c), (fe, e), (d0, 0.0)]
    best, s_hat = min(cands, key=lambda t: t[0])
    return float(s_hat), max(d0 - float(best), 0.0), d0


@dataclass
class EffectEvidence:
    """One candidate effect against the structural gap. Signature units: whitened record change per
    unit strength. strength_estimate in the effect's own unit (profiled over theta, linear)."""

    effect: str
    signature_norm: float           # ||Gw_k|| * typical: whitened change at typical strength
    unmimicable_fraction: float     # ||Gw_k perp|| / ||Gw_k||
    strength_estimate: float
    strength_se: float
    delta_chi2: float
    explained_fraction: float
    score: float                    # delta BIC = delta_chi2 - ln(n): > 0 supports adding it
    lr_p_value: float
    identifiable: bool
    reason: str
    separating_condition: object = None
    separation: float | None = None
    indistinguishable_from: list = field(default_factory=list)
    #: the strength identifiability was judged at: typical, or the estimate less two standard
    #: errors where that is larger
    judged_at_strength: float | None = None

    def to_dict(self) -> dict:
        return dict(self.__dict__)


def effect_evidence(z, jw, gw, names, typical, bounds=None, labels=None, separation_rows=None,
                    ladders=None, dof=None) -> list[EffectEvidence]:
    """Rank candidate effects by how much structural gap each explains.

    z (n,), jw (n, p), gw (n, m) whitened signatures per unit strength; typical (m,) strengths;
    bounds [(lo, hi)] per effect (the estimate is clipped, so a one-sided effect cannot claim a
    residual of the wrong sign); separation_rows: optional (jw_all (N, p), gw_all (N, m),
    labels_all (N,), calibration mask (N,)) over every simulated condition, to name the condition
    where a non-identifiable effect's signature differs most from what theta can mimic.
    ladders: optional, per effect None or (strengths (L,), whitened changes (n, L)) simulated at
    those strengths: the strength estimate and delta chi2 then come from the nonlinear profile
    (profile_strength) and the signature at typical from the ladder, not from gw's slope.
    dof: optional (n,) degrees of freedom of each row's sigma (inf: known): where any is finite,
    the strength estimate and the likelihood-ratio statistic (delta_chi2) are those of the t
    model (robust_profile); the signature norms stay Gaussian (a property of the design).
    Returns the list sorted by score (best first).
    """
    z = np.asarray(z, float)
    gw = np.asarray(gw, float).reshape(len(z), -1)
    n = len(z)
    basis = column_space(jw)
    r_perp = orthogonal_part(-z, basis)
    rr = float(r_perp @ r_perp)
    g_perp = orthogonal_part(gw, basis)
    local_perp = g_perp.copy()        # the signature where the estimate sits (ambiguity test)
    out = []
    for k, name in enumerate(names):
        lo, hi = (bounds[k] if bounds else (None, None))
        ladder = ladders[k] if ladders is not None else None
        if ladder is not None:
            d_typ = response_at(*ladder, typical[k])
            at_typ, perp_typ = float(np.linalg.norm(d_typ)), float(np.linalg.norm(orthogonal_part(d_typ, basis)))
            prof = profile_strength(z, jw, *ladder, bounds=(lo, hi))
            local_perp[:, k] = orthogonal_part(prof.slope, basis)
            s_hat, d_chi2 = prof.s_hat, prof.delta_chi2
            lp = float(np.linalg.norm(local_perp[:, k]))
            se = 1.0 / lp if lp > 0 else float("inf")
        else:
            g, gp = gw[:, k], g_perp[:, k]
            gn, gpn = float(np.linalg.norm(g)), float(np.linalg.norm(gp))
            at_typ, perp_typ = gn * abs(typical[k]), gpn * abs(typical[k])
            if gpn > RANK_RTOL * gn:   # below: rounding of a fully mimicable signature, not a direction
                s_hat = float(gp @ r_perp) / gpn ** 2
                s_hat = float(np.clip(s_hat, -np.inf if lo is None else lo, np.inf if hi is None else hi))
                d_chi2 = max(rr - float(np.sum((r_perp - gp * s_hat) ** 2)), 0.0)
                se = 1.0 / gpn
            else:
                s_hat, d_chi2, se = 0.0, 0.0, float("inf")
        if dof is not None and not np.all(np.isinf(dof)) and perp_typ > RANK_RTOL * at_typ:
            lad = ladder if ladder is not None else (np.array([typical[k]]), gw[:, k:k + 1] * typical[k])
            # a linear signature is trusted as far as the bounds (or 10x typical) reach
            s_hat, d_chi2, _ = robust_profile(z, jw, dof, *lad, bounds=(lo, hi),
                                              extrapolate=2.0 if ladder is not None else 10.0)
        frac = perp_typ / at_typ if at_typ > 0 else 0.0
        # judged at typical, or where the data put the strength if beyond it: a threshold effect
        # (cohesion) barely shows at typical and clearly at twice it (bench: 1.8 against 6.1 sigma
        # unmimicable), and a strength the records themselves ask for is the one to judge. But
        # only as far as the data are sure of it: at the estimate's lower 2-se bound, so that an
        # imprecise overestimate does not lift a mimicable effect over the threshold (bench
        # vr_one_height: 5.4e-5 +- 2.6e-5 for a truth of 4e-5, 2.2 sigma at the estimate, 1.6 at
        # the truth, 0.8 at typical)
        s_judge, at_j, perp_j = typical[k], at_typ, perp_typ
        s_sure = math.copysign(max(abs(s_hat) - 2.0 * se, 0.0), s_hat) if math.isfinite(se) else 0.0
        if abs(s_sure) > abs(typical[k]):
            try:
                d_j = response_at(*ladder, s_sure) if ladder is not None else gw[:, k] * s_sure
            except ValueError:
                d_j = None
            if d_j is not None:
                s_judge = s_sure
                at_j, perp_j = float(np.linalg.norm(d_j)), float(np.linalg.norm(orthogonal_part(d_j, basis)))
        visible = at_j >= VISIBILITY_THRESHOLD
        ident = bool(visible and perp_j >= IDENTIFY_THRESHOLD)
        where = f"strength {s_judge:g}" + (" (the estimate less 2 se)" if s_judge != typical[k] else "")
        if not visible:
            reason = (f"no visible signature: at {where} it moves the records by "
                      f"{at_j:.3g} sigma in total (< {VISIBILITY_THRESHOLD})")
        elif not ident:
            reason = (f"mimicable: the base parameters reproduce {100 * (1 - frac ** 2):.1f} % of its "
                      f"signature (norm^2); what is left moves the records by {perp_j:.3g} "
                      f"sigma at {where} (< {IDENTIFY_THRESHOLD})")
        else:
            reason = (f"{100 * frac:.0f} % of its signature (norm) is beyond what the base parameters can "
                      f"mimic: {perp_j:.3g} sigma at {where}")
        ev = EffectEvidence(effect=name, signature_norm=at_typ, unmimicable_fraction=frac,
                            strength_estimate=s_hat, strength_se=se, delta_chi2=d_chi2,
                            explained_fraction=d_chi2 / rr if rr > 0 else 0.0,
                            score=d_chi2 - math.log(max(n, 2)), lr_p_value=float(stats.chi2.sf(d_chi2, 1)),
                            identifiable=ident, reason=reason, judged_at_strength=float(s_judge))
        if separation_rows is not None:
            ev.separating_condition, ev.separation = _separating_condition(k, *separation_rows)
        out.append(ev)
    # pairs that the tests cannot tell apart
    for i, a in enumerate(out):
        for j, b in enumerate(out):
            if i == j or not (a.identifiable and b.identifiable):
                continue
            ga, gb = local_perp[:, names.index(a.effect)], local_perp[:, names.index(b.effect)]
            cos = abs(float(ga @ gb)) / max(np.linalg.norm(ga) * np.linalg.norm(gb), 1e-300)
            if cos > AMBIGUITY_COS:
                a.indistinguishable_from.append({"effect": b.effect, "cos": cos})
    out.sort(key=lambda e: (e.identifiable, e.score), reverse=True)
    return out


def _separating_condition(k, jw_all, gw_all, labels_all, cal_mask):
    """Where effect k's signature departs most from the theta change that mimics it on the
    calibration records: (label, |whitened departure| per unit strength)."""
    cal = np.asarray(cal_mask, bool)
    g = np.asarray(gw_all, float)[:, k]
    w = linear_theta_fit(-g[cal], np.asarray(jw_all)[cal])  # theta step best reproducing g on cal
    dep = np.abs(g - np.asarray(jw_all) @ w)
    dep_out = np.where(cal, -np.inf, dep)
    idx = int(np.argmax(dep_out)) if (~cal).any() else int(np.argmax(dep))
    return labels_all[idx], float(dep[idx])


def detection_limit_sigma(candidates: int, alpha: float = STRUCTURAL_ALPHA, power: float = 0.9) -> float:
    """The unmimicable signature (whitened norm, sigma) an effect needs for its likelihood-ratio
    test at alpha / candidates (verdict's) to pass with probability `power`: the test statistic
    is chi2_1 with noncentrality norm^2, so norm = z(alpha / 2m) + z(power)."""
    m = max(int(candidates), 1)
    return float(stats.norm.isf(alpha / (2 * m)) + stats.norm.isf(1.0 - power))


def verdict(decomp: Decomposition, ranking: list[EffectEvidence]) -> dict:
    """'none' unless an identifiable effect earns a positive score and its likelihood-ratio test
    (adding it to the base model) is significant at STRUCTURAL_ALPHA / m, m the identifiable
    candidates (Bonferroni: at most ~STRUCTURAL_ALPHA false claims per diagnosis). The targeted
    test has far more power than the omnibus chi2 of the whole structural residual (reported
    beside): an effect that moves a few records by a few sigma is found where the omnibus test,
    spread over every residual degree of freedom, is not significant. 'ambiguous' when the
    runner-up is indistinguishable and scores within AMBIGUITY_DBIC."""
    m = max(sum(e.identifiable for e in ranking), 1)
    alpha = STRUCTURAL_ALPHA / m
    good = [e for e in ranking if e.identifiable and e.score > 0 and e.lr_p_value < alpha]
    if not good:
        mimic = [e.effect for e in ranking if not e.identifiable and e.lr_p_value < alpha]
        omnibus = (f"structural gap {'significant' if decomp.structural_p < STRUCTURAL_ALPHA else 'not significant'}"
                   f" (p = {decomp.structural_p:.3g})")
        return {"verdict": "none", "why": f"no identifiable candidate's likelihood-ratio test passes p < {alpha:.3g}; "
                + omnibus + (f"; not identifiable with these tests: {mimic}" if mimic else ""), "candidates": mimic}
    top = good[0]
    close = [e for e in good[1:] if top.score - e.score < AMBIGUITY_DBIC
             and any(d["effect"] == e.effect for d in top.indistinguishable_from)]
    if close:
        return {"verdict": "ambiguous", "why": "indistinguishable signatures with these tests",
                "candidates": [top.effect] + [e.effect for e in close]}
    return {"verdict": top.effect, "why": f"{top.reason}; likelihood-ratio p = {top.lr_p_value:.3g} < {alpha:.3g}",
            "candidates": [top.effect]}


def _gn_step(jw, r, x, lo, hi, trust_radius):
    """The Gauss-Newton step dx for the whitened residual r: the minimum-norm least-squares step
    when it stays inside the bounds and the trust radius; otherwise the best step of the linear
    model inside that box (bounded least squares). Clipping the free step instead can predict a
    chi2 above the current one when the Jacobian is noisy and the free step large."""
    u, sv, vt = np.linalg.svd(jw, full_matrices=False)
    keep = (sv > RANK_RTOL * (sv.max() if sv.size else 1.0)) & (sv > ABS_RANK_TOL)
    inv = np.where(keep, 1.0 / np.where(keep, sv, 1.0), 0.0)
    dx = vt.T @ (inv * (u.T @ r))
    box_lo, box_hi = lo - x, hi - x
    if trust_radius is not None:
        box_lo, box_hi = np.maximum(box_lo, -trust_radius), np.minimum(box_hi, trust_radius)
    if np.all(dx >= box_lo) and np.all(dx <= box_hi):
        return dx
    from scipy.optimize import lsq_linear

    box_hi = np.maximum(box_hi, np.nextafter(box_lo, np.inf))   # at a bound: a zero-width box
    return lsq_linear(jw, r, bounds=(box_lo, box_hi), method="bvls").x


def runnable_start(simulate, x0, k: int, halvings: int = 4, log=None) -> np.ndarray:
    """x0 (p,) with its component k halved towards zero until simulate(x) runs (does not raise
    ConfigError), up to `halvings` times, then set to zero unchecked (the caller's point with
    that component at zero must run). For a fit that starts at an estimated strength the
    simulator may not reach."""
    x = np.asarray(x0, float).copy()
    for _ in range(halvings):
        try:
            simulate(x)
            return x
        except ConfigError as err:
            if log:
                log(f"gap: x[{k}] = {x[k]:g} cannot be simulated ({err}); starting at half of it")
            x[k] *= 0.5
    x[k] = 0.0
    return x


def gauss_newton(simulate, x0, jac, y_real, sigma, *, bounds=None, steps: int = 3, halvings: int = 2,
                 trust_radius: float | None = None, log=None, min_drop: float = 0.0):
    """Re-calibrate x (k,) against y_real by simulation: Gauss-Newton on the whitened residual with
    the Jacobian jac (n, k) (by finite differences at x0), updated by Broyden's rule after each
    accepted simulated step; a step that does not lower chi2 is halved up to `halvings` times.

    simulate(x) -> y (n,). bounds: (lo (k,), hi (k,)); trust_radius: the largest change of any
    x_k in one step (in x's units), or None. A step that would leave either is the best one of
    the linear model inside them (_gn_step). A step to a point the simulator cannot run
    (simulate raises ConfigError: particles that no longer fit the experiment, say) is rejected
    like one that raises chi2, and halved; x0 itself must run. Returns dict with x, y, chi2
    history, the predicted and achieved chi2 of each step, the number of simulations, the final
    whitened Jacobian and `covariance` (k, k), the linearised covariance of x there. With
    min_drop > 0 it stops (converged) after an accepted step that lowered chi2 by less than that.
    """
    x = np.asarray(x0, float).copy()
    sigma = np.asarray(sigma, float)
    y_real = np.asarray(y_real, float)
    jw = np.asarray(jac, float) / sigma[:, None]
    lo, hi = (np.full(len(x), -np.inf), np.full(len(x), np.inf)) if bounds is None else map(np.asarray, bounds)
    y = np.asarray(simulate(x), float)
    n_sims = 1
    chi2 = float(np.sum(((y - y_real) / sigma) ** 2))
    history = [{"x": x.tolist(), "chi2": chi2, "accepted": True}]
    for _ in range(steps):
        r = (y_real - y) / sigma
        dx = _gn_step(jw, r, x, lo, hi, trust_radius)
        accepted = False
        for h in range(halvings + 1):
            x_new = np.clip(x + dx * 0.5 ** h, lo, hi)
            step = x_new - x
            if not np.any(step):
                break
            predicted = float(np.sum((r - jw @ step) ** 2))
            try:
                y_new = np.asarray(simulate(x_new), float)
            except ConfigError as err:
                history.append({"x": x_new.tolist(), "chi2": math.inf, "predicted_chi2": predicted,
                                "accepted": False, "error": str(err)})
                if log:
                    log(f"  GN step x={np.array2string(x_new, precision=5)} cannot be simulated ({err}); halved")
                continue
            n_sims += 1
            chi2_new = float(np.sum(((y_new - y_real) / sigma) ** 2))
            history.append({"x": x_new.tolist(), "chi2": chi2_new, "predicted_chi2": predicted,
                            "accepted": chi2_new < chi2})
            if log:
                log(f"  GN step x={np.array2string(x_new, precision=5)} chi2 {chi2:.4g} -> {chi2_new:.4g} "
                    f"(predicted {predicted:.4g})")
            if chi2_new < chi2:
                # Broyden rank-1 update keeps the model consistent with what simulation showed
                # (not from a step at the rounding level of x: its secant is rounding noise over
                # a vanishing length, and would wreck the Jacobian and the covariance from it)
                if np.linalg.norm(step) > 1e-9 * max(float(np.linalg.norm(x)), 1.0):
                    dyw = (y_new - y) / sigma
                    jw = jw + np.outer(dyw - jw @ step, step) / float(step @ step)
                drop = chi2 - chi2_new
                x, y, chi2 = x_new, y_new, chi2_new
                accepted = True
                break
        if not accepted or (min_drop > 0 and drop < min_drop):
            break
    # the linearised covariance of x at the end (chi2 = sum of squared whitened residuals, so
    # (J'J)^-1 with the Jacobian as the simulated steps left it): the fitted values' standard errors
    cov = np.linalg.pinv(jw.T @ jw)
    return {"x": x, "y": y, "chi2": chi2, "history": history, "simulations": n_sims, "jac_whitened": jw,
            "covariance": cov}
