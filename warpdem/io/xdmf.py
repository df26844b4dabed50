"""The whole scene of a results file for ParaView and other VTK tools: the XDMF sidecar, walls as
surfaces, and a VTU/PVD export.

XDMF sidecar ``<stem>.xmf`` (XDMF 3 syntax, read by ParaView's Xdmf3 and Xdmf readers). The
heavy data stays in the results file (hyperslabs into its growing /frames datasets); the walls,
which are small, are written into the sidecar itself. Three temporal collections, one grid per
frame, times from ``/frames/time``:

* ``spheres``: Polyvertex of the ns sub-spheres at ``/frames/sphere_position``; node attributes
  ``radius``, ``clump_id``, ``type``; for runs whose clumps are single spheres (sphere k is
  clump k) also ``velocity``, ``angular_velocity`` and ``active`` of each sphere.
* ``clumps``: Polyvertex of the nc clump centres of mass at ``/frames/clump_position``; node
  attributes ``velocity`` [m/s], ``angular_velocity`` [rad/s], ``active`` (1 inserted, 0 not
  yet), ``type``, ``mass`` [kg].
* ``walls`` (when the run has walls): per frame a spatial collection with one surface grid per
  wall, in its pose of that frame (``/frames/wall_pose``: x -> R(q) x + p). Analytic walls are
  tessellated (:func:`wall_surface`): a plane as a square of half-size ``draw_half_size`` (else
  half the scene's bounding-box diagonal) centred on the scene, a rectangle as its quad, a
  cylinder as a strip of 2 x CYLINDER_SEGMENTS triangles, a disc as a fan of DISC_SEGMENTS
  triangles; meshes as given (their vertices and triangles referenced in /model while the mesh
  is at its reference pose). Each wall grid has a cell attribute ``wall_index``.

:func:`export_vtu` writes the same scene as VTK XML files for tools without XDMF: one
``spheres_<i>.vtu`` and one ``walls_<i>.vtu`` per frame and a ``results.pvd`` collection (part 0
spheres, part 1 walls). There every sphere carries its own velocity, the rigid-body velocity of
its clump at its centre: v_c + omega_c x (x_s - x_c), its clump's angular velocity and active
flag.
"""

from __future__ import annotations

import base64
import os
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from warpdem.fileio import atomic_write_text

CYLINDER_SEGMENTS = 48
DISC_SEGMENTS = 48
IDENTITY_POSE = np.array([0, 0, 0, 0, 0, 0, 1.0])


# --------------------------------------------------------------------------- wall surfaces

def _perpendicular(n: np.ndarray) -> np.ndarray:
    """A unit vector perpendicular to the unit vector n."""
    a = np.array([1.0, 0, 0]) if abs(n[0]) < 0.9 else np.array([0, 1.0, 0])
    u = np.cross(n, a)
    return u / np.linalg.norm(u)


def _unit(v, what) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    norm = float(np.linalg.norm(v))
    if not (v.shape == (3,) and np.isfinite(v).all() and norm > 0):
        raise ValueError(f"{what} = {v.tolist()!r} is not a non-zero 3-vector")
    return v / norm


def scene_bounds(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) corners of the axis-aligned box holding the given points (k, 3)."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    p = p[np.isfinite(p).all(axis=1)]
    if p.size == 0:
        return -np.ones(3), np.ones(3)
    return p.min(axis=0), p.max(axis=0)


