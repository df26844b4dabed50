"""`warpdem measure pile FILE`: the angle of repose and shape of a pile from particle positions.

    warpdem measure pile FILE [--json] [--frame N | --step N] [--z0 Z] [--axis mass|apex|X,Y]
                              [--n-sectors 16] [--fit-range 0.2 0.8] [--option KEY=VALUE ...]
                              [--keep-carried]
                              [--records OUT.yaml [--append] --condition KEY=VALUE ...
                               [--source TEXT] [--id-prefix TEXT] [--cv-percent P --n-repeats N]]

FILE is one of (told apart by content, not by name):
* a CSV with a header row x,y,z,r[,type][,mass] (names case-blind, `radius` for r; # lines are
  comments): sphere centres and radii in m, an optional type label per sphere and an optional
  mass [kg] (default: proportional to r^3);
* a LIGGGHTS / LAMMPS text dump (`dump custom ... id type x y z radius`, or `diameter`; an
  optional `mass` column): the last snapshot, or the one at timestep --step;
* a warpdem results.h5: the last frame, or --frame N (negative counts from the end); the
  spheres of active clumps, each with its share of its clump's mass, types by name. Clumps still
  inside a raised cylinder wall, above its rim, are left out as the cylinder-lift experiment does
  (--keep-carried keeps them).

The pile is measured by warpdem.measure.pile.measure_pile_robust, the function the cylinder-lift
experiment uses, with its defaults. --z0 is the floor height (default: the lowest upward plane
wall of a results file, else the lowest sphere bottom, min(z - r)); --axis the pile's vertical
axis (default "mass": the mass-weighted centre in xy). --option passes any other keyword of
measure_pile (e.g. --option bin_width=0.004 --option sector_shape=wedge).

Output: a summary, or with --json the observables under the experiment's names
(angle_of_repose, angle_of_repose_sd, pile_height, base_radius, pile_height_r25, pile_height_r50,
pile_height_r75 (h at 0.25, 0.5, 0.75 of the base radius), toe_fraction_<type>,
core_fraction_<type>) and the height profile h(r) (height_profile: r, h, h_sd), as the
experiment reports them. --records writes measurement records (warpdem.measure.records) for
`warpdem gap`: angle_of_repose (its sd: the sd over the sectors), pile_height, base_radius,
pile_height_r25, _r50, _r75, height_profile (to the last radial bin with particles) and, with types whose name contains
"leaf", toe_leaf_fraction and core_leaf_fraction; the condition comes from --condition
(keys as the gap diagnosis simulates them: lift_speed, diameter, ...).

Exit status: 0 done, 2 bad input (one line `error: ...` naming the file, line, column or option),
1 any other failure (`error: ...`; --debug shows the traceback).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path

import numpy as np
import yaml

from warpdem.errors import ConfigError
from warpdem.experiments.conditions import SCHEMAS, check_condition
from warpdem.fileio import read_user_text
from warpdem.measure.pile import PROFILE_OBSERVABLES

HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
CSV_COLUMNS = {"x": "x", "y": "y", "z": "z", "r": "r", "radius": "r", "type": "type", "mass": "mass"}
#: --condition keys: the cylinder lift's condition schema (warpdem.experiments.conditions)
CONDITION_KEYS = list(SCHEMAS["cylinder_lift"])


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise ConfigError(f"{self.prog}: {message}")


# ----------------------------------------------------------------------------- readers

def read_particle_csv(path: Path) -> dict:
    """Spheres from a CSV (header x,y,z,r[,type][,mass]): centres, radii, types, masses."""
    text = read_user_text(path, what="particle CSV", expected="a CSV of spheres (x,y,z,r[,type][,mass])")
    numbered = [(k + 1, ln) for k, ln in enumerate(text.splitlines())
                if ln.strip() and not ln.lstrip().startswith("#")]
    if not numbered:
        raise ConfigError(f"{path}: no header row (expected x,y,z,r[,type][,mass])")
    head_line, head = numbered[0]
    names = [c.strip().lower() for c in next(csv.reader([head]))]
    unknown = [c for c in names if c not in CSV_COLUMNS]
    if unknown:
        raise ConfigError(f"{path}: line {head_line}: column {unknown[0]!r} is not one of "
                          f"['x', 'y', 'z', 'r' (or 'radius'), 'type', 'mass']")
    canon = [CSV_COLUMNS[c] for c in names]
    dup = [c for c in set(canon) if canon.count(c) > 1]
    if dup:
        raise ConfigError(f"{path}: line {head_line}: column {dup[0]!r} is given twice")
    missing = [c for c in ("x", "y", "z", "r") if c not in canon]
    if missing:
        raise ConfigError(f"{path}: line {head_line}: column(s) {missing} missing; found {names}")
    rows = numbered[1:]
    if not rows:
        raise ConfigError(f"{path}: header but no particles")
    n = len(rows)
    num = {c: np.empty(n) for c in ("x", "y", "z", "r", "mass") if c in canon}
    types = [] if "type" in canon else None
    for k, (lineno, line) in enumerate(rows):
        fields = [f.strip() for f in next(csv.reader([line]))]
        if len(fields) != len(canon):
            raise ConfigError(f"{path}: line {lineno}: {len(fields)} values, the header names {len(canon)} "
                              f"columns ({','.join(names)})")
        for col, name, value in zip(canon, names, fields):
            if col == "type":
                if not value:
                    raise ConfigError(f"{path}: line {lineno}, column {name!r} is empty")
                types.append(value)
                continue
            try:
                v = float(value)
            except ValueError:
                raise ConfigError(f"{path}: line {lineno}, column {name!r} = {value!r} is not a number") from None
            if not math.isfinite(v):
                raise ConfigError(f"{path}: line {lineno}, column {name!r} = {value!r} is not finite")
            if col == "r" and not v > 0:
                raise ConfigError(f"{path}: line {lineno}, column {name!r} = {value!r} is outside the "
                                  f"allowed range (0, inf)")
            if col == "mass" and v < 0:
                raise ConfigError(f"{path}: line {lineno}, column {name!r} = {value!r} is outside the "
                                  f"allowed range [0, inf)")
            num[col][k] = v
    return {"centres": np.column_stack([num["x"], num["y"], num["z"]]), "radii": num["r"],
            "masses": num.get("mass"), "types": None if types is None else np.asarray(types),
            "type_names": None if types is None else list(dict.fromkeys(types)), "floor_z": None,
            "source": {"format": "csv", "path": str(path), "rows": n}}


def read_particle_dump(path: Path, step: int | None) -> dict:
    from warpdem.io.liggghts import dump_spheres, read_dump, select_snapshot

    snap = select_snapshot(read_dump(path), step, source=str(path))
    sph = dump_spheres(snap, source=str(path))
    masses = None
    if "mass" in snap.columns:
        masses = snap.columns["mass"]
        if not (masses >= 0).all():
            raise ConfigError(f"{path}: timestep {snap.timestep}: column 'mass' has negative values")
    types = None if sph["types"] is None else sph["types"].astype(str)
    return {"centres": sph["centres"], "radii": sph["radii"], "masses": masses, "types": types,
            "type_names": None if types is None else [str(t) for t in np.unique(sph["types"])],
            "floor_z": None, "source": {"format": "liggghts-dump", "path": str(path), "timestep": snap.timestep}}


def read_particle_results(path: Path, frame: int | None, keep_carried: bool) -> dict:
    from warpdem.io.hdf5 import ResultsReader, quat_rotate
    from warpdem.measure.pile import carried_clumps

    try:
        reader = ResultsReader(path)
    except (OSError, ValueError, KeyError, RuntimeError) as exc:
        # h5py reports damage in HDF5's words, as OSError, KeyError or RuntimeError
        msg = " ".join(str(exc).strip("'\"").split())
        raise ConfigError(msg if msg.startswith(str(path)) else f"{path}: not a readable warpdem results file: {msg}") from None
    with reader as r:
        if r.n_frames == 0:
            raise ConfigError(f"{path}: the results file has no frames")
        i = -1 if frame is None else int(frame)
        if not -r.n_frames <= i < r.n_frames:
            raise ConfigError(f"{path}: --frame {frame} is outside the allowed range "
                              f"[{-r.n_frames}, {r.n_frames - 1}] ({r.n_frames} frames)")
        j = i % r.n_frames
        fr = r.frame(j)
        st = r.static
        time_s = float(r.times[j])
    active = fr.get("active", np.ones(st.nc, np.uint8)).astype(np.int64)
    keep = active == 1
    carried = np.zeros(st.nc, bool)
    floor_z = None
    poses = fr["wall_pose"]
    for k, wall in enumerate(st.walls):
        pose = poses[k].astype(np.float64) if k < len(poses) else np.array([0, 0, 0, 0, 0, 0, 1.0])
        origin = np.asarray(wall.get("origin", (0, 0, 0)), np.float64)
        normal = np.asarray(wall.get("normal", (0, 0, 1)), np.float64)
        o_now = quat_rotate(pose[3:], origin) + pose[:3]
        n_now = quat_rotate(pose[3:], normal)
        if wall["kind"] == "plane" and n_now[2] > 0.999 * np.linalg.norm(n_now):
            floor_z = o_now[2] if floor_z is None else min(floor_z, o_now[2])
        if wall["kind"] == "cylinder" and not keep_carried and o_now[2] > origin[2] + 1e-12:
            carried |= carried_clumps(fr["clump_position"], active, float(wall["radius"]), o_now[2], o_now[:2])
    keep &= ~carried
    sph = keep[st.sphere_clump]
    if not sph.any():
        raise ConfigError(f"{path}: frame {j} has no active particles")
    counts = np.bincount(st.sphere_clump, minlength=st.nc)
    masses = (st.clump_mass / np.maximum(counts, 1))[st.sphere_clump]
    names = np.asarray(st.type_names)
    types = names[st.sphere_type]
    return {"centres": fr["sphere_position"][sph].astype(np.float64), "radii": st.sphere_radius[sph],
            "masses": masses[sph], "types": types[sph], "type_names": list(st.type_names), "floor_z": floor_z,
            "source": {"format": "warpdem-results", "path": str(path), "frame": j, "time": time_s,
                       "carried_clumps": int(carried.sum())}}


def read_particles(path, *, frame: int | None = None, step: int | None = None, keep_carried: bool = False) -> dict:
    """Spheres of a CSV, LIGGGHTS dump or warpdem results file (told apart by content)."""
    from warpdem.io.liggghts import looks_like_dump

    path = Path(path)
    if not path.exists():
        raise ConfigError(f"{path}: no such file")
    if not path.is_file():
        raise ConfigError(f"{path}: not a regular file (a CSV, a LIGGGHTS dump or a warpdem results.h5)")
    with open(path, "rb") as fh:
        magic = fh.read(8)
    if magic == HDF5_SIGNATURE:
        if step is not None:
            raise ConfigError(f"{path}: --step is for LIGGGHTS dumps; a results file takes --frame")
        return read_particle_results(path, frame, keep_carried)
    if frame is not None:
        raise ConfigError(f"{path}: --frame is for warpdem results files; a dump takes --step")
    if looks_like_dump(path):
        return read_particle_dump(path, step)
    if step is not None:
        raise ConfigError(f"{path}: --step is for LIGGGHTS dumps, and this file is not one (no 'ITEM: TIMESTEP')")
    return read_particle_csv(path)


# ------------------------------------------------------------------------------ measure

def _parse_axis(text: str):
    if text in ("mass", "apex"):
        return text
    parts = text.split(",")
    try:
        xy = [float(p) for p in parts]
    except ValueError:
        xy = []
    if len(xy) != 2 or not all(math.isfinite(v) for v in xy):
        raise ConfigError(f"--axis = {text!r}: allowed are mass, apex or X,Y (two numbers in m)")
    return tuple(xy)


def _parse_options(items) -> dict:
    import inspect

    from warpdem.measure.pile import measure_pile

    allowed = [p for p in inspect.signature(measure_pile).parameters
               if p not in ("centres", "radii", "masses", "types", "z0")]
    out = {}
    for item in items or ():
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep or key not in allowed:
            raise ConfigError(f"--option {item!r}: expected KEY=VALUE with KEY one of {allowed}")
        try:
            value = yaml.safe_load(raw)   # plain data only: numbers, strings, lists
        except yaml.YAMLError:
            raise ConfigError(f"--option {item!r}: {raw!r} is not a number, word or [list]") from None
        if not isinstance(value, (int, float, str, list)) or isinstance(value, bool):
            raise ConfigError(f"--option {item!r}: {raw!r} is not a number, word or [list]")
        out[key] = tuple(value) if isinstance(value, list) else value
    return out


def measure_particles(parts: dict, *, z0: float | None = None, measure: dict | None = None) -> dict:
    """Measure read particles: {"pile": PileMeasurement, "fallback", "observables", "z0",
    "height_profile"} with the observables under the cylinder-lift experiment's names."""
    from warpdem.measure.pile import measure_pile_robust, pile_observables

    c, r = parts["centres"], parts["radii"]
    if z0 is None:
        z0 = parts["floor_z"] if parts.get("floor_z") is not None else float((c[:, 2] - r).min())
    pile, fallback = measure_pile_robust(c, r, parts.get("masses"), parts.get("types"), z0=float(z0),
                                         measure=measure)
    obs = pile_observables(pile, parts.get("type_names") or ())
    return {"pile": pile, "fallback": fallback, "observables": obs, "z0": float(z0),
            "height_profile": {"r": pile.profile_r, "h": pile.profile_h, "h_sd": pile.profile_h_sd}}


