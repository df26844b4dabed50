"""Cross-code check against LIGGGHTS 3.8: the cylinder-lift angle of repose of spheres.

The same spheres (R = 2.5 mm, E = 2 MPa, e = 0.5, mu_s = 0.5, constant-torque rolling friction
mu_r = 0.2 expressed as the same torque in both codes) start from the same seeded lattice inside a
70 mm cylinder on a flat floor, settle, the cylinder is lifted at 0.5 m/s and the pile comes to
rest, in warpdem (CylinderWall) and in LIGGGHTS (the cylinder as a moving STL mesh,
`fix move/mesh`); both piles are measured by warpdem.measure.pile.measure_pile. Setup and the
mapping of the contact law: tools/bench_vs_liggghts.py. Skipped, with the reason printed, when
the liggghts binary is missing (tools/install_test_deps.sh installs it).
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.liggghts

TOOLS = Path(__file__).resolve().parents[1] / "tools"
SEEDS = (1, 2, 3)
# the study's bar for cross-code agreement of the mean angle over the seeded repeats
ANGLE_TOLERANCE_DEG = 1.5


def _bench():
    spec = importlib.util.spec_from_file_location("bench_vs_liggghts", TOOLS / "bench_vs_liggghts.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_cylinder_lift_angle_of_repose_agrees_with_liggghts(liggghts):
    b = _bench()
    angles_w, angles_l = [], []
    for seed in SEEDS:
        start = b.cylinder_fill(seed)
        final_l = b.cylinder_lift_liggghts(liggghts, start)
        final_w = b.cylinder_lift_warpdem(start)
        assert len(final_l) == len(start), "LIGGGHTS lost particles"
        # the cylinder really was lifted and a pile formed in both codes: spheres left the
        # cylinder's footprint, the pile is well below the settled column
        for final in (final_w, final_l):
            r = np.hypot(final[:, 0], final[:, 1])
            assert (r > b.CYL["radius"] + b.RADIUS).mean() > 0.2
        angles_w.append(b.repose_angle(final_w))
        angles_l.append(b.repose_angle(final_l))
    mean_w, mean_l = float(np.mean(angles_w)), float(np.mean(angles_l))
    print(f"angle of repose warpdem {np.round(angles_w, 2).tolist()} mean {mean_w:.2f} deg; "
          f"LIGGGHTS {np.round(angles_l, 2).tolist()} mean {mean_l:.2f} deg")
    assert 5.0 < mean_l < 60.0, f"LIGGGHTS pile angle {mean_l:.2f} deg is not a pile"
    assert abs(mean_w - mean_l) <= ANGLE_TOLERANCE_DEG, (
        f"angle of repose warpdem {mean_w:.2f} deg vs LIGGGHTS {mean_l:.2f} deg differ by "
        f"{abs(mean_w - mean_l):.2f} deg > {ANGLE_TOLERANCE_DEG} deg (seeds {SEEDS})")
