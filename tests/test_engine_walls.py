"""Mesh, disc and rectangle walls against the closed form and against the analytic plane.

A sphere dropped onto a triangle-mesh floor (an STL written by the test), a disc and a finite
rectangle must rebound exactly as on the infinite PlaneWall (the same contact law, the same
geometry where the sphere touches); the plane's rebound matches the input restitution. A sphere
off the edge of a finite rectangle falls past it. A rotating wall drags a resting sphere along
at the wall's surface velocity (contact uses the wall velocity at the contact point).
"""

from __future__ import annotations

import numpy as np
import pytest

from engine_helpers import one_material_table, run
from warpdem.engine.builder import ModelBuilder
from warpdem.engine.contact.models import ContactLaw
from warpdem.engine.motion import Rotation
from warpdem.engine.walls import DiscWall, MeshWall, PlaneWall, RectangleWall

R = 0.005
V = 1.0
MAT = dict(density=1000.0, youngs_modulus=1.0e7, poisson_ratio=0.3)
DT = 2e-6
SAME_AS_PLANE = 1e-5      # relative: the walls see the same overlap history up to float32 rounding
RESTITUTION_TOL = 0.01    # relative, as the normal-impact tests


def _floor_stl(path, half=0.05):
    from stl import mesh as stl_mesh

    tris = np.array([[[-half, -half, 0], [half, -half, 0], [half, half, 0]],
                     [[-half, -half, 0], [half, half, 0], [-half, half, 0]]], float)
    m = stl_mesh.Mesh(np.zeros(2, dtype=stl_mesh.Mesh.dtype))
    m.vectors[:] = tris
    m.save(str(path))
    return path


def _drop(wall, x=0.0, steps=3000, e=0.5):
    mt = one_material_table(restitution=e, **MAT)
    b = ModelBuilder(mt, gravity=(0, 0, 0))
    b.add_sphere(R, "m", (x, 0.0, R + 1e-5), velocity=(0, 0, -V))
    b.add_wall(wall)
    sim = run(b.finalize(), ContactLaw(), DT, steps)
    return sim.clump("clump_velocity")[0], sim.clump("clump_position")[0]


def test_mesh_disc_rectangle_rebound_like_the_plane(tmp_path):
    v_plane, _ = _drop(PlaneWall("m"))
    assert v_plane[2] == pytest.approx(0.5 * V, rel=RESTITUTION_TOL)
    stl = _floor_stl(tmp_path / "floor.stl")
    for wall in (MeshWall("m", stl_path=str(stl)), DiscWall("m", radius=0.05),
                 RectangleWall("m", half_extent=(0.05, 0.05))):
        v, _ = _drop(wall)
        assert v[2] == pytest.approx(v_plane[2], rel=SAME_AS_PLANE), type(wall).__name__
        assert abs(v[0]) < 1e-9 and abs(v[1]) < 1e-9


def test_sphere_beside_a_finite_rectangle_falls_past_it():
    v, p = _drop(RectangleWall("m", half_extent=(0.01, 0.01)), x=0.02)
    assert v[2] == pytest.approx(-V, rel=1e-6)  # never touched
    assert p[2] < 0.0


def test_rotating_wall_drags_a_sphere_at_its_surface_velocity():
    """A sphere set at rest on a turntable (Rotation about z, omega = 2 rad/s) at r0 = 0.03 m:
    friction makes it roll within a short slip, at 2/7 of the surface speed (a ball placed on a
    moving surface), and rolling on a turntable it then orbits the table centre at radius r0
    with angular velocity 2 omega / 7 (the classical result). Both need the wall velocity at
    the contact point."""
    mt = one_material_table(restitution=0.3, static_friction=0.5, **MAT)
    b = ModelBuilder(mt, gravity=(0, 0, -9.81))
    b.add_sphere(R, "m", (0.03, 0.0, R - 2e-6))
    b.add_wall(DiscWall("m", radius=0.1, motion=Rotation(axis=(0, 0, 1), rate=2.0)))
    sim = run(b.finalize(allow_initial_overlap=True), ContactLaw(), 2e-5, 20000)
    v = sim.clump("clump_velocity")[0]
    p = sim.clump("clump_position")[0]
    r = np.hypot(p[0], p[1])
    speed = np.hypot(v[0], v[1])
    assert r == pytest.approx(0.03, rel=0.02)
    assert speed == pytest.approx(2.0 / 7.0 * 2.0 * 0.03, rel=0.05)
    # it moves along the orbit (tangentially), in the table's sense of rotation
    assert (p[0] * v[1] - p[1] * v[0]) / (r * speed) > 0.99
