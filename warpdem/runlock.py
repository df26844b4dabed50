"""One run, one folder: an exclusive lock on an output folder.

A run, a DOE sweep, a calibration chain or a gap study holds ``<folder>/.warpdem.lock`` for as
long as it writes into the folder::

    with run_folder(out, what="run", overwrite=False):
        ...   # write results

The lock is an ``flock`` on that file (the kernel releases it when the holder dies, however it
dies); the file names the holder (pid, host, start time, command) so a second run that finds the
folder taken says by whom. A lock file left by a killed holder is a stale lock: it is taken
over and named in a warning. The holder removes the file when it ends. Within one process the
lock is re-entrant (the Hydra callback and the app's ``main`` both take it for one run).

A folder whose run finished (``result.json`` present) is not run into again unless the caller
asks: ``overwrite=True`` (the app: ``overwrite=true``) replaces the run, ``resume`` (the app:
``resume=true``) leaves it as it is and reports it. Overwriting removes the finished run's
``result.json`` and ``metrics.json`` and any checkpoint first, so the folder never shows an old
result beside new frames. An interrupted run's folder (no ``result.json``) is run into again,
which resumes it from its checkpoint when it has one (overwrite starts it afresh instead).

A refusal exits with 1 when another run holds the folder (run-time state: try again later) and
with 2 when the folder holds a finished run (the command asked for something to be changed).
"""

from __future__ import annotations

import atexit
import datetime as _dt
import errno
import fcntl
import json
import logging
import os
import secrets
import socket
import sys
import threading
from contextlib import contextmanager
from pathlib import Path

from warpdem.errors import ConfigError

log = logging.getLogger(__name__)

LOCK_NAME = ".warpdem.lock"
FINISHED_MARKER = "result.json"
# what overwrite removes: the finished run's record and what a resume would continue from
_FINISHED_FILES = ("result.json", "metrics.json", "checkpoint.npz", "results.interrupted.h5")


class FolderLocked(ConfigError):
    """Another live run holds the folder (the message names it); nothing was touched."""

    exit_code = 1


class FolderFinished(ConfigError):
    """The folder holds a finished run and neither overwrite nor resume was asked for."""

    exit_code = 2


_held: dict[str, list] = {}   # realpath -> [fd, depth]
_held_guard = threading.Lock()


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _read_holder(fd: int) -> dict:
    try:
        os.lseek(fd, 0, os.SEEK_SET)
        data = os.read(fd, 65536)
        holder = json.loads(data.decode("utf-8")) if data.strip() else {}
        return holder if isinstance(holder, dict) else {}
    except (OSError, ValueError):
        return {}


def describe_holder(holder: dict) -> str:
    if not holder:
        return "a run that left no details"
    pid = holder.get("pid")
    host = holder.get("host")
    return (f"{holder.get('what', 'run')} pid {pid} on host {host} started at {holder.get('started')}"
            + (f" ({holder.get('command')})" if holder.get("command") else ""))


def holder_of(folder) -> dict | None:
    """The holder recorded in a folder's lock if a live process holds it, else None."""
    path = Path(folder) / LOCK_NAME
    try:
        fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC)
    except OSError:
        return None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except OSError as e:
            if e.errno in (errno.EAGAIN, errno.EACCES, errno.EWOULDBLOCK):
                return _read_holder(fd) or {"pid": None}
            raise
        fcntl.flock(fd, fcntl.LOCK_UN)
        return None
    finally:
        os.close(fd)


def is_locked(folder) -> bool:
    """True while a live process holds ``folder``'s lock (by this process too)."""
    key = os.path.realpath(folder)
    with _held_guard:
        if key in _held:
            return True
    return holder_of(folder) is not None


def _acquire(folder: Path, what: str) -> int:
    path = folder / LOCK_NAME
    for _ in range(20):   # the file can be replaced between open and flock; a few tries settle it
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as e:
            holder = _read_holder(fd)
            os.close(fd)
            if e.errno in (errno.EAGAIN, errno.EACCES, errno.EWOULDBLOCK):
                raise FolderLocked(
                    f"output folder {folder} is in use by {describe_holder(holder)}; one run per "
                    f"folder: wait for it to end or choose another folder") from None
            raise
        try:
            same = os.fstat(fd).st_ino == os.stat(path).st_ino
        except FileNotFoundError:
            same = False
        if not same:   # the holder removed the file as we opened it: try the new one
            os.close(fd)
            continue
        stale = _read_holder(fd)
        if stale:
            host = stale.get("host")
            pid = stale.get("pid")
            if host == socket.gethostname() and isinstance(pid, int) and _pid_alive(pid) and pid != os.getpid():
                why = f"pid {pid} is alive but no longer holds the lock"
            elif host == socket.gethostname():
                why = f"pid {pid} is no longer running"
            else:
                why = "its lock was released"
            log.warning("%s: taking over the stale lock of %s (%s): that run ended without "
                        "finishing; its files are resumed or replaced", folder, describe_holder(stale), why)
        record = {"what": what, "pid": os.getpid(), "host": socket.gethostname(),
                  "started": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="milliseconds"),
                  "command": " ".join(sys.argv)[:500]}
        os.ftruncate(fd, 0)
        os.lseek(fd, 0, os.SEEK_SET)
        os.write(fd, (json.dumps(record) + "\n").encode())
        os.fsync(fd)
        return fd
    raise FolderLocked(f"output folder {folder}: could not take its lock file {path} (it keeps changing)")


