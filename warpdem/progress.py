"""One progress bar over all the simulations of a study (a calibration chain, a gap study).

    [calibrate] 02_ascent   |#########...........| 27/61 simulations, 0 failed, 3 min 10 s, ETA 4 min

On a terminal the line is redrawn in place (at most every `redraw_s`); elsewhere (CI logs,
`make demo | tee`) a plain line is printed when another `every_percent` of the total is done, the
stage changes, or `every_s` seconds passed, so a log stays a few dozen lines long. It goes to
stderr, leaving stdout to results.

The ETA is the remaining simulations at the rate of those completed in this invocation (done
now / elapsed since the first one started), so parallel jobs count and simulations read back
from an earlier run (`reused`) do not make it optimistic. A total that is not yet known exactly
(the Box-Behnken stage's size depends on the screening) is shown with "~"; a study whose size
is not known at all (a gap diagnosis: as many simulations as its fits take) passes total=None and
shows its counts without a bar or an ETA.

Pure Python: no Warp, no terminal library.
"""

from __future__ import annotations

import math
import sys
import time
from typing import Callable, TextIO

WARP_VERBOSE_ENV = "WARPDEM_WARP_VERBOSE"


def quiet_warp(verbose: bool | None = None) -> None:
    """Switch off Warp's init banner and module-load lines (one per kernel module and process)
    unless asked for: verbose=True, or the environment variable WARPDEM_WARP_VERBOSE=1 (which
    subprocesses and spawned workers inherit). Warnings and errors stay on. Call before the
    first kernel runs."""
    import os

    import warp as wp

    if verbose is None:
        verbose = os.environ.get(WARP_VERBOSE_ENV, "").strip().lower() in ("1", "true", "yes", "on")
    if hasattr(wp.config, "log_level"):      # Warp with log levels no longer reads `quiet`
        wp.config.log_level = wp.LOG_INFO if verbose else wp.LOG_WARNING
    wp.config.quiet = not verbose


def format_duration(seconds: float) -> str:
    """3 s, 2 min 05 s, 1 h 04 min: coarse enough to read at a glance."""
    if seconds is None or not math.isfinite(seconds) or seconds < 0:
        return "?"
    s = int(round(seconds))
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s // 3600} h {(s % 3600) // 60:02d} min"


