"""The replay viewer really draws particles in a real (headless) browser, driven over DevTools."""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from warpdem.viewer.headless import WINDOW, find_chromium as _find_chromium, free_port as _free_port
from warpdem.viewer.headless import launch as _launch, new_tab as _new_tab, stop as _stop

pytestmark = pytest.mark.browser

ARTIFACTS = Path(__file__).resolve().parent.parent / "test-artifacts"
MIN_TYPE_PIXELS = 400  # each type's colour must cover at least this many pixels of the region
HUE_TOL_DEG = 14.0     # shading changes brightness, not hue: match on hue and saturation
MIN_SATURATION = 0.45
MIN_LINE_PIXELS = 300  # the two pile lines, 2 mm thick, span a few hundred pixels
MIN_CHANGED_FRACTION = 0.01  # after the slider move, >= 1 % of the region's pixels differ


def _hsv(img: np.ndarray):
    rgb = img.astype(np.float64) / 255.0
    mx, mn = rgb.max(-1), rgb.min(-1)
    d = mx - mn
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    with np.errstate(invalid="ignore", divide="ignore"):
        h = np.where(mx == r, (g - b) / d % 6, np.where(mx == g, (b - r) / d + 2, (r - g) / d + 4)) * 60.0
        s = np.where(mx > 0, d / mx, 0.0)
    return np.nan_to_num(h), s, mx


def _colour_pixels(img: np.ndarray, rgb) -> int:
    """Pixels whose hue is within HUE_TOL_DEG of rgb's, saturated and not black."""
    h, s, v = _hsv(img)
    h0, _, _ = _hsv(np.array([[rgb]], np.uint8))
    dh = np.abs((h - h0[0, 0] + 180.0) % 360.0 - 180.0)
    return int(np.count_nonzero((dh < HUE_TOL_DEG) & (s > MIN_SATURATION) & (v > 0.2)))


@pytest.fixture(scope="module")
def chromium():
    path = _find_chromium()
    if path is None:
        subprocess.run(["bash", str(Path(__file__).resolve().parent.parent / "tools" / "install_test_deps.sh")],
                       timeout=600)
        path = _find_chromium()
    if path is None:
        print("SKIP REASON: chromium not found and tools/install_test_deps.sh could not install it")
        pytest.skip("chromium not found (tools/install_test_deps.sh could not install it)")
    return path


def _wait_for_particles(dev, region, colours, timeout_s: float):
    """Screenshot every 0.5 s (real time) until every type colour shows, or timeout."""
    deadline = time.monotonic() + timeout_s
    while True:
        img = dev.screenshot()
        counts = [_colour_pixels(img[region], c) for c in colours]
        if min(counts) >= MIN_TYPE_PIXELS or time.monotonic() > deadline:
            return img, counts
        time.sleep(0.5)


def test_replay_viewer_draws_particles_and_the_slider_changes_the_picture(tmp_path, chromium):
    from warpdem.io.synthetic import write_synthetic_run
    from warpdem.viewer.replay import ReplayViewer, export_recording
    from warpdem.viewer.scene import PILE_LINE_COLOR, type_colors

    t0 = time.monotonic()
    ARTIFACTS.mkdir(exist_ok=True)
    path = tmp_path / "results.h5"
    static = write_synthetic_run(path, n_clumps=80, n_frames=30, n_types=2, pile_lines=True)
    viewer = ReplayViewer(path, port=_free_port(), verbose=False)
    profile = tempfile.mkdtemp(prefix="warpdem-chromium-")
    proc, port = _launch(chromium, profile)
    dev = None
    try:
        # open the tab at the viewer's URL: navigating an about:blank tab there can move the page
        # to another renderer and detach the DevTools session ("Not attached to an active page")
        dev = _new_tab(port, viewer.url)
        # Expected region: the middle of the 3D canvas, where the camera (looking at the particles)
        # puts them: between viser's control panel (right ~330 px) and the notification toasts
        # (left ~330 px), central 80 % of the height.
        region = (slice(int(0.1 * WINDOW[1]), int(0.9 * WINDOW[1])), slice(330, WINDOW[0] - 330))
        colours = [tuple(int(x) for x in c) for c in type_colors(len(static.type_names))]
        t_nav = time.monotonic()
        first, counts = _wait_for_particles(dev, region, colours, timeout_s=20)
        t_first = time.monotonic()
        _save(first, "viewer_frame0.png")
        assert min(counts) >= MIN_TYPE_PIXELS, (
            f"type colour pixel counts {counts} in the canvas region, need >= {MIN_TYPE_PIXELS} each "
            f"(screenshot in {ARTIFACTS / 'viewer_frame0.png'})")
        # The same counts outside the region would mean we matched GUI chrome, not particles.
        outside = np.concatenate([first[: region[0].start].reshape(-1, 3), first[region[0].stop:].reshape(-1, 3)])
        assert all(_colour_pixels(outside[None], c) < n for c, n in zip(colours, counts))

        viewer.gui_frame.value = viewer.reader.n_frames - 1  # as a user dragging the slider
        assert viewer.current == viewer.reader.n_frames - 1
        deadline = time.monotonic() + 10
        while True:
            time.sleep(1.0)
            second = dev.screenshot()
            changed = np.mean(np.any(second[region] != first[region], axis=-1))
            if changed >= MIN_CHANGED_FRACTION or time.monotonic() > deadline:
                break
        _save(second, "viewer_last_frame.png")
        assert changed >= MIN_CHANGED_FRACTION, f"only {changed:.4f} of the region changed after the slider move"
        counts2 = [_colour_pixels(second[region], c) for c in colours]
        assert min(counts2) >= MIN_TYPE_PIXELS, counts2
        # The fitted pile lines belong to the last frame: hidden at frame 0, drawn now.
        red0, red1 = (_colour_pixels(img[region], PILE_LINE_COLOR) for img in (first, second))
        assert red0 < 50 and red1 >= MIN_LINE_PIXELS, (red0, red1)

        # The exported page plays the recording from a file, with no server behind it.
        t_export = time.monotonic()
        out = export_recording(path, tmp_path / "export", max_frames=30)
        dev.close()
        dev = _new_tab(port, out["html"].resolve().as_uri())
        exported, counts3 = _wait_for_particles(dev, region, colours, timeout_s=20)
        _save(exported, "viewer_exported_html.png")
        assert min(counts3) >= MIN_TYPE_PIXELS, (
            f"exported page: type colour pixel counts {counts3} (screenshot viewer_exported_html.png)")
        t_export = time.monotonic() - t_export
        print(f"browser test: type pixels {counts} then {counts2}, exported page {counts3} "
              f"({t_export:.1f} s), pile-line pixels {red0} then {red1}, changed {changed:.3f}, "
              f"{time.monotonic() - t0:.1f} s (launch+navigate {t_nav - t0:.1f} s, first picture "
              f"{t_first - t_nav:.1f} s)")
    finally:
        if dev is not None:
            dev.close()
        _stop(proc)
        viewer.close()
        shutil.rmtree(profile, ignore_errors=True)


def _save(img: np.ndarray, name: str):
    from PIL import Image

    tmp = ARTIFACTS / (name + ".tmp")
    Image.fromarray(img).save(tmp, format="PNG")
    os.replace(tmp, ARTIFACTS / name)
