"""Provenance check before fitting: the study simulated stem density 998.91 kg/m^3 (material=table8)
against its own measured 987.91 (shipped dataset); the check must flag it, and not flag the
measured material set."""

import pytest

from warpdem.gap.diagnose import GapSetup, provenance_check
from warpdem.gap.simulator import HydraSimulator
from warpdem.measure.records import load_records, shipped_dataset_path


def check(material):
    sim = HydraSimulator(scale="ci", overrides=[f"material={material}"])
    return provenance_check(load_records(shipped_dataset_path()), GapSetup(simulator=sim, parameters=[], effects=[]))


def test_table8_density_is_flagged():
    flags = {f["path"]: f for f in check("table8")}
    stem = flags["material.stem.density"]
    assert stem["used"] == 998.91 and stem["measured"] == 987.91
    assert stem["relative_difference"] == pytest.approx(11.0 / 987.91, rel=1e-12)
    assert flags["material.leaf.density"]["used"] == 885.36


def test_measured_material_set_passes():
    assert check("measured") == []
