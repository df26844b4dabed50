"""Running a Hydra app from the `warpdem` command line with warpdem's error handling.

Before Hydra makes a run folder, the overrides are composed once through Hydra's compose API:
a bad override, a config-group option that does not exist or an unknown key is one error line
naming the key and the choices (exit 2), and the composed values are validated by the app's
`validate(cfg)` (every value a run reads; exit 2 with the field, value and allowed range). Then
the app's `@hydra.main` function runs with the same arguments. `--debug` / HYDRA_FULL_ERROR=1
leave every error to Hydra, with its traceback.
"""

from __future__ import annotations

import sys
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from warpdem.cli_errors import debug_requested, print_error, report
from warpdem.errors import ConfigError, check_int

HELP_FLAGS = ("--help", "-h", "--hydra-help")
INFO_FLAGS = ("--cfg", "-c", "--info", "-i", "--shell-completion", "-sc", "--resolve")
VALUE_FLAGS = ("--cfg", "-c", "--package", "-p", "--config-path", "-cp", "--config-name", "-cn",
               "--config-dir", "-cd", "--experimental-rerun")
OTHER_CONFIG_FLAGS = ("--config-path", "-cp", "--config-name", "-cn", "--config-dir", "-cd",
                      "--experimental-rerun")
MULTIRUN_FLAGS = ("--multirun", "-m")
MAX_SWEEP_CHECKS = 32  # jobs of a sweep validated before it starts


@dataclass
class CommonFlags:
    json: bool = False
    out: str | None = None
    jobs: int | None = None
    check: bool = False  # --check: compose and validate, run nothing
    rest: list = field(default_factory=list)


def split_common_flags(argv: list[str]) -> CommonFlags:
    """--json, --check, --out DIR (or --out=DIR) and --jobs N out of argv; the rest is Hydra's."""
    flags = CommonFlags()
    k = 0
    while k < len(argv):
        arg = argv[k]
        name, eq, inline = arg.partition("=")
        if arg == "--json":
            flags.json = True
        elif arg == "--check":
            flags.check = True
        elif name in ("--out", "--jobs"):
            if eq:
                value = inline
            elif k + 1 < len(argv):
                k += 1
                value = argv[k]
            else:
                raise ConfigError(f"{name}: needs a value; allowed: {name} {'DIR' if name == '--out' else 'N'}")
            if name == "--out":
                if not value.strip():
                    raise ConfigError(f"--out = {value!r}: an empty folder name; allowed: a folder path")
                flags.out = value
            else:
                flags.jobs = check_int("--jobs", value, 1, None)
        else:
            flags.rest.append(arg)
        k += 1
    return flags


def quote_value(value: str) -> str:
    """value as a Hydra override value (quoted unless it is a plain path)."""
    import re

    return value if re.fullmatch(r"[A-Za-z0-9_/.\-+:]+", value) else "'" + value.replace("\\", "\\\\").replace("'", "\\'") + "'"


def overrides_of(argv: list[str]) -> tuple[list[str], set[str]]:
    """The override arguments of a Hydra command line and the flags present."""
    overrides, flags = [], set()
    k = 0
    while k < len(argv):
        arg = argv[k]
        if arg.startswith("-"):
            name = arg.split("=", 1)[0]
            flags.add(name)
            if name in VALUE_FLAGS and "=" not in arg:
                k += 1
        else:
            overrides.append(arg)
        k += 1
    return overrides, flags


def config_dirs_of(argv: list[str]) -> list[str]:
    """The folders of `--config-dir DIR` / `--config-dir=DIR` / `-cd DIR` in argv."""
    dirs = []
    for k, arg in enumerate(argv):
        name, eq, value = arg.partition("=")
        if name in ("--config-dir", "-cd"):
            if eq:
                dirs.append(value)
            elif k + 1 < len(argv):
                dirs.append(argv[k + 1])
    return dirs


def hoist_config_dirs(argv: list[str]) -> list[str]:
    """argv with `--config-dir DIR` moved first: Hydra's parser takes the overrides as one run of
    words, so `a=1 --config-dir DIR b=2` would leave b=2 unrecognised."""
    front, rest, k = [], [], 0
    while k < len(argv):
        name = argv[k].split("=", 1)[0]
        if name in ("--config-dir", "-cd"):
            take = 1 if "=" in argv[k] else 2
            front += argv[k:k + take]
            k += take
        else:
            rest.append(argv[k])
            k += 1
    return front + rest


