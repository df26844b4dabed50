"""Replay a recorded results.h5 in the browser, or export it as a viser recording + HTML page."""

from __future__ import annotations

import base64
import socket
import threading
import time as _time
from pathlib import Path

import numpy as np
import viser

from warpdem.fileio import atomic_write_bytes
from warpdem.io.hdf5 import ResultsReader
from warpdem.viewer import scene as sc
from warpdem.viewer.live import format_observables
from warpdem.viewer.exposure import warn_if_exposed
from warpdem.viewer.viser_scene import ViserScene


class ReplayViewer:
    """A viser server replaying the frames of one results file.

    GUI: a frame slider, play/pause, playback speed (x sim time), colouring, sim time and
    the observables of the frame shown; fitted pile-surface lines (/analysis/pile_lines) are
    drawn from the frame they were fitted to onwards."""

    def __init__(self, path, *, port: int = 8080, host: str = "127.0.0.1", color_by: str = "type",
                 verbose: bool = True):
        self.reader = ResultsReader(path)
        if self.reader.n_frames == 0:
            self.reader.close()
            raise ValueError(f"{path} has no frames to replay")
        if color_by not in sc.COLOR_MODES:
            raise ValueError(f"color_by = {color_by!r} is not one of {list(sc.COLOR_MODES)}")
        self.static = self.reader.static
        warn_if_exposed(host, "warpdem view")
        self.server = viser.ViserServer(host=host, port=int(port), verbose=False)
        self.url = f"http://{host}:{self.server.get_port()}"
        self.scene = ViserScene(self.server, self.static)
        self.current = -1
        self._lock = threading.Lock()
        self._stop = threading.Event()
        n = self.reader.n_frames
        modes = [m for m in sc.COLOR_MODES if m != "contacts" or "clump_contacts" in self.reader.frame_keys]

        gui = self.server.gui
        gui.add_markdown(f"**{Path(path).name}**: {n} frames, {self.static.nc} clumps, "
                         f"{self.static.ns} spheres" + ("" if self.reader.complete else " (incomplete run)"))
        self.gui_frame = gui.add_slider("frame", min=0, max=max(n - 1, 1), step=1, initial_value=0,
                                        disabled=n < 2)
        self.gui_time = gui.add_text("sim time [s]", "0", disabled=True)
        self.gui_playing = gui.add_checkbox("play", False)
        self.gui_speed = gui.add_slider("speed (x sim time)", min=0.05, max=20.0, step=0.05, initial_value=1.0)
        self.gui_color = gui.add_dropdown("colour by", modes, initial_value=color_by)
        self.gui_range = gui.add_markdown("")
        self.gui_obs = gui.add_markdown(format_observables(None))
        self.gui_frame.on_update(lambda _: self.show_frame(int(self.gui_frame.value)))
        self.gui_color.on_update(lambda _: self.show_frame(self.current, force=True))

        self.pile_lines = self.reader.pile_lines()
        self.pile_frame = self.reader.pile_lines_frame()
        self.show_frame(0)
        self.scene.look_at_frame(self.reader.frame(n - 1))
        self._player = threading.Thread(target=self._play_loop, name="warpdem-replay", daemon=True)
        self._player.start()
        if verbose:
            print(f"warpdem view: {self.url}  ({n} frames, t = {self.reader.times[0]:.4g} .. "
                  f"{self.reader.times[-1]:.4g} s)", flush=True)

    def show_frame(self, i: int, *, force: bool = False):
        """Draw frame i (clipped to the recorded range)."""
        i = int(np.clip(i, 0, self.reader.n_frames - 1))
        with self._lock:
            if i == self.current and not force:
                return
            frame = self.reader.frame(i)
            self.scene.update(frame, self.gui_color.value)
            self.current = i
            self.gui_time.value = f"{self.reader.times[i]:.5g}"
            self.gui_obs.content = format_observables(self.reader.observables_at(i))
            vr = self.scene.value_range
            self.gui_range.content = "" if vr is None else f"colour range: {vr[0]:.3g} to {vr[1]:.3g}"
            if self.pile_lines is not None:
                self.scene.set_pile_lines(self.pile_lines, visible=i >= self.pile_frame)
        if int(self.gui_frame.value) != i:
            self.gui_frame.value = i

    def _play_loop(self):
        times = self.reader.times
        t_wall, t_sim = _time.monotonic(), float(times[0])
        while not self._stop.wait(1 / 30):
            now = _time.monotonic()
            if not self.gui_playing.value:
                t_wall = now
                continue
            t_sim = float(times[max(self.current, 0)]) + (now - t_wall) * float(self.gui_speed.value)
            nxt = int(np.searchsorted(times, t_sim, side="right") - 1)
            if nxt >= len(times) - 1 and self.current >= len(times) - 1:
                nxt = 0  # loop
            if nxt != self.current:
                self.show_frame(nxt)
                t_wall = now

    def run_forever(self):
        """Serve until Ctrl-C."""
        try:
            while True:
                _time.sleep(1.0)
        except KeyboardInterrupt:
            pass
        finally:
            self.close()

    def close(self):
        self._stop.set()
        self._player.join(timeout=2)
        self.server.stop()
        self.reader.close()


