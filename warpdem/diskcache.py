"""Values that cost seconds to compute and are asked for again by every run of a sweep (the
exact-restitution damping ratio, a clump's voxel-integrated mass properties), kept on disk
between processes: one small JSON file per value under $WARPDEM_CACHE_DIR (default
~/.cache/warpdem), in a section named by a hash of the computing functions' source and by the
versions of the libraries they use, so that an edited computation never reads what its earlier
version stored. JSON writes a float as its shortest round-trip repr, so a value read back is
the same float that was stored: a cache hit returns the bits a fresh computation gives, and
caching changes no result. Each file holds a sha256 of its own content (`seal`): a file that is
unreadable, not a JSON object, or whose content does not match its checksum (edited, truncated)
is reported (one stderr line naming the file), ignored and replaced by the next store; a file
of an older warpdem, without a checksum, is replaced quietly. A cache that cannot be written
only costs time.
"""

from __future__ import annotations

import functools
import hashlib
import inspect
import json
import logging
import os
import sys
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


CHECKSUM_KEY = "_sha256"


_REPORTED: set[str] = set()


def ignore_entry(path, why: str) -> None:
    """Report a cache file that is not used: one line on stderr naming the file and why (once
    per file and process: a study consults the same file many times)."""
    msg = f"warpdem: warning: ignoring cache file {str(path)!r}: {why}; it is computed again"
    log.debug(msg)
    if str(path) not in _REPORTED:
        _REPORTED.add(str(path))
        print(msg, file=sys.stderr, flush=True)


def _digest(doc: dict) -> str:
    body = {k: v for k, v in doc.items() if k != CHECKSUM_KEY}
    return hashlib.sha256(json.dumps(body, sort_keys=True, allow_nan=True).encode()).hexdigest()


def seal(doc: dict) -> dict:
    """doc with the sha256 of its content added (under CHECKSUM_KEY)."""
    return {**doc, CHECKSUM_KEY: _digest(doc)}


def unseal(doc, path) -> dict | None:
    """doc without its checksum when it is a JSON object whose checksum matches, else None.
    A file without a checksum (written before entries carried one) is computed again quietly;
    a wrong one is reported with ignore_entry."""
    if not isinstance(doc, dict):
        ignore_entry(path, "not a JSON object")
        return None
    if CHECKSUM_KEY not in doc:
        log.info("cache file %s has no checksum (an older warpdem's); computed again", path)
        return None
    if doc[CHECKSUM_KEY] != _digest(doc):
        ignore_entry(path, "its content does not match its checksum (edited or truncated)")
        return None
    return {k: v for k, v in doc.items() if k != CHECKSUM_KEY}


def read_sealed(path) -> dict | None:
    """The sealed JSON document at path, None when there is none or it is not usable (reported)."""
    try:
        doc = json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None
    except (OSError, ValueError) as err:
        ignore_entry(path, f"unreadable ({err})")
        return None
    return unseal(doc, path)


def cache_path(section: str, name: str) -> Path:
    return cache_dir() / section / f"{name}.json"


def load_json(section: str, name: str) -> dict | None:
    """The stored document, or None when there is none or it cannot be used (reported)."""
    return read_sealed(cache_path(section, name))


def store_json(section: str, name: str, doc: dict):
    """Write doc atomically (a concurrent reader sees the old file or the new one, never half)."""
    from warpdem.fileio import atomic_write_json

    path = cache_path(section, name)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_json(path, seal(doc))
    except OSError as err:  # a read-only home: compute each time
        log.debug("cache file %s not written (%s)", path, err)