def compose(config_dir: str, config_name: str, overrides: list[str]):
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir

    with initialize_config_dir(config_dir=config_dir, version_base="1.3"), warnings.catch_warnings():
        # a hydra.searchpath override (--config-dir) makes Hydra list every search path source
        # without files, e.g. a plugin's empty conf package: nothing is missing from the config
        warnings.filterwarnings("ignore", message=r"provider=.* is not available\.", category=UserWarning)
        return hydra_compose(config_name=config_name, overrides=overrides, return_hydra_config=False)


def validate_or_check(conf_dir, argv: list[str], validate, check: bool, what: str) -> int | None:
    """Validate a command's config before any work (the exit status when it is refused), and end
    there under --check; None: go on and run."""
    code = precheck(conf_dir, "config", argv, validate)
    if code is not None:
        return code
    if check:
        print(f"ok: the {what} config is valid (--check: nothing was run)")
        return 0
    return None


def precheck(config_dir: str, config_name: str, argv: list[str], validate: Callable | None) -> int | None:
    """Compose and validate what Hydra would run; an exit status on bad input, else None."""
    overrides, flags = overrides_of(argv)
    extra_dirs = config_dirs_of(argv)
    if extra_dirs and not any(o.split("=", 1)[0].lstrip("+") == "hydra.searchpath" for o in overrides):
        # --config-dir adds a folder to the search path (as Hydra's own flag does): composed the same way
        flags = flags - {"--config-dir", "-cd"}
        overrides = overrides + ["hydra.searchpath=[" + ",".join(
            quote_value("file://" + str(Path(d).expanduser().resolve())) for d in extra_dirs) + "]"]
    if flags & set(HELP_FLAGS) or flags & set(OTHER_CONFIG_FLAGS):
        return None
    multirun = bool(flags & set(MULTIRUN_FLAGS))
    check_values = validate is not None and not flags & set(INFO_FLAGS)
    try:
        jobs = [overrides]
        if multirun:
            from hydra.core.override_parser.overrides_parser import OverridesParser

            parsed = OverridesParser.create().parse_overrides(overrides)
            jobs = [[o.input_line for o in parsed if not o.is_sweep_override()]]
            # a basic sweep's jobs (a=1,2 and its products) are checked here, the first
            # MAX_SWEEP_CHECKS of them; another sweeper's points (hydra/sweeper=...) and ranges
            # are checked by each job when it starts
            basic = all(o.is_discrete_sweep() for o in parsed if o.is_sweep_override()) and not any(
                o.key_or_group.startswith("hydra/sweeper") for o in parsed)
            if check_values and basic:
                from hydra._internal.core_plugins.basic_sweeper import BasicSweeper

                jobs = BasicSweeper.split_arguments(parsed, None)[0][:MAX_SWEEP_CHECKS]
            else:
                check_values = False
        for job in jobs:
            cfg = compose(config_dir, config_name, job)
            if check_values:
                validate(cfg)
    except Exception as exc:
        if debug_requested():
            raise
        return report(exc)
    return None


def run_hydra_app(hydra_main: Callable, prog: str, argv: list[str]) -> int:
    """Call a @hydra.main function with argv as its command line; returns the exit status."""
    saved = sys.argv
    sys.argv = [prog] + hoist_config_dirs(list(argv))
    try:
        hydra_main()
    except SystemExit as exc:
        code = exc.code
        return code if isinstance(code, int) else (0 if code is None else (print_error(code) or 1))
    finally:
        sys.argv = saved
    return 0



# ------------------------------------------------------------------ `warpdem run --help`
RUN_GROUPS = ("experiment", "scale", "material", "interaction", "contact", "device", "viewer")


def _options(config_dir: str, group: str) -> list[str]:
    from pathlib import Path

    return sorted(p.stem for p in (Path(config_dir) / group).glob("*.yaml"))


