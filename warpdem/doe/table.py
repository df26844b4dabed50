"""CSV tables: read into columns, write atomically (warpdem.fileio)."""

from __future__ import annotations

import csv
import io
import math
import os
from pathlib import Path
from typing import Iterable, Mapping, Sequence

import numpy as np

from warpdem.csvtable import read_csv
from warpdem.errors import ConfigError
from warpdem.fileio import atomic_write_text


def write_text_atomic(path: str | os.PathLike, text: str) -> Path:
    return atomic_write_text(path, text, newline="")


def write_csv_atomic(path, rows: Sequence[Mapping], columns: Sequence[str] | None = None) -> Path:
    """Rows of dicts -> CSV; columns default to the union of keys in first-seen order."""
    if columns is None:
        columns = []
        for r in rows:
            for k in r:
                if k not in columns:
                    columns.append(k)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(columns), extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in columns})
    return write_text_atomic(path, buf.getvalue())


def read_csv_rows(path) -> list[dict[str, str]]:
    """The data rows of a CSV table (warpdem.csvtable.read_csv: duplicated or unnamed columns,
    missing or extra cells, binary content are errors naming the file and line; `#` comment
    lines and a UTF-8 BOM are accepted). Each row's `.line` is its line in the file."""
    return read_csv(path, what="table file")[1]


def numeric_columns(rows: list[dict[str, str]], names: Iterable[str], path="table",
                    finite: bool = False) -> dict[str, np.ndarray]:
    """Float arrays for the named columns; errors name the column, line, row and value.
    finite: NaN and +-inf cells are errors too."""
    out = {}
    for name in names:
        if rows and name not in rows[0]:
            raise ConfigError(f"{path}: column {name!r} not found; columns are {list(rows[0])}")
        vals = []
        for i, r in enumerate(rows):
            at = f"line {r.line}, " if getattr(r, "line", 0) else ""
            try:
                v = float(r[name])
            except (TypeError, ValueError):
                raise ConfigError(f"{path}: {at}column {name!r}, row {i + 1} = {r[name]!r} is not a number") from None
            if finite and not math.isfinite(v):
                raise ConfigError(f"{path}: {at}column {name!r}, row {i + 1} = {r[name]!r} is not a finite number")
            vals.append(v)
        out[name] = np.asarray(vals, dtype=float)
    return out
