"""Static friction: a flat 4-sphere raft (a clump, so it cannot roll) on a slowly tilting plane
starts to slide at tan(a) = mu_s.

The plane is a PlaneWall with a TiltRamp motion about the x axis through the raft's footprint.
It starts already tilted to atan(mu_s) - 1.5 deg (the raft settles there, held by friction),
then tilts at 0.02 rad/s. Sliding onset is the first time the raft's centre, expressed in the
plane's own (rotating) frame, has moved more than ONSET_DISPLACEMENT down the slope from where
it sat when the ramp started. The Mindlin spring's elastic creep over the ramp is about 1e-5 m,
well below that threshold; once sliding starts the displacement grows as g (1 + mu^2) cos(a)
rate t^3 / 6, so the threshold is crossed ~0.15 deg after the true onset. The closed form does
not depend on the elastic constants, so a soft material (E = 1e6 Pa) keeps the steps cheap.
"""

import math

import numpy as np

from engine_helpers import Sim, one_material_table
from warpdem.engine.builder import ModelBuilder
from warpdem.engine.motion import TiltRamp
from warpdem.engine.rotations import quat_from_axis_angle, quat_to_matrix
from warpdem.engine.walls import PlaneWall

ONSET_ANGLE_TOL_DEG = 0.5   # sliding onset vs atan(mu_s) (issue 2)
ONSET_DISPLACEMENT = 1e-4   # [m] down-slope displacement relative to the plane that is "sliding"

R = 0.01
SOFT = dict(density=2500.0, youngs_modulus=1e6, poisson_ratio=0.3)
MU_S = 0.3
RATE = 0.02         # [rad/s] tilt rate
START_BELOW = math.radians(1.5)
T_SETTLE = 0.2      # [s] before the ramp starts
DT = 2e-4           # 0.07 x Rayleigh time of the soft material


def test_raft_slides_at_atan_mu_s():
    limit = math.atan(MU_S)
    a0 = limit - START_BELOW
    normal = np.array([0.0, -math.sin(a0), math.cos(a0)])  # (0,0,1) turned by a0 about +x
    mt = one_material_table(restitution=0.3, static_friction=MU_S, **SOFT)
    b = ModelBuilder(mt, gravity=(0, 0, -9.81))
    b.add_wall(PlaneWall("m", normal=tuple(normal), motion=TiltRamp(
        axis=(1, 0, 0), pivot=(0, 0, 0), rate=RATE, t_start=T_SETTLE, max_angle=math.radians(10))))
    s = 1.5 * R
    tid = b.add_template("raft", [[0, 0, 0], [s, 0, 0], [0, s, 0], [s, s, 0]], [R] * 4, "m")
    b.add_clump(tid, normal * (R + 1e-6), orientation=quat_from_axis_angle((1, 0, 0), a0))
    sim = Sim(b.finalize())

    def plane_angle(t):
        return a0 + RATE * max(t - T_SETTLE, 0.0)

    def in_plane_frame(t):
        rot = quat_to_matrix(quat_from_axis_angle((1, 0, 0), plane_angle(t)))
        return rot.T @ sim.clump("clump_position")[0].astype(np.float64)

    sim.run(DT, int(round(T_SETTLE / DT)))
    y_start = in_plane_frame(sim.time)[1]  # down-slope is -y in the plane frame
    log = []

    def watch(_s):
        p = in_plane_frame(sim.time)
        log.append((sim.time, y_start - p[1], p[2]))
        return y_start - p[1] > ONSET_DISPLACEMENT

    ramp_steps = int(round((START_BELOW + math.radians(3)) / RATE / DT))
    sim.run(DT, ramp_steps, watch)
    t, down, height = np.array(log).T
    assert down[-1] > ONSET_DISPLACEMENT, "the raft never slid"
    onset = math.degrees(plane_angle(t[-1]))
    # before the onset, the raft stayed put (elastic creep only) and stayed on the plane
    angles = a0 + RATE * (t - T_SETTLE)
    creep = float(np.max(np.abs(down[angles < limit - math.radians(0.5)])))
    print(f"slide onset {onset:.3f} deg vs atan(mu_s) {math.degrees(limit):.3f} deg; creep before "
          f"{creep:.2e} m; height above plane {height.min():.5f}..{height.max():.5f} m")
    assert abs(onset - math.degrees(limit)) < ONSET_ANGLE_TOL_DEG
    assert creep < 0.2 * ONSET_DISPLACEMENT
    assert np.all(np.abs(height - R) < 0.05 * R)
