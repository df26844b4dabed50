"""warpdem results files: one HDF5 file per run (h5py + NumPy only, no Warp) and an XDMF sidecar.

This module docstring is the data contract between the engine (writer), the analysis code and the
viewer (readers). Symbols: nc = clump capacity (fixed for a run; clumps not yet inserted are
inactive), ns = number of sub-spheres of all clumps, nw = number of walls, T = frames written.
Units are SI: positions [m], velocities [m/s], angular velocities [rad/s], masses [kg], time [s].
Quaternions are (x, y, z, w), Warp's order, and rotate body frame -> world frame.

Layout of ``results.h5``
------------------------
Root attributes
    ``format`` = "warpdem-results", ``format_version`` = 1,
    ``config``   the full resolved run configuration as YAML text,
    one attribute per metadata key (``warpdem_version``, ``git_revision``, ``seed``, ...; values
    that are not str/int/float/bool are stored as JSON text and listed in ``json_attrs``),
    ``complete`` (bool) true only once the writer closed normally, and ``n_frames`` (int, the
    frame count, set at close). A file whose writer was killed has ``complete`` false; its frame
    count is then the length of ``/frames/time`` (see crash safety below).
``/model/`` (static, written once)
    ``sphere_radius (ns,) f4``      radius of every sub-sphere [m]
    ``sphere_clump (ns,) i4``       index of the clump each sphere belongs to, in [0, nc)
    ``sphere_offset (ns,3) f4``     sphere centre in its clump's body frame, relative to the
                                    clump's centre of mass [m]
    ``sphere_type (ns,) i4``        = clump_type[sphere_clump] (derived, for ParaView)
    ``clump_type (nc,) i4``         particle type index of each clump, in [0, len(type_names))
    ``clump_mass (nc,) f8``         [kg]
    attribute ``type_names``        JSON list of particle type names
    attribute ``walls``             JSON list, one object per wall (index = wall index in
                                    ``wall_pose``): ``name``, ``kind`` (plane | rectangle |
                                    cylinder | disc | mesh), ``material`` (name), ``motion``
                                    (object, free form, e.g. {"kind": "translation", ...}) and the
                                    geometry in the reference pose (the world frame at t = 0):
                                      plane:     origin (3), normal (3, unit, particle side)
                                      rectangle: origin (3, centre), normal (3), axis_u (3, first
                                                 in-plane axis), half_extent (2: along axis_u,
                                                 along normal x axis_u)
                                      cylinder:  origin (3, centre of the bottom circle),
                                                 normal (3, unit axis), radius, height
                                      disc:      origin (3, centre), normal (3), radius
                                      mesh:      mesh_index k -> datasets below
                                    optional for any kind: ``draw_half_size`` (viewer hint for
                                    the size of the drawn patch of an infinite plane [m]).
    ``mesh_<k>_vertices (V,3) f8``, ``mesh_<k>_triangles (F,3) i4``  mesh wall geometry in its
                                    reference pose.
``/frames/`` (resizable, chunked, growing along axis 0; row i of every dataset is frame i)
    ``time (T,) f8``                    simulation time [s], strictly increasing
    ``step (T,) i8``                    solver step number
    ``clump_position (T,nc,3) f4``      centre of mass, world [m]
    ``clump_orientation (T,nc,4) f4``   quaternion (x, y, z, w), body -> world
    ``clump_velocity (T,nc,3) f4``      world [m/s]
    ``clump_angular_velocity (T,nc,3) f4``  world [rad/s]
    ``sphere_position (T,ns,3) f4``     sphere centres, world [m]
                                        (= clump_position + R(q) sphere_offset)
    ``active (T,nc) u1``                1 = clump inserted and simulated, 0 = not yet inserted
    ``wall_pose (T,nw,7) f4``           rigid displacement of each wall from its reference pose,
                                        position xyz + quaternion xyzw: a reference point x maps
                                        to R(q) x + p at that time (identity for static walls);
                                        absent when nw = 0
    ``clump_contacts (T,nc) i4``        optional: number of contacts of each clump
    ``observables/<name> (T,) f8``      optional named scalar observables per frame (NaN where a
                                        frame did not report that observable)
``/analysis/`` (optional, written after the run by analysis code, see :func:`write_pile_lines`)
    ``pile_lines (L,2,3) f8``           fitted pile-surface lines, each a segment given by its
                                        two end points, world [m]; attributes ``frame`` (index of
                                        the frame the fit belongs to) and ``time``.

Crash safety
------------
The writer uses HDF5's single-writer/multiple-reader mode (``libver="latest"``, SWMR), which
orders its metadata writes so that the file on disk stays consistent at every moment, and it
flushes every dataset after each frame, ``/frames/time`` last. The length of ``/frames/time``
is the commit marker: a reader (:class:`ResultsReader`) gets every frame whose ``write_frame``
returned and never a partial one. After each frame the writer clears the "open for write"
flags of the superblock on disk, so a killed run's file opens in plain h5py (and ParaView); a
reader opens a file in SWMR mode only while its writer lives (SWMR read mode retries damaged
metadata for minutes), and checks the superblock and file length first. A plain ``File.flush()`` without SWMR was measured to leave, rarely, a frame whose
time row was on disk but whose position rows were not (1 in 30 SIGKILLs), hence SWMR.

The XDMF sidecar ``<stem>.xmf`` beside the file lets ParaView open the whole scene over time:
the spheres (positions, radius, clump_id, type), the clumps (velocity, angular velocity, active
flag) and the walls in their pose of each frame; its layout is in :mod:`warpdem.io.xdmf`, which
also exports VTU/PVD files. It is rewritten atomically at close and at most every
``xdmf_interval_s`` seconds while frames are written, so it always refers only to frames that
exist; :func:`write_xdmf` regenerates it from any results file.
"""

from __future__ import annotations

import fcntl
import io
import json
import os
import shutil
import signal
import time as _time
import weakref
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import h5py
import numpy as np

from warpdem.errors import ConfigError, SimulationDiverged
from warpdem.fileio import publish