def wall_surface(wall: dict, bounds=None) -> tuple[np.ndarray, str, np.ndarray]:
    """Surface of one wall (the results-file wall dict) in its reference pose:
    (vertices (V, 3) f8, cell kind "quad" | "triangle", cells (F, 4 or 3) int). bounds: (lo, hi)
    of the scene, sizing an infinite plane that has no ``draw_half_size``."""
    kind = wall["kind"]
    if kind == "mesh":
        return (np.asarray(wall["vertices"], np.float64), "triangle", np.asarray(wall["triangles"], np.int64))
    o = np.asarray(wall["origin"], dtype=np.float64)
    n = _unit(wall["normal"], f"wall {wall.get('name')!r} normal")
    if kind in ("plane", "rectangle"):
        if kind == "plane":
            lo, hi = (np.asarray(b, np.float64) for b in (bounds if bounds is not None else (o - 1, o + 1)))
            centre = 0.5 * (lo + hi)
            centre = centre - np.dot(centre - o, n) * n           # the scene's centre, on the plane
            half = wall.get("draw_half_size") or max(0.5 * float(np.linalg.norm(hi - lo)), 1e-3)
            u = _perpendicular(n)
            hu = hv = float(half)
        else:
            centre = o
            u = _unit(wall["axis_u"], f"wall {wall.get('name')!r} axis_u")
            hu, hv = (float(h) for h in wall["half_extent"])
        v = np.cross(n, u)
        verts = np.array([centre - hu * u - hv * v, centre + hu * u - hv * v,
                          centre + hu * u + hv * v, centre - hu * u + hv * v])
        return verts, "quad", np.array([[0, 1, 2, 3]])
    u = _perpendicular(n)
    v = np.cross(n, u)
    if kind == "cylinder":
        s = CYLINDER_SEGMENTS
        phi = 2 * np.pi * np.arange(s) / s
        ring = float(wall["radius"]) * (np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * v)
        verts = np.concatenate([o + ring, o + float(wall["height"]) * n + ring])
        k = np.arange(s)
        k1 = (k + 1) % s
        tris = np.concatenate([np.column_stack([k, k1, s + k]), np.column_stack([k1, s + k1, s + k])])
        return verts, "triangle", tris
    if kind == "disc":
        s = DISC_SEGMENTS
        phi = 2 * np.pi * np.arange(s) / s
        ring = float(wall["radius"]) * (np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * v)
        verts = np.concatenate([o[None, :], o + ring])
        k = np.arange(s)
        return verts, "triangle", np.column_stack([np.zeros(s, np.int64), 1 + k, 1 + (k + 1) % s])
    raise ValueError(f"wall kind {kind!r} has no surface")


def posed(points: np.ndarray, pose) -> np.ndarray:
    """Reference points (V, 3) moved by a wall pose (position xyz, quaternion xyzw): R(q) x + p."""
    from warpdem.io.hdf5 import quat_rotate

    pose = np.asarray(pose, dtype=np.float64)
    return quat_rotate(np.broadcast_to(pose[3:], (len(points), 4)), points) + pose[:3]


def _scene_bounds_of(f, static, n_frames: int):
    """Bounds of the finite walls and of the active spheres of the first frame: fixed once a run
    has started, so a plane's drawn size does not change while frames are added."""
    pts = [wall_surface(w)[0] for w in static.walls if w["kind"] != "plane"]
    frames = f["frames"] if "frames" in f else {}
    if n_frames and "sphere_position" in frames:
        sp = frames["sphere_position"][0]
        if "active" in frames:
            sp = sp[frames["active"][0][static.sphere_clump] == 1]
        pts.append(sp)
    return scene_bounds(np.concatenate(pts)) if pts else None


# ------------------------------------------------------------------------------------ XDMF

def _xml_text(s: str) -> str:
    return s.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


_NUMBER = {np.dtype("float32"): 'NumberType="Float" Precision="4"', np.dtype("float64"): 'NumberType="Float" Precision="8"',
           np.dtype("int32"): 'NumberType="Int" Precision="4"', np.dtype("int64"): 'NumberType="Int" Precision="8"',
           np.dtype("uint8"): 'NumberType="UChar" Precision="1"'}


def _inline(a: np.ndarray, indent: str) -> str:
    a = np.asarray(a)
    fmt = repr if a.dtype.kind == "f" else (lambda x: str(int(x)))
    body = " ".join(fmt(float(x)) if a.dtype.kind == "f" else fmt(x) for x in a.reshape(-1).tolist())
    dims = " ".join(str(d) for d in a.shape)
    return f'{indent}<DataItem Dimensions="{dims}" {_NUMBER[a.dtype]} Format="XML">{body}</DataItem>'


