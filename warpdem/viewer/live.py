"""Live viewer: stream a running simulation to the browser, with pause / resume / step.

The run loop calls ``viewer.wait_if_paused()`` before each step and ``viewer.update(frame, t,
observables, step=n)`` after it. ``update`` returns at once unless 1/update_hz wall seconds have
passed since the last push (or the run is paused: then every step is shown), so streaming costs
a bounded, small share of the solver's time whatever the step rate.
"""

from __future__ import annotations

import threading
import time as _time

import numpy as np
import viser

from warpdem.errors import check_range
from warpdem.io.hdf5 import StaticData
from warpdem.viewer import scene as sc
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
                 update_hz: float = 10.0, color_by: str = "type", verbose: bool = True):
        self.update_hz = check_range("viewer.update_hz", update_hz, 0.0, 1000.0, low_open=True)
        check_range("viewer.port", port, 0, 65535)
        if color_by not in sc.COLOR_MODES:
            raise ValueError(f"viewer.color_by = {color_by!r} is not one of {list(sc.COLOR_MODES)}")
        self.static = static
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
        self.steps_per_second = float("nan")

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
        self._last_frame = {k: np.array(v) for k, v in frame.items() if v is not None}
        self.scene.update(self._last_frame, self.gui_color.value)
        if self.pushes == 0:
            self.scene.look_at_frame(self._last_frame)
        if self._last_step_push is not None and now > self._last_step_push[0]:
            self.steps_per_second = (step - self._last_step_push[1]) / (now - self._last_step_push[0])
            self.gui_rate.value = f"{self.steps_per_second:.1f}"
        self._last_step_push = (now, step)
        self.gui_time.value = f"{float(time):.5g}"
        self.gui_obs.content = format_observables(observables)
        self._show_range()
        self.pushes += 1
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
        with self._cond:
            self._closed = True
            self._cond.notify_all()
        self.server.stop()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
