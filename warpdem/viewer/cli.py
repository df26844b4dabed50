"""``warpdem view``: replay a results file in the browser, or export it for sharing.

    warpdem view PATH/results.h5 [--port 8080] [--host 127.0.0.1] [--color-by type]
    warpdem view PATH/results.h5 --export OUT_DIR [--fps 20] [--max-frames 300]
    warpdem view PATH/results.h5 --export-vtu OUT_DIR [--every N]

A PATH that is a folder means PATH/results.h5. The export writes OUT_DIR/scene.viser (a viser
recording) and OUT_DIR/index.html, a single self-contained page that plays it without Python.
--export-vtu writes VTK XML files for ParaView and other VTK tools (no XDMF needed): per frame
spheres_<i>.vtu and walls_<i>.vtu, and results.pvd, the collection to open (warpdem.io.xdmf);
--every N keeps every N-th frame (and the last).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from warpdem.viewer.scene import COLOR_MODES


def _results_path(p: str) -> Path:
    path = Path(p)
    if path.is_dir():
        path = path / "results.h5"
    if not path.exists():
        raise FileNotFoundError(f"no results file at {path}")
    return path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="warpdem view", description=__doc__.split("\n")[0])
    ap.add_argument("path", help="results.h5 (or the run folder holding it)")
    ap.add_argument("--port", type=int, default=8080, help="port of the viewer (default 8080)")
    ap.add_argument("--host", default="127.0.0.1", help="interface to serve on (default 127.0.0.1)")
    ap.add_argument("--color-by", choices=COLOR_MODES, default="type")
    ap.add_argument("--export", metavar="OUT_DIR", help="write scene.viser + index.html there and exit")
    ap.add_argument("--fps", type=float, default=20.0, help="export: recorded frames per playback second")
    ap.add_argument("--max-frames", type=int, default=300, help="export: keep at most this many frames")
    ap.add_argument("--export-vtu", metavar="OUT_DIR", help="write VTU files + results.pvd there and exit")
    ap.add_argument("--every", type=int, default=1, help="export-vtu: every N-th frame (default 1)")
    args = ap.parse_args(argv)
    try:
        path = _results_path(args.path)
        if not 0 <= args.port <= 65535:
            raise ValueError(f"--port = {args.port} is outside the allowed range [0, 65535]")
        if args.export_vtu:
            from warpdem.io.hdf5 import ResultsReader
            from warpdem.io.xdmf import export_vtu

            if args.every < 1:
                raise ValueError(f"--every = {args.every} is outside the allowed range [1, inf)")
            if os.path.exists(args.export_vtu) and not os.path.isdir(args.export_vtu):
                raise ValueError(f"--export-vtu = {args.export_vtu!r} exists and is not a folder")
            with ResultsReader(path) as r:
                n = r.n_frames
            if n == 0:
                raise ValueError(f"{path} has no frames to export")
            frames = sorted(set(range(0, n, args.every)) | {n - 1})
            out = export_vtu(path, args.export_vtu, frames=frames)
            print(f"wrote {out['frames']} frames to {args.export_vtu}; open {out['pvd']} in ParaView")
            return 0
        if args.export:
            from warpdem.viewer.replay import export_recording

            out = export_recording(path, args.export, color_by=args.color_by, fps=args.fps,
                                   max_frames=args.max_frames)
            print(f"wrote {out['viser']} and {out['html']} ({out['frames']} frames); open the HTML "
                  f"file in a browser, no Python needed")
            return 0
        from warpdem.viewer.replay import ReplayViewer

        ReplayViewer(path, port=args.port, host=args.host, color_by=args.color_by).run_forever()
        return 0
    except (OSError, ValueError) as e:  # a missing, damaged or foreign file; a busy port
        print(f"error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
