"""`warpdem measure pile FILE`: a cone of known angle from CSV, LIGGGHTS dump and results.h5."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from warpdem.cli import main
from warpdem.io.hdf5 import ResultsWriter, StaticData
from warpdem.io.liggghts import DumpSnapshot, write_dump
from warpdem.measure.pile import synthetic_cone_pile
from warpdem.measure.records import load_records

ANGLE = 38.0       # deg, slope of the synthetic cone
H = 0.1            # m, its height
RAD = 0.0025       # m, mean sphere radius
CONE_TOL_DEG = 0.3  # the bar tests/test_measure_pile.py sets for this cone with noise


@pytest.fixture(scope="module")
def cone():
    c, r = synthetic_cone_pile(ANGLE, H, RAD, seed=2)
    c = c + np.array([0.3, -0.2, 0.05])           # off the origin, floor at z = 0.05
    # float32-exact values: a results file stores positions and radii as float32, so the three
    # files then hold the same numbers
    return c.astype(np.float32).astype(np.float64), r.astype(np.float32).astype(np.float64)


def _write_csv(path, c, r, types=None):
    head = "x,y,z,r" + (",type" if types is not None else "")
    rows = [",".join(repr(float(v)) for v in (*p, rk)) + (f",{types[k]}" if types is not None else "")
            for k, (p, rk) in enumerate(zip(c, r))]
    path.write_text("# synthetic cone\n" + head + "\n" + "\n".join(rows) + "\n")


def _write_results(path, c, r):
    n = len(r)
    static = StaticData(sphere_radius=r, sphere_clump=np.arange(n), sphere_offset=np.zeros((n, 3)),
                        clump_type=np.zeros(n, int), clump_mass=r ** 3, type_names=["1"])
    with ResultsWriter(path, config_yaml="x: 1\n", metadata={"seed": 0}, static=static, xdmf=False) as w:
        for k, shift in enumerate((0.5, 0.0)):     # an earlier frame elsewhere, the pile last
            w.write_frame({"clump_position": c + shift, "clump_orientation": np.tile([0, 0, 0, 1.0], (n, 1)),
                           "clump_velocity": np.zeros((n, 3)), "clump_angular_velocity": np.zeros((n, 3))},
                          time=0.1 * k, step=10 * k)


def _run_json(capsys, *args):
    assert main(["measure", "pile", *map(str, args), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_cone_angle_and_identical_observables_from_csv_dump_and_results(tmp_path, cone, capsys):
    c, r = cone
    _write_csv(tmp_path / "pile.csv", c, r, types=["1"] * len(r))
    write_dump(tmp_path / "pile.dump", [
        DumpSnapshot(timestep=0, box=((-1, 1),) * 3, columns={"id": [1], "type": [1], "x": [0.0], "y": [0.0],
                                                               "z": [0.0], "radius": [0.01]}),
        DumpSnapshot(timestep=5000, box=((-1, 1),) * 3,
                     columns={"id": np.arange(1, len(r) + 1), "type": np.ones(len(r)), "x": c[:, 0],
                              "y": c[:, 1], "z": c[:, 2], "radius": r})])
    _write_results(tmp_path / "results.h5", c, r)
    from_csv = _run_json(capsys, tmp_path / "pile.csv")
    obs = from_csv["observables"]
    assert set(obs) >= {"angle_of_repose", "pile_height", "base_radius"}
    assert obs["angle_of_repose"] == pytest.approx(ANGLE, abs=CONE_TOL_DEG)
    assert obs["pile_height"] == pytest.approx(H, abs=2 * RAD)
    # base_radius encloses 99 % of the mass: inside the cone's foot R = H / tan(angle), and past
    # 0.8 R (a solid cone has 90 % of its mass within 0.8 R; the surface layer adds to the rim)
    foot = H / np.tan(np.radians(ANGLE))
    assert 0.8 * foot < obs["base_radius"] <= foot + RAD
    # h(r) follows the slope H - r tan(angle) on the flank: the surface spheres are centred one
    # radius inside it (noise 0.3 r), so their tops lie within about a radius of it
    prof_r, prof_h = (np.asarray(from_csv["height_profile"][k]) for k in ("r", "h"))
    flank = (prof_r > 0.2 * foot) & (prof_r < 0.8 * foot)
    assert flank.sum() >= 10
    np.testing.assert_allclose(prof_h[flank], H - prof_r[flank] * np.tan(np.radians(ANGLE)), atol=1.5 * RAD)
    assert from_csv["z0"] == pytest.approx(0.05, abs=RAD)        # min(z - r): the floor
    assert len(from_csv["height_profile"]["r"]) == len(from_csv["height_profile"]["h"]) > 5
    from_dump = _run_json(capsys, tmp_path / "pile.dump")
    from_h5 = _run_json(capsys, tmp_path / "results.h5")
    assert from_dump["source"]["timestep"] == 5000 and from_h5["source"]["frame"] == 1
    for other in (from_dump, from_h5):
        assert other["observables"] == obs
        assert other["height_profile"] == from_csv["height_profile"]
        assert other["z0"] == from_csv["z0"]
    # the options reach the measurement: another floor height changes the pile height by as much
    lower = _run_json(capsys, tmp_path / "pile.csv", "--z0", 0.04, "--n-sectors", 8)
    assert lower["observables"]["pile_height"] == pytest.approx(obs["pile_height"] + from_csv["z0"] - 0.04, abs=1e-12)
    assert lower["measure_params"]["n_sectors"] == 8
    # --frame / --step pick another snapshot
    first = _run_json(capsys, tmp_path / "results.h5", "--frame", 0, "--z0", from_csv["z0"] + 0.5)
    assert first["source"]["frame"] == 0
    assert first["observables"]["pile_height"] == pytest.approx(obs["pile_height"], abs=1e-6)


def test_records_for_the_gap_diagnosis(tmp_path, cone, capsys):
    c, r = cone
    _write_csv(tmp_path / "pile.csv", c, r)
    out = tmp_path / "aor.yaml"
    assert main(["measure", "pile", str(tmp_path / "pile.csv"), "--records", str(out),
                 "--condition", "diameter=0.1", "--condition", "lift_speed=0.01"]) == 0
    printed = capsys.readouterr().out
    assert "angle_of_repose" in printed and "wrote 7 record(s)" in printed
    recs = {rec.observable: rec for rec in load_records(out)}
    assert set(recs) == {"angle_of_repose", "pile_height", "base_radius", "height_profile",
                         "pile_height_r25", "pile_height_r50", "pile_height_r75"}
    foot = H / math.tan(math.radians(ANGLE))   # h(r) = tan(angle) (foot - r), within a particle radius
    for name, frac in (("pile_height_r25", 0.25), ("pile_height_r50", 0.5), ("pile_height_r75", 0.75)):
        ideal = math.tan(math.radians(ANGLE)) * (foot - frac * recs["base_radius"].value)
        assert recs[name].unit == "m" and recs[name].value == pytest.approx(ideal, abs=RAD)
    for rec in recs.values():
        assert rec.experiment == "cylinder_lift" and rec.condition == {"diameter": 0.1, "lift_speed": 0.01}
    assert recs["angle_of_repose"].value == pytest.approx(ANGLE, abs=CONE_TOL_DEG)
    assert 0 < recs["angle_of_repose"].sd < 2.0
    prof = recs["height_profile"]
    assert prof.coordinate_name == "r" and prof.value.size == prof.coordinate.size and prof.value[-1] > 0
    # --append replaces the records of the same ids, keeps the others
    assert main(["measure", "pile", str(tmp_path / "pile.csv"), "--records", str(out), "--append",
                 "--id-prefix", "b_", "--condition", "diameter=0.2"]) == 0
    assert len(load_records(out)) == 14


@pytest.mark.parametrize("body, message", [
    ("x,y,z,r\n0,0,0,0.01\n0,0,abc,0.01\n", r"pile.csv: line 3, column 'z' = 'abc' is not a number"),
    ("x,y,z,r\n0,0,0,0.01\n0,0,0\n", r"pile.csv: line 3: 3 values, the header names 4 columns"),
    ("x,y,z,r\n0,0,0,-0.01\n", r"pile.csv: line 2, column 'r' = '-0.01' is outside the allowed range \(0, inf\)"),
    ("x,y,z,r\n0,0,0,nan\n", r"pile.csv: line 2, column 'r' = 'nan' is not finite"),
    ("x,y,z,colour\n0,0,0,red\n", r"pile.csv: line 1: column 'colour' is not one of"),
    ("x,y,r\n0,0,0.01\n", r"pile.csv: line 1: column\(s\) \['z'\] missing"),
])
def test_bad_csv_rows_get_one_clear_line(tmp_path, capsys, body, message):
    (tmp_path / "pile.csv").write_text(body)
    assert main(["measure", "pile", str(tmp_path / "pile.csv")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and "Traceback" not in err
    import re
    assert re.search(message, err), err


def _bad_files(d):
    from warpdem.io.synthetic import write_synthetic_run

    (d / "adir").mkdir()
    (d / "empty.csv").write_text("")
    (d / "header_only.csv").write_text("x,y,z,r\n")
    (d / "noise.csv").write_bytes(bytes(range(256)) * 2)
    (d / "corrupt.h5").write_bytes(b"\x89HDF\r\n\x1a\n" + b"x" * 40)
    import h5py

    with h5py.File(d / "other.h5", "w") as f:
        f["a"] = [1, 2]
    write_synthetic_run(d / "whole.h5", n_clumps=5, n_frames=3)
    data = (d / "whole.h5").read_bytes()
    (d / "cut.h5").write_bytes(data[: len(data) // 2])  # a copy cut short
    dump = "ITEM: TIMESTEP\n100\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS pp pp pp\n0 1\n0 1\n0 1\n"
    (d / "short.dump").write_text(dump.format(n=3) + "ITEM: ATOMS id type x y z radius\n1 1 0 0 0 0.01\n")
    (d / "norad.dump").write_text(dump.format(n=1) + "ITEM: ATOMS id type x y z\n1 1 0 0 0\n")


@pytest.mark.parametrize("name, message", [
    ("missing.csv", r"missing.csv: no such file"),
    ("adir", r"adir: not a regular file"),
    ("empty.csv", r"empty.csv: no header row"),
    ("header_only.csv", r"header_only.csv: header but no particles"),
    ("noise.csv", r"noise.csv, line \d+: not a text file"),
    ("corrupt.h5", r"corrupt.h5 is not a readable HDF5 file"),
    ("other.h5", r"other.h5 is not a warpdem results file"),
    ("cut.h5", r"cut.h5 is not a readable HDF5 file: .*truncated file"),
    ("short.dump", r"short.dump: timestep 100: 3 atoms declared but the file ends after 1 row"),
    ("norad.dump", r"norad.dump: timestep 100 has no radius \(or diameter\) column"),
])
def test_bad_files_exit_2_with_one_line(tmp_path, capsys, name, message):
    _bad_files(tmp_path)
    assert main(["measure", "pile", str(tmp_path / name)]) == 2
    err = capsys.readouterr().err
    import re
    assert err.startswith("error: ") and err.count("\n") == 1 and "Traceback" not in err, err
    assert re.search(message, err), err


@pytest.mark.parametrize("args, message", [
    (["--records", "{out}", "--condition", "diameter=abc"], r"--condition.diameter = 'abc' is not a number; allowed: a finite number in \(0.0, 2.0\] m"),
    (["--records", "{out}", "--condition", "colour=3"], r"'colour' is not one of \['lift_speed', 'diameter'"),
    (["--records", "{out}"], r"--records needs the test condition"),
    (["--condition", "diameter=0.1"], r"--condition needs --records"),
    (["--axis", "1,2,3"], r"--axis = '1,2,3': allowed are mass, apex or X,Y"),
    (["--option", "colour=1"], r"--option 'colour=1': expected KEY=VALUE with KEY one of"),
    (["--frame", "0"], r"--frame is for warpdem results files"),
])
def test_bad_options_exit_2(tmp_path, cone, capsys, args, message):
    c, r = cone
    _write_csv(tmp_path / "pile.csv", c[:50], r[:50])
    args = [a.format(out=tmp_path / "o.yaml") for a in args]
    assert main(["measure", "pile", str(tmp_path / "pile.csv"), *args]) == 2
    err = capsys.readouterr().err
    import re
    assert err.startswith("error: ") and re.search(message, err), err
    assert not (tmp_path / "o.yaml").exists()
