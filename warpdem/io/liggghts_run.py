"""Running LIGGGHTS 3.8 (LIGGGHTS-PUBLIC, Debian's `liggghts`) beside warpdem: finding the
binary, running an input deck in a folder, and the open-cylinder STL the cylinder lift uses."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np

from warpdem.errors import ConfigError
from warpdem.fileio import atomic_write_text


def find_liggghts() -> str:
    """The LIGGGHTS binary on PATH (`liggghts`, or `lmp_auto`); ConfigError saying how to get it."""
    exe = shutil.which("liggghts") or shutil.which("lmp_auto")
    if exe is None:
        raise ConfigError("liggghts: no LIGGGHTS binary on PATH (liggghts or lmp_auto); allowed: install "
                          "LIGGGHTS 3.8, e.g. `apt-get install liggghts` on Debian")
    return exe


def run_liggghts(exe: str, deck: Path, workdir: Path, variables: dict | None = None, procs: int = 1,
                 timeout_s: float = 3600.0) -> str:
    """Run LIGGGHTS on the input file `deck` in `workdir` (with -var NAME VALUE for each of
    `variables`, on `procs` MPI ranks); returns the log text. RuntimeError with the log's tail
    when LIGGGHTS fails or reports an ERROR."""
    # (no "-screen none": some LIGGGHTS warnings fprintf to the screen stream and crash on NULL)
    cmd = [exe, "-in", str(deck), "-echo", "none", "-log", str(Path(workdir) / "log.liggghts")]
    for k, v in (variables or {}).items():
        cmd += ["-var", k, str(v)]
    if procs > 1:
        mpirun = shutil.which("mpirun")
        if mpirun is None:
            raise RuntimeError("mpirun not found (install openmpi-bin) for LIGGGHTS on several ranks")
        cmd = [mpirun, "--allow-run-as-root", "--oversubscribe", "-np", str(procs), "--bind-to", "none"] + cmd
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OMPI_MCA_btl_vader_single_copy_mechanism": "none"}
    p = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, timeout=timeout_s, env=env)
    log_path = Path(workdir) / "log.liggghts"
    log = log_path.read_text(errors="replace") if log_path.exists() else ""
    if p.returncode != 0 or "ERROR" in log:
        tail = "\n".join((log + p.stdout + p.stderr).splitlines()[-15:])
        raise RuntimeError(f"LIGGGHTS failed (rc {p.returncode}):\n{tail}")
    return log


def write_cylinder_stl(path: Path, radius: float, height: float, segments: int, centre=(0.0, 0.0)) -> None:
    """ASCII STL of the open lateral surface of a cylinder (axis z through `centre`, bottom
    circle at z = 0), vertices on the circle, normals inward, written atomically."""
    a = np.linspace(0, 2 * np.pi, segments + 1)
    cx, cy = centre
    lines = ["solid cylinder\n"]
    for k in range(segments):
        p0 = (float(cx + radius * np.cos(a[k])), float(cy + radius * np.sin(a[k])))
        p1 = (float(cx + radius * np.cos(a[k + 1])), float(cy + radius * np.sin(a[k + 1])))
        mid = 0.5 * (a[k] + a[k + 1])
        nx, ny = float(-np.cos(mid)), float(-np.sin(mid))
        for tri in (((p0, 0), (p1, 0), (p1, height)), ((p0, 0), (p1, height), (p0, height))):
            lines.append(f"facet normal {nx!r} {ny!r} 0.0\n outer loop\n")
            lines += [f"  vertex {p[0]!r} {p[1]!r} {z!r}\n" for p, z in tri]
            lines.append(" endloop\nendfacet\n")
    lines.append("endsolid cylinder\n")
    atomic_write_text(path, "".join(lines))
