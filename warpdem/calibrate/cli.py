"""`warpdem-calibrate [hydra overrides]` (or `warpdem calibrate`): run the study's calibration chain.

    warpdem-calibrate app=toy target=40.12
    warpdem-calibrate app=cylinder_lift target=40.12 --jobs 2           # joblib with 2 processes
    warpdem-calibrate app=cylinder_lift target=40.12 launcher=slurm     # pip install 'warpdem[slurm]'
    warpdem-calibrate app=toy --out outputs/calibrate/run1              # rerun: resumes

--out DIR sets out_dir (and Hydra's run folder), --jobs N the launcher's n_jobs, --json prints
the result as JSON. Bad input is one `error:` line and exit 2 before any stage starts.
"""

from __future__ import annotations

import json
import logging
import sys
import time

import hydra
from omegaconf import DictConfig, OmegaConf

from warpdem.cli_errors import debug_requested, report
from warpdem.errors import ConfigError
from warpdem.paths import conf_dir
from warpdem.runlock import register_resolvers

log = logging.getLogger("warpdem.calibrate")
CONF_DIR = str(conf_dir() / "calibrate")
register_resolvers()   # ${warpdem_run_suffix:} in the default output folder name
PRINT_JSON = False  # --json


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="config")
def _main(cfg: DictConfig) -> float:
    try:
        return _task(cfg)
    except Exception as exc:
        if debug_requested():
            raise
        raise SystemExit(report(exc)) from None


def _task(cfg: DictConfig) -> float:
    from warpdem.calibrate.chain import Chain, ChainError, install_sigterm
    from warpdem.calibrate.report import closing_lines, write_outputs

    c = OmegaConf.to_container(cfg, resolve=True)
    t0 = time.perf_counter()
    chain = Chain(c, c["out_dir"])
    install_sigterm(chain)
    try:
        res = chain.run()
    except ChainError as e:
        log.error(str(e))
        raise SystemExit(1)
    paths = write_outputs(res, c["out_dir"], c["app"], int(c.get("seed", 0)))
    v = res["verification"]
    log.info(f"calibrated {res['optimum_real']}; verification mean {v['mean']:.4g} "
             f"(relative error {v['relative_error_percent']:.3g} %); chain {time.perf_counter() - t0:.1f} s")
    if PRINT_JSON:
        from warpdem.experiments.base import finite_or_none, json_safe

        print(json.dumps(finite_or_none(json_safe({
            "optimum": res["optimum_real"], "verification": v, "out_dir": str(c["out_dir"]),
            "outputs": {k: str(p) for k, p in paths.items()}}))))
    else:
        print("\n".join(closing_lines(res, paths)), flush=True)
    return float(v["relative_error"])


def validate_config(cfg: DictConfig):
    """The chain's values, before Hydra makes the run folder (out_dir is Hydra's, unresolved)."""
    from warpdem.calibrate.chain import validate_chain_config

    c = OmegaConf.to_container(cfg, resolve=False)
    c.pop("hydra", None)
    validate_chain_config(c)


def cli_main(argv: list[str]) -> int:
    global PRINT_JSON
    from warpdem.hydra_cli import quote_value, run_hydra_app, split_common_flags, validate_or_check

    try:
        flags = split_common_flags(argv)
        argv = flags.rest
        if any(a in ("--help", "-h") for a in argv):
            from warpdem.hydra_cli import calibrate_help_text

            print(calibrate_help_text(CONF_DIR))
            return 0
        if flags.out is not None:
            if any(a.startswith("out_dir=") for a in argv):
                raise ConfigError(f"--out = {flags.out!r}: out_dir is given too; allowed: one of --out, out_dir=")
            argv = argv + [f"out_dir={quote_value(flags.out)}", f"hydra.run.dir={quote_value(flags.out)}"]
        if flags.jobs is not None:
            if any(a.startswith(("launcher.overrides=", "+launcher.overrides=")) for a in argv):
                raise ConfigError(f"--jobs = {flags.jobs}: launcher.overrides is given too; allowed: one of "
                                  f"--jobs, launcher.overrides=[hydra.launcher.n_jobs=N]")
            chosen = [a.split("=", 1)[1] for a in argv if a.startswith(("launcher=", "launcher.name="))]
            if chosen and chosen[-1] != "local":
                # only the joblib launcher has n_jobs; a cluster launcher runs as many jobs as it has room for
                raise ConfigError(f"--jobs = {flags.jobs}: launcher = {chosen[-1]!r} has no process count; "
                                  f"allowed: --jobs with launcher=local only (Ray and Slurm run as many jobs "
                                  f"as the cluster has room for; slurm: launcher.array_parallelism=N)")
            # quoted: an unquoted '=' inside a list element is not Hydra override grammar
            argv = argv + [f"launcher.overrides=['hydra.launcher.n_jobs={flags.jobs}']"]
    except ConfigError as exc:
        return report(exc)
    code = validate_or_check(CONF_DIR, argv, validate_config, flags.check, "calibrate")
    if code is not None:
        return code
    PRINT_JSON = flags.json
    try:
        return run_hydra_app(_main, sys.argv[0] if sys.argv else "warpdem-calibrate", argv)
    finally:
        PRINT_JSON = False


def main(argv: list[str] | None = None) -> int:
    from warpdem.cli_errors import request_debug

    argv = list(sys.argv[1:] if argv is None else argv)
    if "--debug" in argv:
        argv = [a for a in argv if a != "--debug"]
        request_debug()
    return cli_main(argv)


if __name__ == "__main__":
    sys.exit(main())