def _defaults(config_dir: str) -> dict:
    """group -> option of the primary config's defaults list (plain `group: option` entries)."""
    from pathlib import Path

    import yaml

    data = yaml.safe_load((Path(config_dir) / "config.yaml").read_text()) or {}
    out = {}
    for entry in data.get("defaults") or []:
        if isinstance(entry, dict):
            for key, value in entry.items():
                out[str(key)] = str(value)
    return out


def run_help_text(config_dir: str) -> str:
    """The page of `warpdem run --help`: the groups a run can use (default marked *) and examples."""
    defaults = _defaults(config_dir)
    lines = ["usage: warpdem run [--out DIR] [--json] [--check] [--debug] [-m] [group=option ...] [key=value ...]",
             "", "Run one simulation (the Hydra app; `python -m warpdem` is the same). Results land in the run",
             "folder (--out DIR, else outputs/<experiment>/<date_time>): results.h5, result.json, metrics.json.",
             "", "config groups (group=option; * = default):"]
    for group in RUN_GROUPS:
        opts = [o + ("*" if defaults.get(group) == o else "") for o in _options(config_dir, group)]
        lines.append(f"  {group:<14} {', '.join(opts)}")
    lines.append(f"  {'shape':<14} {', '.join(_options(config_dir, 'shape'))}"
                 f"  (per particle type: shape@shapes.long_stem=OPTION)")
    lines.append(f"  {'effect':<14} {', '.join(_options(config_dir, 'effect'))}"
                 f"  (add one: +effect@effects.NAME=OPTION)")
    lines.append(f"  {'hydra/launcher':<14} {', '.join(_options(config_dir, 'hydra/launcher'))}"
                 f"  (sweeps with -m; hydra/sweeper: {', '.join(_options(config_dir, 'hydra/sweeper'))})")
    lines += ["", "keys: any value of the composed config, e.g. seed=1, experiment.lift_speed=0.05,",
              "      scale.cylinder_lift.fill_height=0.06 (warpdem run --cfg job prints them all)",
              "", "examples:",
              "  warpdem run experiment=inclined_plate scale=ci",
              "  warpdem run experiment=cylinder_lift scale=bench device=cuda --out outputs/pile1",
              "  warpdem run --check experiment=incline_sliding scale.dt_fraction=0.2   # validate only",
              "  warpdem run -m experiment=inclined_plate seed=0,1,2                    # a sweep",
              "", "--check validates and runs nothing; --debug shows tracebacks; --hydra-help is Hydra's page.",
              "exit status: 0 done, 2 bad input (one 'error:' line), 1 a failure at run time."]
    return "\n".join(lines)


def calibrate_help_text(config_dir: str) -> str:
    """The page of `warpdem calibrate --help` (config_dir: conf/calibrate)."""
    defaults = _defaults(config_dir)
    lines = ["usage: warpdem calibrate [--out DIR] [--jobs N] [--json] [--check] [--debug] [group=option ...] "
             "[key=value ...]", "       (warpdem-calibrate is the same command)", "",
             "The study's calibration chain: Plackett-Burman screening, ascent, Box-Behnken, verification;",
             "each stage a sweep of the app's simulations. Rerun with the same --out to resume; the chain",
             "ends by printing where its report and material card are.", "",
             "config groups (group=option; * = default):"]
    for group in ("app", "launcher"):
        opts = [o + ("*" if defaults.get(group) == o else "") for o in _options(config_dir, group)]
        lines.append(f"  {group:<10} {', '.join(opts)}")
    lines += ["", "keys: target (the measured value to reach), alpha, seed, max_factors, screening.runs,",
              "      ascent.steps, ascent.path, box_behnken.center, verification.replicates, max_batch_size",
              "      (warpdem calibrate --cfg job prints them all)",
              "", "examples:",
              "  warpdem calibrate app=toy target=40.12",
              "  warpdem calibrate app=cylinder_lift target=40.12 --jobs 2 --out outputs/calibrate/run1",
              "  warpdem calibrate app=cylinder_lift launcher=slurm     # pip install 'warpdem[slurm]'",
              "  warpdem calibrate --check app=cylinder_lift_bench      # validate only",
              "", "--jobs N sets the local launcher's processes; --check validates and runs nothing.",
              "exit status: 0 done, 2 bad input (one 'error:' line), 1 a failure at run time."]
    return "\n".join(lines)
