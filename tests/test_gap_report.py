"""The diagnosis report's residual-profile figure: profile points grouped per condition and
observable, in coordinate order, and no figure where every record is a scalar."""

import numpy as np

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