def _release(folder: Path, fd: int):
    try:
        os.unlink(folder / LOCK_NAME)   # while still holding it: the next one creates its own
    except FileNotFoundError:
        pass
    finally:
        os.close(fd)


def acquire(folder, *, what: str = "run", overwrite: bool = False, resume: bool = False,
            finished_marker: str | None = FINISHED_MARKER) -> Path:
    """Take ``folder``'s lock (re-entrant in one process); call release(folder) once per call.

    Raises FolderLocked if a live run holds it and FolderFinished if ``finished_marker`` is in
    the folder and neither ``overwrite`` nor ``resume``; neither touches a file of the folder."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    key = os.path.realpath(folder)
    with _held_guard:
        if key in _held:
            _held[key][1] += 1
            return folder
        if overwrite and resume:
            raise FolderFinished(f"output folder {folder}: overwrite=true and resume=true ask for "
                                 f"opposite things; type one of them")
        if finished_marker and (folder / finished_marker).exists() and not (overwrite or resume):
            holder = holder_of(folder)
            if holder is not None:
                raise FolderLocked(f"output folder {folder} is in use by {describe_holder(holder)}; "
                                   f"one run per folder")
            raise FolderFinished(
                f"output folder {folder} holds a finished run ({finished_marker} is there); "
                f"refusing to run into it: type overwrite=true to run it again from the start, "
                f"resume=true to keep it and report its result, or choose another folder")
        fd = _acquire(folder, what)
        if finished_marker and overwrite:
            for name in _FINISHED_FILES:
                try:
                    os.unlink(folder / name)
                except FileNotFoundError:
                    pass
        _held[key] = [fd, 1]
    return folder


def release(folder):
    key = os.path.realpath(folder)
    with _held_guard:
        entry = _held.get(key)
        if entry is None:
            return
        entry[1] -= 1
        if entry[1] == 0:
            del _held[key]
            _release(Path(folder), entry[0])


def hold_until_exit(folder, *, what: str = "run", overwrite: bool = False,
                    finished_marker: str | None = None) -> Path:
    """acquire(folder) for the rest of this process (a command's whole output folder)."""
    acquire(folder, what=what, overwrite=overwrite, finished_marker=finished_marker)
    atexit.register(release, folder)
    return Path(folder)


@contextmanager
def run_folder(folder, *, what: str = "run", overwrite: bool = False, resume: bool = False,
               finished_marker: str | None = FINISHED_MARKER):
    """Hold ``folder``'s lock for the ``with`` block (see acquire)."""
    acquire(folder, what=what, overwrite=overwrite, resume=resume, finished_marker=finished_marker)
    try:
        yield Path(folder)
    finally:
        release(folder)


# ------------------------------------------------------------------------------ folder names

_SUFFIX_ENV = "WARPDEM_RUN_SUFFIX"


def run_suffix() -> str:
    """A short suffix for default output folder names, the same for the whole process tree
    (a sweep's launcher processes resolve the sweep folder again: they must get the same)."""
    s = os.environ.get(_SUFFIX_ENV)
    if not s or not s.isalnum() or len(s) > 32:
        s = f"{os.getpid() % 100000:05d}{secrets.token_hex(2)}"
        os.environ[_SUFFIX_ENV] = s
    return s


def register_resolvers():
    """``${warpdem_run_suffix:}`` for conf/config.yaml's hydra.run.dir and hydra.sweep.dir."""
    from omegaconf import OmegaConf

    if not OmegaConf.has_resolver("warpdem_run_suffix"):
        OmegaConf.register_new_resolver("warpdem_run_suffix", run_suffix, use_cache=True)


# ------------------------------------------------------------------------------ Hydra callback

#: config keys that say how to treat the folder, not what to simulate
RUN_FOLDER_KEYS = ("overwrite", "resume")


def _exit_refused(err: Exception):
    print(f"error: {err}", file=sys.stderr)
    raise SystemExit(getattr(err, "exit_code", 2))


def _first_difference(a, b, prefix: str = "") -> str | None:
    """The first key (dotted) where two plain config trees differ, with both values."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b), key=str):
            if k not in a or k not in b:
                return f"{prefix}{k} ({'absent' if k not in a else repr(a[k])[:80]} there, " \
                       f"{'absent' if k not in b else repr(b[k])[:80]} here)"
            d = _first_difference(a[k], b[k], f"{prefix}{k}.")
            if d is not None:
                return d
        return None
    if a != b:
        return f"{prefix.rstrip('.')} ({repr(a)[:80]} there, {repr(b)[:80]} here)"
    return None


def finished_record(folder: Path, config) -> dict:
    """The finished run's result.json, if it was run with ``config`` (a composed run config,
    the hydra node aside); FolderFinished naming the first difference otherwise."""
    from omegaconf import OmegaConf, open_dict

    path = Path(folder) / FINISHED_MARKER
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
        if not isinstance(record, dict) or not isinstance(record.get("observables"), dict):
            raise ValueError("no observables in it")
    except (OSError, ValueError) as e:
        raise FolderFinished(f"resume=true: {path} cannot be read back ({e}); type overwrite=true to "
                             f"run it again") from None
    here = config.copy()
    with open_dict(here):
        here.pop("hydra", None)
    here = OmegaConf.to_container(here, resolve=True)
    there = record.get("config") if isinstance(record.get("config"), dict) else {}
    drop = set(RUN_FOLDER_KEYS) | {"progress"}
    diff = _first_difference({k: v for k, v in there.items() if k not in drop},
                             {k: v for k, v in here.items() if k not in drop})
    if diff is not None:
        raise FolderFinished(f"resume=true: the finished run in {folder} was run with another config "
                             f"(first difference: {diff}); type overwrite=true to replace it with "
                             f"this one, or choose another folder")
    return record


try:
    from hydra.experimental.callback import Callback as _HydraCallback
except ImportError:   # hydra is a dependency of the app only
    _HydraCallback = object


class HydraRunLock(_HydraCallback):
    """Hydra callback (conf/config.yaml hydra.callbacks): takes the run folder's lock (a
    single run) or the sweep folder's lock (a multirun) before Hydra writes anything there, and
    refuses, touching nothing, when another run holds it or (single run) it holds a finished run
    and neither ``overwrite`` nor ``resume`` is true. ``resume=true`` on a finished run reports
    its result (when it was run with the same config) and ends, writing nothing.
    ``finished_marker: null`` (conf/calibrate/config.yaml) leaves the rerun of a finished run
    to the app (a calibration chain reuses its finished stages)."""

    def __init__(self, what: str = "run", finished_marker: str | None = FINISHED_MARKER, **_):
        self._folder = None
        self._what = str(what)
        self._marker = finished_marker

    def on_run_start(self, config, **kwargs):
        folder = Path(str(config.hydra.run.dir))
        overwrite = bool(config.get("overwrite", False))
        resume = bool(config.get("resume", False))
        try:
            if self._marker is None:
                acquire(folder, what=self._what, finished_marker=None)
                self._folder = folder
                return
            if resume and not any((folder / n).exists() for n in (FINISHED_MARKER, "checkpoint.npz", "results.h5")):
                raise FolderFinished(f"resume=true: {folder} holds no run to resume (no result.json, "
                                     f"checkpoint.npz or results.h5); name the folder of the run to "
                                     f"resume with hydra.run.dir=FOLDER, or leave resume out to start one")
            acquire(folder, what=self._what, overwrite=overwrite, resume=resume, finished_marker=self._marker)
            self._folder = folder
            if resume and (folder / self._marker).exists():
                record = finished_record(folder, config)
                print(f"[warpdem] the run in {folder} finished: nothing to resume; its result:")
                print_observables(record["observables"])
                release(folder)
                self._folder = None
                raise SystemExit(0)
        except (FolderLocked, FolderFinished) as err:
            if self._folder is not None:
                release(self._folder)
                self._folder = None
            _exit_refused(err)

    def on_run_end(self, config, **kwargs):
        if self._folder is not None:
            release(self._folder)
            self._folder = None

    def on_multirun_start(self, config, **kwargs):
        folder = Path(str(config.hydra.sweep.dir))
        try:
            acquire(folder, what=f"{self._what} sweep", finished_marker=None)
        except FolderLocked as err:
            _exit_refused(err)
        self._folder = folder

    def on_multirun_end(self, config, **kwargs):
        self.on_run_end(config)


def print_observables(obs: dict):
    for k, v in obs.items():
        print(f"  {k:32s} {v if not isinstance(v, (int, float)) else f'{v:.6g}'}")
