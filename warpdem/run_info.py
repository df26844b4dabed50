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


def code_fingerprint() -> str:
    """sha256 of warpdem's Python sources and shipped configs (path and content of each): what
    made a simulation's result, whether or not the checkout is committed."""
    import warpdem
    from warpdem.app import CONF_DIR

    h = hashlib.sha256(warpdem.__version__.encode())
    for root, pattern in ((Path(warpdem.__file__).parent, "*.py"), (Path(CONF_DIR), "*.yaml")):
        for path in sorted(root.rglob(pattern)):
            h.update(str(path.relative_to(root)).encode())
            h.update(path.read_bytes())
    return h.hexdigest()[:16]