def _slab(h5: str, path: str, i: int, stored: tuple, dtype) -> list[str]:
    """A HyperSlab DataItem selecting row i of an HDF dataset of shape `stored` (T, n[, k])."""
    row = stored[1:]
    nd = len(stored)
    start = " ".join([str(i)] + ["0"] * (nd - 1))
    ones = " ".join(["1"] * nd)
    count = " ".join(["1"] + [str(d) for d in row])
    return [f'<DataItem ItemType="HyperSlab" Dimensions="{" ".join(map(str, row))}" Type="HyperSlab">',
            f'  <DataItem Dimensions="3 {nd}" Format="XML" NumberType="Int">{start} {ones} {count}</DataItem>',
            f'  <DataItem Dimensions="{" ".join(map(str, stored))}" {_NUMBER[np.dtype(dtype)]} Format="HDF">'
            f'{_xml_text(f"{h5}:{path}")}</DataItem>',
            "</DataItem>"]


def _attribute(name: str, items: list[str], kind: str = "Scalar", center: str = "Node") -> list[str]:
    return ([f'<Attribute Name={quoteattr(name)} AttributeType="{kind}" Center="{center}">']
            + ["  " + s for s in items] + ["</Attribute>"])


def _hdf(h5: str, path: str, shape, dtype) -> list[str]:
    return [f'<DataItem Dimensions="{" ".join(map(str, shape))}" {_NUMBER[np.dtype(dtype)]} Format="HDF">'
            f'{_xml_text(f"{h5}:{path}")}</DataItem>']


def _ref(name: str) -> str:
    return f'<DataItem Reference="XML">/Xdmf/Domain/DataItem[@Name="{name}"]</DataItem>'


def _named(name: str, a, cache: dict, key, make=None) -> str:
    """A named inline DataItem (Domain level); its formatted numbers are cached under key."""
    if key not in cache:
        cache[key] = _inline(np.asarray(make() if a is None else a), "")
    return cache[key].replace("<DataItem ", f'<DataItem Name="{name}" ', 1)