FORMAT_NAME = "warpdem-results"
FORMAT_VERSION = 1
WALL_KINDS = ("plane", "rectangle", "cylinder", "disc", "mesh")
_CHUNK_TARGET_BYTES = 1 << 18  # ~256 KiB chunks: large enough for throughput, small for latency


# --------------------------------------------------------------------------- file integrity

_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
_SUPERBLOCK_V3_LEN = 48   # with 8-byte offsets: 12 + 4 addresses + checksum
_WRITE_LOCK_SUFFIX = ".writing"


def _lookup3(data: bytes, initval: int = 0) -> int:
    """Bob Jenkins' lookup3 ``hashlittle``, the checksum of HDF5's version 2/3 superblock."""
    m = 0xFFFFFFFF

    def rot(x, k):
        return ((x << k) | (x >> (32 - k))) & m

    n = len(data)
    a = b = c = (0xDEADBEEF + n + initval) & m
    i = 0
    while n > 12:
        a = (a + int.from_bytes(data[i:i + 4], "little")) & m
        b = (b + int.from_bytes(data[i + 4:i + 8], "little")) & m
        c = (c + int.from_bytes(data[i + 8:i + 12], "little")) & m
        a = (a - c) & m; a ^= rot(c, 4); c = (c + b) & m      # noqa: E702
        b = (b - a) & m; b ^= rot(a, 6); a = (a + c) & m      # noqa: E702
        c = (c - b) & m; c ^= rot(b, 8); b = (b + a) & m      # noqa: E702
        a = (a - c) & m; a ^= rot(c, 16); c = (c + b) & m     # noqa: E702
        b = (b - a) & m; b ^= rot(a, 19); a = (a + c) & m     # noqa: E702
        c = (c - b) & m; c ^= rot(b, 4); b = (b + a) & m      # noqa: E702
        i += 12
        n -= 12
    if n == 0:
        return c
    tail = data[i:] + bytes(12 - n)
    a = (a + int.from_bytes(tail[0:4], "little")) & m
    b = (b + int.from_bytes(tail[4:8], "little")) & m
    c = (c + int.from_bytes(tail[8:12], "little")) & m
    c ^= b; c = (c - rot(b, 14)) & m      # noqa: E702
    a ^= c; a = (a - rot(c, 11)) & m      # noqa: E702
    b ^= a; b = (b - rot(a, 25)) & m      # noqa: E702
    c ^= b; c = (c - rot(b, 16)) & m      # noqa: E702
    a ^= c; a = (a - rot(c, 4)) & m       # noqa: E702
    b ^= a; b = (b - rot(a, 14)) & m      # noqa: E702
    c ^= b; c = (c - rot(b, 24)) & m      # noqa: E702
    return c


def _clear_open_flags(fd: int) -> None:
    """Make the file on disk what a plain (non-SWMR) reader accepts, as ``h5clear -s
    --increment`` does: clear the "open for (SWMR) write" flags HDF5 keeps in a version 3
    superblock while the file is open, and record the file's length as its end of file (a SWMR
    writer leaves an older one on disk). HDF5 refuses a plain open of a file with the flags set,
    so a killed writer's file would open only in SWMR read mode (not in ParaView); the writer
    calls this after every flush (HDF5 never reads its superblock back while open)."""
    head = os.pread(fd, _SUPERBLOCK_V3_LEN, 0)
    if len(head) < _SUPERBLOCK_V3_LEN or head[:8] != _HDF5_SIGNATURE or head[8] != 3 or head[9] != 8:
        return
    size = os.fstat(fd).st_size
    body = head[:11] + b"\x00" + head[12:28] + size.to_bytes(8, "little") + head[36:44]
    if body != head[:44]:
        os.pwrite(fd, body + _lookup3(body).to_bytes(4, "little"), 0)


def _superblock_eof(head: bytes) -> int | None:
    """The end-of-file address the superblock records (None: a layout this check does not know)."""
    version = head[8]
    if version in (0, 1):
        off = 24 + (4 if version == 1 else 0)
        size_off = head[13]
        if size_off != 8:
            return None
        return int.from_bytes(head[off + 16:off + 24], "little")
    if version in (2, 3):
        if head[9] != 8:
            return None
        return int.from_bytes(head[28:36], "little")
    return None


def _check_hdf5_file(path: Path) -> None:
    """ConfigError unless ``path`` starts with an HDF5 superblock and is as long as it says."""
    try:
        size = path.stat().st_size
        with open(path, "rb") as fh:
            head = fh.read(64)
    except OSError as e:
        raise ConfigError(f"{path} is not a readable HDF5 file: {e.strerror}") from None
    if len(head) < 8 or head[:8] != _HDF5_SIGNATURE:
        raise ConfigError(f"{path} is not a readable HDF5 file: no HDF5 signature at its start ("
                          f"{size} bytes); expected a warpdem results.h5")
    eof = _superblock_eof(head) if len(head) >= 48 else None
    if len(head) < 48:
        raise ConfigError(f"{path} is not a readable HDF5 file: truncated file ({size} bytes, shorter "
                          f"than its superblock)")
    # a writer killed inside a flush left HDF5's own end of file, which may run ahead of the
    # bytes written by the space HDF5 sets aside in blocks (2 KiB by default)
    slack = (1 << 16) if head[8] == 3 and head[11] != 0 else 0
    if eof is not None and eof != 0xFFFFFFFFFFFFFFFF and size + slack < eof:
        raise ConfigError(f"{path} is not a readable HDF5 file: truncated file ({size} bytes on disk, "
                          f"its superblock records {eof}: copied or downloaded only in part?)")


def _write_lock_path(path: Path) -> Path:
    return path.with_name("." + path.name + _WRITE_LOCK_SUFFIX)


