"""Values that cost seconds to compute and are asked for again by every run of a sweep (the
exact-restitution damping ratio, a clump's voxel-integrated mass properties), kept on disk
between processes: one small JSON file per value under $WARPDEM_CACHE_DIR (default
~/.cache/warpdem), in a section named by a hash of the computing functions' source and by the
versions of the libraries they use, so that an edited computation never reads what its earlier
version stored. JSON writes a float as its shortest round-trip repr, so a value read back is
the same float that was stored: a cache hit returns the bits a fresh computation gives, and
caching changes no result. An unreadable file is ignored (and replaced by the next store); a
cache that cannot be written only costs time.
"""

from __future__ import annotations

import functools
import hashlib
import inspect
import json
import logging
import os
from pathlib import Path

log = logging.getLogger(__name__)


def cache_dir() -> Path:
    """$WARPDEM_CACHE_DIR, or ~/.cache/warpdem."""
    env = os.environ.get("WARPDEM_CACHE_DIR")
    return Path(env) if env else Path.home() / ".cache" / "warpdem"


@functools.lru_cache(maxsize=None)
def source_fingerprint(*functions) -> str:
    """12 hex digits of a hash of the functions' source code (the cache section of what they compute)."""
    h = hashlib.sha256()
    for f in functions:
        h.update(inspect.getsource(f).encode())
    return h.hexdigest()[:12]


def cache_path(section: str, name: str) -> Path:
    return cache_dir() / section / f"{name}.json"


def load_json(section: str, name: str) -> dict | None:
    """The stored document, or None when there is none or it cannot be read."""
    path = cache_path(section, name)
    try:
        doc = json.loads(path.read_text())
    except FileNotFoundError:
        return None
    except (OSError, ValueError) as err:
        log.warning("ignoring unreadable cache file %s (%s)", path, err)
        return None
    if not isinstance(doc, dict):
        log.warning("ignoring cache file %s: not a JSON object", path)
        return None
    return doc


def store_json(section: str, name: str, doc: dict):
    """Write doc atomically (a concurrent reader sees the old file or the new one, never half)."""
    from warpdem.fileio import atomic_write_json

    path = cache_path(section, name)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_json(path, doc)
    except OSError as err:  # a read-only home: compute each time
        log.debug("cache file %s not written (%s)", path, err)
