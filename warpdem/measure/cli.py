"""`warpdem lab ...`: lab readings in, the study's statistics and measurement records out.

    warpdem lab restitution FILE.csv [--out records.yaml [--append]] [--json]
                [--length-unit m|cm|mm] [--band HALF_WIDTH] [--g 9.81] [--plate-angle 45]
                [--source TEXT]
    warpdem lab friction FILE.csv [--tilt-rate DEG_PER_S] [...]
    warpdem lab density FILE.csv [--mass-unit kg|g] [--volume-unit m3|cm3|ml]
                [--observable particle_density|bulk_density] [...]

CSV columns (header row required; lines starting with # are comments; names are case-blind):
* restitution, per-throw pairs: h0, h1, h2, s1, s2 (one throw per row, both distances read for
  it) -> e per throw, mean, sd, CV, 95 % interval. Or the study's layout: h0, height_level, s
  (one throw per row; exactly two distinct height_level values, the receiving-plate depth below
  the impact point) -> e from the mean distance of each group, with a propagated standard error.
  Optional: partner (one result per partner), body, lateral (offset of the landing point from
  the flight line; with --band, throws with |lateral| > band are discarded as the study did).
  Lengths in --length-unit (default m); --plate-angle [deg, 20 to 80] the plate's inclination
  (default the study's 45): e is read with the formula for that angle, and the records say it.
* friction: angle_deg (tilt angle at slide onset, degrees), optional partner, body; --tilt-rate
  [deg/s] the rate the plate was tilted at, recorded in the records' condition when given.
* density: mass, volume (displaced), optional material; units from --mass-unit, --volume-unit.

Results print one line per group in the study's style; --json prints them as JSON instead.
--out writes measurement records (warpdem.measure.records) that `warpdem gap` reads; --append
adds to an existing file, replacing records with the same id. Exit status 0, or 2 on bad input
(the message names the file, row, column and value).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections import OrderedDict
from pathlib import Path

import numpy as np
from scipy import stats as _st

from warpdem.csvtable import read_csv
from warpdem.errors import ConfigError, check_range
from warpdem.experiments.conditions import check_identifier
from warpdem.measure.density import density_from_displacement
from warpdem.measure.friction import friction_from_angles
from warpdem.measure.records import Record, load_records, save_records
from warpdem.measure.friction import TILT_RATE_RANGE
from warpdem.measure.restitution import (G, PLATE_ANGLE, band_mask, check_plate_angle, restitution_mean_of_groups,
                                         restitution_pairs)

LENGTH = {"m": 1.0, "cm": 1e-2, "mm": 1e-3}
MASS = {"kg": 1.0, "g": 1e-3}
VOLUME = {"m3": 1.0, "cm3": 1e-6, "ml": 1e-6}


def read_table(path: Path) -> list[dict]:
    """Rows of a CSV as dicts with lower-case, stripped keys; # lines skipped; each row's `.line`
    is its line in the file (warpdem.csvtable: duplicated columns, missing or extra cells and
    binary content are errors naming the file and line)."""
    header, rows = read_csv(path, what="readings file", comments=True, normalise=str.lower)
    if not rows:
        raise ConfigError(f"{path}: header {header} but no readings")
    return rows


def _need(path, rows, names):
    missing = [n for n in names if n not in rows[0]]
    if missing:
        raise ConfigError(f"{path}: column(s) {missing} missing; found {list(rows[0])}")


def _col(path, rows, name, scale=1.0) -> np.ndarray:
    out = np.empty(len(rows))
    for i, r in enumerate(rows):
        line = getattr(r, "line", i + 2)
        try:
            out[i] = float(r[name]) * scale
        except (ValueError, TypeError):
            raise ConfigError(f"{path}: line {line}, column {name!r} = {r.get(name)!r} is not a number") from None
        if not math.isfinite(out[i]):
            raise ConfigError(f"{path}: line {line}, column {name!r} = {r.get(name)!r} is not finite")
    return out


def _groups(path, rows, keys):
    """Row indices per group of the label columns `keys` (body, partner, material). A label
    becomes a record condition and part of a record id: a plain name, or empty."""
    g = OrderedDict()
    for i, r in enumerate(rows):
        for k in keys:
            if r.get(k, "") != "":
                try:
                    check_identifier(f"{path}: line {getattr(r, 'line', i + 2)}, column {k!r}", r[k])
                except ConfigError as exc:
                    raise ConfigError(f"{exc} (a label becomes a record condition)") from None
        g.setdefault(tuple(r.get(k, "") for k in keys), []).append(i)
    return g


def _condition(keys, key_values):
    return {k: v for k, v in zip(keys, key_values) if v != ""}


def _slug(*parts):
    return "_".join(str(p).replace(" ", "-") for p in parts if p not in ("", None))


def _restitution(path, rows, args):
    scale = LENGTH[args.length_unit]
    angle = args.plate_angle
    check_plate_angle(angle, "--plate-angle", test_range=True)
    keys = [k for k in ("body", "partner") if k in rows[0]]
    wide = all(c in rows[0] for c in ("h1", "h2", "s1", "s2"))
    if not wide:
        _need(path, rows, ["h0", "height_level", "s"])
    else:
        _need(path, rows, ["h0"])
    results, records = [], []
    for kv, idx in _groups(path, rows, keys).items():
        sub = [rows[i] for i in idx]
        cond = _condition(keys, kv)
        label = _slug(*kv) or "all"
        keep = np.ones(len(sub), dtype=bool)
        if args.band is not None:
            _need(path, rows, ["lateral"])
            keep = band_mask(_col(path, sub, "lateral", scale), args.band * scale)
        h0 = _col(path, sub, "h0", scale)
        if wide:
            h1, h2 = _col(path, sub, "h1", scale), _col(path, sub, "h2", scale)
            s1, s2 = _col(path, sub, "s1", scale), _col(path, sub, "s2", scale)
            try:
                res = restitution_pairs(h0, h1, h2, s1, s2, g=args.g, keep=keep, plate_angle=angle)
            except ConfigError as exc:   # throw index -> CSV row
                raise ConfigError(f"{path} (group {label}; throw i is data row i + 1 of the group): {exc}") from None
            s = res.summary
            out = {"group": label, "condition": cond, "method": "per_throw_pairs", "e": s.mean,
                   **s.to_dict(), "n_discarded": int((~keep).sum())}
            results.append(out)
            geom = {}
            for name, arr in (("h0", h0), ("h1", h1), ("h2", h2)):
                if np.allclose(arr[keep], arr[keep][0], rtol=1e-9, atol=0):
                    geom[name] = float(arr[keep][0])
            c = {**cond, **geom, "plate_angle": angle}
            records.append(Record("inclined_plate", c, "restitution", args.source or f"lab readings {path.name}",
                                  value=s.mean, cv_percent=None if s.n < 2 else s.cv_percent,
                                  sd=None if s.n < 2 else s.sd, uncertainty=None if s.n < 2 else s.sem,
                                  n_repeats=s.n, id=_slug("e", label),
                                  note="per-throw pairs (s1, s2 of the same throw)"))
            if {"h0", "h1", "h2"} <= set(geom):
                for name, arr in (("landing_distance_s1", s1), ("landing_distance_s2", s2)):
                    a = arr[keep]
                    records.append(Record("inclined_plate", c, name, records[-1].source, value=float(a.mean()),
                                          sd=float(a.std(ddof=1)) if a.size > 1 else None,
                                          uncertainty=float(a.std(ddof=1) / math.sqrt(a.size)) if a.size > 1 else None,
                                          n_repeats=int(a.size), id=_slug(name.replace("landing_distance", "s"), label)))
        else:
            level = _col(path, sub, "height_level", scale)
            s = _col(path, sub, "s", scale)
            h0k, level, s = h0[keep], level[keep], s[keep]
            levels = np.unique(level)
            if levels.size != 2:
                raise ConfigError(f"{path} (group {label}): height_level has {levels.size} distinct values "
                                  f"{levels.tolist()}; allowed: exactly 2 (h1 and h2)")
            if not np.allclose(h0k, h0k[0], rtol=1e-9, atol=0):
                raise ConfigError(f"{path} (group {label}): h0 varies ({h0k.min()}..{h0k.max()}); "
                                  "the mean-of-groups method needs one fall height")
            h1, h2 = levels
            res = restitution_mean_of_groups(h0k[0], h1, s[level == h1], h2, s[level == h2], g=args.g,
                                             plate_angle=angle)
            z = float(_st.norm.ppf(0.975))
            out = {"group": label, "condition": cond, "method": "mean_of_groups", **res.to_dict(),
                   "ci95": [res.e - z * res.sem, res.e + z * res.sem], "n_discarded": int((~keep).sum())}
            results.append(out)
            c = {**cond, "h0": float(h0k[0]), "h1": float(h1), "h2": float(h2), "plate_angle": angle}
            src = args.source or f"lab readings {path.name}"
            records.append(Record("inclined_plate", c, "restitution", src, value=res.e,
                                  uncertainty=res.sem if math.isfinite(res.sem) else None, n_repeats=res.n,
                                  id=_slug("e", label),
                                  note=f"mean of groups: e from mean s1 ({res.s1.n} throws at h1) and mean s2 "
                                       f"({res.s2.n} throws at h2); uncertainty propagated from both means"))
            for name, summ in (("landing_distance_s1", res.s1), ("landing_distance_s2", res.s2)):
                records.append(Record("inclined_plate", c, name, src, value=summ.mean,
                                      sd=None if summ.n < 2 else summ.sd,
                                      uncertainty=None if summ.n < 2 else summ.sem, n_repeats=summ.n,
                                      id=_slug(name.replace("landing_distance", "s"), label)))
    return results, records


def _format_restitution(r):
    head = f"restitution [{r['group']}]"
    if r["method"] == "per_throw_pairs":
        return (f"{head}: e = {r['mean']:.3f}  (sd {r['sd'] if r['sd'] is None else round(r['sd'], 4)}, "
                f"CV {r['cv_percent'] if r['cv_percent'] is None else round(r['cv_percent'], 2)} %, "
                f"95 % CI {_fmt_ci(r['ci95'])}, n = {r['n']} throws, {r['n_discarded']} off-band), per-throw pairs")
    return (f"{head}: e = {r['e']:.3f}  (sem {r['sem']:.4f}, 95 % CI {_fmt_ci(r['ci95'])}, "
            f"n = {r['s1']['n']} + {r['s2']['n']} throws at h1 = {r['h1']:.4g} m, h2 = {r['h2']:.4g} m, "
            f"{r['n_discarded']} off-band), mean of groups")


def _fmt_ci(ci):
    return "n/a" if ci[0] is None else f"[{ci[0]:.4g}, {ci[1]:.4g}]"


def _friction(path, rows, args):
    col = next((c for c in ("angle_deg", "alpha_deg", "angle") if c in rows[0]), None)
    if col is None:
        raise ConfigError(f"{path}: column 'angle_deg' (tilt angle at slide onset, deg) missing; found {list(rows[0])}")
    keys = [k for k in ("body", "partner") if k in rows[0]]
    extra = {}
    if args.tilt_rate is not None:
        extra["tilt_rate"] = check_range("--tilt-rate", args.tilt_rate, *TILT_RATE_RANGE, low_open=True)
    results, records = [], []
    for kv, idx in _groups(path, rows, keys).items():
        sub = [rows[i] for i in idx]
        label = _slug(*kv) or "all"
        res = friction_from_angles(_col(path, sub, col), field=f"{path.name} [{label}] {col}")
        m, a = res.mu_summary, res.angle_summary
        cond = {**_condition(keys, kv), **extra}
        results.append({"group": label, "condition": cond, **res.to_dict()})
        src = args.source or f"lab readings {path.name}"
        for obs, summ, rid in (("friction", m, "mu"), ("slide_onset_angle", a, "alpha")):
            records.append(Record("incline_sliding", dict(cond), obs, src, value=summ.mean,
                                  sd=None if summ.n < 2 else summ.sd,
                                  cv_percent=None if summ.n < 2 else summ.cv_percent,
                                  uncertainty=None if summ.n < 2 else summ.sem, n_repeats=summ.n,
                                  id=_slug(rid, label), note="mu = tan(alpha) per trial, then averaged"
                                  if obs == "friction" else None))
    return results, records


def _format_friction(r):
    m = r["mu"]
    return (f"friction [{r['group']}]: mu = {m['mean']:.3f}  (sd {_r(m['sd'])}, CV {_r(m['cv_percent'], 2)} %, "
            f"95 % CI {_fmt_ci(m['ci95'])}, range {r['range'][0]:.3f}-{r['range'][1]:.3f}, n = {m['n']}; "
            f"tilt angle {r['angle_deg']['mean']:.2f} deg)")


def _r(x, nd=4):
    return "n/a" if x is None else round(x, nd)


def _density(path, rows, args):
    _need(path, rows, ["mass", "volume"])
    keys = [k for k in ("material",) if k in rows[0]]
    results, records = [], []
    for kv, idx in _groups(path, rows, keys).items():
        sub = [rows[i] for i in idx]
        label = _slug(*kv) or "all"
        res = density_from_displacement(_col(path, sub, "mass", MASS[args.mass_unit]),
                                        _col(path, sub, "volume", VOLUME[args.volume_unit]))
        s = res.summary
        results.append({"group": label, "condition": _condition(keys, kv), "observable": args.observable,
                        **res.to_dict()})
        records.append(Record("density", _condition(keys, kv), args.observable,
                              args.source or f"lab readings {path.name}", value=s.mean,
                              sd=None if s.n < 2 else s.sd, cv_percent=None if s.n < 2 else s.cv_percent,
                              uncertainty=None if s.n < 2 else s.sem, n_repeats=s.n, id=_slug("rho", label),
                              note="mass / displaced volume per sample, then averaged"))
    return results, records


def _format_density(r):
    return (f"{r['observable']} [{r['group']}]: rho = {r['mean']:.2f} kg/m^3  (sd {_r(r['sd'], 2)}, "
            f"CV {_r(r['cv_percent'], 2)} %, 95 % CI {_fmt_ci(r['ci95'])}, n = {r['n']})")


TESTS = {"restitution": (_restitution, _format_restitution), "friction": (_friction, _format_friction),
         "density": (_density, _format_density)}


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="warpdem lab", description="Lab readings to the study's statistics and "
                                "measurement records.")
    p.add_argument("test", choices=list(TESTS))
    p.add_argument("file", type=Path, help="CSV of readings (see `warpdem.measure.cli` for columns)")
    p.add_argument("--out", type=Path, help="write measurement records (YAML) here")
    p.add_argument("--append", action="store_true", help="add to an existing --out file")
    p.add_argument("--json", action="store_true", help="print results as JSON")
    p.add_argument("--source", help="source text for the records (default: the file name)")
    p.add_argument("--length-unit", choices=list(LENGTH), default="m")
    p.add_argument("--band", type=float, help="restitution: discard throws with |lateral| > BAND (length unit)")
    p.add_argument("--g", type=float, default=G, help="gravity, m/s^2")
    p.add_argument("--plate-angle", type=float, default=int(PLATE_ANGLE), metavar="DEG",
                   help="restitution: the plate's angle from the horizontal [deg, 20 to 80] (default 45)")
    p.add_argument("--tilt-rate", type=float, metavar="DEG_PER_S",
                   help="friction: the rate the plate was tilted at [deg/s], recorded in the condition")
    p.add_argument("--mass-unit", choices=list(MASS), default="kg")
    p.add_argument("--volume-unit", choices=list(VOLUME), default="m3")
    p.add_argument("--observable", choices=["particle_density", "bulk_density"], default="particle_density")
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(sys.argv[1:] if argv is None else argv)
    compute, fmt = TESTS[args.test]
    try:
        if args.append and not args.out:
            raise ConfigError("--append needs --out FILE")
        rows = read_table(args.file)
        results, records = compute(args.file, rows, args)
        if args.out:
            if args.append and args.out.exists():
                new_ids = {r.id for r in records}
                records = [r for r in load_records(args.out) if r.id not in new_ids] + records
            save_records(args.out, records, description=f"warpdem lab {args.test} {args.file.name}")
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps({"test": args.test, "file": str(args.file), "results": results,
                          "records_written": str(args.out) if args.out else None}, indent=2))
    else:
        for r in results:
            print(fmt(r))
        if args.out:
            print(f"records written to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
