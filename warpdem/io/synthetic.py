"""A synthetic "run" with closed-form kinematics, for tests and viewer demos (no physics, no Warp).

Clumps of 1-3 spheres start on a grid inside a cylinder, fall freely (z(t) = z0 - g t^2 / 2,
stopped on the floor), spin at a constant angular velocity and are inserted progressively; the
cylinder is lifted at a constant speed after ``t_lift``. Every frame is a deterministic function
of its index, so a reader can check any frame exactly.
"""

from __future__ import annotations

import numpy as np

from warpdem.io.hdf5 import StaticData, sphere_positions

GRAVITY = 9.81  # [m/s^2]


def synthetic_static(n_clumps: int = 60, *, n_types: int = 2, cylinder_radius: float = 0.08,
                     with_mesh: bool = False, seed: int = 0) -> StaticData:
    """Clumps of 1 to 3 spheres (radius 6-9 mm), types cycling 0..n_types-1; walls: a base disc,
    an inner cylinder (lifted in the frames) and an infinite floor plane; optionally a mesh."""
    rng = np.random.default_rng(seed)
    radii, clump_of, offsets, ctype, mass = [], [], [], [], []
    for c in range(n_clumps):
        k = 1 + c % 3
        r = rng.uniform(0.006, 0.009)
        for j in range(k):
            radii.append(r)
            clump_of.append(c)
            offsets.append(((j - (k - 1) / 2) * 1.2 * r, 0.0, 0.0))
        ctype.append(c % n_types)
        mass.append(k * 1000.0 * 4.0 / 3.0 * np.pi * r**3)
    walls = [
        dict(name="base", kind="disc", material="steel", motion={"kind": "static"},
             origin=[0, 0, 0], normal=[0, 0, 1], radius=0.15),
        dict(name="tube", kind="cylinder", material="steel",
             motion={"kind": "translation", "velocity": [0, 0, 0.05], "t_start": 0.15},
             origin=[0, 0, 0], normal=[0, 0, 1], radius=cylinder_radius, height=0.3),
        dict(name="floor", kind="plane", material="steel", motion={"kind": "static"},
             origin=[0, 0, -0.001], normal=[0, 0, 1], draw_half_size=0.2),
    ]
    if with_mesh:
        walls.append(dict(name="ramp", kind="mesh", material="steel", motion={"kind": "static"},
                          vertices=np.array([[0.2, -0.05, 0], [0.3, -0.05, 0], [0.3, 0.05, 0.05],
                                             [0.2, 0.05, 0.05]]),
                          triangles=np.array([[0, 1, 2], [0, 2, 3]])))
    return StaticData(sphere_radius=np.array(radii), sphere_clump=np.array(clump_of),
                      sphere_offset=np.array(offsets), clump_type=np.array(ctype),
                      clump_mass=np.array(mass), type_names=[f"type{t}" for t in range(n_types)],
                      walls=walls)


def _axis_angle_quat(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    half = 0.5 * angle[:, None]
    return np.concatenate([axis * np.sin(half), np.cos(half)], axis=1)


def synthetic_frame(static: StaticData, i: int, *, dt: float = 0.01, t_lift: float = 0.15,
                    lift_speed: float = 0.05, seed: int = 0) -> tuple[dict, float, int, dict]:
    """Frame i: (frame arrays, time [s], step, observables). Step = 100 i."""
    nc = static.nc
    rng = np.random.default_rng(seed + 1)
    side = int(np.ceil(np.sqrt(nc / 4)))
    idx = np.arange(nc)
    layer, cell = idx // (side * side), idx % (side * side)
    spacing = 0.1 / max(side, 1)
    x0 = np.stack([(cell % side - (side - 1) / 2) * spacing, (cell // side - (side - 1) / 2) * spacing,
                   0.05 + 0.03 * layer], axis=1)
    axis = rng.normal(size=(nc, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    rate = rng.uniform(2.0, 6.0, nc)  # [rad/s]
    t = (i + 1) * dt
    # Per clump the largest sphere radius: its floor height.
    rmax = np.zeros(nc)
    np.maximum.at(rmax, static.sphere_clump, static.sphere_radius)
    z_free = x0[:, 2] - 0.5 * GRAVITY * t**2
    landed = z_free <= rmax
    pos = x0.copy()
    pos[:, 2] = np.where(landed, rmax, z_free)
    vel = np.zeros((nc, 3))
    vel[:, 2] = np.where(landed, 0.0, -GRAVITY * t)
    omega = axis * rate[:, None]
    quat = _axis_angle_quat(axis, rate * t)
    n_active = min(nc, max(1, int(round(nc * min(1.0, (i + 1) / 5)))))
    active = (idx < n_active).astype(np.uint8)
    wall_pose = np.tile(np.array([0, 0, 0, 0, 0, 0, 1.0]), (static.nw, 1))
    for k, w in enumerate(static.walls):
        if w["kind"] == "cylinder":
            wall_pose[k, 2] = lift_speed * max(0.0, t - t_lift)
    contacts = np.where(landed, 1 + idx % 4, 0).astype(np.int32)
    frame = dict(clump_position=pos, clump_orientation=quat, clump_velocity=vel,
                 clump_angular_velocity=omega, active=active,
                 sphere_position=sphere_positions(static, pos, quat), clump_contacts=contacts)
    if static.nw:
        frame["wall_pose"] = wall_pose
    observables = {"kinetic_energy": float(0.5 * np.sum(static.clump_mass * np.sum(vel**2, 1)))}
    if t > t_lift:
        observables["angle_of_repose"] = 30.0 + float(i % 3)
    return frame, t, 100 * i, observables


def write_synthetic_run(path, *, n_clumps: int = 60, n_frames: int = 20, n_types: int = 2,
                        with_mesh: bool = False, pile_lines: bool = False) -> StaticData:
    """Write a synthetic results file (and sidecar) at ``path``; returns its static data."""
    from warpdem.io.hdf5 import ResultsWriter, write_pile_lines
    from warpdem.run_info import run_metadata

    static = synthetic_static(n_clumps, n_types=n_types, with_mesh=with_mesh)
    with ResultsWriter(path, config_yaml="synthetic: true\n", metadata=run_metadata(0), static=static,
                       observable_names=("angle_of_repose",)) as w:
        for i in range(n_frames):
            frame, t, step, obs = synthetic_frame(static, i)
            w.write_frame(frame, time=t, step=step, observables=obs)
    if pile_lines:
        # Two generatrices of a 30 degree cone of base radius 0.1 m, apex on the axis.
        h = 0.1 * np.tan(np.radians(30.0))
        write_pile_lines(path, np.array([[[0.1, 0, 0], [0, 0, h]], [[-0.1, 0, 0], [0, 0, h]]]))
    return static
