"""The `warpdem` command: one entry point for the simulation app and every tool.

    warpdem run [hydra overrides]           run a simulation (also `warpdem [overrides]`, python -m warpdem)
    warpdem calibrate [hydra overrides]     the calibration chain (same as warpdem-calibrate)
    warpdem doe analyze FILE.csv ...        DOE statistics on an existing table
    warpdem lab restitution FILE.csv ...    lab readings to measurement records
    warpdem gap diagnose|validate|next ...  sim-to-real gap diagnosis
    warpdem view PATH/results.h5            replay a recorded run in the browser
    warpdem import liggghts IN_FILE --out DIR   a LIGGGHTS input's materials as warpdem configs

Exit status: 0 done, 2 bad input, 1 a failure at run time; every error is one line starting
`error: `, with a traceback only under --debug (or HYDRA_FULL_ERROR=1).
"""

from __future__ import annotations

import importlib
import importlib.util
import sys

from warpdem.cli_errors import EXIT_BAD_INPUT, guarded, print_error, request_debug

# tool subcommands: name -> module with main(argv) -> exit status
SUBCOMMANDS = {
    "doe": "warpdem.doe.cli",
    "lab": "warpdem.measure.cli",
    "measure": "warpdem.measure.pile_cli",
    "gap": "warpdem.gap.cli",
    "view": "warpdem.viewer.cli",
    "import": "warpdem.io.import_cli",
}
# the Hydra apps (their arguments are Hydra overrides; `--help` of each is warpdem's page)
APPS = {"run": "warpdem.app", "calibrate": "warpdem.calibrate.cli"}
SUMMARIES = {
    "run": "run one simulation (a Hydra app: warpdem run experiment=inclined_plate scale=ci)",
    "calibrate": "the calibration chain: screening, ascent, Box-Behnken, verification (= warpdem-calibrate)",
    "doe": "design-of-experiments statistics on a results table (warpdem doe analyze FILE.csv ...)",
    "lab": "lab readings (CSV) to the study's statistics and measurement records",
    "measure": "the angle of repose of a pile in results.h5, a CSV of spheres or a LIGGGHTS dump",
    "gap": "sim-to-real gap diagnosis and its twin-experiment validation",
    "view": "replay a recorded run (results.h5) in the browser, or export it as HTML",
    "import": "a LIGGGHTS input's materials and contact model as warpdem configs",
}
COMMON_FLAGS = (
    ("--json", "print the result as JSON on stdout (run, calibrate, doe, lab, measure, gap)"),
    ("--out DIR", "where a command writes (run: the run folder; calibrate: out_dir; gap: its folder)"),
    ("--jobs N", "parallel worker processes (calibrate, gap)"),
    ("--debug", "show the Python traceback of an error (same as HYDRA_FULL_ERROR=1)"),
)


def available_commands() -> list[str]:
    """The commands whose module is installed (a tool whose module is absent is not offered)."""
    names = list(APPS)
    for name, module in SUBCOMMANDS.items():
        try:
            found = importlib.util.find_spec(module) is not None
        except (ImportError, ValueError):
            found = False
        if found:
            names.append(name)
    return names


def version() -> str:
    import warpdem

    return warpdem.__version__


def help_text() -> str:
    names = available_commands()
    width = max(len(n) for n in names) + 2
    lines = [f"warpdem {version()}: discrete element method on NVIDIA Warp for agricultural bulk materials",
             "", "usage: warpdem COMMAND [ARGS ...]", "       warpdem [hydra overrides]        (same as warpdem run)",
             "", "commands:"]
    lines += [f"  {n:<{width}}{SUMMARIES.get(n, _module_summary(n))}" for n in names]
    lines += ["", "options shared by the commands:"]
    lines += [f"  {flag:<12}{text}" for flag, text in COMMON_FLAGS]
    lines += ["  --version   print warpdem's version", "",
              "warpdem COMMAND --help shows a command's options; warpdem run --help and warpdem",
              "calibrate --help list their config groups with examples (--check: validate only).",
              "exit status: 0 done, 2 bad input, 1 a failure at run time; errors start with 'error: '."]
    return "\n".join(lines)


def _module_summary(name: str) -> str:
    try:
        doc = importlib.import_module(SUBCOMMANDS[name]).__doc__ or ""
    except Exception:  # a tool that does not import is described by its name only
        return name
    return next((line.strip().strip("`") for line in doc.splitlines() if line.strip()), name)


def looks_like_override(arg: str) -> bool:
    """A Hydra override (key=value, +key=value, ~key, group=option) or a Hydra flag (-m, --cfg)."""
    return "=" in arg or arg.startswith(("+", "~", "-"))


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if "--debug" in argv:
        argv = [a for a in argv if a != "--debug"]
        request_debug()
    if argv and argv[0] in ("-h", "--help", "help"):
        print(help_text())
        return 0
    if argv and argv[0] in ("--version", "-V"):
        print(f"warpdem {version()}")
        return 0
    if not argv or looks_like_override(argv[0]):
        return run_app("run", argv)
    command, rest = argv[0], argv[1:]
    if command in APPS:
        return run_app(command, rest)
    if command in SUBCOMMANDS and command in available_commands():
        return guarded(lambda: importlib.import_module(SUBCOMMANDS[command]).main(rest))
    print_error(f"command = {command!r}: not a warpdem command; allowed: {', '.join(available_commands())} "
                f"(or Hydra overrides key=value for run; warpdem --help lists them)")
    return EXIT_BAD_INPUT


def run_app(name: str, argv: list[str]) -> int:
    """One of the Hydra apps with these overrides; bad overrides and bad values are one error
    line and exit 2 before Hydra makes a run folder."""
    module = importlib.import_module(APPS[name])
    return module.cli_main(argv)


if __name__ == "__main__":
    sys.exit(main())