def sidecar_text(h5_name: str, f, static, n_frames: int, cache: dict | None = None) -> str:
    """XDMF text for frames 0..n_frames-1 of the open results file `f` (h5py.File, also one being
    written), named `h5_name` relative to the sidecar. Layout in the module docstring. cache: a
    dict kept between calls for one run (a writer rewriting its sidecar) so that wall surfaces
    are formatted once."""
    frames = f["frames"]
    times = frames["time"][:n_frames] if n_frames else np.zeros(0)
    ns, nc, nw = static.ns, static.nc, static.nw
    stored = {k: tuple(frames[k].shape) for k in ("sphere_position", "clump_position", "clump_velocity",
                                                   "clump_angular_velocity", "active", "wall_pose") if k in frames}
    dtypes = {k: frames[k].dtype for k in stored}
    single = ns == nc and np.array_equal(static.sphere_clump, np.arange(nc))
    out = ['<?xml version="1.0" ?>', '<Xdmf Version="3.0">', "  <Domain>"]

    def block(lines, indent):
        out.extend(indent + s for s in lines)

    def points_frame(i, t, n, position):
        # one frame's opening: its time, n points and their positions (closed by the caller)
        out.extend([f'      <Grid Name="frame_{i}" GridType="Uniform">', f'        <Time Value="{float(t)!r}"/>',
                    f'        <Topology TopologyType="Polyvertex" NumberOfElements="{n}" NodesPerElement="1"/>',
                    '        <Geometry GeometryType="XYZ">'])
        block(_slab(h5_name, f"/frames/{position}", i, stored[position], dtypes[position]), "          ")
        out.append("        </Geometry>")

    # spheres
    out.append('    <Grid Name="spheres" GridType="Collection" CollectionType="Temporal">')
    for i, t in enumerate(times):
        points_frame(i, t, ns, "sphere_position")
        for att, path, dt in (("radius", "/model/sphere_radius", np.float32), ("clump_id", "/model/sphere_clump", np.int32),
                              ("type", "/model/sphere_type", np.int32)):
            block(_attribute(att, _hdf(h5_name, path, (ns,), dt)), "        ")
        if single:
            block(_kinematics(h5_name, i, stored, dtypes), "        ")
        out.append("      </Grid>")
    out.append("    </Grid>")
    # clumps
    out.append('    <Grid Name="clumps" GridType="Collection" CollectionType="Temporal">')
    for i, t in enumerate(times):
        points_frame(i, t, nc, "clump_position")
        block(_kinematics(h5_name, i, stored, dtypes), "        ")
        block(_attribute("type", _hdf(h5_name, "/model/clump_type", (nc,), np.int32)), "        ")
        block(_attribute("mass", _hdf(h5_name, "/model/clump_mass", (nc,), np.float64)), "        ")
        out.append("      </Grid>")
    out.append("    </Grid>")
    # walls: each distinct (wall, pose) surface once as a named DataItem of the Domain, the frames
    # refer to it (a static wall is written once, not once per frame)
    if nw:
        bounds = _scene_bounds_of(f, static, n_frames)
        surfaces = [wall_surface(w, bounds) for w in static.walls]
        poses = frames["wall_pose"][:n_frames].astype(np.float64) if "wall_pose" in frames and n_frames else \
            np.tile(IDENTITY_POSE, (n_frames, nw, 1))
        cache = {} if cache is None else cache
        items, names, wall_grids, n_named = [], {}, [], [0] * nw
        for k, (w, (verts, cell, cells)) in enumerate(zip(static.walls, surfaces)):
            mesh = w["kind"] == "mesh" and w.get("mesh_index") is not None
            if mesh:
                topo_item = _hdf(h5_name, f"/model/mesh_{w['mesh_index']}_triangles", cells.shape, np.int32)
            else:
                topo_item = [_named(f"wall_{k}_cells", cells.astype(np.int32), cache, (k, "cells", cell, len(verts)))]
                items += topo_item
                topo_item = [_ref(f"wall_{k}_cells")]
            grid_k = []
            for i in range(n_frames):
                pose = poses[i, k]
                if mesh and np.array_equal(pose, IDENTITY_POSE):
                    geom = _hdf(h5_name, f"/model/mesh_{w['mesh_index']}_vertices", verts.shape, np.float64)
                else:
                    key = (k, pose.tobytes(), cell, len(verts))
                    if key not in names:
                        names[key] = f"wall_{k}_pose_{n_named[k]}"
                        n_named[k] += 1
                        items.append(_named(names[key], None, cache, key, lambda: posed(verts, pose)))
                    geom = [_ref(names[key])]
                grid_k.append((topo_item, geom))
            wall_grids.append(grid_k)
        out.extend("    " + s for s in items)
        out.append('    <Grid Name="walls" GridType="Collection" CollectionType="Temporal">')
        for i, t in enumerate(times):
            out += [f'      <Grid Name="walls_{i}" GridType="Collection" CollectionType="Spatial">',
                    f'        <Time Value="{float(t)!r}"/>']
            for k, (w, (verts, cell, cells)) in enumerate(zip(static.walls, surfaces)):
                topo_item, geom = wall_grids[k][i]
                topo = "Quadrilateral" if cell == "quad" else "Triangle"
                name = f"wall_{k}_{w.get('name') or w['kind']}"
                out += [f'        <Grid Name={quoteattr(name)} GridType="Uniform">',
                        f'          <Topology TopologyType="{topo}" NumberOfElements="{len(cells)}">']
                block(topo_item, "            ")
                out += ["          </Topology>", '          <Geometry GeometryType="XYZ">']
                block(geom, "            ")
                out.append("          </Geometry>")
                block(_attribute("wall_index", [_inline(np.full(len(cells), k, np.int32), "")], center="Cell"),
                      "          ")
                out.append("        </Grid>")
            out.append("      </Grid>")
        out.append("    </Grid>")
    out += ["  </Domain>", "</Xdmf>", ""]
    return "\n".join(out)


