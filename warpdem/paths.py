"""Where warpdem's Hydra configs are: one answer for a source checkout and for a wheel.

The repository's top-level `conf/` is the source of truth. A checkout (or an editable install)
reads it directly, so an edited config takes effect without reinstalling; a wheel carries a copy
as package data, `warpdem/conf/` (setup.py copies it in at build time).
"""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def conf_dir() -> Path:
    """The folder holding `config.yaml` and the config groups."""
    checkout = _PACKAGE.parent
    # pyproject.toml tells a checkout from a site-packages folder that happens to hold a `conf/`
    if (checkout / "pyproject.toml").is_file() and (checkout / "conf" / "config.yaml").is_file():
        return checkout / "conf"
    packaged = _PACKAGE / "conf"
    if (packaged / "config.yaml").is_file():
        return packaged
    raise FileNotFoundError(
        f"warpdem's configs are missing: neither {checkout / 'conf'} (a source checkout) nor "
        f"{packaged} (an installed wheel) holds config.yaml; reinstall warpdem")