def _finite_or_none(x):
    if isinstance(x, dict):
        return {k: _finite_or_none(v) for k, v in x.items()}
    if isinstance(x, (list, tuple, np.ndarray)):
        return [_finite_or_none(v) for v in np.asarray(x).tolist()] if isinstance(x, np.ndarray) else \
            [_finite_or_none(v) for v in x]
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(float(x)) else None
    if isinstance(x, np.integer):
        return int(x)
    return x


def result_json(parts: dict, res: dict) -> dict:
    pile = res["pile"]
    return _finite_or_none({
        "source": parts["source"], "n_spheres": int(len(parts["radii"])), "z0": res["z0"],
        "axis_xy": pile.axis_xy, "observables": res["observables"], "height_profile": res["height_profile"],
        "n_valid_sectors": pile.n_valid_sectors, "sector_angle_deg": pile.sector_angle_deg,
        "measure_params": pile.params, "measure_fallback": res["fallback"]})


# ------------------------------------------------------------------------------ records

def _parse_conditions(items) -> dict:
    cond = {}
    for item in items or ():
        key, sep, raw = item.partition("=")
        key, raw = key.strip(), raw.strip()
        if not sep or not key or not raw:
            raise ConfigError(f"--condition {item!r}: expected KEY=VALUE")
        if key not in CONDITION_KEYS:
            raise ConfigError(f"--condition {item!r}: {key!r} is not one of {list(CONDITION_KEYS)}")
        if key in cond:
            raise ConfigError(f"--condition {key} is given twice")
        cond[key] = raw
    return check_condition("cylinder_lift", cond, where="--condition")


