import math
import os

import numpy as np
import pytest
import yaml

from warpdem.errors import ConfigError
from warpdem.measure.records import (Record, load_records, records_from_data, save_records, select,
                                     shipped_dataset_path)


def _doc(*records):
    return {"format": "warpdem-measurements", "version": 1, "records": list(records)}


def _rec(**kw):
    base = {"experiment": "cylinder_lift", "condition": {"cylinder_diameter": 0.16}, "observable": "angle_of_repose",
            "value": 40.0, "source": "test"}
    base.update(kw)
    return base


def test_shipped_dataset_values_and_derived_uncertainty():
    recs = load_records(shipped_dataset_path())
    (aor,) = select(recs, "cylinder_lift", "angle_of_repose")
    assert aor.value == 40.12 and aor.n_repeats == 5 and aor.unit == "deg"
    assert aor.sd == pytest.approx(40.12 * 0.0236, rel=1e-12)
    assert aor.uncertainty == pytest.approx(40.12 * 0.0236 / math.sqrt(5), rel=1e-12)
    e = {r.condition["partner"]: r for r in select(recs, "inclined_plate", "restitution")}
    assert {k: v.value for k, v in e.items()} == {"stem": 0.32, "leaf": 0.28, "steel": 0.44}
    assert e["steel"].uncertainty == pytest.approx(0.44 * 0.0903 / 5, rel=1e-12)
    (mu,) = select(recs, "incline_sliding", "friction", body="stem", partner="steel")
    assert mu.kind == "range" and mu.range == (0.3, 0.8) and mu.value is None
    assert mu.mean_and_sd() == pytest.approx((0.55, 0.5 / math.sqrt(12)))
    (rho,) = select(recs, "density", material="stem")
    assert rho.value == 987.91 and rho.uncertainty is None
    assert rho.mean_and_sd() == pytest.approx((987.91, 987.91 * 0.0334))  # repeats unknown: sd
    (E,) = select(recs, "compression", "elastic_modulus")
    assert E.value == 15.34e6


def test_round_trip_with_profile(tmp_path):
    r = np.linspace(0.0, 0.1, 6)
    recs = [Record("cylinder_lift", {"cylinder_diameter": np.float64(0.16), "lift_speed": 0.05}, "height_profile",
                   "sim", value=0.1 - r, uncertainty=np.full(6, 0.002), n_repeats=3, coordinate=r,
                   coordinate_name="r", coordinate_unit="m"),
            Record("inclined_plate", {"partner": "steel", "h0": 0.3}, "restitution", "lab", value=0.41,
                   cv_percent=9.0, n_repeats=20, id="e1")]
    path = save_records(tmp_path / "m.yaml", recs, description="test")
    assert not [p for p in os.listdir(tmp_path) if p.endswith(".tmp")]
    back = load_records(path)
    np.testing.assert_allclose(back[0].value, 0.1 - r, rtol=1e-15)
    np.testing.assert_allclose(back[0].coordinate, r, rtol=1e-15)
    assert back[0].condition == {"cylinder_diameter": 0.16, "lift_speed": 0.05}
    assert back[1].uncertainty == pytest.approx(0.41 * 0.09 / math.sqrt(20), rel=1e-12)
    assert yaml.safe_load(path.read_text())["provenance"]["git_revision"]


def test_save_failure_leaves_old_file(tmp_path):
    path = tmp_path / "m.yaml"
    save_records(path, [Record("density", {}, "particle_density", "lab", value=990.0)])
    before = path.read_text()
    with pytest.raises(ConfigError):
        save_records(path, [Record("density", {}, "no_such", "lab", value=1.0)])
    assert path.read_text() == before


@pytest.mark.parametrize("record,pattern", [
    (_rec(experiment="pile"), r"records\[0\]\.experiment = 'pile' is not one of \['cylinder_lift'"),
    (_rec(observable="restitution"), r"observable = 'restitution' is not one of \['angle_of_repose'"),
    (_rec(unit="rad"), r"unit = 'rad': angle_of_repose is recorded in 'deg'"),
    (_rec(value="forty"), r"value = 'forty' is not a number"),
    (_rec(value=float("nan")), r"value = nan is not a finite number"),
    (_rec(n_repeats=0), r"n_repeats = 0: allowed is an integer >= 1"),
    (_rec(cv_percent=-1), r"cv_percent = -1.0 is outside the allowed range \[0.0, inf\)"),
    (_rec(value=[1.0, 2.0]), r"coordinate is missing"),
    (_rec(value=[1.0, 2.0], coordinate=[0.0], coordinate_name="r"), r"coordinate has 1 entries, value has 2"),
    (_rec(kind="range", value=None, range=[0.8, 0.2]), r"need low <= high"),
    (_rec(kind="guess"), r"kind = 'guess' is not one of \['measured', 'range'\]"),
    (_rec(colour="red"), r"unknown field\(s\) \['colour'\]"),
    (_rec(condition={"d": [1, 2]}), r"condition.d = \[1, 2\]: allowed are"),
    ({"experiment": "density", "observable": "bulk_density", "value": 1.0}, r"source is missing"),
])
def test_validation_errors_name_field_value_allowed(record, pattern):
    with pytest.raises(ConfigError, match=pattern):
        records_from_data(_doc(record))


def test_file_level_errors(tmp_path):
    with pytest.raises(ConfigError, match="format = None"):
        records_from_data({"records": [_rec()]})
    with pytest.raises(ConfigError, match="version = 2"):
        records_from_data({"format": "warpdem-measurements", "version": 2, "records": [_rec()]})
    with pytest.raises(ConfigError, match=r"id = 'a' repeats records\[0\]"):
        records_from_data(_doc(_rec(id="a"), _rec(id="a")))
    p = tmp_path / "bad.yaml"
    p.write_text("records: [")
    with pytest.raises(ConfigError, match="is not valid YAML"):
        load_records(p)
    with pytest.raises(ConfigError, match="cannot be read"):
        load_records(tmp_path / "missing.yaml")
    # PyYAML reads 1e-3 as a string; it is accepted as the number it means
    assert records_from_data(_doc(_rec(value="1e-3")))[0].value == 1e-3