def writer_alive(path) -> bool:
    """True while a ResultsWriter (in any process) writes ``path``: it holds an flock on
    ``.<name>.writing`` beside it, which the kernel releases when the writer dies."""
    lock = _write_lock_path(Path(path))
    try:
        fd = os.open(lock, os.O_RDONLY | os.O_CLOEXEC)
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except OSError:
        return True
    else:
        fcntl.flock(fd, fcntl.LOCK_UN)
        return False
    finally:
        os.close(fd)


def _fault_point(phase: str, count: int | None = None) -> None:
    """Test hook: WARPDEM_KILL_AT=<phase>[:<count>] makes the process SIGKILL itself here
    (phases: frame (after frame <count> was written), resume_copy (after copying frame
    <count>), final (inside the final write, once every frame is in and before close))."""
    spec = os.environ.get("WARPDEM_KILL_AT")
    if not spec:
        return
    name, _, n = spec.partition(":")
    if name == phase and (not n or count is None or int(n) == count):
        os.kill(os.getpid(), signal.SIGKILL)


# ----------------------------------------------------------------------------- static model

@dataclass
class StaticData:
    """What does not change during a run: the spheres of every clump, types and walls.

    sphere_radius (ns,) [m]; sphere_clump (ns,) int in [0, nc); sphere_offset (ns, 3) [m] in the
    clump body frame relative to its centre of mass; clump_type (nc,) int in
    [0, len(type_names)); clump_mass (nc,) [kg]; type_names list[str]; walls: list of dicts in
    the layout described in this module's docstring (mesh walls carry ``vertices`` (V,3) and
    ``triangles`` (F,3) arrays instead of ``mesh_index``).
    """

    sphere_radius: np.ndarray
    sphere_clump: np.ndarray
    sphere_offset: np.ndarray
    clump_type: np.ndarray
    clump_mass: np.ndarray
    type_names: list = field(default_factory=lambda: ["particle"])
    walls: list = field(default_factory=list)

    def __post_init__(self):
        self.sphere_radius = np.asarray(self.sphere_radius, dtype=np.float64).reshape(-1)
        self.sphere_clump = np.asarray(self.sphere_clump).reshape(-1)
        self.sphere_offset = np.asarray(self.sphere_offset, dtype=np.float64)
        self.clump_type = np.asarray(self.clump_type).reshape(-1)
        self.clump_mass = np.asarray(self.clump_mass, dtype=np.float64).reshape(-1)
        self.type_names = [str(n) for n in self.type_names]
        self.walls = [dict(w) for w in self.walls]
        ns, nc = self.sphere_radius.size, self.clump_type.size
        if ns == 0 or nc == 0:
            raise ConfigError(f"static model: need at least one sphere and one clump, got ns={ns}, nc={nc}")
        if self.sphere_clump.shape != (ns,):
            raise ConfigError(f"static.sphere_clump has shape {self.sphere_clump.shape}, expected ({ns},)")
        if self.sphere_offset.shape != (ns, 3):
            raise ConfigError(f"static.sphere_offset has shape {self.sphere_offset.shape}, expected ({ns}, 3)")
        if self.clump_mass.shape != (nc,):
            raise ConfigError(f"static.clump_mass has shape {self.clump_mass.shape}, expected ({nc},)")
        _check_index_range("static.sphere_clump", self.sphere_clump, nc)
        _check_index_range("static.clump_type", self.clump_type, len(self.type_names))
        bad = np.flatnonzero(~(self.sphere_radius > 0) | ~np.isfinite(self.sphere_radius))
        if bad.size:
            raise ConfigError(f"static.sphere_radius[{bad[0]}] = {float(self.sphere_radius[bad[0]])!r} is "
                              f"outside the allowed range (0, inf)")
        for k, wall in enumerate(self.walls):
            kind = wall.get("kind")
            if kind not in WALL_KINDS:
                raise ConfigError(f"static.walls[{k}].kind = {kind!r} is not one of {list(WALL_KINDS)}")
            if kind == "mesh" and ("vertices" not in wall or "triangles" not in wall):
                raise ConfigError(f"static.walls[{k}] (mesh) needs 'vertices' (V,3) and 'triangles' (F,3)")
        self.sphere_clump = self.sphere_clump.astype(np.int32)
        self.clump_type = self.clump_type.astype(np.int32)

    @property
    def ns(self) -> int:
        return int(self.sphere_radius.size)

    @property
    def nc(self) -> int:
        return int(self.clump_type.size)

    @property
    def nw(self) -> int:
        return len(self.walls)

    @property
    def sphere_type(self) -> np.ndarray:
        """(ns,) int32: the particle type of each sphere's clump."""
        return self.clump_type[self.sphere_clump]


def _check_index_range(name: str, idx: np.ndarray, n: int):
    if not np.issubdtype(idx.dtype, np.integer):
        raise ConfigError(f"{name} must be integers, got dtype {idx.dtype}")
    bad = np.flatnonzero((idx < 0) | (idx >= n))
    if bad.size:
        raise ConfigError(f"{name}[{bad[0]}] = {int(idx[bad[0]])} is outside the allowed range [0, {n - 1}]")


# ------------------------------------------------------------------------ frame kinematics