def pile_records(res: dict, condition: dict, source: str, id_prefix: str, cv_percent=None,
                 n_repeats=None) -> list:
    """Measurement records (warpdem.measure.records) of one measured pile."""
    from warpdem.measure.records import validate_record

    obs, pile = res["observables"], res["pile"]
    base = {"experiment": "cylinder_lift", "condition": dict(condition), "source": source}
    if cv_percent is not None:
        base["cv_percent"] = cv_percent
    if n_repeats is not None:
        base["n_repeats"] = n_repeats
    raw = []
    angle = {**base, "id": f"{id_prefix}angle_of_repose", "observable": "angle_of_repose",
             "value": obs["angle_of_repose"]}
    sd = obs.get("angle_of_repose_sd")
    if cv_percent is None and sd is not None and math.isfinite(sd) and sd > 0:
        angle["sd"] = sd
        angle["note"] = f"sd: over the {pile.n_valid_sectors} sectors of this pile"
    raw.append(angle)
    for name in ("pile_height", "base_radius"):
        raw.append({**base, "id": f"{id_prefix}{name}", "observable": name, "value": obs[name]})
    for name in PROFILE_OBSERVABLES:   # h(r) at fixed fractions of the base radius
        if math.isfinite(obs.get(name, float("nan"))):
            raw.append({**base, "id": f"{id_prefix}{name}", "observable": name, "value": obs[name]})
    h, rr = np.asarray(pile.profile_h), np.asarray(pile.profile_r)
    filled = np.flatnonzero(h > 0)
    if filled.size:
        k = int(filled[-1]) + 1
        raw.append({**base, "id": f"{id_prefix}height_profile", "observable": "height_profile",
                    "value": h[:k].tolist(), "coordinate": rr[:k].tolist(), "coordinate_name": "r",
                    "coordinate_unit": "m"})
    for where in ("toe", "core"):
        leaf = [v for k2, v in obs.items() if k2.startswith(f"{where}_fraction_") and "leaf" in k2]
        if leaf and all(math.isfinite(v) for v in leaf):
            raw.append({**base, "id": f"{id_prefix}{where}_leaf_fraction", "observable": f"{where}_leaf_fraction",
                        "value": float(np.sum(leaf))})
    return [validate_record(d, i) for i, d in enumerate(raw)]


