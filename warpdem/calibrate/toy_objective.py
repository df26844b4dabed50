"""A cheap Hydra app with a known answer, for testing and demonstrating the calibration chain.

angle_of_repose [deg] = 15 + 35 (1 - exp(-s)) + noise,
    s = 1.16 mu_ss + 0.62 mu_s,steel + 2.3 mu_r,ss + 0.93 mu_r,sl
(stem-stem / stem-steel static friction = x3 / x5, stem-stem / stem-leaf rolling friction =
x8 / x9 of the study). It saturates like a real pile: steep at low friction, flat at high.
Every other parameter has no effect, so screening must find exactly these four.
Noise ~ N(0, noise_sd) from numpy's default_rng(seed).

    python -m warpdem.calibrate.toy_objective interaction.stem_stem.static_friction=0.42
"""

from __future__ import annotations

import os
import time

import hydra
import numpy as np
from omegaconf import DictConfig

from warpdem.calibrate.protocol import write_result
from warpdem.errors import check_range
from warpdem.paths import conf_dir

SENSITIVITY = {  # d s / d parameter
    ("interaction", "stem_stem", "static_friction"): 1.16,
    ("interaction", "stem_steel", "static_friction"): 0.62,
    ("interaction", "stem_stem", "rolling_friction"): 2.3,
    ("interaction", "stem_leaf", "rolling_friction"): 0.93,
}
BASE_ANGLE = 15.0   # [deg] angle at zero friction
SPAN = 35.0         # [deg] rise from zero to infinite friction


def true_angle(cfg) -> float:
    """The noise-free response [deg] for a config (mapping with interaction.* values)."""
    s = 0.0
    for (sec, pair, key), k in SENSITIVITY.items():
        s += k * check_range(f"{sec}.{pair}.{key}", cfg[sec][pair][key], 0.0)
    return BASE_ANGLE + SPAN * (1.0 - np.exp(-s))


def evaluate(cfg) -> dict:
    noise_sd = check_range("noise_sd", cfg.noise_sd, 0.0)
    rng = np.random.default_rng(int(cfg.seed))
    angle = true_angle(cfg) + noise_sd * rng.standard_normal()
    return {"angle_of_repose": float(angle), "angle_noise_free": float(true_angle(cfg))}


@hydra.main(version_base="1.3", config_path=str(conf_dir()), config_name="calibrate/toy_objective")
def main(cfg: DictConfig) -> dict:
    if cfg.fail_if_exists and os.path.exists(cfg.fail_if_exists):
        raise RuntimeError(f"injected failure: {cfg.fail_if_exists} exists")
    if cfg.sleep_s:
        time.sleep(check_range("sleep_s", cfg.sleep_s, 0.0, 60.0))
    obs = evaluate(cfg)
    write_result(obs, seed=int(cfg.seed))
    if cfg.run_log:
        from hydra.core.hydra_config import HydraConfig

        line = " ".join(sorted(HydraConfig.get().overrides.task)) + "\n"
        with open(cfg.run_log, "a") as fh:  # one short O_APPEND write per job: lines stay whole
            fh.write(line)
    return obs


if __name__ == "__main__":
    main()
