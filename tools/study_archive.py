"""Carry a long study (a calibration chain, a gap study) across machines that do not keep outputs/.

    python tools/study_archive.py pack OUT_DIR STUDY.tar.gz     # the small files, one compressed file
    python tools/study_archive.py pack --checkpoints OUT_DIR STUDY.tar.gz  # and runs cut off mid-way
    python tools/study_archive.py unpack STUDY.tar.gz OUT_DIR   # back, then rerun the same command

The archive is kept outside the source tree (a study is reproduced by its command; the archive
only saves rerunning it). A destination not ending in .tar.gz or .tgz is written as a folder
with the same contents.

A bench study needs more machine time than one session has, and a fresh checkout starts with an
empty outputs/. What a sweep or a gap study needs to resume is small: each finished job's
`result.json` and `.hydra/*.yaml` (the sweep reuses a job whose overrides match), the stage
tables and summaries, and the gap study's `simulations/*.json` (tagged with the code fingerprint
that made them), and at the end the report with its figures. `pack` copies exactly those files
(suffixes in TEXT_SUFFIXES and FIGURE_SUFFIXES, each at most --max-kb) and leaves out
results.h5, checkpoints and huge logs, listing what it left out and their bytes in
MANIFEST.json next to a sha256 of every file it kept. The archive is replaced as a
whole (written beside it, then renamed), so an interrupted pack leaves the previous one intact.
`unpack` verifies every sha256 first, then copies the files into OUT_DIR, never overwriting a
file already there (a newer result of the same job wins); it prints how many it restored.
A job cut off mid-run is not in the archive (its checkpoint is binary): the rerun runs it again,
unless `--checkpoints` is given: then the `checkpoint.npz` of each job without a `result.json`
(a run cut off mid-way) is kept too, re-written compressed (a bench cylinder lift's 14 MB of
mostly empty contact slots shrink to a few MB; the arrays are the same), up to
--max-checkpoint-mb each. Finished jobs' checkpoints stay out.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import shutil
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import numpy as np

TEXT_SUFFIXES = (".json", ".yaml", ".yml", ".csv", ".md", ".log", ".txt",
                 ".in")   # (a calibration's LIGGGHTS snippet, liggghts_materials.in)
# a finished study's report figures, kept so its report.md reads in the repo (same size cap)
FIGURE_SUFFIXES = (".png", ".svg")
MANIFEST = "MANIFEST.json"
TARBALL_SUFFIXES = (".tar.gz", ".tgz")


def _is_tarball(path: Path) -> bool:
    return path.name.lower().endswith(TARBALL_SUFFIXES)


def _safe_rel(rel: str, where: str) -> str:
    """`rel` as read from an archive, refused unless it is a plain relative path inside it."""
    parts = Path(rel).parts
    if not rel or Path(rel).is_absolute() or ".." in parts or "\\" in rel:
        raise SystemExit(f"unpack: {where} names {rel!r}, a path outside the archive")
    return rel


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


CHECKPOINT = "checkpoint.npz"


def _pack_checkpoint(path: Path, target: Path, max_mb: float) -> str | None:
    """Write `path`'s arrays compressed to `target`; None if kept, else why it was left out."""
    if (path.parent / "result.json").exists():
        return "its job finished (result.json)"
    target.parent.mkdir(parents=True, exist_ok=True)
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    part = target.with_name(target.name + ".part.npz")
    np.savez_compressed(part, **arrays)
    if part.stat().st_size > max_mb * 2**20:
        part.unlink()
        return f"over {max_mb:g} MiB compressed"
    os.replace(part, target)
    return None


def pack(src: Path, dest: Path, max_kb: float = 256.0, checkpoints: bool = False,
         max_checkpoint_mb: float = 8.0) -> dict:
    """Mirror the small text files of `src` into `dest` (with `checkpoints`, also the checkpoints
    of jobs cut off mid-way, compressed); returns the manifest written there. `dest` ending in
    .tar.gz/.tgz is one compressed file, written beside itself and renamed into place."""
    src, dest = Path(src), Path(dest)
    if not _is_tarball(dest):
        return _pack_dir(src, dest, max_kb, checkpoints, max_checkpoint_mb)
    if not src.is_dir():
        raise SystemExit(f"pack: source {str(src)!r} is not a directory")
    with tempfile.TemporaryDirectory(prefix="study_archive_") as tmp:
        staged = Path(tmp) / "study"
        manifest = _pack_dir(src, staged, max_kb, checkpoints, max_checkpoint_mb)
        dest.parent.mkdir(parents=True, exist_ok=True)
        part = dest.with_name(dest.name + ".part")
        with tarfile.open(part, "w:gz") as tar:
            for path in sorted(staged.rglob("*")):
                if path.is_file():
                    tar.add(path, arcname=path.relative_to(staged).as_posix(), recursive=False)
        os.replace(part, dest)
    return manifest