def write_records(path: Path, records: list, append: bool) -> Path:
    from warpdem.measure.records import load_records, save_records

    if append and path.exists():
        old = load_records(path)
        new_ids = {r.id for r in records}
        records = [r for r in old if r.id not in new_ids] + records
    return save_records(path, records, description="pile measurements by warpdem measure pile")


# ---------------------------------------------------------------------------------- main

def _summary(parts: dict, res: dict) -> str:
    o, src = res["observables"], parts["source"]
    where = {"csv": "", "liggghts-dump": f" (timestep {src.get('timestep')})",
             "warpdem-results": f" (frame {src.get('frame')}, t = {src.get('time', float('nan')):.4g} s)"}[src["format"]]
    lines = [f"{src['path']}{where}: {len(parts['radii'])} spheres, floor z0 = {res['z0']:.6g} m",
             f"angle_of_repose  {o['angle_of_repose']:.3f} deg (sd over {res['pile'].n_valid_sectors} sectors "
             f"{o['angle_of_repose_sd']:.3f})",
             f"pile_height      {o['pile_height']:.6g} m", f"base_radius      {o['base_radius']:.6g} m"]
    lines += [f"{k:<16} {o[k]:.6g} m" for k in PROFILE_OBSERVABLES if k in o]
    lines += [f"{k:<16} {v:.4f}" for k, v in o.items() if k.startswith(("toe_", "core_"))]
    if res["fallback"]:
        lines.append(f"flat pile: measured with {res['fallback']['params']}")
    return "\n".join(lines)


