"""Live viewer: stream a running simulation to the browser, with pause / resume / step.

The run loop calls ``viewer.wait_if_paused()`` before each step and ``viewer.update(frame, t,
observables, step=n)`` after it. ``update`` returns at once unless 1/update_hz wall seconds have
passed since the last push (or the run is paused: then every step is shown), so streaming costs
a bounded, small share of the solver's time whatever the step rate. A push copies the arrays
and hands them to a worker thread that colours and sends them (``background=True``), so the
run loop pays for the copy only; ``flush()`` waits until the newest pushed frame is drawn.
"""

from __future__ import annotations

import threading
import time as _time

import numpy as np
import viser

from warpdem.errors import check_range
from warpdem.io.hdf5 import StaticData
from warpdem.viewer import scene as sc
from warpdem.viewer.exposure import warn_if_exposed
from warpdem.viewer.viser_scene import ViserScene


def format_observables(observables: dict | None) -> str:
    """Markdown list of observables (name: value), or a dash."""
    if not observables:
        return "observables: -"
    return "\n".join(f"- **{k}**: {v:.4g}" for k, v in observables.items())


class LiveViewer:
    """A viser server showing one running simulation of `static` (warpdem.io.hdf5.StaticData).

    Frames passed to ``update`` are dicts of arrays named like /frames in the results file
    (sphere_position (ns,3), clump_position (nc,3), clump_velocity, clump_angular_velocity,
    active (nc,), optionally wall_pose (nw,7) and clump_contacts (nc,))."""

    def __init__(self, static: StaticData, *, port: int = 8080, host: str = "127.0.0.1",
                 update_hz: float = 10.0, color_by: str = "type", background: bool = True,
                 verbose: bool = True):
        self.update_hz = check_range("viewer.update_hz", update_hz, 0.0, 1000.0, low_open=True)
        check_range("viewer.port", port, 0, 65535)
        if color_by not in sc.COLOR_MODES:
            raise ValueError(f"viewer.color_by = {color_by!r} is not one of {list(sc.COLOR_MODES)}")
        self.static = static
        warn_if_exposed(host, "warpdem viewer")
        self.server = viser.ViserServer(host=host, port=int(port), verbose=False)
        self.url = f"http://{host}:{self.server.get_port()}"
        if verbose:
            print(f"warpdem viewer: {self.url}", flush=True)
        self.scene = ViserScene(self.server, static)
        self.pushes = 0
        self._cond = threading.Condition()
        self._paused = False
        self._step_tokens = 0
        self._closed = False
        self._last_push = -np.inf
        self._last_step_push: tuple[float, int] | None = None
        self._calls = 0
        self._last_frame: dict | None = None
        self._camera_set = False
        self.steps_per_second = float("nan")
        # With background=True the run loop only copies the arrays; colouring and sending happen
        # on a worker thread that always draws the newest pending frame (older ones are dropped).
        self._background = bool(background)
        self._pending: tuple | None = None
        self._render_busy = False
        self._render_cond = threading.Condition()
        self._worker = None
        if self._background:
            self._worker = threading.Thread(target=self._render_loop, name="warpdem-viewer", daemon=True)
            self._worker.start()

        gui = self.server.gui
        self.gui_color = gui.add_dropdown("colour by", sc.COLOR_MODES, initial_value=color_by)
        self.gui_time = gui.add_text("sim time [s]", "0", disabled=True)
        self.gui_rate = gui.add_text("steps / s", "-", disabled=True)
        self.gui_range = gui.add_markdown("")
        self.gui_obs = gui.add_markdown(format_observables(None))
        self.gui_pause = gui.add_button("Pause")
        self.gui_resume = gui.add_button("Resume", disabled=True)
        self.gui_step = gui.add_button("Step", disabled=True)
        self.gui_pause.on_click(lambda _: self.pause())
        self.gui_resume.on_click(lambda _: self.resume())
        self.gui_step.on_click(lambda _: self.step_once())
        self.gui_color.on_update(lambda _: self._redraw())

    # ---------------------------------------------------------------- pause / resume / step
    @property
    def paused(self) -> bool:
        return self._paused

    def pause(self):
        with self._cond:
            self._paused = True
            self._cond.notify_all()
        self.gui_pause.disabled, self.gui_resume.disabled, self.gui_step.disabled = True, False, False

    def resume(self):
        with self._cond:
            self._paused = False
            self._step_tokens = 0
            self._cond.notify_all()
        self.gui_pause.disabled, self.gui_resume.disabled, self.gui_step.disabled = False, True, True

    def step_once(self):
        """While paused, let exactly one more step through wait_if_paused."""
        with self._cond:
            if self._paused:
                self._step_tokens += 1
                self._cond.notify_all()

    def wait_if_paused(self, timeout: float | None = None) -> bool:
        """Block while paused (a Step click releases one call). Returns False if `timeout` [s]
        ran out while still paused, True when the caller may step."""
        deadline = None if timeout is None else _time.monotonic() + timeout
        with self._cond:
            while self._paused and self._step_tokens == 0 and not self._closed:
                remaining = None if deadline is None else deadline - _time.monotonic()
                if remaining is not None and remaining <= 0:
                    return False
                self._cond.wait(remaining)
            if self._paused and self._step_tokens:
                self._step_tokens -= 1
            return True

    # ---------------------------------------------------------------------------- streaming
    def due(self) -> bool:
        """True if the next update() would push (lets callers skip building a frame)."""
        return self._paused or _time.monotonic() - self._last_push >= 1.0 / self.update_hz

    def update(self, frame: dict, time: float, observables: dict | None = None, *,
               step: int | None = None, force: bool = False) -> bool:
        """Offer the current state; push it to the browser if 1/update_hz wall seconds passed
        since the last push, or while paused, or with force. `step` is the solver step number
        (for steps/s; if omitted each call counts as one step). Returns True if pushed."""
        self._calls += 1
        step = self._calls if step is None else int(step)
        now = _time.monotonic()
        if not (force or self._paused or now - self._last_push >= 1.0 / self.update_hz):
            return False
        self._last_push = now
        # Copy: the caller may reuse its buffers, and a colour change redraws this frame later.
        frame_copy = {k: np.array(v) for k, v in frame.items() if v is not None}
        if self._last_step_push is not None and now > self._last_step_push[0]:
            self.steps_per_second = (step - self._last_step_push[1]) / (now - self._last_step_push[0])
        self._last_step_push = (now, step)
        job = (frame_copy, float(time), dict(observables or {}), self.steps_per_second)
        if self._background:
            with self._render_cond:
                self._pending = job
                self._render_cond.notify_all()
        else:
            self._render(*job)
        self.pushes += 1
        return True

    def _render(self, frame: dict, time: float, observables: dict, rate: float):
        self._last_frame = frame
        self.scene.update(frame, self.gui_color.value)
        if not self._camera_set:
            self.scene.look_at_frame(frame)
            self._camera_set = True
        if np.isfinite(rate):
            self.gui_rate.value = f"{rate:.1f}"
        self.gui_time.value = f"{time:.5g}"
        self.gui_obs.content = format_observables(observables)
        self._show_range()

    def _render_loop(self):
        while True:
            with self._render_cond:
                while self._pending is None and not self._closed:
                    self._render_cond.wait()
                if self._closed:
                    return
                job, self._pending = self._pending, None
                self._render_busy = True
            try:
                self._render(*job)
            except Exception as e:  # a drawing error must not kill the run; show it instead
                self.gui_range.content = f"*viewer error: {e}*"
            finally:
                with self._render_cond:
                    self._render_busy = False
                    self._render_cond.notify_all()

    def flush(self, timeout: float = 10.0) -> bool:
        """Wait until the last pushed frame has been drawn (background mode). True if idle."""
        deadline = _time.monotonic() + timeout
        with self._render_cond:
            while self._pending is not None or self._render_busy:
                remaining = deadline - _time.monotonic()
                if remaining <= 0:
                    return False
                self._render_cond.wait(remaining)
        return True

    def _redraw(self):
        if self._last_frame is not None:
            try:
                self.scene.update(self._last_frame, self.gui_color.value)
            except ValueError as e:  # e.g. contacts not recorded: say so, keep the old colours
                self.gui_range.content = f"*{e}*"
                return
            self._show_range()

    def _show_range(self):
        vr = self.scene.value_range
        self.gui_range.content = "" if vr is None else f"colour range: {vr[0]:.3g} to {vr[1]:.3g}"

    def close(self):
        self.flush(timeout=5.0)
        with self._cond:
            self._closed = True
            self._cond.notify_all()
        with self._render_cond:
            self._render_cond.notify_all()
        if self._worker is not None:
            self._worker.join(timeout=5.0)
        self.server.stop()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
