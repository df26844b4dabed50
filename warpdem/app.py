"""The Hydra app: `python -m warpdem [overrides]` or `warpdem [overrides]`.

Composes conf/ (material, interaction, shape, contact, experiment, scale, device, viewer),
instantiates every `_target_`, runs the experiment and writes into the Hydra output dir:
`results.h5` (frames), `result.json` (observables, details, provenance and the resolved
config) and `metrics.json` (observables with units). The task function returns the
experiment's main observable (a float, for sweepers such as Optuna); the DOE sweeper reads
the full set from result.json.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.errors import InstantiationException
from hydra.types import RunMode
from hydra.utils import get_class, instantiate
from omegaconf import DictConfig, OmegaConf

from warpdem.cli_errors import debug_requested, report
from warpdem.errors import ConfigError, check_int
from warpdem.paths import conf_dir
from warpdem.experiments.base import RunContext, finite_or_none, observable_unit, write_json_atomic
from warpdem.run_info import run_metadata
from warpdem.runlock import RUN_FOLDER_KEYS, register_resolvers, run_folder

CONF_DIR = str(conf_dir())
SEED_MAX = 2 ** 32 - 1  # numpy's SeedSequence takes any int >= 0; warpdem keeps seeds to 32 bits
PRINT_JSON = False  # `warpdem run --json`: the observables as one JSON object on stdout
register_resolvers()   # ${warpdem_run_suffix:} in the default output folder names


def make(node):
    """Instantiate a plugin with plain Python containers, surfacing our ConfigError (which
    names the field and range) instead of Hydra's wrapper."""
    try:
        return instantiate(node, _convert_="all")
    except InstantiationException as err:
        cause = err.__cause__
        while cause is not None and not isinstance(cause, ConfigError):
            cause = cause.__cause__
        if cause is not None:
            raise cause from None
        raise


def check_seed(value) -> int:
    return check_int("seed", value, 0, SEED_MAX)


def build_context(cfg: DictConfig, output_dir: Path | None, with_viewer: bool = True) -> RunContext:
    """Instantiate every plugin of the composed config into a RunContext (the viewer only with
    `with_viewer`: validation must not open a server)."""
    seed = check_seed(cfg.get("seed", 0))
    progress = cfg.get("progress", False)
    if not isinstance(progress, bool):
        raise ConfigError(f"progress = {progress!r}: not a boolean; allowed: true, false")
    shapes = {}
    for key, node in (cfg.get("shapes") or {}).items():
        try:
            shapes[key] = make(node)
        except ConfigError as err:
            # a shape's messages say shape.<its name>; one added as shapes.<key> (e.g. an stl
            # shape, named stl) is also named as the user wrote it
            if key == node.get("name"):
                raise
            raise ConfigError(f"shapes.{key}: {err}") from None
    effects = [make(node) for node in (cfg.get("effects") or {}).values()]
    viewer = None
    if with_viewer and cfg.get("viewer") is not None and cfg.viewer.get("_target_"):
        viewer = make(cfg.viewer)
    return RunContext(
        materials=make(cfg.material), interactions=make(cfg.interaction),
        contact=make(cfg.contact), shapes=shapes, scale=make(cfg.scale),
        device=make(cfg.device), seed=seed, output_dir=output_dir,
        config_yaml=OmegaConf.to_yaml(_simulated(cfg), resolve=True), viewer=viewer,
        progress=progress, effects=effects)


def validate_config(cfg: DictConfig):
    """Every value a run reads, checked before anything is built or stepped: the plugins'
    constructors (materials, pairs, contact, shapes, scale, device, effects), the experiment's
    arguments, and the experiment's `check` (its scale section, geometry, the estimated step
    count). Raises ConfigError naming the key to change."""
    for key in ("material", "interaction", "contact", "scale", "device", "experiment"):
        if cfg.get(key) is None:
            raise ConfigError(f"{key} = None: the config has no {key}; allowed: a {key}=OPTION choice")
    ctx = build_context(cfg, None, with_viewer=False)
    ctx.device.resolve()
    experiment = make(cfg.experiment)
    check = getattr(experiment, "check", None)
    if check is not None:
        check(ctx)
    return experiment


def _simulated(cfg: DictConfig) -> DictConfig:
    """The config without the keys that say how to treat the output folder or the terminal
    (they change nothing simulated, so neither the results file nor a checkpoint's
    fingerprint: a run started with a progress bar resumes from a log without one)."""
    skip = (*RUN_FOLDER_KEYS, "progress")
    if not any(k in cfg for k in skip):
        return cfg
    return OmegaConf.masked_copy(cfg, [k for k in cfg if k not in skip])