def _kinematics(h5: str, i: int, stored: dict, dtypes: dict) -> list[str]:
    lines = []
    for att, key, kind in (("velocity", "clump_velocity", "Vector"),
                           ("angular_velocity", "clump_angular_velocity", "Vector"),
                           ("active", "active", "Scalar")):
        if key in stored:
            lines += _attribute(att, _slab(h5, f"/frames/{key}", i, stored[key], dtypes[key]), kind)
    return lines


def xdmf_text(h5_path, xmf_path=None) -> str:
    """The sidecar text for a results file on disk (relative reference from xmf_path's folder)."""
    from warpdem.io.hdf5 import ResultsReader

    h5_path = Path(h5_path)
    xmf_path = Path(xmf_path) if xmf_path else h5_path.with_suffix(".xmf")
    with ResultsReader(h5_path) as r:
        return sidecar_text(os.path.relpath(h5_path, xmf_path.parent), r._file, r.static, r.n_frames)


def write_xdmf(h5_path, xmf_path=None, *, h5_file=None, static=None, n_frames: int | None = None,
               cache: dict | None = None) -> Path:
    """(Re)write the XDMF sidecar of a results file, atomically. With h5_file (the writer's open
    h5py.File), static and n_frames it is written from the open file during a run; otherwise the
    file is read with ResultsReader (complete or not, e.g. after a crash)."""
    h5_path = Path(h5_path)
    xmf_path = Path(xmf_path) if xmf_path else h5_path.with_suffix(".xmf")
    if h5_file is not None:
        text = sidecar_text(os.path.relpath(h5_path, xmf_path.parent), h5_file, static, int(n_frames), cache)
    else:
        text = xdmf_text(h5_path, xmf_path)
    atomic_write_text(xmf_path, text)
    return xmf_path


# ------------------------------------------------------------------------------------- VTU

_VTK_TYPE = {np.dtype("float32"): "Float32", np.dtype("float64"): "Float64", np.dtype("int32"): "Int32",
             np.dtype("int64"): "Int64", np.dtype("uint8"): "UInt8"}
VTK_TRIANGLE, VTK_QUAD, VTK_VERTEX = 5, 9, 1


def _data_array(name: str, a: np.ndarray, indent: str) -> str:
    """A binary (base64, UInt64 byte-count header) inline DataArray."""
    a = np.ascontiguousarray(a)
    if a.dtype not in _VTK_TYPE:
        a = a.astype(np.float64)
    raw = a.astype(a.dtype.newbyteorder("<"), copy=False).tobytes()
    payload = base64.b64encode(np.uint64(len(raw)).tobytes() + raw).decode("ascii")
    ncomp = f' NumberOfComponents="{a.shape[1]}"' if a.ndim == 2 else ""
    return (f'{indent}<DataArray type="{_VTK_TYPE[a.dtype]}" Name={quoteattr(name)}{ncomp} '
            f'format="binary">{payload}</DataArray>')


def vtu_text(points: np.ndarray, connectivity: np.ndarray, offsets: np.ndarray, cell_types: np.ndarray,
             point_data: dict, cell_data: dict) -> str:
    """A VTK XML UnstructuredGrid document (little-endian, UInt64 headers)."""
    n_pts, n_cells = len(points), len(cell_types)
    lines = ['<?xml version="1.0"?>',
             '<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">',
             "  <UnstructuredGrid>", f'    <Piece NumberOfPoints="{n_pts}" NumberOfCells="{n_cells}">',
             "      <Points>", _data_array("Points", np.asarray(points, np.float64).reshape(-1, 3), "        "),
             "      </Points>", "      <Cells>",
             _data_array("connectivity", np.asarray(connectivity, np.int64), "        "),
             _data_array("offsets", np.asarray(offsets, np.int64), "        "),
             _data_array("types", np.asarray(cell_types, np.uint8), "        "), "      </Cells>"]
    for tag, data in (("PointData", point_data), ("CellData", cell_data)):
        lines.append(f"      <{tag}>")
        lines += [_data_array(k, v, "        ") for k, v in data.items()]
        lines.append(f"      </{tag}>")
    lines += ["    </Piece>", "  </UnstructuredGrid>", "</VTKFile>", ""]
    return "\n".join(lines)


