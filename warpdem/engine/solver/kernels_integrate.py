"""Rigid clump integration: symplectic Euler for translation; for rotation the world angular
momentum is advanced by the torque and the quaternion by a midpoint exponential map in the
principal frame, so a free clump conserves angular momentum exactly and energy closely."""

import warp as wp


@wp.func
def world_angular_velocity(q: wp.quat, inertia: wp.vec3, angular_momentum: wp.vec3):
    body_l = wp.quat_rotate_inv(q, angular_momentum)
    body_w = wp.cw_div(body_l, inertia)
    return wp.quat_rotate(q, body_w)


@wp.func
def rotate_by(q: wp.quat, omega: wp.vec3, dt: float):
    w = wp.length(omega)
    out = q
    if w > 0.0:
        out = wp.normalize(wp.quat_from_axis_angle(omega / w, w * dt) * q)
    return out


@wp.kernel
def integrate_clumps(
    # model
    clump_mass: wp.array(dtype=float),
    clump_inertia: wp.array(dtype=wp.vec3),
    clump_sphere_start: wp.array(dtype=wp.int32),
    clump_sphere_count: wp.array(dtype=wp.int32),
    gravity: wp.vec3,
    # state in
    position_in: wp.array(dtype=wp.vec3),
    orientation_in: wp.array(dtype=wp.quat),
    velocity_in: wp.array(dtype=wp.vec3),
    angular_velocity_in: wp.array(dtype=wp.vec3),
    clump_active: wp.array(dtype=wp.int32),
    sphere_force: wp.array(dtype=wp.vec3),
    sphere_torque: wp.array(dtype=wp.vec3),
    dt: float,
    # state out
    position_out: wp.array(dtype=wp.vec3),
    orientation_out: wp.array(dtype=wp.quat),
    velocity_out: wp.array(dtype=wp.vec3),
    angular_velocity_out: wp.array(dtype=wp.vec3),
):
    c = wp.tid()
    x = position_in[c]
    q = orientation_in[c]
    v = velocity_in[c]
    w = angular_velocity_in[c]
    if clump_active[c] != 0:
        m = clump_mass[c]
        f = gravity * m
        t = wp.vec3(0.0)
        start = clump_sphere_start[c]
        for s in range(start, start + clump_sphere_count[c]):
            f += sphere_force[s]
            t += sphere_torque[s]
        v = v + f * (dt / m)
        x = x + v * dt
        inertia = clump_inertia[c]
        body_w = wp.quat_rotate_inv(q, w)
        ang_mom = wp.quat_rotate(q, wp.cw_mul(inertia, body_w)) + t * dt
        w0 = world_angular_velocity(q, inertia, ang_mom)
        q_half = rotate_by(q, w0, 0.5 * dt)
        w_half = world_angular_velocity(q_half, inertia, ang_mom)
        q = rotate_by(q, w_half, dt)
        w = world_angular_velocity(q, inertia, ang_mom)
    position_out[c] = x
    orientation_out[c] = q
    velocity_out[c] = v
    angular_velocity_out[c] = w


@wp.kernel
def find_non_finite(
    position: wp.array(dtype=wp.vec3),
    velocity: wp.array(dtype=wp.vec3),
    angular_velocity: wp.array(dtype=wp.vec3),
    clump_active: wp.array(dtype=wp.int32),
    first_bad: wp.array(dtype=wp.int32),
):
    c = wp.tid()
    if clump_active[c] != 0:
        x = position[c]
        v = velocity[c]
        w = angular_velocity[c]
        s = x[0] + x[1] + x[2] + v[0] + v[1] + v[2] + w[0] + w[1] + w[2]
        if not wp.isfinite(s):
            wp.atomic_min(first_bad, 0, c)