def run(cfg: DictConfig, output_dir: Path | None) -> dict:
    """Run the configured experiment; returns the observables and writes result.json."""
    from warpdem.progress import quiet_warp

    quiet_warp()
    t0 = time.perf_counter()
    ctx = build_context(cfg, output_dir)
    experiment = make(cfg.experiment)
    check = getattr(experiment, "check", None)
    if check is not None:  # geometry and step budget, before anything is built (sweeps included)
        check(ctx)
    result = experiment.run(ctx)
    record = {
        "experiment": experiment.name,
        "observables": result.observables,
        "info": {**result.info, "total_wall_time_s": time.perf_counter() - t0},
        "details": result.details,
        "metadata": run_metadata(ctx.seed),
        "config": OmegaConf.to_container(cfg, resolve=True),
    }
    if output_dir is not None:
        write_json_atomic(Path(output_dir) / "result.json", finite_or_none(record))
        metrics = {name: {"value": value, "unit": observable_unit(name)}
                   for name, value in result.observables.items()}
        write_json_atomic(Path(output_dir) / "metrics.json",
                          finite_or_none({"experiment": experiment.name,
                                          "main_observable": experiment.main_observable,
                                          "metrics": metrics}))
    return result.observables


@hydra.main(config_path=CONF_DIR, config_name="config", version_base="1.3")
def main(cfg: DictConfig):
    try:
        return _task(cfg)
    except Exception as exc:
        from hydra.types import RunMode

        # a sweep's job failure is the sweeper's to record; one run's is one error line
        if debug_requested() or HydraConfig.get().mode == RunMode.MULTIRUN:
            raise
        raise SystemExit(report(exc)) from None


def _task(cfg: DictConfig):
    out = Path(HydraConfig.get().runtime.output_dir)
    if cfg.get("progress") and (HydraConfig.get().mode == RunMode.MULTIRUN or not sys.stderr.isatty()):
        cfg.progress = False   # a bar per job would fill a sweep's log; in a file it is only noise
    # one run per folder (the run_lock callback took it already for a single run; a sweep's
    # jobs take theirs here); a finished run's folder only with overwrite=true or resume=true
    resume = bool(cfg.get("resume", False))
    with run_folder(out, overwrite=bool(cfg.get("overwrite", False)), resume=resume):
        if resume and (out / "result.json").exists():   # a sweep's job already done
            obs = json.loads((out / "result.json").read_text())["observables"]
        else:
            obs = run(cfg, out)
    if PRINT_JSON:
        print(json.dumps({"experiment": cfg.experiment._target_.rsplit('.', 1)[-1], "scale": cfg.scale.name,
                          "seed": cfg.seed, "observables": finite_or_none(obs), "output_dir": str(out)}))
    else:
        print(f"[warpdem] {cfg.experiment._target_.rsplit('.', 1)[-1]} at scale={cfg.scale.name}, seed={cfg.seed}")
        for k, v in obs.items():
            print(f"  {k:32s} {v if v is None else f'{v:.6g}'}")
        print(f"  results in {out}")
    # a sweeper gets the main observable (Optuna minimises a float); the full set is in
    # result.json, which the DOE sweeper reads
    main_value = obs.get(get_class(cfg.experiment._target_).main_observable)
    return float("nan") if main_value is None else float(main_value)


def cli_main(argv: list[str]) -> int:
    """`warpdem run [--out DIR] [--json] [hydra overrides]`: compose and validate first (bad
    input: one error line, exit 2, no run folder), then the Hydra app."""
    global PRINT_JSON
    from warpdem.hydra_cli import MULTIRUN_FLAGS, quote_value, run_hydra_app, split_common_flags, validate_or_check

    try:
        flags = split_common_flags(argv)
    except ConfigError as exc:
        return report(exc)
    argv = flags.rest
    if any(a in ("--help", "-h") for a in argv):
        from warpdem.hydra_cli import run_help_text

        print(run_help_text(CONF_DIR))
        return 0
    if flags.jobs is not None:
        return report(ConfigError(f"--jobs = {flags.jobs}: one run is one process; allowed: --jobs with "
                                  f"calibrate or gap (a sweep sets hydra.launcher.n_jobs)"))
    if flags.out is not None:
        multirun = any(a in MULTIRUN_FLAGS for a in argv)
        argv = argv + [f"hydra.{'sweep' if multirun else 'run'}.dir={quote_value(flags.out)}"]
    code = validate_or_check(CONF_DIR, argv, validate_config, flags.check, "run")
    if code is not None:
        return code
    PRINT_JSON = flags.json
    try:
        return run_hydra_app(main, sys.argv[0] if sys.argv else "warpdem", argv)
    finally:
        PRINT_JSON = False


if __name__ == "__main__":
    main()