def sphere_velocities(static, frame: dict) -> np.ndarray:
    """(ns, 3) f8 velocity of every sphere centre: v_c + omega_c x (x_s - x_c) of its clump."""
    c = static.sphere_clump
    arm = np.asarray(frame["sphere_position"], np.float64) - np.asarray(frame["clump_position"], np.float64)[c]
    w = np.asarray(frame["clump_angular_velocity"], np.float64)[c]
    return np.asarray(frame["clump_velocity"], np.float64)[c] + np.cross(w, arm)


def export_vtu(h5_path, out_dir, *, frames=None) -> dict:
    """Write spheres_<i>.vtu and walls_<i>.vtu for each frame (default all; or an iterable of
    indices) and results.pvd into out_dir. Returns {"pvd": path, "frames": count}."""
    from warpdem.io.hdf5 import ResultsReader

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    entries = []
    with ResultsReader(h5_path) as r:
        st = r.static
        idx = list(range(r.n_frames)) if frames is None else [r._index(i) for i in frames]
        bounds = _scene_bounds_of(r._file, st, r.n_frames) if st.nw else None
        surfaces = [wall_surface(w, bounds) for w in st.walls]
        for i in idx:
            fr = r.frame(i)
            t = float(r.times[i])
            active = fr.get("active", np.ones(st.nc, np.uint8))
            pdata = {"radius": st.sphere_radius, "clump_id": st.sphere_clump.astype(np.int32),
                     "type": st.sphere_type.astype(np.int32), "velocity": sphere_velocities(st, fr),
                     "angular_velocity": np.asarray(fr["clump_angular_velocity"], np.float64)[st.sphere_clump],
                     "active": np.asarray(active, np.uint8)[st.sphere_clump]}
            ns = st.ns
            sph = vtu_text(fr["sphere_position"], np.arange(ns), np.arange(1, ns + 1), np.full(ns, VTK_VERTEX),
                           pdata, {})
            name = f"spheres_{i:06d}.vtu"
            atomic_write_text(out / name, sph)
            entries.append((t, 0, name))
            if st.nw:
                pts, conn, offs, types, wid = [], [], [], [], []
                base = 0
                for k, (verts, cell, cells) in enumerate(surfaces):
                    pts.append(posed(verts, fr["wall_pose"][k]))
                    conn.append((cells + base).reshape(-1))
                    types.append(np.full(len(cells), VTK_QUAD if cell == "quad" else VTK_TRIANGLE, np.uint8))
                    wid.append(np.full(len(cells), k, np.int32))
                    base += len(verts)
                    offs.append(np.full(len(cells), cells.shape[1], np.int64))
                offsets = np.cumsum(np.concatenate(offs))
                wall = vtu_text(np.concatenate(pts), np.concatenate(conn), offsets, np.concatenate(types), {},
                                {"wall_index": np.concatenate(wid)})
                name = f"walls_{i:06d}.vtu"
                atomic_write_text(out / name, wall)
                entries.append((t, 1, name))
    pvd = ['<?xml version="1.0"?>', '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
           "  <Collection>"]
    pvd += [f'    <DataSet timestep="{t!r}" group="" part="{part}" file={quoteattr(name)}/>' for t, part, name in entries]
    pvd += ["  </Collection>", "</VTKFile>", ""]
    atomic_write_text(out / "results.pvd", "\n".join(pvd))
    return {"pvd": out / "results.pvd", "frames": len(idx)}
