"""What every run records about itself: warpdem version, git revision, seed, host."""

from __future__ import annotations

import hashlib
import os
import platform
import subprocess
import time
from pathlib import Path

from warpdem import __version__


def git_revision(start: str | os.PathLike | None = None) -> str:
    """The git revision of the warpdem checkout (with "-dirty" if modified), or "unknown"."""
    here = Path(start) if start else Path(__file__).resolve().parent
    try:
        rev = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True,
                             text=True, timeout=5)
        if rev.returncode != 0:
            return "unknown"
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                               capture_output=True, text=True, timeout=5)
        return rev.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def run_metadata(seed: int | None = None) -> dict:
    """A flat dict of provenance attributes for HDF5 files, JSON results and reports."""
    return {
        "warpdem_version": __version__,
        "git_revision": git_revision(),
        "seed": -1 if seed is None else int(seed),
        "host": platform.node(),
        "python": platform.python_version(),
        "created_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }


#: warpdem modules no simulation imports (statistics, the gap diagnosis' maths, reports, command
#: lines; tests/test_run_info.py checks a simulation loads none of them): a change there changes
#: no simulated result, so it leaves the fingerprint that cached simulations and checkpoints are
#: matched by unchanged, and improving an analysis does not re-run hours of simulation
ANALYSIS_ONLY = ("doe/", "calibrate/chain.py", "calibrate/cli.py", "calibrate/report.py",
                 "gap/cli.py", "gap/core.py", "gap/diagnose.py", "gap/next.py", "gap/report.py",
                 "gap/validate.py")


def fingerprint_files() -> list[tuple[Path, Path]]:
    """(root, path) of every file code_fingerprint hashes, in order."""
    import warpdem
    from warpdem.app import CONF_DIR

    out = []
    package = Path(warpdem.__file__).parent
    for root, pattern in ((package, "*.py"), (Path(CONF_DIR), "*.yaml")):
        for path in sorted(root.rglob(pattern)):
            rel = path.relative_to(root).as_posix()
            if root == package and any(rel == a or (a.endswith("/") and rel.startswith(a)) for a in ANALYSIS_ONLY):
                continue
            out.append((root, path))
    return out


def code_fingerprint() -> str:
    """sha256 of warpdem's Python sources (but ANALYSIS_ONLY) and shipped configs (path and content
    of each): what made a simulation's result, whether or not the checkout is committed."""
    import warpdem

    h = hashlib.sha256(warpdem.__version__.encode())
    for root, path in fingerprint_files():
        h.update(str(path.relative_to(root)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]
