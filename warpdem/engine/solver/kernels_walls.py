"""Wall pose from prescribed motion and sphere-wall closest points, evaluated on the device."""

import warp as wp

from warpdem.types import (MOTION_ROTATION, MOTION_STATIC, MOTION_TILT_RAMP, MOTION_TRANSLATION,
                           WALL_CYLINDER, WALL_DISC, WALL_MESH, WALL_PLANE, WALL_RECTANGLE, WallData)


@wp.func
def wall_motion_angle(w: WallData, t: float):
    """Rotation angle [rad] of a rotating or tilting wall at time t."""
    angle = float(0.0)
    if w.motion == MOTION_ROTATION:
        angle = w.rate * (wp.clamp(t, w.t_start, w.t_end) - w.t_start)
    elif w.motion == MOTION_TILT_RAMP:
        angle = wp.min(w.rate * wp.max(t - w.t_start, 0.0), w.max_angle)
    return angle


@wp.func
def wall_pose(w: WallData, t: float):
    """(displacement, rotation): x_world = pivot + R (x_ref - pivot) + displacement."""
    d = wp.vec3(0.0)
    q = wp.quat_identity()
    if w.motion == MOTION_TRANSLATION:
        d = w.velocity * (wp.clamp(t, w.t_start, w.t_end) - w.t_start)
    elif w.motion == MOTION_ROTATION or w.motion == MOTION_TILT_RAMP:
        q = wp.quat_from_axis_angle(w.axis, wall_motion_angle(w, t))
    return d, q


@wp.func
def wall_point_velocity(w: WallData, t: float, x: wp.vec3):
    """Velocity [m/s] of the wall's material point at world position x, time t."""
    v = wp.vec3(0.0)
    if w.motion == MOTION_TRANSLATION:
        if t >= w.t_start and t < w.t_end:
            v = w.velocity
    elif w.motion == MOTION_ROTATION:
        if t >= w.t_start and t < w.t_end:
            v = wp.cross(w.axis * w.rate, x - w.pivot)
    elif w.motion == MOTION_TILT_RAMP:
        if t >= w.t_start and w.rate * (t - w.t_start) < w.max_angle:
            v = wp.cross(w.axis * w.rate, x - w.pivot)
    return v


@wp.func
def wall_angular_velocity(w: WallData, t: float):
    om = wp.vec3(0.0)
    if w.motion == MOTION_ROTATION:
        if t >= w.t_start and t < w.t_end:
            om = w.axis * w.rate
    elif w.motion == MOTION_TILT_RAMP:
        if t >= w.t_start and w.rate * (t - w.t_start) < w.max_angle:
            om = w.axis * w.rate
    return om


@wp.func
def closest_point_reference(w: WallData, p: wp.vec3, max_dist: float):
    """Closest point of the wall (reference pose) to p, and whether one was found.

    For the one-sided infinite plane this is the foot of the perpendicular even when p is
    behind the plane, so a deeply penetrated sphere is still pushed out."""
    found = int(1)
    q = wp.vec3(0.0)
    if w.kind == WALL_PLANE:
        q = p - wp.dot(p - w.origin, w.normal) * w.normal
    elif w.kind == WALL_RECTANGLE:
        rel = p - w.origin
        axis_v = wp.cross(w.normal, w.axis_u)
        a = wp.clamp(wp.dot(rel, w.axis_u), -w.half_extent[0], w.half_extent[0])
        b = wp.clamp(wp.dot(rel, axis_v), -w.half_extent[1], w.half_extent[1])
        q = w.origin + a * w.axis_u + b * axis_v
    elif w.kind == WALL_DISC:
        rel = p - w.origin
        in_plane = rel - wp.dot(rel, w.normal) * w.normal
        rho = wp.length(in_plane)
        if rho > w.radius:
            in_plane = in_plane * (w.radius / rho)
        q = w.origin + in_plane
    elif w.kind == WALL_CYLINDER:
        rel = p - w.origin
        h = wp.dot(rel, w.normal)
        radial = rel - h * w.normal
        rho = wp.length(radial)
        if rho > 0.0:
            radial = radial * (w.radius / rho)
        else:
            radial = w.radius * w.axis_u
        q = w.origin + wp.clamp(h, 0.0, w.height) * w.normal + radial
    elif w.kind == WALL_MESH:
        query = wp.mesh_query_point_no_sign(w.mesh, p, max_dist)
        if query.result:
            q = wp.mesh_eval_position(w.mesh, query.face, query.u, query.v)
        else:
            found = 0
    return found, q


@wp.func
def posed_wall(w: WallData, t: float):
    """w at time t with its geometry (origin, normal, axis_u) in the world frame, so that a
    contact needs no frame change: what the contact kernels read (SolverDEM._posed_walls, once
    per step, not once per contact). A static wall, and a mesh (its vertices stay in the
    reference frame), come back unchanged."""
    out = w
    if w.motion != MOTION_STATIC and w.kind != WALL_MESH:
        d, q = wall_pose(w, t)
        out.origin = w.pivot + wp.quat_rotate(q, w.origin - w.pivot) + d
        out.normal = wp.quat_rotate(q, w.normal)
        out.axis_u = wp.quat_rotate(q, w.axis_u)
    return out


@wp.kernel(enable_backward=False)
def pose_walls(walls: wp.array(dtype=WallData), time: float, walls_now: wp.array(dtype=WallData)):
    k = wp.tid()
    walls_now[k] = posed_wall(walls[k], time)


@wp.func
def sphere_wall_contact(w: WallData, t: float, p: wp.vec3, r: float):
    """Contact of a sphere (centre p, radius r) with wall w, posed at time t (posed_wall).

    Returns (delta, n, contact_point, wall_velocity, wall_omega): overlap [m] (<= 0: none),
    unit normal from the sphere towards the wall, the contact point (on the wall surface),
    the wall's velocity there and its angular velocity."""
    delta = float(-1.0)
    n = wp.vec3(0.0, 0.0, 1.0)
    c = p
    v = wp.vec3(0.0)
    om = wp.vec3(0.0)
    found = int(0)
    if w.kind != WALL_MESH or w.motion == MOTION_STATIC:
        # the geometry is where it is at t: the closest point as for a wall that never moves
        found, c = closest_point_reference(w, p, r)
        if found == 1 and w.kind == WALL_PLANE:
            delta = r - wp.dot(p - w.origin, w.normal)
            n = -w.normal
    else:
        # a moving mesh: the sphere taken into the mesh's reference frame and back
        d, q = wall_pose(w, t)
        p_ref = w.pivot + wp.quat_rotate_inv(q, p - d - w.pivot)
        found, c_ref = closest_point_reference(w, p_ref, r)
        if found == 1:
            c = w.pivot + wp.quat_rotate(q, c_ref - w.pivot) + d
    if w.motion != MOTION_STATIC:
        v = wall_point_velocity(w, t, c)
        om = wall_angular_velocity(w, t)
    if found == 1 and w.kind != WALL_PLANE:
        # a curved or bounded wall: the normal points from the centre to the closest point
        diff = c - p
        dist = wp.length(diff)
        delta = r - dist
        if dist > 0.0:
            n = diff / dist
    if found == 0:
        c = p
    return delta, n, c, v, om