def build_parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="warpdem measure pile", description=__doc__.split("\n")[0])
    ap.add_argument("file", help="CSV (x,y,z,r[,type]), LIGGGHTS dump or warpdem results.h5")
    ap.add_argument("--json", action="store_true", help="print the result as JSON")
    ap.add_argument("--frame", type=int, help="results.h5: frame index (default: the last; negative from the end)")
    ap.add_argument("--step", type=int, help="dump: timestep (default: the last snapshot)")
    ap.add_argument("--z0", type=float, help="floor height [m] (default: floor wall, else min(z - r))")
    ap.add_argument("--axis", default=None, help="pile axis: mass (default), apex or X,Y [m]")
    ap.add_argument("--n-sectors", type=int, help="azimuthal sectors (default 16)")
    ap.add_argument("--fit-range", type=float, nargs=2, metavar=("LO", "HI"),
                    help="fit the surface between LO H and HI H (default 0.2 0.8)")
    ap.add_argument("--option", action="append", metavar="KEY=VALUE", help="any other measure_pile keyword")
    ap.add_argument("--keep-carried", action="store_true",
                    help="results.h5: keep clumps inside a raised cylinder above its rim")
    ap.add_argument("--records", metavar="OUT.yaml", help="write measurement records there")
    ap.add_argument("--append", action="store_true", help="--records: add to an existing file (same ids replaced)")
    ap.add_argument("--condition", action="append", metavar="KEY=VALUE",
                    help=f"--records: the test condition, KEY one of {list(CONDITION_KEYS)}")
    ap.add_argument("--source", help="--records: where the pile comes from (default: the file name)")
    ap.add_argument("--id-prefix", default=None, help="--records: record id prefix (default: FILE's stem + _)")
    ap.add_argument("--cv-percent", type=float, help="--records: stated CV of one reading [%%], every record")
    ap.add_argument("--n-repeats", type=int, help="--records: readings behind each value")
    ap.add_argument("--debug", action="store_true", help="show the traceback of an unexpected failure")
    return ap


