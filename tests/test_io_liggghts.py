"""LIGGGHTS files: read_data and dump round trips, and clear errors for bad files."""

from __future__ import annotations

import numpy as np
import pytest

from warpdem.errors import ConfigError
from warpdem.io.liggghts import (DumpSnapshot, dump_spheres, looks_like_dump, read_data, read_dump,
                                 select_snapshot, write_data, write_dump)


def _particles(n=25, seed=3):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-0.1, 0.1, (n, 3)), rng.uniform(1e-3, 3e-3, n), rng.uniform(800, 1200, n),
            rng.integers(1, 4, n))


def test_read_data_round_trip_is_exact(tmp_path):
    x, d, rho, t = _particles()
    v, w = np.random.default_rng(4).normal(size=(2, len(x), 3))
    box = ((-0.2, 0.2), (-0.25, 0.25), (-0.1, 0.3))
    write_data(tmp_path / "in.data", x, d, rho, box=box, types=t, n_types=4, velocities=v,
               angular_velocities=w, title="round trip")
    back = read_data(tmp_path / "in.data")
    assert back.title == "round trip" and back.n_types == 4 and back.box == box
    # repr() of a float64 reads back to the same float64
    np.testing.assert_array_equal(back.positions, x)
    np.testing.assert_array_equal(back.diameters, d)
    np.testing.assert_array_equal(back.radii, d / 2)
    np.testing.assert_array_equal(back.densities, rho)
    np.testing.assert_array_equal(back.types, t)
    np.testing.assert_array_equal(back.ids, np.arange(1, len(x) + 1))
    np.testing.assert_array_equal(back.velocities, v)
    np.testing.assert_array_equal(back.angular_velocities, w)


def test_dump_round_trip_is_exact_and_sorted_by_id(tmp_path):
    x, d, _, t = _particles(30)
    ids = np.random.default_rng(5).permutation(30) + 1      # LIGGGHTS writes ids unordered
    snaps = [DumpSnapshot(timestep=k * 1000, box=((-0.2, 0.2),) * 3,
                          columns={"id": ids, "type": t, "x": x[:, 0] + k, "y": x[:, 1], "z": x[:, 2],
                                   "radius": d / 2, "vx": np.full(30, 0.5 * k)}) for k in range(3)]
    write_dump(tmp_path / "a.dump", snaps)
    assert looks_like_dump(tmp_path / "a.dump")
    back = read_dump(tmp_path / "a.dump")
    assert [s.timestep for s in back] == [0, 1000, 2000]
    order = np.argsort(ids)
    for s, b in zip(snaps, back):
        assert list(b.columns) == list(s.columns) and b.box == s.box
        for name, col in s.columns.items():
            np.testing.assert_array_equal(b.columns[name], np.asarray(col, float)[order])
    last = dump_spheres(select_snapshot(back, None))
    np.testing.assert_array_equal(last["centres"], np.column_stack([x[:, 0] + 2, x[:, 1], x[:, 2]])[order])
    np.testing.assert_array_equal(last["radii"], d[order] / 2)
    assert select_snapshot(back, 1000).timestep == 1000
    with pytest.raises(ConfigError, match=r"--step 7 is not in the dump; timesteps present: \[0, 1000, 2000\]"):
        select_snapshot(back, 7)


def test_bad_files_name_the_line(tmp_path):
    p = tmp_path / "bad.dump"
    p.write_text("ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n"
                 "ITEM: ATOMS id x y z radius\n1 0 0 0 0.1\n2 0 abc 0 0.1\n")
    with pytest.raises(ConfigError, match=r"bad.dump: line 11, column 3: 'abc' is not a number"):
        read_dump(p)
    p.write_text("ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n3\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n"
                 "ITEM: ATOMS id x y z radius\n1 0 0 0 0.1\n")
    with pytest.raises(ConfigError, match=r"3 atoms declared but the file ends after 1 row"):
        read_dump(p)
    p.write_text("ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n"
                 "ITEM: ATOMS id x y z\n1 0 0 0\n")
    with pytest.raises(ConfigError, match=r"no radius \(or diameter\) column"):
        dump_spheres(read_dump(p)[0], source=str(p))
    d = tmp_path / "bad.data"
    d.write_text("t\n\n2 atoms\n1 atom types\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\nAtoms\n\n"
                 "1 1 0.01 1000 0.5 0.5 0.5\n2 3 0.01 1000 0.5 0.5 0.5\n")
    with pytest.raises(ConfigError, match=r"atom id 2 has type 3, allowed: integers 1..1"):
        read_data(d)
    d.write_text("t\n\n3 atoms\n1 atom types\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\nAtoms\n\n"
                 "1 1 0.01 1000 0.5 0.5 0.5\n2 1 0.01 1000 0.5 0.5 0.5\n")
    with pytest.raises(ConfigError, match=r"Atoms section has 2 rows, the header declares 3 atoms"):
        read_data(d)
