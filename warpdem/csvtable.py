"""Strict CSV reading for every table warpdem reads (lab readings, DOE tables).

A table is a header row and data rows. Refused, each with a ConfigError naming the file, the
line (the file's own line number, comment and blank lines counted) and the column: a file that
is not UTF-8 text (binary content, a NUL byte), a missing header, a column without a name, two
columns with the same name (a silently dropped factor otherwise), a row with fewer cells than
the header, a row with more (non-empty) cells than the header. Accepted: a UTF-8 byte-order
mark, `\\r\\n` line ends, blank lines and, where the caller allows them, comment lines whose
first character (after blanks) is `#`. Quoted cells may span lines; a row's line is the line
it starts on.
"""

from __future__ import annotations

import csv
import os
from pathlib import Path


from warpdem.errors import ConfigError
from warpdem.fileio import read_user_text

#: the largest table read (a DOE table of 10^5 points is ~20 MB); more is not a table of ours
MAX_BYTES = 256 * 2**20


class CsvRow(dict):
    """One data row: {column: cell text}, with the file line it starts on as `.line`."""

    line: int = 0


def read_csv(path: str | os.PathLike, *, what: str = "table file", comments: bool = True,
             normalise=None) -> tuple[list[str], list[CsvRow]]:
    """(header, rows) of a CSV file, checked as the module docstring says.

    comments: skip lines starting with `#`; normalise: applied to each header name (and cells
    stripped of surrounding blanks) before the duplicate check, e.g. str.lower for case-blind
    names."""
    path = Path(path)
    text = read_user_text(path, what=what, expected="a CSV table", max_bytes=MAX_BYTES)
    lines = text.splitlines(keepends=True)
    state = {"next": 0, "in_row": False, "start": 0}

    def feed():
        # gives the csv reader physical lines; skips blank and comment lines between rows only
        # (inside a quoted cell that spans lines they are part of the cell)
        while state["next"] < len(lines):
            ln = lines[state["next"]]
            state["next"] += 1
            if not state["in_row"]:
                stripped = ln.strip()
                if not stripped or (comments and stripped.startswith("#")):
                    continue
                state["start"] = state["next"]
                state["in_row"] = True
            yield ln

    reader = csv.reader(feed(), strict=True)
    header: list[str] | None = None
    rows: list[CsvRow] = []
    while True:
        try:
            cells = next(reader)
        except StopIteration:
            break
        except csv.Error as exc:
            raise ConfigError(f"{path}, line {state['start']}: not valid CSV ({exc})") from None
        state["in_row"] = False
        line = state["start"]
        if header is None:
            header = [c.strip() for c in cells]
            if normalise is not None:
                header = [normalise(c) for c in header]
            for j, name in enumerate(header):
                if not name:
                    raise ConfigError(f"{path}, line {line}: header column {j + 1} has no name; "
                                      f"header is {header}")
                if name in header[:j]:
                    raise ConfigError(f"{path}, line {line}: header column {j + 1} {name!r} repeats "
                                      f"column {header.index(name) + 1}; each column name once")
            continue
        if len(cells) < len(header):
            raise ConfigError(f"{path}, line {line}: {len(cells)} cells, the header has {len(header)}; "
                              f"column {header[len(cells)]!r} is missing")
        extra = [c for c in cells[len(header):] if c.strip()]
        if extra:
            raise ConfigError(f"{path}, line {line}: {len(cells)} cells, the header has {len(header)}; "
                              f"extra cell(s) {extra} beyond column {header[-1]!r}")
        row = CsvRow((name, cell.strip()) for name, cell in zip(header, cells))
        row.line = line
        rows.append(row)
    if header is None:
        raise ConfigError(f"{what} {str(path)!r} has no header row")
    return header, rows
