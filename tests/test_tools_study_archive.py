"""tools/study_archive.py: a sweep packed on one machine (into one .tar.gz or a folder) resumes on
another without rerunning a finished job; binary and oversized files stay out; a corrupted archive,
or one naming a path outside itself, is refused."""

import io
import json
import os
import subprocess
import tarfile
import sys
from pathlib import Path

import pytest

from warpdem.doe.sweep import Outcome, StageSpec, run_stage

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
import study_archive  # noqa: E402

FACTORS = [{"name": "a", "path": "p.a", "low": 0.0, "high": 2.0},
           {"name": "b", "path": "p.b", "low": 10.0, "high": 20.0}]
SPEC = StageSpec.from_mapping({"factors": FACTORS, "design": {"type": "two-level-factorial"},
                               "response": "y", "seed_path": "seed", "stage": "t"})


def _launcher(sweep_dir, calls):
    """In-process jobs: y = a + b; each writes result.json, overrides.yaml and a binary results.h5."""
    def launch(jobs, first):
        out = []
        for job in jobs:
            vals = dict(o.split("=", 1) for o in job)
            calls.append(vals["hydra.sweep.subdir"])
            jd = sweep_dir / vals["hydra.sweep.subdir"]
            (jd / ".hydra").mkdir(parents=True, exist_ok=True)
            task = [o for o in job if not o.startswith("hydra.")]
            (jd / ".hydra" / "overrides.yaml").write_text("".join(f"- {t}\n" for t in task))
            y = float(vals["p.a"]) + float(vals["p.b"])
            (jd / "result.json").write_text(json.dumps({"observables": {"y": y}}))
            (jd / "results.h5").write_bytes(b"\x89HDF\r\n" + bytes(2048))
            out.append(Outcome("ok", {"y": y}, "", str(jd)))
        return out
    return launch


def test_packed_sweep_resumes_elsewhere_without_rerunning(tmp_path):
    first = tmp_path / "machine1" / "stage"
    calls = []
    res1 = run_stage(SPEC, first, _launcher(first, calls))
    assert len(calls) == 4 and not res1.failed
    (first / "sweep.log").write_text("x" * 300_000)  # a log over the size cap
    (first / "report").mkdir()   # a finished chain's report, its figure and its LIGGGHTS snippet
    (first / "report" / "contour.png").write_bytes(b"\x89PNG\r\n" + bytes(1000))
    (first / "report" / "liggghts_materials.in").write_text("fix m all property/global youngsModulus peratomtype 1e7\n")
    archive = tmp_path / "kept" / "stage"
    m = study_archive.pack(first, archive, max_kb=256)
    assert "point_000/result.json" in m["files"] and "point_000/.hydra/overrides.yaml" in m["files"]
    assert m["left_out"]["point_000/results.h5"]["why"] == "not a text result file"
    assert m["left_out"]["sweep.log"]["bytes"] == 300_000
    assert "report/contour.png" in m["files"] and "report/liggghts_materials.in" in m["files"]
    assert not (archive / "sweep.log").exists() and not (archive / "point_001" / "results.h5").exists()

    second = tmp_path / "machine2" / "stage"
    restored, present = study_archive.unpack(archive, second)
    assert restored == len(m["files"]) and present == 0
    calls2 = []
    res2 = run_stage(SPEC, second, _launcher(second, calls2))
    assert calls2 == [] and res2.n_reused == 4
    assert res2.response_values().tolist() == res1.response_values().tolist()

    # a job that had not finished when packing runs again; the others are reused
    (second / "point_002" / "result.json").unlink()
    (second / "doe_table.csv").unlink()
    calls3 = []
    run_stage(SPEC, second, _launcher(second, calls3))
    assert calls3 == ["point_002"]


def test_unpack_keeps_existing_files_and_repacking_replaces_the_archive(tmp_path):
    src = tmp_path / "src"
    (src / "a").mkdir(parents=True)
    (src / "a" / "r.json").write_text('{"v": 1}')
    archive = tmp_path / "arc"
    study_archive.pack(src, archive)
    out = tmp_path / "out"
    (out / "a").mkdir(parents=True)
    (out / "a" / "r.json").write_text('{"v": 2}')
    assert study_archive.unpack(archive, out) == (0, 1)
    assert json.loads((out / "a" / "r.json").read_text()) == {"v": 2}
    (src / "a" / "r.json").unlink()
    (src / "b.csv").write_text("x\n1\n")
    m = study_archive.pack(src, archive)
    assert sorted(m["files"]) == ["b.csv"] and not (archive / "a" / "r.json").exists()
    assert not (tmp_path / "arc.packing").exists() and not (tmp_path / "arc.old").exists()


def test_corrupted_archive_is_refused_before_anything_is_copied(tmp_path):
    src = tmp_path / "src"
    src.mkdir()
    (src / "one.json").write_text("{}")
    (src / "two.json").write_text("[]")
    archive = tmp_path / "arc"
    study_archive.pack(src, archive)
    (archive / "two.json").write_text("[1]")
    out = tmp_path / "out"
    with pytest.raises(SystemExit, match="two.json does not match its sha256"):
        study_archive.unpack(archive, out)
    assert not out.exists()
    with pytest.raises(SystemExit, match="has no MANIFEST.json"):
        study_archive.unpack(src, out)


