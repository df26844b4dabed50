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
is the commit marker: a reader (:class:`ResultsReader`, which opens with ``swmr=True`` so a file
whose writer died still opens) gets every frame whose ``write_frame`` returned and never a
partial one. A plain ``File.flush()`` without SWMR was measured to leave, rarely, a frame whose
time row was on disk but whose position rows were not (1 in 30 SIGKILLs), hence SWMR.

The XDMF sidecar ``<stem>.xmf`` beside the file lets ParaView (Xdmf3 reader) open the spheres as
a point cloud over time (one Polyvertex grid per frame in a temporal collection, hyperslabs into
``/frames/sphere_position``, attributes radius, clump_id and type). It is rewritten atomically at
close and at most every ``xdmf_interval_s`` seconds while frames are written, so it always
refers only to frames that exist; :func:`write_xdmf` regenerates it from any results file.
"""

from __future__ import annotations

import json
import os
import time as _time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence
from xml.sax.saxutils import quoteattr

import h5py
import numpy as np

from warpdem.errors import ConfigError, SimulationDiverged
from warpdem.fileio import atomic_write_text

FORMAT_NAME = "warpdem-results"
FORMAT_VERSION = 1
WALL_KINDS = ("plane", "rectangle", "cylinder", "disc", "mesh")
_CHUNK_TARGET_BYTES = 1 << 18  # ~256 KiB chunks: large enough for throughput, small for latency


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
        self._compression = compression
        self._observable_names = list(dict.fromkeys(str(n) for n in observable_names))
        self._specs = _frame_specs(static)
        self._times: list[float] = []
        self._last_step: int | None = None
        self._datasets: dict[str, h5py.Dataset] = {}
        self._obs_datasets: dict[str, h5py.Dataset] = {}
        self._closed = False
        self._failed = False

        self._file = h5py.File(self.path, "w", libver="latest")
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
        if self._closed:
            raise ValueError(f"{self.path}: write_frame after close")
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
        else:
            if set(arrays) != set(self._datasets) - {"time", "step"}:
                missing = sorted(set(self._datasets) - {"time", "step"} - set(arrays))
                extra = sorted(set(arrays) - set(self._datasets))
                raise ValueError(f"frame {self.n_frames} has different arrays than frame 0: "
                                 f"missing {missing}, unexpected {extra}")
            unknown = sorted(set(obs) - set(self._obs_datasets))
            if unknown:
                raise ValueError(f"observables {unknown} were not declared: pass them in "
                                 f"ResultsWriter(observable_names=...) or report them in frame 0 "
                                 f"(declared: {sorted(self._obs_datasets)})")

        i = self.n_frames
        # Order matters for crash safety: payload first, /frames/time (the commit marker) last.
        for name, a in arrays.items():
            ds = self._datasets[name]
            ds.resize(i + 1, axis=0)
            ds[i] = a
            ds.flush()
        for name, ds in self._obs_datasets.items():
            ds.resize(i + 1, axis=0)
            ds[i] = obs.get(name, np.nan)
            ds.flush()
        for name, value in (("step", step), ("time", time_f)):
            ds = self._datasets[name]
            ds.resize(i + 1, axis=0)
            ds[i] = value
            ds.flush()
        if i == 0:
            self._file.swmr_mode = True
        self._times.append(time_f)
        self._last_step = step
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
        self._datasets["step"] = _growing(g, "step", (), np.int64, None)
        self._datasets["time"] = _growing(g, "time", (), np.float64, None)
        names = list(dict.fromkeys(list(obs) + self._observable_names))
        if names:
            og = g.create_group("observables")
            for name in names:
                self._obs_datasets[name] = _growing(og, name, (), np.float64, None)

    def _write_xdmf(self):
        atomic_write_text(self.xdmf_path, xdmf_text(self.path.name, np.asarray(self._times), self.static.ns))
        self._last_xdmf = _time.monotonic()

    def close(self):
        """Close the file; mark it complete (unless leaving with an exception) and write the XDMF."""
        if self._closed:
            return
        self._closed = True
        self._file.close()
        # SWMR forbids attribute writes while open: reopen briefly to commit count and status.
        with h5py.File(self.path, "r+", libver="latest") as f:
            f.attrs["n_frames"] = np.int64(self.n_frames)
            f.attrs["complete"] = not self._failed
        if self.xdmf_path is not None and self._times:
            self._write_xdmf()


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

def xdmf_text(h5_name: str, times: np.ndarray, ns: int, stored_rows: int | None = None) -> str:
    """XDMF 3 text for frames 0..len(times)-1 of a results file named ``h5_name`` (relative to
    the sidecar): one Polyvertex grid of the ns spheres per frame in a temporal collection.
    ``stored_rows`` is the row count of /frames/sphere_position on disk (default len(times); it
    is one more after a writer was killed between a frame's payload and its commit)."""
    T = len(times) if stored_rows is None else int(stored_rows)
    h5 = lambda p: f"{h5_name}:{p}"  # noqa: E731
    lines = ['<?xml version="1.0" ?>', '<Xdmf Version="3.0">', "  <Domain>",
             '    <Grid Name="spheres" GridType="Collection" CollectionType="Temporal">']
    for i, t in enumerate(times):
        lines += [
            f'      <Grid Name="frame_{i}" GridType="Uniform">',
            f'        <Time Value="{float(t)!r}"/>',
            f'        <Topology TopologyType="Polyvertex" NumberOfElements="{ns}" NodesPerElement="1"/>',
            '        <Geometry GeometryType="XYZ">',
            f'          <DataItem ItemType="HyperSlab" Dimensions="{ns} 3" Type="HyperSlab">',
            f'            <DataItem Dimensions="3 3" Format="XML" NumberType="Int">{i} 0 0 1 1 1 1 {ns} 3</DataItem>',
            f'            <DataItem Dimensions="{T} {ns} 3" NumberType="Float" Precision="4" Format="HDF">'
            f'{_xml_text(h5("/frames/sphere_position"))}</DataItem>',
            "          </DataItem>",
            "        </Geometry>",
        ]
        for att, path, ntype in (("radius", "/model/sphere_radius", 'NumberType="Float" Precision="4"'),
                                 ("clump_id", "/model/sphere_clump", 'NumberType="Int" Precision="4"'),
                                 ("type", "/model/sphere_type", 'NumberType="Int" Precision="4"')):
            lines += [f'        <Attribute Name={quoteattr(att)} AttributeType="Scalar" Center="Node">',
                      f'          <DataItem Dimensions="{ns}" {ntype} Format="HDF">{_xml_text(h5(path))}</DataItem>',
                      "        </Attribute>"]
        lines.append("      </Grid>")
    lines += ["    </Grid>", "  </Domain>", "</Xdmf>", ""]
    return "\n".join(lines)


def _xml_text(s: str) -> str:
    return s.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def write_xdmf(h5_path, xmf_path=None) -> Path:
    """(Re)write the XDMF sidecar of a results file from its contents, e.g. after a crash."""
    h5_path = Path(h5_path)
    xmf_path = Path(xmf_path) if xmf_path else h5_path.with_suffix(".xmf")
    with ResultsReader(h5_path) as r:
        text = xdmf_text(os.path.relpath(h5_path, xmf_path.parent), r.times, r.static.ns,
                         r.stored_rows("sphere_position"))
    atomic_write_text(xmf_path, text)
    return xmf_path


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
        # swmr=True also opens files whose SWMR writer died (their "open for write" flag stays set).
        self._file = h5py.File(self.path, "r", libver="latest", swmr=True)
        f = self._file
        if f.attrs.get("format") != FORMAT_NAME:
            self._file.close()
            raise ValueError(f"{self.path} is not a warpdem results file (format attribute "
                             f"{f.attrs.get('format')!r}, expected {FORMAT_NAME!r})")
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
            n = min(n, int(f.attrs["n_frames"]))
        self.n_frames = int(n)
        self.times = self._arrays["time"][:n] if n else np.zeros(0)
        self.steps = self._arrays["step"][:n] if n else np.zeros(0, np.int64)
        self.frame_keys = [k for k in self._arrays if k not in ("time", "step")]
        self.observable_names = list(self._obs)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def close(self):
        self._file.close()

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
        if g is None or "pile_lines" not in g:
            return None
        return g["pile_lines"][()]

    def pile_lines_frame(self) -> int | None:
        g = self._file.get("analysis")
        if g is None or "pile_lines" not in g:
            return None
        return int(g["pile_lines"].attrs.get("frame", self.n_frames - 1))


def write_pile_lines(path, lines: np.ndarray, *, frame: int = -1) -> None:
    """Store fitted pile-surface lines (L, 2, 3) [m] (segments as end-point pairs, world frame)
    in ``/analysis/pile_lines`` of a closed results file, replacing earlier ones. ``frame`` is the
    frame index the fit belongs to (negative counts from the end). Written in place (the file is
    the run's record; HDF5 cannot be replaced atomically without copying every frame)."""
    lines = np.asarray(lines, dtype=np.float64)
    if lines.ndim != 3 or lines.shape[1:] != (2, 3):
        raise ValueError(f"pile lines have shape {lines.shape}, expected (L, 2, 3)")
    _first_nonfinite("pile_lines", lines, "pile lines")
    with ResultsReader(path) as r:
        n = r.n_frames
        j = r._index(frame) if n else 0
        t = float(r.times[j]) if n else float("nan")
    with h5py.File(path, "r+", libver="latest") as f:
        g = f.require_group("analysis")
        if "pile_lines" in g:
            del g["pile_lines"]
        ds = g.create_dataset("pile_lines", data=lines)
        ds.attrs["frame"] = np.int64(j)
        ds.attrs["time"] = t