def quat_rotate(q_xyzw: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors v (..., 3) by unit quaternions q (..., 4) in (x, y, z, w) order, float64."""
    q = np.asarray(q_xyzw, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    u, w = q[..., :3], q[..., 3:4]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def sphere_positions(static: StaticData, clump_position: np.ndarray,
                     clump_orientation: np.ndarray) -> np.ndarray:
    """(ns, 3) float64 sphere centres [m] from clump centres (nc, 3) and orientations (nc, 4)."""
    c = static.sphere_clump
    return np.asarray(clump_position, np.float64)[c] + quat_rotate(
        np.asarray(clump_orientation)[c], static.sphere_offset)


def _frame_specs(static: StaticData) -> dict:
    """name -> (per-frame shape, dtype) of every per-frame array."""
    nc, ns, nw = static.nc, static.ns, static.nw
    specs = {
        "clump_position": ((nc, 3), np.float32),
        "clump_orientation": ((nc, 4), np.float32),
        "clump_velocity": ((nc, 3), np.float32),
        "clump_angular_velocity": ((nc, 3), np.float32),
        "sphere_position": ((ns, 3), np.float32),
        "active": ((nc,), np.uint8),
        "clump_contacts": ((nc,), np.int32),
    }
    if nw:
        specs["wall_pose"] = ((nw, 7), np.float32)
    return specs


REQUIRED_FRAME_KEYS = ("clump_position", "clump_orientation", "clump_velocity", "clump_angular_velocity")
OPTIONAL_FRAME_KEYS = ("sphere_position", "active", "wall_pose", "clump_contacts")
_BOOKKEEPING = {"time", "step", "checksum"}


def frame_checksum(arrays: Mapping[str, np.ndarray], observables: Mapping[str, float], step: int,
                   time: float) -> int:
    """CRC-32 of one frame as stored: its arrays (by name, in their stored dtypes), its
    observables (by name, float64, NaN where not reported), step and time."""
    crc = zlib.crc32(np.array([step], np.int64).tobytes() + np.array([time], np.float64).tobytes())
    for name in sorted(arrays):
        crc = zlib.crc32(name.encode() + np.ascontiguousarray(arrays[name]).tobytes(), crc)
    for name in sorted(observables):
        crc = zlib.crc32(name.encode() + np.array([observables[name]], np.float64).tobytes(), crc)
    return crc & 0xFFFFFFFF


def frames_digest(checksums: Sequence[int]) -> int:
    """CRC-32 over a run of frame checksums (what a checkpoint records of its frames)."""
    return zlib.crc32(np.asarray(list(checksums), np.uint32).tobytes()) & 0xFFFFFFFF


def _first_nonfinite(name: str, a: np.ndarray, what: str):
    """Raise SimulationDiverged naming the array, the first bad index and its value."""
    bad = ~np.isfinite(a)
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        raise SimulationDiverged(
            f"refusing to write {what}: {name}[{', '.join(map(str, idx))}] = {a[idx].item()!r} is not "
            f"finite ({int(bad.sum())} non-finite value(s) in {name})")


# ---------------------------------------------------------------------------------- writer

class ResultsWriter:
    """Streams frames of one run into ``path`` (HDF5, layout in the module docstring).

    Use as a context manager::

        with ResultsWriter(out / "results.h5", config_yaml=yaml_text,
                           metadata=run_metadata(seed), static=static) as w:
            w.write_frame({"clump_position": x, ...}, time=t, step=n, observables={...})

    ``observable_names`` lists observables that may first appear after frame 0 (the datasets must
    exist before SWMR mode starts, which is after the first frame); names present in the first
    frame are added automatically. The file itself is written in place, not via a temporary file:
    readers must see the frames while the run is going, and SWMR keeps it consistent instead.
    """

    def __init__(self, path, *, config_yaml: str, metadata: Mapping, static: StaticData,
                 observable_names: Sequence[str] = (), xdmf: bool = True,
                 xdmf_interval_s: float = 10.0, compression: str | None = None):
        if not isinstance(static, StaticData):
            raise TypeError(f"static must be a StaticData, got {type(static).__name__}")
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.static = static
        self.xdmf_path = self.path.with_suffix(".xmf") if xdmf else None
        self._xdmf_interval_s = float(xdmf_interval_s)
        self._last_xdmf = 0.0
        self._xdmf_cache: dict = {}
        self._compression = compression
        self._observable_names = list(dict.fromkeys(str(n) for n in observable_names))
        self._specs = _frame_specs(static)
        self._times: list[float] = []
        self._last_step: int | None = None
        self._datasets: dict[str, h5py.Dataset] = {}
        self._obs_datasets: dict[str, h5py.Dataset] = {}
        self._closed = False
        self._failed = False
        self._checksums: list[int] = []

        # While it writes, the writer holds an flock on .<name>.writing (readers open a file
        # nobody writes without SWMR, see ResultsReader) and the file is created under a new
        # name and renamed over `path` once its header is on disk: an existing file is
        # replaced whole, never truncated, and a writer that fails before that leaves it as it was.
        self._lock_path = _write_lock_path(self.path)
        self._lock_fd = _take_write_lock(self._lock_path, self.path)
        _writers_here[os.path.realpath(self._lock_path)] = weakref.ref(self)
        new_path = self.path.with_name(f".{self.path.name}.{os.getpid()}.new")
        try:
            self._file = h5py.File(new_path, "w", libver="latest", locking=False)
            self._write_header(config_yaml, metadata, static)
            self._file.flush()
            self._superblock = open(new_path, "rb+", buffering=0)   # for _clear_open_flags
            _clear_open_flags(self._superblock.fileno())
            publish(new_path, self.path)
        except BaseException:
            if getattr(self, "_file", None) is not None and self._file.id.valid:
                self._file.close()
            if getattr(self, "_superblock", None) is not None:
                self._superblock.close()
            if new_path.exists():
                new_path.unlink()
            self._release_lock()
            raise

    def _release_lock(self):
        _writers_here.pop(os.path.realpath(self._lock_path), None)
        if self._lock_fd is not None:
            try:
                os.unlink(self._lock_path)
            except FileNotFoundError:
                pass
            self._lock_fd.close()
            self._lock_fd = None

    def _write_header(self, config_yaml: str, metadata: Mapping, static: StaticData):
        f = self._file
        f.attrs["format"] = FORMAT_NAME
        f.attrs["format_version"] = FORMAT_VERSION
        f.attrs["config"] = str(config_yaml)
        json_keys = []
        for key, value in dict(metadata).items():
            if key in ("format", "format_version", "config", "complete", "n_frames", "json_attrs"):
                raise ConfigError(f"metadata key {key!r} is reserved by the results format")
            if isinstance(value, (str, bool, int, float, np.integer, np.floating)):
                f.attrs[key] = value
            else:
                f.attrs[key] = json.dumps(value, default=_json_default)
                json_keys.append(key)
        f.attrs["json_attrs"] = json.dumps(json_keys)
        # Attributes cannot be created once SWMR starts: create them now, set their values at close.
        f.attrs["complete"] = False
        f.attrs["n_frames"] = np.int64(0)
        _write_model(f.create_group("model"), static)
        f.create_group("frames")
        # created empty now (SWMR allows no new objects), filled by set_pile_lines before close
        pl = f.create_group("analysis").create_dataset("pile_lines", shape=(0, 2, 3), maxshape=(None, 2, 3),
                                                        chunks=(64, 2, 3), dtype=np.float64)
        pl.attrs["frame"] = np.int64(-1)
        pl.attrs["time"] = np.nan

    # -- context manager
    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is not None:
            self._failed = True
        self.close()
        return False

    @property
    def n_frames(self) -> int:
        return len(self._times)

    def write_frame(self, frame: Mapping[str, np.ndarray], *, time: float, step: int,
                    observables: Mapping[str, float] | None = None) -> int:
        """Append one frame; returns its index. Raises SimulationDiverged (naming the array and
        index) if any value is NaN/inf, and ValueError on wrong shapes or unknown keys; nothing is
        written in either case. ``frame`` holds the /frames arrays by name (REQUIRED_FRAME_KEYS,
        optionally OPTIONAL_FRAME_KEYS: ``sphere_position`` is computed from the clump pose when
        missing, ``active`` defaults to all 1, ``wall_pose`` to the identity)."""
        if self._closed or self._lock_fd is None:
            raise ValueError(f"{self.path}: write_frame after close (or after another writer took the file over)")
        step = int(step)
        time_f = float(time)
        if not np.isfinite(time_f):
            raise SimulationDiverged(f"refusing to write frame at step {step}: time = {time!r} is not finite")
        if self._times and not time_f > self._times[-1]:
            raise ValueError(f"frame time = {time_f!r} s must be greater than the previous frame's "
                             f"{self._times[-1]!r} s")
        arrays = self._prepare(frame, step, time_f)
        obs = {str(k): float(v) for k, v in (observables or {}).items()}
        for name, v in obs.items():
            _first_nonfinite(f"observables[{name!r}]", np.asarray(v), f"frame at step {step} (t = {time_f!r} s)")

        if not self._datasets:
            self._create_datasets(arrays, obs)
            # SWMR from before the first frame: the file on disk is consistent at every moment
            self._file.flush()
            self._file.swmr_mode = True
            _clear_open_flags(self._superblock.fileno())
        else:
            if set(arrays) != set(self._datasets) - _BOOKKEEPING:
                missing = sorted(set(self._datasets) - _BOOKKEEPING - set(arrays))
                extra = sorted(set(arrays) - set(self._datasets))
                raise ValueError(f"frame {self.n_frames} has different arrays than frame 0: "
                                 f"missing {missing}, unexpected {extra}")
            unknown = sorted(set(obs) - set(self._obs_datasets))
            if unknown:
                raise ValueError(f"observables {unknown} were not declared: pass them in "
                                 f"ResultsWriter(observable_names=...) or report them in frame 0 "
                                 f"(declared: {sorted(self._obs_datasets)})")

        i = self.n_frames
        obs_row = {name: obs.get(name, np.nan) for name in self._obs_datasets}
        checksum = frame_checksum(arrays, obs_row, step, time_f)
        # Order matters for crash safety: payload first, /frames/time (the commit marker) last.
        for name, a in arrays.items():
            ds = self._datasets[name]
            ds.resize(i + 1, axis=0)
            ds[i] = a
            ds.flush()
        for name, ds in self._obs_datasets.items():
            ds.resize(i + 1, axis=0)
            ds[i] = obs_row[name]
            ds.flush()
        for name, value in (("checksum", checksum), ("step", step), ("time", time_f)):
            ds = self._datasets[name]
            ds.resize(i + 1, axis=0)
            ds[i] = value
            ds.flush()
        _clear_open_flags(self._superblock.fileno())
        self._times.append(time_f)
        self._checksums.append(checksum)
        self._last_step = step
        _fault_point("frame", i)
        if self.xdmf_path is not None and (
                _time.monotonic() - self._last_xdmf >= self._xdmf_interval_s or i == 0):
            self._write_xdmf()
        return i

    def _prepare(self, frame: Mapping, step: int, time_f: float) -> dict:
        unknown = sorted(set(frame) - set(REQUIRED_FRAME_KEYS) - set(OPTIONAL_FRAME_KEYS))
        if unknown:
            raise ValueError(f"unknown frame arrays {unknown}; allowed: "
                             f"{list(REQUIRED_FRAME_KEYS) + list(OPTIONAL_FRAME_KEYS)}")
        missing = [k for k in REQUIRED_FRAME_KEYS if k not in frame]
        if missing:
            raise ValueError(f"frame is missing required arrays {missing}")
        st = self.static
        out = {}
        for name in REQUIRED_FRAME_KEYS + OPTIONAL_FRAME_KEYS:
            if name in frame and frame[name] is not None:
                a = np.asarray(frame[name])
            elif name == "sphere_position":
                a = sphere_positions(st, frame["clump_position"], frame["clump_orientation"])
            elif name == "active":
                a = np.ones(st.nc, np.uint8)
            elif name == "wall_pose" and st.nw:
                a = np.tile(np.array([0, 0, 0, 0, 0, 0, 1], np.float32), (st.nw, 1))
            else:
                continue
            if name not in self._specs:
                raise ValueError(f"frame array {name!r} given but the model has no walls")
            shape, dtype = self._specs[name]
            if a.shape != shape:
                raise ValueError(f"frame array {name} has shape {a.shape}, expected {shape}")
            if np.issubdtype(a.dtype, np.floating):
                _first_nonfinite(name, a, f"frame at step {step} (t = {time_f!r} s)")
            out[name] = a.astype(dtype, copy=False)
        return out

    def _create_datasets(self, arrays: dict, obs: dict):
        g = self._file["frames"]
        for name, a in arrays.items():
            self._datasets[name] = _growing(g, name, a.shape, a.dtype, self._compression)
        self._datasets["checksum"] = _growing(g, "checksum", (), np.uint32, None)
        self._datasets["step"] = _growing(g, "step", (), np.int64, None)
        self._datasets["time"] = _growing(g, "time", (), np.float64, None)
        names = list(dict.fromkeys(list(obs) + self._observable_names))
        if names:
            og = g.create_group("observables")
            for name in names:
                self._obs_datasets[name] = _growing(og, name, (), np.float64, None)

    def _write_xdmf(self):
        from warpdem.io.xdmf import write_xdmf as _write_xdmf

        if self._closed:
            _write_xdmf(self.path, self.xdmf_path)
        else:
            _write_xdmf(self.path, self.xdmf_path, h5_file=self._file, static=self.static, n_frames=self.n_frames,
                        cache=self._xdmf_cache)
        self._last_xdmf = _time.monotonic()

    def frames_record(self) -> dict:
        """What a checkpoint records of the frames written so far, to verify them on resume:
        their count, the last one's time and a digest of their checksums."""
        return {"n_frames": self.n_frames, "last_time": self._times[-1] if self._times else None,
                "digest": frames_digest(self._checksums)}

    def set_pile_lines(self, lines: np.ndarray, *, frame: int = -1) -> None:
        """Store fitted pile-surface lines (L, 2, 3) [m] with the file (before close), for
        ``frame`` (negative counts from the end); see write_pile_lines."""
        lines = _check_pile_lines(lines)
        n = self.n_frames
        j = frame + n if frame < 0 else frame
        if n and not 0 <= j < n:
            raise IndexError(f"frame index {frame} is outside [0, {n - 1}] of {self.path}")
        ds = self._file["analysis/pile_lines"]
        ds.resize(len(lines), axis=0)
        ds[...] = lines
        ds.attrs.modify("frame", np.int64(j if n else 0))
        ds.attrs.modify("time", float(self._times[j]) if n else float("nan"))
        ds.flush()

    def close(self):
        """Close the file; mark it complete (unless leaving with an exception, or frames are
        missing on disk) and write the XDMF."""
        if self._closed:
            return
        self._closed = True
        f = self._file
        try:
            on_disk = [d.shape[0] for d in list(self._datasets.values()) + list(self._obs_datasets.values())]
            whole = all(k == self.n_frames for k in on_disk)
            # existing attributes may change in SWMR mode: the count and status are committed
            # with the file still consistent on disk at every moment
            f.attrs.modify("n_frames", np.int64(self.n_frames))
            f.flush()
            _fault_point("final")
            f.attrs.modify("complete", bool(whole and not self._failed))
            f.flush()
        finally:
            f.close()
            self._superblock.close()
            self._release_lock()
        if self.xdmf_path is not None and self._times:
            self._write_xdmf()


#: the writers of this process by lock file: a writer left open by an exception (a run that
#: raised, in a process that goes on) is no writer any more once another one opens its path
_writers_here: dict[str, "weakref.ref[ResultsWriter]"] = {}


def _take_write_lock(lock_path: Path, path: Path):
    """The flocked lock file (a file object: a writer dropped without close releases it)."""
    for _ in range(2):
        fh = open(os.open(lock_path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644), "rb+", buffering=0)
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            return fh
        except OSError:
            fh.close()
        ref = _writers_here.get(os.path.realpath(lock_path))
        old = ref() if ref is not None else None
        if old is None:
            break
        old._release_lock()   # abandoned in this process: as if its process had been killed
    raise ConfigError(f"results file {path} is being written by another process; one run per output folder")


def _growing(group: h5py.Group, name: str, frame_shape: tuple, dtype, compression) -> h5py.Dataset:
    frame_bytes = max(1, int(np.prod(frame_shape, dtype=np.int64)) * np.dtype(dtype).itemsize)
    frames_per_chunk = int(np.clip(_CHUNK_TARGET_BYTES // frame_bytes, 1, 4096))
    return group.create_dataset(name, shape=(0,) + tuple(frame_shape), maxshape=(None,) + tuple(frame_shape),
                                chunks=(frames_per_chunk,) + tuple(frame_shape), dtype=dtype,
                                compression=compression)


def _json_default(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, (np.floating,)):
        return float(o)
    if hasattr(o, "__dict__"):
        return {"kind": type(o).__name__, **{k: v for k, v in vars(o).items() if not k.startswith("_")}}
    raise TypeError(f"cannot store {type(o).__name__} in a results file attribute")


def _write_model(g: h5py.Group, st: StaticData):
    g.create_dataset("sphere_radius", data=st.sphere_radius.astype(np.float32))
    g.create_dataset("sphere_clump", data=st.sphere_clump.astype(np.int32))
    g.create_dataset("sphere_offset", data=st.sphere_offset.astype(np.float32))
    g.create_dataset("sphere_type", data=st.sphere_type.astype(np.int32))
    g.create_dataset("clump_type", data=st.clump_type.astype(np.int32))
    g.create_dataset("clump_mass", data=st.clump_mass.astype(np.float64))
    g.attrs["type_names"] = json.dumps(st.type_names)
    walls_json = []
    n_mesh = 0
    for wall in st.walls:
        w = {k: v for k, v in wall.items() if k not in ("vertices", "triangles")}
        if wall["kind"] == "mesh":
            g.create_dataset(f"mesh_{n_mesh}_vertices", data=np.asarray(wall["vertices"], np.float64))
            g.create_dataset(f"mesh_{n_mesh}_triangles", data=np.asarray(wall["triangles"], np.int32))
            w["mesh_index"] = n_mesh
            n_mesh += 1
        walls_json.append(w)
    g.attrs["walls"] = json.dumps(walls_json, default=_json_default)


def _read_model(g: h5py.Group) -> StaticData:
    walls = json.loads(g.attrs["walls"])
    for w in walls:
        if w["kind"] == "mesh":
            k = w["mesh_index"]
            w["vertices"] = g[f"mesh_{k}_vertices"][()]
            w["triangles"] = g[f"mesh_{k}_triangles"][()]
    return StaticData(sphere_radius=g["sphere_radius"][()], sphere_clump=g["sphere_clump"][()],
                      sphere_offset=g["sphere_offset"][()], clump_type=g["clump_type"][()],
                      clump_mass=g["clump_mass"][()], type_names=json.loads(g.attrs["type_names"]),
                      walls=walls)




# ------------------------------------------------------------------------------------ XDMF

def write_xdmf(h5_path, xmf_path=None) -> Path:
    """(Re)write the XDMF sidecar of a results file from its contents, e.g. after a crash
    (warpdem.io.xdmf.write_xdmf)."""
    from warpdem.io.xdmf import write_xdmf as _write_xdmf

    return _write_xdmf(h5_path, xmf_path)


# ---------------------------------------------------------------------------------- reader

class ResultsReader:
    """Read a results file, complete or not (a file whose writer was killed, or is still writing).

    Attributes: ``static`` (StaticData), ``config_yaml`` (str), ``metadata`` (dict),
    ``complete`` (bool), ``n_frames``, ``times`` (T,) f8 [s], ``steps`` (T,) i8,
    ``observable_names`` (list[str]), ``frame_keys`` (the per-frame arrays present).
    """

    def __init__(self, path):
        self.path = Path(path)
        if not self.path.exists():
            raise FileNotFoundError(f"results file {self.path} does not exist")
        self._file, self._view = _open_for_reading(self.path)
        try:
            self._read_contents()
        except ConfigError:
            self.close()
            raise
        except (OSError, KeyError, ValueError, TypeError, RuntimeError) as e:
            self.close()
            raise ConfigError(f"{self.path} is not a readable HDF5 file: damaged ({type(e).__name__}: {' '.join(str(e).split())})") from None

    def _read_contents(self):
        f = self._file
        fmt = f.attrs.get("format")
        if isinstance(fmt, bytes):
            fmt = fmt.decode("utf-8", "replace")
        if fmt != FORMAT_NAME:
            raise ConfigError(f"{self.path} is not a warpdem results file (an HDF5 file with format "
                              f"attribute {fmt!r}, expected {FORMAT_NAME!r})")
        for key in ("config", "complete"):
            if key not in f.attrs:
                raise ConfigError(f"{self.path} is not a readable HDF5 file: damaged (attribute {key!r} is missing)")
        for group in ("model", "frames"):
            if not isinstance(f.get(group), h5py.Group):
                raise ConfigError(f"{self.path} is not a readable HDF5 file: damaged (group /{group} is missing)")
        self.static = _read_model(f["model"])
        self.config_yaml = str(f.attrs["config"])
        self.complete = bool(f.attrs["complete"])
        json_keys = set(json.loads(f.attrs.get("json_attrs", "[]")))
        reserved = {"format", "format_version", "config", "complete", "n_frames", "json_attrs"}
        self.metadata = {}
        for k, v in f.attrs.items():
            if k in reserved:
                continue
            v = v.item() if isinstance(v, np.generic) else v
            self.metadata[k] = json.loads(v) if k in json_keys else v
        frames = f["frames"]
        self._arrays = {k: frames[k] for k in frames if isinstance(frames[k], h5py.Dataset)}
        self._obs = dict(frames["observables"].items()) if "observables" in frames else {}
        if "time" in self._arrays:
            # Frames are committed by their time row (written last), so it bounds the others too.
            n = min([self._arrays["time"].shape[0]] + [d.shape[0] for d in self._arrays.values()]
                    + [d.shape[0] for d in self._obs.values()])
        else:
            n = 0
        if self.complete:
            claimed = int(f.attrs["n_frames"])
            # "complete" is only believed with every frame it counts on disk
            self.complete = n >= claimed
            n = min(n, claimed)
        self.n_frames = int(n)
        self.times = self._arrays["time"][:n] if n else np.zeros(0)
        self.steps = self._arrays["step"][:n] if n else np.zeros(0, np.int64)
        self.frame_keys = [k for k in self._arrays if k not in _BOOKKEEPING]
        self.observable_names = list(self._obs)
        self.has_checksums = "checksum" in self._arrays

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def close(self):
        self._file.close()
        if self._view is not None:
            self._view.close()

    def __len__(self):
        return self.n_frames

    def _index(self, i: int) -> int:
        j = int(i) + (self.n_frames if int(i) < 0 else 0)
        if not 0 <= j < self.n_frames:
            raise IndexError(f"frame index {i} is outside [0, {self.n_frames - 1}] of {self.path}")
        return j

    def frame(self, i: int) -> dict:
        """Frame i as {name: array} for every per-frame array (``wall_pose`` is (0,7) if nw = 0)."""
        j = self._index(i)
        out = {k: self._arrays[k][j] for k in self.frame_keys}
        out.setdefault("wall_pose", np.zeros((0, 7), np.float32))
        return out

    def array(self, name: str) -> np.ndarray:
        """All committed frames of one per-frame array, shape (T, ...)."""
        if name not in self._arrays:
            raise KeyError(f"{self.path} has no /frames/{name}; present: {sorted(self._arrays)}")
        return self._arrays[name][: self.n_frames]

    def stored_checksums(self) -> np.ndarray:
        """(T,) u4 checksum each frame was written with (empty for files without them)."""
        if not self.has_checksums:
            return np.zeros(0, np.uint32)
        return self._arrays["checksum"][: self.n_frames]

    def frame_checksum(self, i: int) -> int:
        """The checksum of frame i as read back now (frame_checksum of its arrays)."""
        j = self._index(i)
        arrays = {k: self._arrays[k][j] for k in self.frame_keys}
        obs = {k: float(d[j]) for k, d in self._obs.items()}
        return frame_checksum(arrays, obs, int(self.steps[j]), float(self.times[j]))

    def frame_intact(self, i: int) -> bool:
        """True if frame i reads back as it was written (its stored checksum matches)."""
        if not self.has_checksums:
            return True
        return self.frame_checksum(i) == int(self._arrays["checksum"][self._index(i)])

    def stored_rows(self, name: str) -> int:
        """Rows of /frames/<name> on disk (may exceed n_frames by one after a crash)."""
        return int(self._arrays[name].shape[0]) if name in self._arrays else 0

    def observable(self, name: str) -> np.ndarray:
        """(T,) f8 values of one observable, NaN where a frame did not report it."""
        if name not in self._obs:
            raise KeyError(f"{self.path} has no observable {name!r}; present: {self.observable_names}")
        return self._obs[name][: self.n_frames]

    def observables_at(self, i: int) -> dict:
        """{name: value} of the observables reported at frame i (NaN entries left out)."""
        j = self._index(i)
        vals = {k: float(d[j]) for k, d in self._obs.items()}
        return {k: v for k, v in vals.items() if np.isfinite(v)}

    def pile_lines(self) -> np.ndarray | None:
        """(L, 2, 3) f8 fitted pile-surface segments [m], or None if the file has none."""
        g = self._file.get("analysis")
        if g is None or "pile_lines" not in g or g["pile_lines"].shape[0] == 0:
            return None
        return g["pile_lines"][()]

    def pile_lines_frame(self) -> int | None:
        g = self._file.get("analysis")
        if g is None or "pile_lines" not in g or g["pile_lines"].shape[0] == 0:
            return None
        return int(g["pile_lines"].attrs.get("frame", self.n_frames - 1))


class _ClearedView(io.RawIOBase):
    """A results file read through a superblock with the "open for write" flags cleared and the
    file's length as its end, as ``h5clear -s --increment`` would write it, without changing
    the file: what a SWMR writer killed inside a flush left on disk opens without SWMR (SWMR
    read mode retries a damaged file's metadata for minutes)."""

    def __init__(self, path: Path):
        self._fh = open(path, "rb", buffering=0)
        fd = self._fh.fileno()
        head = os.pread(fd, _SUPERBLOCK_V3_LEN, 0)
        size = os.fstat(fd).st_size
        body = head[:11] + b"\x00" + head[12:28] + size.to_bytes(8, "little") + head[36:44]
        self._head = body + _lookup3(body).to_bytes(4, "little")
        self._pos = 0

    def readable(self):
        return True

    def seekable(self):
        return True

    def seek(self, offset, whence=io.SEEK_SET):
        self._pos = self._fh.seek(offset, whence)
        return self._pos

    def tell(self):
        return self._pos

    def readinto(self, b):
        data = os.pread(self._fh.fileno(), len(b), self._pos)
        if self._pos < len(self._head):
            k = min(len(data), len(self._head) - self._pos)
            data = self._head[self._pos:self._pos + k] + data[k:]
        b[:len(data)] = data
        self._pos += len(data)
        return len(data)

    def close(self):
        self._fh.close()
        super().close()


def _needs_cleared_view(path: Path) -> bool:
    """True for a version 3 superblock still flagged open for write, or whose recorded end of
    file is not the file's length (a SWMR writer killed inside a flush)."""
    with open(path, "rb") as fh:
        head = fh.read(_SUPERBLOCK_V3_LEN)
    if len(head) < _SUPERBLOCK_V3_LEN or head[8] != 3 or head[9] != 8:
        return False
    return head[11] != 0 or _superblock_eof(head) != path.stat().st_size


def _open_for_reading(path: Path) -> tuple[h5py.File, "_ClearedView | None"]:
    """Open a results file read-only without waiting on anything: the superblock and the file
    length are checked first; a file a live writer is writing is opened in SWMR mode (what it
    shows is consistent at every moment), any other without SWMR, so HDF5 checks it whole and
    fails at once on damage. Returns the file and the view it reads through (or None)."""
    _check_hdf5_file(path)
    view = None
    try:
        if writer_alive(path):
            return h5py.File(path, "r", libver="latest", swmr=True, locking=False), None
        if _needs_cleared_view(path):
            view = _ClearedView(path)
            return h5py.File(view, "r", locking=False), view
        return h5py.File(path, "r", locking=False), None
    except OSError as e:
        if view is not None:
            view.close()
        raise ConfigError(f"{path} is not a readable HDF5 file: damaged ({' '.join(str(e).split())})") from None


def _check_pile_lines(lines) -> np.ndarray:
    lines = np.asarray(lines, dtype=np.float64)
    if lines.ndim != 3 or lines.shape[1:] != (2, 3):
        raise ValueError(f"pile lines have shape {lines.shape}, expected (L, 2, 3)")
    _first_nonfinite("pile_lines", lines, "pile lines")
    return lines


def write_pile_lines(path, lines: np.ndarray, *, frame: int = -1) -> None:
    """Store fitted pile-surface lines (L, 2, 3) [m] (segments as end-point pairs, world frame)
    in ``/analysis/pile_lines`` of a closed results file, replacing earlier ones. ``frame`` is the
    frame index the fit belongs to (negative counts from the end). The file is copied, the copy
    changed and renamed over the original: a crash leaves the old file or the new one, whole
    (a run in progress stores its lines with ResultsWriter.set_pile_lines instead)."""
    path = Path(path)
    lines = _check_pile_lines(lines)
    if writer_alive(path):
        raise ConfigError(f"results file {path} is being written; pile lines are stored by its writer")
    with ResultsReader(path) as r:
        n = r.n_frames
        j = r._index(frame) if n else 0
        t = float(r.times[j]) if n else float("nan")
    new_path = path.with_name(f".{path.name}.{os.getpid()}.new")
    try:
        shutil.copyfile(path, new_path)
        with h5py.File(new_path, "r+", locking=False) as f:
            g = f.require_group("analysis")
            if "pile_lines" in g:
                del g["pile_lines"]
            ds = g.create_dataset("pile_lines", data=lines)
            ds.attrs["frame"] = np.int64(j)
            ds.attrs["time"] = t
        publish(new_path, path)
    finally:
        if new_path.exists():
            new_path.unlink()