def _pack_dir(src: Path, dest: Path, max_kb: float, checkpoints: bool,
              max_checkpoint_mb: float) -> dict:
    if not src.is_dir():
        raise SystemExit(f"pack: source {str(src)!r} is not a directory")
    if max_kb <= 0:
        raise SystemExit(f"pack: --max-kb must be > 0, got {max_kb}")
    if max_checkpoint_mb <= 0:
        raise SystemExit(f"pack: --max-checkpoint-mb must be > 0, got {max_checkpoint_mb}")
    tmp = dest.with_name(dest.name + ".packing")
    if tmp.exists():
        shutil.rmtree(tmp)
    kept, left_out = {}, {}
    for path in sorted(p for p in src.rglob("*") if p.is_file()):
        rel = path.relative_to(src).as_posix()
        size = path.stat().st_size
        if checkpoints and path.name == CHECKPOINT:
            why = _pack_checkpoint(path, tmp / rel, max_checkpoint_mb)
            if why is None:
                kept[rel] = {"bytes": (tmp / rel).stat().st_size, "sha256": _sha256(tmp / rel),
                             "source_bytes": size}
            else:
                left_out[rel] = {"bytes": size, "why": why}
        elif path.suffix.lower() not in TEXT_SUFFIXES + FIGURE_SUFFIXES:
            left_out[rel] = {"bytes": size, "why": "not a text result file"}
        elif size > max_kb * 1024:
            left_out[rel] = {"bytes": size, "why": f"over {max_kb:g} KiB"}
        else:
            target = tmp / rel
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(path, target)
            kept[rel] = {"bytes": size, "sha256": _sha256(target)}
    manifest = {"source": str(src), "packed_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                "max_kb": max_kb, "files": kept, "left_out": left_out}
    tmp.mkdir(parents=True, exist_ok=True)
    (tmp / MANIFEST).write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n")
    if dest.exists():
        old = dest.with_name(dest.name + ".old")
        if old.exists():
            shutil.rmtree(old)
        os.replace(dest, old)
        os.replace(tmp, dest)
        shutil.rmtree(old)
    else:
        dest.parent.mkdir(parents=True, exist_ok=True)
        os.replace(tmp, dest)
    return manifest


def unpack(archive: Path, out: Path) -> tuple[int, int]:
    """Copy an archive's files into `out` (existing files kept); returns (restored, already there)."""
    archive, out = Path(archive), Path(out)
    if archive.is_file() and _is_tarball(archive):
        with tempfile.TemporaryDirectory(prefix="study_archive_") as tmp:
            _extract(archive, Path(tmp))
            return _unpack_dir(Path(tmp), out)
    return _unpack_dir(archive, out)


def _extract(archive: Path, into: Path) -> None:
    """Unpack a tarball made by `pack`: regular files and folders at plain relative paths only."""
    try:
        with tarfile.open(archive, "r:gz") as tar:
            members = tar.getmembers()
            for m in members:
                _safe_rel(m.name, str(archive))
                if not (m.isfile() or m.isdir()):
                    raise SystemExit(f"unpack: {archive} holds {m.name!r}, which is not a plain file")
            # the "data" filter (Python >= 3.11.4) refuses the same again, and device files
            kw = {"filter": "data"} if hasattr(tarfile, "data_filter") else {}
            tar.extractall(into, members=members, **kw)
    except (tarfile.TarError, EOFError, OSError) as e:
        raise SystemExit(f"unpack: {archive} is not a readable .tar.gz ({e})") from None


def _unpack_dir(archive: Path, out: Path) -> tuple[int, int]:
    mf = archive / MANIFEST
    if not mf.is_file():
        raise SystemExit(f"unpack: {str(archive)!r} has no {MANIFEST} (not made by `pack`)")
    files = json.loads(mf.read_text())["files"]
    for rel, meta in files.items():  # all or nothing: check before copying anything
        _safe_rel(rel, MANIFEST)
        f = archive / rel
        if not f.is_file():
            raise SystemExit(f"unpack: {rel} is listed in {MANIFEST} but missing from the archive")
        if _sha256(f) != meta["sha256"]:
            raise SystemExit(f"unpack: {rel} does not match its sha256 in {MANIFEST} (edited or corrupt)")
    restored = present = 0
    for rel in files:
        target = out / rel
        if target.exists():
            present += 1
            continue
        target.parent.mkdir(parents=True, exist_ok=True)
        part = target.with_name(target.name + ".unpacking")
        shutil.copy2(archive / rel, part)
        os.replace(part, target)
        restored += 1
    return restored, present


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("pack", help="copy a study's small result files into one .tar.gz (or a folder)")
    p.add_argument("src")
    p.add_argument("dest")
    p.add_argument("--max-kb", type=float, default=256.0, help="largest file kept (KiB, default 256)")
    p.add_argument("--checkpoints", action="store_true",
                   help="also keep the checkpoints of jobs cut off mid-way (compressed)")
    p.add_argument("--max-checkpoint-mb", type=float, default=8.0,
                   help="largest compressed checkpoint kept (MiB, default 8)")
    u = sub.add_parser("unpack", help="restore an archive (.tar.gz or folder) into a study's output folder")
    u.add_argument("archive")
    u.add_argument("out")
    a = ap.parse_args(argv)
    if a.cmd == "pack":
        m = pack(Path(a.src), Path(a.dest), a.max_kb, a.checkpoints, a.max_checkpoint_mb)
        kb = sum(f["bytes"] for f in m["files"].values()) / 1024
        skipped = sum(f["bytes"] for f in m["left_out"].values()) / 2**20
        print(f"packed {len(m['files'])} files ({kb:.0f} KiB) into {a.dest}; left out "
              f"{len(m['left_out'])} files ({skipped:.1f} MiB), listed in {MANIFEST}")
    else:
        restored, present = unpack(Path(a.archive), Path(a.out))
        print(f"restored {restored} files into {a.out} ({present} already there, kept)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