def _free_port(host: str = "127.0.0.1") -> int:
    with socket.socket() as s:
        s.bind((host, 0))
        return s.getsockname()[1]




def embed_html(recording: bytes, *, dark_mode: bool = False) -> str:
    """A self-contained HTML page (viser's single-file client with the recording inlined as
    base64) that plays the recording in a browser without Python or a server."""
    # Same injection as viser's StateSerializer.as_html, which we cannot call after serialize().
    client = Path(viser.__file__).parent / "client" / "build" / "index.html"
    if not client.exists():
        raise FileNotFoundError(f"viser's built client {client} is missing; reinstall viser")
    html = client.read_text(encoding="utf-8")
    inject = (f'<script>window.__VISER_EMBED_DATA__="{base64.b64encode(recording).decode("ascii")}";'
              f"window.__VISER_EMBED_CONFIG__={{darkMode:{'true' if dark_mode else 'false'}}};</script>")
    head_end = html.index("</head>")
    return html[:head_end] + inject + html[head_end:]


def export_recording(h5_path, out_dir, *, color_by: str = "type", fps: float = 20.0,
                     max_frames: int = 300) -> dict:
    """Write ``scene.viser`` (viser recording: one frame every 1/fps s of playback) and
    ``index.html`` (self-contained page embedding it) into out_dir. At most max_frames frames
    are kept (evenly strided). Returns {"viser": path, "html": path, "frames": n}."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    with ResultsReader(h5_path) as reader:
        n = reader.n_frames
        if n == 0:
            raise ValueError(f"{h5_path} has no frames to export")
        if fps <= 0 or max_frames < 1:
            raise ValueError(f"export fps = {fps!r} must be > 0 and max_frames = {max_frames!r} >= 1")
        frames = np.unique(np.linspace(0, n - 1, min(n, int(max_frames))).round().astype(int))
        server = viser.ViserServer(host="127.0.0.1", port=_free_port(), verbose=False)
        try:
            scene = ViserScene(server, reader.static)
            scene.update(reader.frame(int(frames[0])), color_by)
            scene.look_at_frame(reader.frame(n - 1))
            lines, pile_frame = reader.pile_lines(), reader.pile_lines_frame()
            if lines is not None:
                scene.set_pile_lines(lines, visible=frames[0] >= pile_frame)
            recorder = server.get_scene_serializer()
            for i in frames[1:]:
                recorder.insert_sleep(1.0 / fps)
                scene.update(reader.frame(int(i)), color_by)
                if lines is not None:
                    scene.set_pile_lines(lines, visible=i >= pile_frame)
            recorder.insert_sleep(1.0 / fps)
            data = recorder.serialize()
        finally:
            server.stop()
    viser_path, html_path = out_dir / "scene.viser", out_dir / "index.html"
    atomic_write_bytes(viser_path, data)
    atomic_write_bytes(html_path, embed_html(data).encode("utf-8"))
    return {"viser": viser_path, "html": html_path, "frames": int(len(frames))}
