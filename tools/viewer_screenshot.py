"""A screenshot of a recorded run in warpdem's replay viewer, through headless chromium.

    python tools/viewer_screenshot.py outputs/pile_picture/results.h5 docs/pile.png [--frame -1]

Makes the README's picture: the last frame of a `scale=ci` cylinder lift
(`python -m warpdem experiment=cylinder_lift scale=ci hydra.run.dir=outputs/pile_picture`).
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def main(argv: list[str] | None = None) -> int:
    from PIL import Image

    from warpdem.viewer.headless import find_chromium, free_port, launch, new_tab, stop
    from warpdem.viewer.replay import ReplayViewer

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results")
    ap.add_argument("png")
    ap.add_argument("--frame", type=int, default=-1, help="frame index (negative: from the end)")
    ap.add_argument("--settle-s", type=float, default=8.0, help="real seconds to let the page draw")
    ap.add_argument("--crop", default="320,0,935,600", help="left,top,right,bottom in pixels")
    args = ap.parse_args(argv)
    chromium = find_chromium()
    if chromium is None:
        print("error: chromium not found on PATH (apt-get install chromium)", file=sys.stderr)
        return 2
    viewer = ReplayViewer(args.results, port=free_port(), verbose=False)
    profile = tempfile.mkdtemp(prefix="warpdem-chromium-")
    proc, port = launch(chromium, profile)
    try:
        frame = args.frame % viewer.reader.n_frames
        viewer.gui_frame.value = frame
        dev = new_tab(port, viewer.url)
        time.sleep(args.settle_s)   # the page loads viser's client and draws the scene in real time
        img = dev.screenshot()
        dev.close()
    finally:
        stop(proc)
        viewer.close()
        shutil.rmtree(profile, ignore_errors=True)
    left, top, right, bottom = (int(v) for v in args.crop.split(","))
    Path(args.png).parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(np.ascontiguousarray(img[top:bottom, left:right])).save(args.png, optimize=True)
    print(f"{args.png}: frame {frame} of {viewer.reader.n_frames}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
