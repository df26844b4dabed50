"""The warning for a viewer served beyond this machine: viser has no authentication, so anyone
who can reach the address sees the run (and can use its controls)."""

from __future__ import annotations

import ipaddress
import sys


def is_loopback(host: str) -> bool:
    """True for localhost and loopback addresses (127.0.0.0/8, ::1); False for anything else,
    including the all-interfaces addresses ('', 0.0.0.0, ::) and other host names."""
    h = str(host).strip().strip("[]")
    if h.lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(h).is_loopback
    except ValueError:
        return False   # a host name: it may resolve to a reachable interface


def warn_if_exposed(host: str, what: str = "warpdem viewer", stream=None) -> bool:
    """Print a warning (stderr) when `host` is not a loopback address; True when it warned."""
    if is_loopback(host):
        return False
    print(f"{what}: warning: serving on host = {host!r}, which other machines may reach; the viewer "
          "has no authentication, so anyone who can reach this port sees the run and can use its "
          "controls. Use --host 127.0.0.1 (or viewer.host=127.0.0.1) and an SSH tunnel "
          "(ssh -L PORT:127.0.0.1:PORT) to view from another machine.",
          file=stream or sys.stderr, flush=True)
    return True
