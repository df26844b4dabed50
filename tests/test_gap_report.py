"""The diagnosis report's residual-profile figure: profile points grouped per condition and
observable, in coordinate order, and no figure where every record is a scalar."""

import numpy as np
import pytest

from warpdem.gap.report import plot_residual_profiles, profile_series


def _row(label, observable, coordinate, z, heldout=False):
    return {"label": label, "observable": observable, "coordinate": coordinate, "heldout": heldout,
            "z_before": z, "z_base_recalibrated": z / 2, "z_after": z / 4}


COND = "cylinder_lift[cylinder_diameter=0.16,lift_speed=0.05]"
ROWS = ([_row(f"{COND}:height_profile@{r:g}", "height_profile", r, z)
         for r, z in ((0.06, 3.0), (0.02, 1.0), (0.04, 2.0))]            # listed out of order
        + [_row(f"{COND}:angle_of_repose", "angle_of_repose", None, -1.5),
           _row("cylinder_lift[cylinder_diameter=0.1,lift_speed=0.05]:height_profile@0.01", "height_profile",
                0.01, 0.5, heldout=True)])


def test_profile_points_are_grouped_and_ordered_by_coordinate():
    series = profile_series(ROWS)
    assert list(series) == [f"{COND}:height_profile", "cylinder_lift[cylinder_diameter=0.1,lift_speed=0.05]:height_profile"]
    s = series[f"{COND}:height_profile"]
    np.testing.assert_array_equal(s["coordinate"], [0.02, 0.04, 0.06])
    np.testing.assert_array_equal(s["z_before"], [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(s["z_after"], [0.25, 0.5, 0.75])
    assert not s["heldout"].any()
    assert series["cylinder_lift[cylinder_diameter=0.1,lift_speed=0.05]:height_profile"]["heldout"].all()


def test_the_figure_is_written_only_when_there_are_profiles(tmp_path):
    names = plot_residual_profiles(ROWS, "cohesion", tmp_path / "p.png")
    assert len(names) == 2 and (tmp_path / "p.png").stat().st_size > 1000
    scalars = [r for r in ROWS if r["coordinate"] is None]
    assert plot_residual_profiles(scalars, None, tmp_path / "q.png") == []
    assert not (tmp_path / "q.png").exists()


def test_a_refit_strength_far_from_the_screens_is_reported_as_uncertain():
    """diagnose.strength_agreement: within STRENGTH_DISAGREEMENT_SIGMA combined standard errors no
    warning; beyond it a warning naming both readings (the bench's velocity restitution: 1.10e-4
    +- 1.07e-5 re-fitted against 6.80e-5 +- 7.4e-6 screened, 3.2 apart)."""
    from types import SimpleNamespace

    from warpdem.gap.diagnose import STRENGTH_DISAGREEMENT_SIGMA, strength_agreement

    fit = {"strength": 1.10e-4, "strength_se": 1.07e-5}
    far = strength_agreement(fit, SimpleNamespace(strength_estimate=6.80e-5, strength_se=7.4e-6))
    assert far["added_strength_disagreement_sigma"] == pytest.approx(4.2e-5 / (1.07e-5 ** 2 + 7.4e-6 ** 2) ** 0.5)
    assert far["added_strength_disagreement_sigma"] > STRENGTH_DISAGREEMENT_SIGMA
    assert "1.1e-04" in far["added_strength_warning"] or "0.00011" in far["added_strength_warning"]
    assert "6.8e-05" in far["added_strength_warning"]
    near = strength_agreement(fit, SimpleNamespace(strength_estimate=0.98e-4, strength_se=7.4e-6))
    assert near["added_strength_disagreement_sigma"] < STRENGTH_DISAGREEMENT_SIGMA
    assert near["added_strength_warning"] is None and near["added_strength_screen"] == 0.98e-4
    assert strength_agreement(None, None)["added_strength_warning"] is None