def run(argv) -> int:
    args = build_parser().parse_args(argv)
    measure = _parse_options(args.option)
    if args.axis is not None:
        measure["axis"] = _parse_axis(args.axis)
    if args.n_sectors is not None:
        measure["n_sectors"] = args.n_sectors
    if args.fit_range is not None:
        measure["fit_range"] = tuple(args.fit_range)
    if args.z0 is not None and not math.isfinite(args.z0):
        raise ConfigError(f"--z0 = {args.z0!r} is not a finite number")
    record_opts = [o for o in ("append", "condition", "source", "id_prefix", "cv_percent", "n_repeats")
                   if getattr(args, o) not in (None, False)]
    condition = {}
    if args.records is None and record_opts:
        raise ConfigError(f"--{record_opts[0].replace('_', '-')} needs --records OUT.yaml")
    if args.records is not None:
        condition = _parse_conditions(args.condition)
        if not condition:
            raise ConfigError("--records needs the test condition: --condition KEY=VALUE (e.g. "
                              "--condition diameter=0.16 --condition lift_speed=0.05)")
        if args.cv_percent is not None and not (math.isfinite(args.cv_percent) and args.cv_percent >= 0):
            raise ConfigError(f"--cv-percent = {args.cv_percent!r} is outside the allowed range [0, inf)")
        if args.n_repeats is not None and args.n_repeats < 1:
            raise ConfigError(f"--n-repeats = {args.n_repeats} is outside the allowed range [1, inf)")
        out_dir = Path(args.records).resolve().parent
        if not out_dir.is_dir():
            raise ConfigError(f"--records {args.records}: folder {out_dir} does not exist")
    parts = read_particles(args.file, frame=args.frame, step=args.step, keep_carried=args.keep_carried)
    res = measure_particles(parts, z0=args.z0, measure=measure)
    if args.records is not None:
        prefix = args.id_prefix if args.id_prefix is not None else f"{Path(args.file).stem}_"
        recs = pile_records(res, condition, args.source or f"warpdem measure pile {Path(args.file).name}",
                            prefix, args.cv_percent, args.n_repeats)
        write_records(Path(args.records), recs, args.append)
    if args.json:
        print(json.dumps(result_json(parts, res), indent=1))
    else:
        print(_summary(parts, res))
        if args.records is not None:
            print(f"wrote {len(recs)} record(s) to {args.records}")
    return 0


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv
    if not argv or argv[0] in ("-h", "--help"):
        print("usage: warpdem measure pile FILE [options]   (warpdem measure pile --help)")
        return 0 if argv else 2
    if argv[0] != "pile":
        print(f"error: warpdem measure: unknown subcommand {argv[0]!r}; allowed: ['pile']", file=sys.stderr)
        return 2
    try:
        return run(argv[1:])
    except ConfigError as exc:
        print(f"error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    except Exception as exc:   # noqa: BLE001 - one line for the user, the traceback on --debug
        if debug:
            raise
        print(f"error: {type(exc).__name__}: {' '.join(str(exc).split())}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
