"""Structured config of the DOE sweeper, registered as `hydra/sweeper=doe` for any Hydra app."""

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

from hydra.core.config_store import ConfigStore


@dataclass
class DoeSweeperConf:
    _target_: str = "hydra_plugins.warpdem_doe_sweeper.doe_sweeper.DoeSweeper"
    # YAML file with any of the keys below; its values replace the ones here
    spec: Optional[str] = None
    stage: str = "sweep"
    # [{name: x3, path: interaction.stem_stem.static_friction, low: 0.3, high: 0.6}, ...]
    factors: List[Any] = field(default_factory=list)
    # {type: plackett-burman|box-behnken|central-composite|full-factorial|two-level-factorial|
    #  fractional-factorial|latin-hypercube|points, ...options, replicates: 1}
    design: Dict[str, Any] = field(default_factory=dict)
    # observable (key of result.json "observables") that is the response column of the table
    response: Optional[str] = None
    # config path -> value, set in every job
    fixed: Dict[str, Any] = field(default_factory=dict)
    # config path that receives base_seed + run index (distinct replicates); null: not set
    seed_path: Optional[str] = None
    base_seed: int = 0
    result_file: str = "result.json"
    # stage table, relative to hydra.sweep.dir
    table: str = "doe_table.csv"
    job_subdir: str = "point_{run:03d}"
    resume: bool = True
    retry_failed: bool = True
    # jobs per launcher call (the table is rewritten after each); null: all at once
    max_batch_size: Optional[int] = None
    # exit with an error when any point failed (after writing the table)
    fail_on_error: bool = False


# Only the schema goes into the ConfigStore; `doe` itself is a YAML (this package's conf/, added to
# every app's search path by DoeSearchPathPlugin) that extends it, so an app may ship its own
# hydra/sweeper/doe.yaml without tripping Hydra's deprecated same-name schema matching.
ConfigStore.instance().store(group="hydra/sweeper", name="doe_schema", node=DoeSweeperConf,
                             provider="warpdem_doe_sweeper")
