"""`warpdem-calibrate [hydra overrides]`: run the study's calibration chain.

    warpdem-calibrate app=toy target=40.12
    warpdem-calibrate app=cylinder_lift target=40.12 "launcher.overrides=['hydra.launcher.n_jobs=1']"
    warpdem-calibrate app=toy out_dir=outputs/calibrate/run1      # rerun: resumes
"""

from __future__ import annotations

import logging
import sys
import time

from pathlib import Path

import hydra
from omegaconf import DictConfig, OmegaConf

from warpdem.errors import ConfigError

log = logging.getLogger("warpdem.calibrate")


@hydra.main(version_base="1.3", config_path=str(Path(__file__).resolve().parents[2] / "conf" / "calibrate"), config_name="config")
def _main(cfg: DictConfig) -> float:
    from warpdem.calibrate.chain import Chain, ChainError, install_sigterm
    from warpdem.calibrate.report import write_outputs

    c = OmegaConf.to_container(cfg, resolve=True)
    t0 = time.perf_counter()
    chain = Chain(c, c["out_dir"])
    install_sigterm(chain)
    try:
        res = chain.run()
    except (ChainError, ConfigError) as e:
        log.error(str(e))
        raise SystemExit(1)
    paths = write_outputs(res, c["out_dir"], c["app"], int(c.get("seed", 0)))
    v = res["verification"]
    log.info(f"calibrated {res['optimum_real']}; verification mean {v['mean']:.4g} "
             f"(relative error {v['relative_error_percent']:.3g} %); report {paths['report']}; "
             f"chain {time.perf_counter() - t0:.1f} s")
    return float(v["relative_error"])


def main() -> int:
    _main()
    return 0


if __name__ == "__main__":
    sys.exit(main())
