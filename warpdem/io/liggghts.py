"""LIGGGHTS / LAMMPS particle files: `read_data` input files and text dumps, read and written.

Data file (``read_data``), ``atom_style granular``::

    title line
    <blank>
    N atoms
    K atom types
    xlo xhi xlo xhi
    ylo yhi ylo yhi
    zlo zhi zlo zhi
    <blank>
    Atoms            (an optional "# granular" comment may follow)
    <blank>
    id type diameter density x y z [ix iy iz]
    ...
    Velocities       (optional)
    <blank>
    id vx vy vz omegax omegay omegaz

Dump (``dump custom`` / ``write_dump ... custom``), any number of snapshots::

    ITEM: TIMESTEP
    1000
    ITEM: NUMBER OF ATOMS
    N
    ITEM: BOX BOUNDS ff ff ff
    xlo xhi
    ylo yhi
    zlo zhi
    ITEM: ATOMS id type x y z radius ...
    <N rows of numbers, one column per name>

Readers validate what they read (a bad line raises ConfigError naming the file, the line number
and what was expected) and never evaluate anything from the file. Writers write atomically.
Units are whatever the LIGGGHTS input uses; warpdem's are SI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from warpdem.errors import ConfigError
from warpdem.fileio import atomic_write_text, read_user_text

#: columns of a granular Atoms row, in order (image flags ix iy iz may follow)
DATA_ATOM_COLUMNS = ("id", "type", "diameter", "density", "x", "y", "z")
#: columns of a granular Velocities row
DATA_VELOCITY_COLUMNS = ("id", "vx", "vy", "vz", "omegax", "omegay", "omegaz")
_HEADER_COUNTS = ("atoms", "atom types")


def _read_lines(path: Path) -> list[str]:
    return read_user_text(path, what="LIGGGHTS file", expected="a LIGGGHTS dump or data file").splitlines()


def _numbers(path: Path, lineno: int, text: str, n: int | None, what: str) -> list[float]:
    fields = text.split()
    if n is not None and len(fields) < n:
        raise ConfigError(f"{path}: line {lineno}: {what} needs {n} numbers, got {len(fields)}: {text.strip()!r}")
    out = []
    for j, f in enumerate(fields[:n] if n is not None else fields):
        try:
            v = float(f)
        except ValueError:
            raise ConfigError(f"{path}: line {lineno}, column {j + 1}: {f!r} is not a number ({what})") from None
        if not math.isfinite(v):
            raise ConfigError(f"{path}: line {lineno}, column {j + 1}: {f!r} is not finite ({what})")
        out.append(v)
    return out


# ----------------------------------------------------------------------------- data files

@dataclass
class DataFile:
    """Particles of a granular `read_data` file. positions (n,3), diameters (n,), densities (n,),
    types (n,) int >= 1, ids (n,) int; velocities / angular_velocities (n,3) or None; box
    ((xlo, xhi), (ylo, yhi), (zlo, zhi)); n_types: the declared atom-type count."""

    positions: np.ndarray
    diameters: np.ndarray
    densities: np.ndarray
    types: np.ndarray
    ids: np.ndarray
    box: tuple
    n_types: int
    title: str = ""
    velocities: np.ndarray | None = None
    angular_velocities: np.ndarray | None = None

    @property
    def radii(self) -> np.ndarray:
        return 0.5 * self.diameters


def _box_bounds(box) -> tuple:
    b = np.asarray(box, dtype=np.float64)
    if b.shape == (3,):          # (lx, ly, lz) from the origin
        b = np.column_stack([np.zeros(3), b])
    if b.shape != (3, 2) or not np.isfinite(b).all() or not (b[:, 1] > b[:, 0]).all():
        raise ConfigError(f"box = {np.asarray(box).tolist()!r}: expected (lx, ly, lz) > 0 or "
                          "((xlo, xhi), (ylo, yhi), (zlo, zhi)) with lo < hi")
    return tuple((float(lo), float(hi)) for lo, hi in b)


def write_data(path, positions, diameters, densities, *, box, types=None, n_types: int | None = None,
               velocities=None, angular_velocities=None, title: str = "warpdem particles") -> Path:
    """Write a granular `read_data` file (atomically). diameters / densities: (n,) or scalar;
    types (n,) ints >= 1 (default 1); n_types default max(types); box (lx, ly, lz) or
    ((xlo, xhi), ...). velocities and angular_velocities, if given, go to a Velocities section."""
    path = Path(path)
    x = np.asarray(positions, dtype=np.float64)
    if x.ndim != 2 or x.shape[1] != 3:
        raise ConfigError(f"positions has shape {x.shape}, expected (n, 3)")
    n = x.shape[0]
    d = np.broadcast_to(np.asarray(diameters, dtype=np.float64), (n,))
    rho = np.broadcast_to(np.asarray(densities, dtype=np.float64), (n,))
    t = np.ones(n, np.int64) if types is None else np.broadcast_to(np.asarray(types), (n,)).astype(np.int64)
    if n and (t < 1).any():
        raise ConfigError(f"types[{int(np.flatnonzero(t < 1)[0])}] < 1: LIGGGHTS atom types start at 1")
    nt = int(t.max()) if n_types is None and n else int(n_types or 1)
    if n and t.max() > nt:
        raise ConfigError(f"n_types = {nt} is smaller than the largest type {int(t.max())}")
    for name, a in (("positions", x), ("diameters", d), ("densities", rho)):
        if not np.isfinite(a).all():
            raise ConfigError(f"{name} holds non-finite values")
    if n and not ((d > 0).all() and (rho > 0).all()):
        raise ConfigError("diameters and densities must be > 0")
    (xlo, xhi), (ylo, yhi), (zlo, zhi) = _box_bounds(box)
    title = " ".join(str(title).split()) or "warpdem particles"
    lines = [f"{title}\n\n{n} atoms\n{nt} atom types\n\n",
             f"{xlo!r} {xhi!r} xlo xhi\n{ylo!r} {yhi!r} ylo yhi\n{zlo!r} {zhi!r} zlo zhi\n\nAtoms\n\n"]
    lines += [f"{k + 1} {tk} {dk!r} {rk!r} {p[0]!r} {p[1]!r} {p[2]!r}\n"
              for k, (tk, dk, rk, p) in enumerate(zip(t.tolist(), d.tolist(), rho.tolist(), x.tolist()))]
    if velocities is not None or angular_velocities is not None:
        v = np.zeros((n, 3)) if velocities is None else np.asarray(velocities, np.float64).reshape(n, 3)
        w = np.zeros((n, 3)) if angular_velocities is None else np.asarray(angular_velocities, np.float64).reshape(n, 3)
        if not (np.isfinite(v).all() and np.isfinite(w).all()):
            raise ConfigError("velocities / angular_velocities hold non-finite values")
        lines.append("\nVelocities\n\n")
        lines += [f"{k + 1} {a[0]!r} {a[1]!r} {a[2]!r} {b[0]!r} {b[1]!r} {b[2]!r}\n"
                  for k, (a, b) in enumerate(zip(v.tolist(), w.tolist()))]
    atomic_write_text(path, "".join(lines))
    return path


def read_data(path) -> DataFile:
    """Read a granular `read_data` file (header counts, box, Atoms and optional Velocities)."""
    path = Path(path)
    lines = _read_lines(path)
    if not lines:
        raise ConfigError(f"{path}: empty file")
    counts: dict[str, int] = {}
    bounds: dict[str, tuple] = {}
    sections: dict[str, int] = {}
    i = 1
    while i < len(lines):
        text = lines[i].split("#", 1)[0].strip()
        i += 1
        if not text:
            continue
        words = text.split()
        if words[0] in ("Atoms", "Velocities", "Masses"):
            sections[words[0]] = i          # rows start after this line (blank line skipped below)
            i = _skip_section(lines, i)
            continue
        if words[0][0].isalpha() or words[0] in ("Bonds", "Angles"):
            raise ConfigError(f"{path}: line {i}: section {words[0]!r} is not supported; allowed: "
                              "Atoms, Velocities, Masses")
        tail = " ".join(w for w in words if not _is_number(w))
        if tail in _HEADER_COUNTS:
            vals = [w for w in words if _is_number(w)]
            if len(vals) != 1 or not float(vals[0]).is_integer() or float(vals[0]) < 0:
                raise ConfigError(f"{path}: line {i}: {text!r}: expected one integer count >= 0")
            counts[tail] = int(float(vals[0]))
        elif tail in ("xlo xhi", "ylo yhi", "zlo zhi"):
            lo, hi = _numbers(path, i, text, 2, tail)
            if not hi > lo:
                raise ConfigError(f"{path}: line {i}: {tail} = {lo!r} {hi!r}: need lo < hi")
            bounds[tail[0]] = (lo, hi)
        elif tail in ("xy xz yz", "extra bond per atom", "extra angle per atom") or tail.endswith("types"):
            continue   # tilt factors and counts of features granular runs do not use
        else:
            raise ConfigError(f"{path}: line {i}: header line {text!r} is not understood")
    for key in _HEADER_COUNTS:
        if key not in counts:
            raise ConfigError(f"{path}: header has no '{key}' line")
    missing = [a for a in "xyz" if a not in bounds]
    if missing:
        raise ConfigError(f"{path}: header has no {', '.join(f'{a}lo {a}hi' for a in missing)} line")
    n = counts["atoms"]
    if "Atoms" not in sections and n:
        raise ConfigError(f"{path}: no Atoms section ({n} atoms declared)")
    rows = _section_rows(path, lines, sections.get("Atoms"), n, len(DATA_ATOM_COLUMNS), "Atoms",
                         DATA_ATOM_COLUMNS)
    ids = rows[:, 0].astype(np.int64)
    _check_ids(path, "Atoms", rows[:, 0])
    order = np.argsort(ids)
    rows = rows[order]
    types = rows[:, 1]
    if not (np.equal(types, np.round(types)).all() and (types >= 1).all() and (types <= counts["atom types"]).all()):
        k = int(np.flatnonzero(~((types >= 1) & (types <= counts["atom types"]) & (types == np.round(types))))[0])
        raise ConfigError(f"{path}: Atoms: atom id {int(rows[k, 0])} has type {float(types[k]):g}, allowed: integers "
                          f"1..{counts['atom types']}")
    if n and not ((rows[:, 2] > 0).all() and (rows[:, 3] > 0).all()):
        k = int(np.flatnonzero(~((rows[:, 2] > 0) & (rows[:, 3] > 0)))[0])
        raise ConfigError(f"{path}: Atoms: atom id {int(rows[k, 0])}: diameter {float(rows[k, 2])!r} and density "
                          f"{float(rows[k, 3])!r} must be > 0")
    out = DataFile(positions=rows[:, 4:7].copy(), diameters=rows[:, 2].copy(), densities=rows[:, 3].copy(),
                   types=types.astype(np.int64), ids=ids[order], box=(bounds["x"], bounds["y"], bounds["z"]),
                   n_types=counts["atom types"], title=lines[0].strip())
    if "Velocities" in sections:
        vel = _section_rows(path, lines, sections["Velocities"], n, len(DATA_VELOCITY_COLUMNS), "Velocities",
                            DATA_VELOCITY_COLUMNS)
        _check_ids(path, "Velocities", vel[:, 0])
        vel = vel[np.argsort(vel[:, 0])]
        if not np.array_equal(vel[:, 0].astype(np.int64), out.ids):
            raise ConfigError(f"{path}: Velocities: atom ids differ from the Atoms section's")
        out.velocities, out.angular_velocities = vel[:, 1:4].copy(), vel[:, 4:7].copy()
    return out


def _is_number(w: str) -> bool:
    try:
        float(w)
        return True
    except ValueError:
        return False


def _skip_section(lines, i):
    """Index of the first line after the section body starting at line index i."""
    while i < len(lines) and not lines[i].strip():
        i += 1
    while i < len(lines) and lines[i].strip() and not lines[i].strip()[0].isalpha():
        i += 1
    return i


def _section_rows(path, lines, start, n, ncol, name, colnames) -> np.ndarray:
    if not n:
        return np.zeros((0, ncol))
    i = start
    while i < len(lines) and not lines[i].strip():
        i += 1
    rows = []
    while i < len(lines) and lines[i].strip() and not lines[i].strip()[0].isalpha():
        text = lines[i].split("#", 1)[0]
        vals = _numbers(path, i + 1, text, ncol, f"{name} row: {' '.join(colnames)}")
        rows.append(vals[:ncol])
        i += 1
    if len(rows) != n:
        raise ConfigError(f"{path}: {name} section has {len(rows)} rows, the header declares {n} atoms")
    return np.asarray(rows, dtype=np.float64)


def _check_ids(path, section, ids):
    if not (np.equal(ids, np.round(ids)).all() and (ids >= 1).all()):
        raise ConfigError(f"{path}: {section}: atom ids must be integers >= 1")
    u, c = np.unique(ids, return_counts=True)
    if (c > 1).any():
        raise ConfigError(f"{path}: {section}: atom id {int(u[c > 1][0])} appears {int(c[c > 1][0])} times")


# ----------------------------------------------------------------------------------- dumps

@dataclass
class DumpSnapshot:
    """One snapshot of a text dump: timestep, box ((lo, hi) x 3), box flags (e.g. "ff ff ff"),
    and columns {name: (n,) float64} in file order (sorted by id when an id column exists)."""

    timestep: int
    box: tuple
    columns: dict = field(default_factory=dict)
    box_flags: str = "ff ff ff"

    @property
    def n_atoms(self) -> int:
        return len(next(iter(self.columns.values()))) if self.columns else 0

    def vector(self, *names: str) -> np.ndarray:
        missing = [n for n in names if n not in self.columns]
        if missing:
            raise ConfigError(f"dump snapshot at timestep {self.timestep} has no column(s) {missing}; "
                              f"present: {list(self.columns)}")
        return np.column_stack([self.columns[n] for n in names])


def looks_like_dump(path) -> bool:
    """True if the file's first non-blank line is a dump's `ITEM: TIMESTEP` header."""
    try:
        with open(path, encoding="utf-8", errors="replace") as fh:
            for line in fh:
                if line.strip():
                    return line.strip().startswith("ITEM: TIMESTEP")
    except OSError:
        return False
    return False


def read_dump(path) -> list[DumpSnapshot]:
    """Every snapshot of a text dump, in file order (see the module docstring for the layout)."""
    path = Path(path)
    lines = _read_lines(path)
    snaps: list[DumpSnapshot] = []
    i = 0

    def expect(prefix: str) -> str:
        nonlocal i
        while i < len(lines) and not lines[i].strip():
            i += 1
        if i >= len(lines) or not lines[i].startswith(prefix):
            got = repr(lines[i].strip()) if i < len(lines) else "the end of the file"
            raise ConfigError(f"{path}: line {i + 1}: expected {prefix!r}, got {got}")
        i += 1
        return lines[i - 1][len(prefix):].strip()

    def value_line(what: str, n: int) -> list[float]:
        nonlocal i
        if i >= len(lines):
            raise ConfigError(f"{path}: line {i + 1}: expected {what}, got the end of the file")
        vals = _numbers(path, i + 1, lines[i], n, what)
        i += 1
        return vals

    while True:
        while i < len(lines) and not lines[i].strip():
            i += 1
        if i >= len(lines):
            break
        expect("ITEM: TIMESTEP")
        (ts,) = value_line("the timestep (one integer)", 1)
        if not ts.is_integer():
            raise ConfigError(f"{path}: line {i}: timestep {ts!r} is not an integer")
        expect("ITEM: NUMBER OF ATOMS")
        (n,) = value_line("the number of atoms (one integer)", 1)
        if not (n.is_integer() and n >= 0):
            raise ConfigError(f"{path}: line {i}: number of atoms {n!r} is not an integer >= 0")
        n = int(n)
        flags = expect("ITEM: BOX BOUNDS")
        if "xy" in flags.split():
            raise ConfigError(f"{path}: line {i}: triclinic boxes ({flags!r}) are not supported")
        box = tuple(tuple(value_line(f"{a}lo {a}hi", 2)[:2]) for a in "xyz")
        cols = expect("ITEM: ATOMS").split()
        if not cols:
            raise ConfigError(f"{path}: line {i}: 'ITEM: ATOMS' names no columns")
        dup = [c for c in set(cols) if cols.count(c) > 1]
        if dup:
            raise ConfigError(f"{path}: line {i}: column {dup[0]!r} appears twice in 'ITEM: ATOMS'")
        if i + n > len(lines):
            raise ConfigError(f"{path}: timestep {int(ts)}: {n} atoms declared but the file ends after "
                              f"{len(lines) - i} row(s)")
        data = np.empty((n, len(cols)))
        for k in range(n):
            fields = lines[i + k].split()
            if len(fields) != len(cols):
                raise ConfigError(f"{path}: line {i + k + 1}: {len(fields)} values, 'ITEM: ATOMS' names "
                                  f"{len(cols)} columns ({' '.join(cols)})")
            data[k] = _numbers(path, i + k + 1, lines[i + k], len(cols), "atom row")
        i += n
        if "id" in cols:
            j = cols.index("id")
            _check_ids(path, f"timestep {int(ts)}", data[:, j])
            data = data[np.argsort(data[:, j], kind="stable")]
        snaps.append(DumpSnapshot(timestep=int(ts), box=box, box_flags=flags,
                                  columns={c: data[:, k].copy() for k, c in enumerate(cols)}))
    if not snaps:
        raise ConfigError(f"{path}: no snapshot (a dump starts with 'ITEM: TIMESTEP')")
    return snaps


def write_dump(path, snapshots) -> Path:
    """Write snapshots (a DumpSnapshot or a list of them) as a text dump, atomically. Integer
    columns (id, type, ix, ...) holding whole numbers are written as integers, others with repr."""
    path = Path(path)
    if isinstance(snapshots, DumpSnapshot):
        snapshots = [snapshots]
    out = []
    for s in snapshots:
        cols = list(s.columns)
        if not cols:
            raise ConfigError(f"dump snapshot at timestep {s.timestep} has no columns")
        arrays = [np.asarray(s.columns[c], dtype=np.float64).reshape(-1) for c in cols]
        n = arrays[0].size
        if any(a.size != n for a in arrays):
            raise ConfigError(f"dump snapshot at timestep {s.timestep}: columns have different lengths")
        for c, a in zip(cols, arrays):
            if not np.isfinite(a).all():
                raise ConfigError(f"dump snapshot at timestep {s.timestep}: column {c!r} holds non-finite values")
            if any(ch.isspace() for ch in c) or not c:
                raise ConfigError(f"dump column name {c!r} is empty or has white space")
        as_int = [c in ("id", "type", "mol", "ix", "iy", "iz") and np.equal(a, np.round(a)).all()
                  for c, a in zip(cols, arrays)]
        (xlo, xhi), (ylo, yhi), (zlo, zhi) = _box_bounds(s.box)
        out.append(f"ITEM: TIMESTEP\n{int(s.timestep)}\nITEM: NUMBER OF ATOMS\n{n}\n"
                   f"ITEM: BOX BOUNDS {s.box_flags}\n{xlo!r} {xhi!r}\n{ylo!r} {yhi!r}\n{zlo!r} {zhi!r}\n"
                   f"ITEM: ATOMS {' '.join(cols)}\n")
        cells = [[str(int(v)) for v in a.tolist()] if ii else [repr(v) for v in a.tolist()]
                 for a, ii in zip(arrays, as_int)]
        out += [" ".join(row) + "\n" for row in zip(*cells)]
    atomic_write_text(path, "".join(out))
    return path


def dump_spheres(snapshot: DumpSnapshot, source="dump") -> dict:
    """Sphere centres (n,3), radii (n,) and types (n,) or None from a snapshot: positions from
    x y z (or unwrapped xu yu zu), radius from `radius` (or `diameter` / 2)."""
    cols = snapshot.columns
    pos = next((names for names in (("x", "y", "z"), ("xu", "yu", "zu")) if all(n in cols for n in names)), None)
    if pos is None:
        raise ConfigError(f"{source}: timestep {snapshot.timestep} has no x y z (or xu yu zu) columns; "
                          f"present: {list(cols)}")
    if "radius" in cols:
        r = cols["radius"]
    elif "diameter" in cols:
        r = 0.5 * cols["diameter"]
    else:
        raise ConfigError(f"{source}: timestep {snapshot.timestep} has no radius (or diameter) column; "
                          f"present: {list(cols)}")
    bad = np.flatnonzero(~(r > 0))
    if bad.size:
        who = f"atom id {int(cols['id'][bad[0]])}" if "id" in cols else f"row {int(bad[0]) + 1}"
        raise ConfigError(f"{source}: timestep {snapshot.timestep}, {who}: radius {float(r[bad[0]])!r} must be > 0")
    types = cols["type"].astype(np.int64) if "type" in cols else None
    return {"centres": snapshot.vector(*pos), "radii": np.asarray(r, np.float64).copy(), "types": types}


def select_snapshot(snapshots: list[DumpSnapshot], step: int | None, source="dump") -> DumpSnapshot:
    """The snapshot at timestep `step`, or the last one when step is None."""
    if step is None:
        return snapshots[-1]
    for s in snapshots:
        if s.timestep == step:
            return s
    steps = [s.timestep for s in snapshots]
    shown = steps if len(steps) <= 10 else steps[:5] + ["..."] + steps[-5:]
    raise ConfigError(f"{source}: --step {step} is not in the dump; timesteps present: {shown}")


__all__ = ["DataFile", "DumpSnapshot", "read_data", "write_data", "read_dump", "write_dump", "dump_spheres",
           "select_snapshot", "looks_like_dump"]
