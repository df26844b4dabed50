"""The `warpdem` command: tool subcommands, otherwise the Hydra simulation app.

    warpdem doe analyze FILE.csv ...      DOE statistics on an existing table
    warpdem lab restitution FILE.csv ...  lab readings to measurement records
    warpdem view PATH/results.h5          replay a recorded run in the browser
    warpdem gap diagnose|validate ...     sim-to-real gap diagnosis
    warpdem [hydra overrides]             run a simulation (same as python -m warpdem)
"""

from __future__ import annotations

import importlib
import sys

SUBCOMMANDS = {
    "doe": "warpdem.doe.cli",
    "lab": "warpdem.measure.cli",
    "view": "warpdem.viewer.cli",
    "gap": "warpdem.gap.cli",
}


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in SUBCOMMANDS:
        module = importlib.import_module(SUBCOMMANDS[argv[0]])
        return int(module.main(argv[1:]) or 0)
    from warpdem.app import main as app_main  # Hydra reads sys.argv itself

    sys.argv = [sys.argv[0]] + argv
    app_main()
    return 0


if __name__ == "__main__":
    sys.exit(main())
