"""Headless chromium driven over the DevTools protocol: screenshots of a viewer page.

Used by `tools/viewer_screenshot.py` (the README's picture) and by the browser test. Needs a
`chromium` on PATH and the `websocket-client` package (the test extra)."""

from __future__ import annotations

import base64
import io
import json
import shutil
import socket
import subprocess
import time
import urllib.request

import numpy as np

WINDOW = (1280, 800)


def find_chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        path = shutil.which(name)
        if path:
            return path
    return None


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class DevTools:
    """Minimal Chrome DevTools protocol client over one page's websocket."""

    def __init__(self, ws_url: str):
        import websocket

        self.ws = websocket.create_connection(ws_url, timeout=30, suppress_origin=True)
        self._id = 0

    def call(self, method: str, **params):
        self._id += 1
        self.ws.send(json.dumps({"id": self._id, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == self._id:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})

    def screenshot(self) -> np.ndarray:
        """The page as an (H, W, 3) uint8 RGB array."""
        from PIL import Image

        for attempt in range(10):
            try:
                data = base64.b64decode(self.call("Page.captureScreenshot", format="png")["data"])
                break
            except RuntimeError as err:
                # the page is still being (re)attached while it loads: wait real time and retry
                if "Not attached" not in str(err) or attempt == 9:
                    raise
                time.sleep(0.5)
        return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))

    def close(self):
        self.ws.close()


def launch(chromium: str, profile: str, window=WINDOW):
    """Start headless chromium; returns (process, DevTools port) once the endpoint answers."""
    port = free_port()
    proc = subprocess.Popen(
        [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
         "--use-angle=swiftshader", "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", f"--user-data-dir={profile}",
         f"--remote-debugging-port={port}", f"--window-size={window[0]},{window[1]}", "about:blank"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline:
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/version", timeout=1):
                return proc, port
        except OSError:
            time.sleep(0.2)
    proc.kill()
    raise RuntimeError("chromium started but its DevTools endpoint never answered")


def new_tab(port: int, url: str, window=WINDOW) -> DevTools:
    """A fresh tab at `url`. A new tab per origin: a cross-origin navigation (http -> file) moves
    the page to another renderer and detaches the DevTools session."""
    req = urllib.request.Request(f"http://127.0.0.1:{port}/json/new?{url}", method="PUT")
    with urllib.request.urlopen(req, timeout=5) as r:
        target = json.load(r)
    dev = DevTools(target["webSocketDebuggerUrl"])
    dev.call("Emulation.setDeviceMetricsOverride", width=window[0], height=window[1],
             deviceScaleFactor=1, mobile=False)
    return dev


def stop(proc, timeout_s: float = 10.0):
    proc.terminate()
    try:
        proc.wait(timeout_s)
    except subprocess.TimeoutExpired:
        proc.kill()
