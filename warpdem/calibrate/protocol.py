"""The job protocol every app swept by the DOE sweeper follows.

The task function returns a dict of observables AND writes `result.json`
({"observables": {name: value}, "overrides": [...], "provenance": {...}}) into its Hydra output
dir, atomically, so a killed sweep can be resumed from the files alone.
"""

from __future__ import annotations

import json
from pathlib import Path

from warpdem.fileio import atomic_write_text
from warpdem.run_info import run_metadata

RESULT_FILE = "result.json"


def write_result(observables: dict, seed: int | None = None, output_dir: str | None = None,
                 extra: dict | None = None) -> Path:
    """Write result.json into the job's output dir (HydraConfig runtime.output_dir by default)."""
    from hydra.core.hydra_config import HydraConfig

    overrides = []
    if output_dir is None or HydraConfig.initialized():
        hc = HydraConfig.get()
        output_dir = output_dir or hc.runtime.output_dir
        overrides = list(hc.overrides.task)
    payload = {"observables": {k: float(v) for k, v in observables.items()},
               "overrides": overrides, "provenance": run_metadata(seed)}
    payload.update(extra or {})
    return atomic_write_text(Path(output_dir) / RESULT_FILE, json.dumps(payload, indent=2), newline="")
