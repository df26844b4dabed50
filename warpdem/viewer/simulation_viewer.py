"""The run loop's side of the live viewer: what `viewer=viser` instantiates (conf/viewer/).

warpdem.engine.simulation.Simulation.run calls ``steps_allowed(n)`` before each block of steps
and ``update(sim)`` after it. The viser server starts at the first update, when the model's
static data exist; viser is imported only then, so a run without a viewer imports none of it.
"""

from __future__ import annotations

from warpdem.errors import check_range
from warpdem.viewer.scene import COLOR_MODES


class SimulationViewer:
    """Live viewer for a Simulation: port/host of the server, update_hz [1/s] wall-clock push
    rate, color_by in COLOR_MODES. Pause takes effect at the next block boundary of the run
    loop; while paused each Step click runs exactly one solver step."""

    def __init__(self, port: int = 8080, host: str = "127.0.0.1", update_hz: float = 10.0,
                 color_by: str = "type", verbose: bool = True):
        self.port = int(check_range("viewer.port", port, 0, 65535))
        self.host = str(host)
        self.update_hz = check_range("viewer.update_hz", update_hz, 0.0, 1000.0, low_open=True)
        if color_by not in COLOR_MODES:
            raise ValueError(f"viewer.color_by = {color_by!r} is not one of {list(COLOR_MODES)}")
        self.color_by = color_by
        self.verbose = verbose
        self.live = None  # warpdem.viewer.live.LiveViewer once the run has started

    def steps_allowed(self, n: int) -> int:
        """How many of the next n steps may run now: blocks while paused, 1 after a Step click."""
        if self.live is None:
            return n
        if not self.live.paused:
            return n
        self.live.wait_if_paused()
        return 1 if self.live.paused else n

    def update(self, sim) -> bool:
        """Offer the simulation's current state; returns True if it was pushed to the browser."""
        if self.live is None:
            from warpdem.viewer.live import LiveViewer

            self.live = LiveViewer(sim.static_data(), port=self.port, host=self.host,
                                   update_hz=self.update_hz, color_by=self.color_by, verbose=self.verbose)
        if not self.live.due():
            return False  # skip the device -> host copy of a frame nobody will see
        return self.live.update(sim.frame(), sim.state.time, dict(sim.observables), step=sim.step_count)

    def close(self):
        if self.live is not None:
            self.live.close()
            self.live = None