def test_command_line_pack_and_unpack(tmp_path):
    src = tmp_path / "src"
    (src / "p").mkdir(parents=True)
    (src / "p" / "result.json").write_text('{"observables": {"y": 1}}')
    (src / "p" / "ckpt.h5").write_bytes(bytes(10))
    tool = [sys.executable, str(ROOT / "tools" / "study_archive.py")]
    r = subprocess.run(tool + ["pack", str(src), str(tmp_path / "arc")], capture_output=True, text=True)
    assert r.returncode == 0 and "packed 1 files" in r.stdout and "left out 1 files" in r.stdout
    r = subprocess.run(tool + ["unpack", str(tmp_path / "arc"), str(tmp_path / "out")],
                       capture_output=True, text=True)
    assert r.returncode == 0 and "restored 1 files" in r.stdout
    assert (tmp_path / "out" / "p" / "result.json").read_text() == '{"observables": {"y": 1}}'
    r = subprocess.run(tool + ["pack", str(tmp_path / "nope"), str(tmp_path / "arc2")],
                       capture_output=True, text=True)
    assert r.returncode != 0 and "is not a directory" in r.stderr


def test_checkpoints_of_cut_off_jobs_travel_compressed_with_checkpoints(tmp_path):
    """With --checkpoints a job cut off mid-way (checkpoint.npz, no result.json) keeps its
    checkpoint, compressed, with the same arrays; a finished job's checkpoint stays out, and
    without the option every checkpoint does."""
    import numpy as np

    study = tmp_path / "study"
    running, finished = study / "stage" / "point_001", study / "stage" / "point_000"
    for d in (running, finished):
        d.mkdir(parents=True)
    arrays = {"shear": np.zeros((20000, 3), np.float32), "step": np.array(42),
              "meta": np.array('{"phase": "lift"}')}
    arrays["shear"][::97] = 1.5
    for d in (running, finished):
        np.savez(d / "checkpoint.npz", **arrays)
    (finished / "result.json").write_text("{}")

    plain = study_archive.pack(study, tmp_path / "plain")
    assert "stage/point_001/checkpoint.npz" in plain["left_out"]

    m = study_archive.pack(study, tmp_path / "archive", checkpoints=True)
    kept = m["files"]["stage/point_001/checkpoint.npz"]
    assert kept["bytes"] < kept["source_bytes"] / 4   # compressed
    assert "finished" in m["left_out"]["stage/point_000/checkpoint.npz"]["why"]
    out = tmp_path / "elsewhere"
    restored, _ = study_archive.unpack(tmp_path / "archive", out)
    assert restored == 2   # the checkpoint and the finished job's result.json
    with np.load(out / "stage" / "point_001" / "checkpoint.npz") as z:
        assert set(z.files) == set(arrays)
        for k, v in arrays.items():
            assert np.array_equal(z[k], v), k
    assert not (out / "stage" / "point_000" / "checkpoint.npz").exists()
    with pytest.raises(SystemExit, match="max-checkpoint-mb"):
        study_archive.pack(study, tmp_path / "bad", checkpoints=True, max_checkpoint_mb=0)


def test_tarball_is_one_file_and_resumes_the_sweep(tmp_path):
    first = tmp_path / "machine1" / "stage"
    run_stage(SPEC, first, _launcher(first, []))
    archive = tmp_path / "kept" / "stage.tar.gz"
    m = study_archive.pack(first, archive)
    assert archive.is_file() and list(archive.parent.iterdir()) == [archive]   # no .part left
    assert (archive.stat().st_mode & 0o777) == 0o666 & ~_umask()
    with tarfile.open(archive, "r:gz") as tar:
        names = set(tar.getnames())
    assert names == set(m["files"]) | {"MANIFEST.json"}
    second = tmp_path / "machine2" / "stage"
    restored, present = study_archive.unpack(archive, second)
    assert restored == len(m["files"]) and present == 0
    calls = []
    assert run_stage(SPEC, second, _launcher(second, calls)).n_reused == 4 and calls == []


def _umask():
    u = os.umask(0)
    os.umask(u)
    return u


def test_tarball_or_manifest_naming_a_path_outside_is_refused(tmp_path):
    bad = tmp_path / "bad.tar.gz"
    with tarfile.open(bad, "w:gz") as tar:
        data = b"{}"
        info = tarfile.TarInfo("../escaped.json")
        info.size = len(data)
        tar.addfile(info, io.BytesIO(data))
    with pytest.raises(SystemExit, match="a path outside the archive"):
        study_archive.unpack(bad, tmp_path / "out")
    assert not (tmp_path / "escaped.json").exists() and not (tmp_path / "out").exists()

    folder = tmp_path / "arc"
    folder.mkdir()
    (folder / "MANIFEST.json").write_text(json.dumps({"files": {"../x.json": {"sha256": "0"}}}))
    with pytest.raises(SystemExit, match="MANIFEST.json names '../x.json'"):
        study_archive.unpack(folder, tmp_path / "out")

    (tmp_path / "not.tgz").write_bytes(b"not a tarball")
    with pytest.raises(SystemExit, match="is not a readable .tar.gz"):
        study_archive.unpack(tmp_path / "not.tgz", tmp_path / "out")


def test_command_line_tarball(tmp_path):
    src = tmp_path / "src"
    (src / "p").mkdir(parents=True)
    (src / "p" / "result.json").write_text('{"observables": {"y": 2}}')
    tool = [sys.executable, str(ROOT / "tools" / "study_archive.py")]
    r = subprocess.run(tool + ["pack", str(src), str(tmp_path / "s.tar.gz")], capture_output=True, text=True)
    assert r.returncode == 0 and "packed 1 files" in r.stdout, r.stderr
    r = subprocess.run(tool + ["unpack", str(tmp_path / "s.tar.gz"), str(tmp_path / "out")],
                       capture_output=True, text=True)
    assert r.returncode == 0 and "restored 1 files" in r.stdout, r.stderr
    assert (tmp_path / "out" / "p" / "result.json").read_text() == '{"observables": {"y": 2}}'