class Progress:
    """Counts of a study's simulations and the line that shows them.

    total: planned simulations, None when unknown (may change: set_total); label: the prefix, e.g. "calibrate";
    clock: seconds (time.monotonic; tests pass a fake one); tty: redraw in place (default: the
    stream is a terminal).
    """

    def __init__(self, total: int | None, label: str = "", stream: TextIO | None = None,
                 clock: Callable[[], float] = time.monotonic, tty: bool | None = None,
                 every_percent: float = 10.0, every_s: float = 30.0, redraw_s: float = 0.5,
                 width: int = 20, unit: str = "simulations"):
        self.label, self.unit, self.width = label, unit, int(width)
        self.stream = stream if stream is not None else sys.stderr
        self.clock = clock
        if tty is None:
            isatty = getattr(self.stream, "isatty", None)
            tty = bool(isatty and isatty())
        self.tty = tty
        self.every_percent, self.every_s, self.redraw_s = float(every_percent), float(every_s), float(redraw_s)
        self.total, self.estimated = None, False
        self.set_total(total)
        self.done = self.failed = self.reused = 0
        self.stage = ""
        self.t_start = self.clock()          # the time shown: since the study began here
        self.t_first: float | None = None   # when the first simulation of this invocation started
        self._last_t: float | None = None
        self._last_step = -1
        self._last_stage = None
        self._drawn = False
        self.lines: list[str] = []          # every line written (plain mode), for the caller's log

    # -- counts -----------------------------------------------------------------------------
    def set_total(self, total: int | None, estimated: bool = False):
        """The planned count (shown with the next line, not a line of its own); None: unknown."""
        self.total = None if total is None else max(int(total), 0)
        self.estimated = bool(estimated)

    def set_stage(self, name: str):
        self.stage = str(name)
        self._show()

    def started(self):
        """A simulation of this invocation started (the ETA's clock starts at the first)."""
        if self.t_first is None:
            self.t_first = self.clock()

    def update(self, done: int | None = None, failed: int | None = None, reused: int | None = None):
        """Absolute counts over the whole study (done includes failed and reused ones)."""
        if done is not None:
            self.done = int(done)
        if failed is not None:
            self.failed = int(failed)
        if reused is not None:
            self.reused = int(reused)
        self._show()

    def advance(self, n: int = 1, failed: int = 0, reused: int = 0):
        self.update(self.done + n, self.failed + failed, self.reused + reused)

    # -- the numbers shown ------------------------------------------------------------------
    def elapsed(self) -> float:
        return 0.0 if self.t_first is None else self.clock() - self.t_first

    def eta(self) -> float | None:
        """Seconds left at this invocation's rate; None before one simulation has completed."""
        run_now = self.done - self.reused
        if self.total is None or run_now <= 0 or self.t_first is None:
            return None
        elapsed = self.elapsed()
        if elapsed <= 0:
            return None
        return max(self.total - self.done, 0) * elapsed / run_now

    def text(self, bar: bool = True) -> str:
        total = None if self.total is None else f"~{self.total}" if self.estimated else str(self.total)
        parts = []
        if self.label:
            parts.append(f"[{self.label}]")
        if self.stage:
            parts.append(self.stage)
        if bar and total is not None:
            frac = min(self.done / self.total, 1.0) if self.total else 0.0
            n = int(round(frac * self.width))
            parts.append("|" + "#" * n + "." * (self.width - n) + "|")
        counts = (f"{self.done} {self.unit}" if total is None else f"{self.done}/{total} {self.unit}") \
            + f", {self.failed} failed"
        if self.reused:
            counts += f", {self.reused} reused"
        eta = self.eta() if self.total is not None and self.done < self.total else None
        parts.append(counts + f", {format_duration(self.clock() - self.t_start)}"
                     + (f", ETA {'~' if self.estimated else ''}{format_duration(eta)}" if eta is not None else ""))
        return " ".join(parts)

    # -- output -----------------------------------------------------------------------------
    def _step(self) -> int:
        if not self.total or self.every_percent <= 0:     # unknown or empty: on the interval only
            return 0
        return int(100.0 * min(self.done / self.total, 1.0) // self.every_percent)

    def _show(self, force: bool = False):
        now = self.clock()
        if self.tty:
            if force or self._last_t is None or now - self._last_t >= self.redraw_s or self.stage != self._last_stage:
                self.stream.write("\r\x1b[2K" + self.text())
                self.stream.flush()
                self._drawn, self._last_t, self._last_stage = True, now, self.stage
            return
        step = self._step()
        due = (force or self._last_t is None or step != self._last_step or self.stage != self._last_stage
               or now - self._last_t >= self.every_s)
        if due:
            line = self.text(bar=False)
            self.lines.append(line)
            self.stream.write(line + "\n")
            self.stream.flush()
            self._last_t, self._last_step, self._last_stage = now, step, self.stage

    def print(self, text: str, file: TextIO | None = None):
        """A log line (to stdout by default) that the bar does not garble: on a terminal the bar
        is cleared first and redrawn after it."""
        out = file if file is not None else sys.stdout
        if self.tty and self._drawn:
            self.stream.write("\r\x1b[2K")
            self.stream.flush()
        out.write(text + "\n")
        out.flush()
        if self.tty and self._drawn:
            self._show(force=True)

    def tick(self):
        """Call now and then while waiting: the plain line every `every_s` seconds, the bar's clock."""
        self._show()

    def close(self):
        """The final state, on its own line (nothing when nothing was shown: a study stopped
        before its first stage, e.g. by a config error, leaves no empty bar behind)."""
        if not self.lines and not self._drawn:
            return
        if self.tty:
            self._show(force=True)
            self.stream.write("\n")
            self.stream.flush()
        elif self.lines and self.lines[-1] == self.text(bar=False):
            return
        else:
            self._show(force=True)
