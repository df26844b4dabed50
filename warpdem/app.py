"""The Hydra app: `python -m warpdem [overrides]` or `warpdem [overrides]`.

Composes conf/ (material, interaction, shape, contact, experiment, scale, device, viewer),
instantiates every `_target_`, runs the experiment and writes into the Hydra output dir:
`results.h5` (frames), `result.json` (observables, details, provenance and the resolved
config) and `metrics.json` (observables with units). The task function returns the
experiment's main observable (a float, for sweepers such as Optuna); the DOE sweeper reads
the full set from result.json.
"""

from __future__ import annotations

import time
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.errors import InstantiationException
from hydra.utils import get_class, instantiate
from omegaconf import DictConfig, OmegaConf

from warpdem.errors import ConfigError
from warpdem.experiments.base import RunContext, finite_or_none, observable_unit, write_json_atomic
from warpdem.run_info import run_metadata

CONF_DIR = str(Path(__file__).resolve().parent.parent / "conf")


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


def build_context(cfg: DictConfig, output_dir: Path | None) -> RunContext:
    """Instantiate every plugin of the composed config into a RunContext."""
    shapes = {name: make(node) for name, node in (cfg.get("shapes") or {}).items()}
    effects = [make(node) for node in (cfg.get("effects") or {}).values()]
    viewer = None
    if cfg.get("viewer") is not None and cfg.viewer.get("_target_"):
        viewer = make(cfg.viewer)
    return RunContext(
        materials=make(cfg.material), interactions=make(cfg.interaction),
        contact=make(cfg.contact), shapes=shapes, scale=make(cfg.scale),
        device=make(cfg.device), seed=int(cfg.seed), output_dir=output_dir,
        config_yaml=OmegaConf.to_yaml(cfg, resolve=True), viewer=viewer,
        progress=bool(cfg.get("progress", False)), effects=effects)


def run(cfg: DictConfig, output_dir: Path | None) -> dict:
    """Run the configured experiment; returns the observables and writes result.json."""
    import warp as wp

    wp.config.quiet = True
    t0 = time.perf_counter()
    ctx = build_context(cfg, output_dir)
    experiment = make(cfg.experiment)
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
    out = Path(HydraConfig.get().runtime.output_dir)
    obs = run(cfg, out)
    print(f"[warpdem] {cfg.experiment._target_.rsplit('.', 1)[-1]} at scale={cfg.scale.name}, seed={cfg.seed}")
    for k, v in obs.items():
        print(f"  {k:32s} {v if v is None else f'{v:.6g}'}")
    print(f"  results in {out}")
    # a sweeper gets the main observable (Optuna minimises a float); the full set is in
    # result.json, which the DOE sweeper reads
    main_value = obs.get(get_class(cfg.experiment._target_).main_observable)
    return float("nan") if main_value is None else float(main_value)


if __name__ == "__main__":
    main()
