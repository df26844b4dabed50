"""STL geometry from configs: `shape=stl` (a clump filled from a closed STL, its mass properties
from the mesh) and STL walls with prescribed motion in an experiment's `walls` list.

Expected values are closed form, not warpdem's: the right-corner tetrahedron with legs a, b, c
(tests/data/tetra_30x20x12mm.stl, in mm) has volume abc/6, centroid (a, b, c)/4 and, about the
centroid, I_xx = 3 m (b^2 + c^2) / 80 (cyclic) and I_xy = m a b / 80 (cyclic) (textbook; the
products of inertia enter the tensor with this sign because the tetrahedron lies in the
positive octant); the 10 mm cube (tests/data/cube_10mm.stl) has I = m L^2 / 6 about each axis.
The mesh formulae are exact, so the tolerance is float64 round-off (1e-12 relative; 1e-9 for
eigenvalues, which go through an eigensolver)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from warpdem.app import CONF_DIR, build_context, make
from warpdem.engine.builder import ModelBuilder
from warpdem.engine.walls import MeshWall
from warpdem.errors import ConfigError
from warpdem.experiments.base import shape_templates
from warpdem.experiments.walls import walls_from_config
from warpdem.shapes.builders import from_stl, load_closed_stl
from warpdem.shapes.mass import mesh_mass_properties

DATA = Path(__file__).parent / "data"
TETRA = DATA / "tetra_30x20x12mm.stl"
CUBE = DATA / "cube_10mm.stl"
A, B, C = 0.030, 0.020, 0.012
EXACT = 1e-12


def tetra_closed_form(density):
    m = density * A * B * C / 6.0
    inertia = m / 80.0 * np.array([[3 * (B * B + C * C), A * B, A * C],
                                   [A * B, 3 * (A * A + C * C), B * C],
                                   [A * C, B * C, 3 * (A * A + B * B)]])
    return m, np.array([A, B, C]) / 4.0, inertia


def test_mesh_mass_properties_against_closed_form():
    mp = mesh_mass_properties(load_closed_stl(TETRA, 1e-3), 1000.0)
    m, com, inertia = tetra_closed_form(1000.0)
    assert mp.mass == pytest.approx(m, rel=EXACT)
    np.testing.assert_allclose(mp.com, com, rtol=EXACT)
    np.testing.assert_allclose(mp.inertia_tensor, inertia, rtol=EXACT, atol=EXACT * inertia.max())
    cube = mesh_mass_properties(load_closed_stl(CUBE, 1e-3), 2500.0)
    m_cube = 2500.0 * 1e-6
    assert cube.mass == pytest.approx(m_cube, rel=EXACT)
    np.testing.assert_allclose(cube.com, [5e-3] * 3, rtol=EXACT)
    np.testing.assert_allclose(cube.inertia_tensor, np.eye(3) * m_cube * 1e-4 / 6.0, rtol=EXACT,
                               atol=EXACT * m_cube * 1e-4)


def _inside_tetra_by(centers, r):
    """Distance from each centre to each of the four face planes (closed form), minus r."""
    n_hyp = np.array([1 / A, 1 / B, 1 / C])
    d_hyp = (1.0 - centers @ n_hyp) / np.linalg.norm(n_hyp)
    return np.minimum(np.minimum(centers[:, 0], centers[:, 1]), np.minimum(centers[:, 2], d_hyp)) - r


def _compose(tmp_path, *overrides):
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        return compose(config_name="config", overrides=[
            "+shape@shapes.pellet=stl", f"shapes.pellet.path={TETRA}", "shapes.pellet.scale=1.0e-3",
            "shapes.pellet.spheres=30", "experiment.particles=[pellet]", *overrides])


def test_shape_stl_config_composes_and_builds_the_mesh_mass(tmp_path):
    wall = ("experiment.walls=[{kind: stl, path: '" + str(CUBE) + "', scale: 1.0e-3, material: steel, "
            "name: lifter, offset: [0.1, 0, 0], motion: {kind: translation, velocity: [0, 0, 0.05], "
            "t_start: 0.5, t_end: 1.5}}]")
    cfg = _compose(tmp_path, wall)
    ctx = build_context(cfg, None)
    spec = ctx.shapes["pellet"]
    assert spec.kind == "stl" and Path(spec.path) == TETRA.resolve()
    experiment = make(cfg.experiment)
    (w,) = experiment.walls
    assert isinstance(w, MeshWall) and w.name == "lifter" and w.material == "steel"
    fields = w.motion.fields()
    assert fields["motion"] == 1 and fields["velocity"] == (0.0, 0.0, 0.05)
    assert (fields["t_start"], fields["t_end"]) == (0.5, 1.5)
    verts, tris = w.load()
    np.testing.assert_allclose(verts.min(axis=0), [0.1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(verts.max(axis=0), [0.11, 0.01, 0.01], rtol=1e-12)
    assert len(tris) == 12

    from warpdem.experiments.base import material_table

    mt, _ = material_table(ctx)
    b = ModelBuilder(mt)
    info = shape_templates(b, ctx, ["pellet"])
    (tid,) = info["pellet"]["templates"]
    t = b.templates[tid]
    density = mt.materials[mt.index(spec.material)].density
    m, com, inertia = tetra_closed_form(density)
    assert t.mass == pytest.approx(m, rel=EXACT)
    np.testing.assert_allclose(t.com_in_template, com, rtol=EXACT)
    np.testing.assert_allclose(np.sort(t.inertia), np.linalg.eigvalsh(inertia), rtol=1e-9)
    # the spheres: the fill closest to 30 x the scale's resolution (counts jump with the grid,
    # so within 10 %), each wholly inside the tetrahedron
    n = len(t.radii)
    target = round(30 * ctx.scale.resolution)
    assert abs(n - target) <= max(2, 0.1 * target)
    shape = spec.build(ctx.scale.resolution)
    assert shape.n_spheres == n
    assert _inside_tetra_by(shape.centers, shape.radii[0]).min() >= -1e-12
    # resolution multiplies the count
    finer = spec.build(resolution_factor=4.0)
    assert abs(finer.n_spheres - 120) <= 12 and finer.radii[0] < shape.radii[0]


def test_stl_sphere_radius_fill(tmp_path):
    s = from_stl(TETRA, 1.5e-3, scale=1e-3)
    assert s.n_spheres > 10
    assert _inside_tetra_by(s.centers, 1.5e-3).min() >= -1e-12
    with pytest.raises(ConfigError, match="exactly one of sphere_radius and spheres"):
        from_stl(TETRA, 1.5e-3, spheres=10, scale=1e-3)


def test_a_config_stl_wall_moves_as_prescribed(tmp_path):
    """The cube wall rises at V (translation from the config) into a sphere at rest without
    gravity: in the wall's frame the sphere comes in at V and leaves at e V, so in the lab it
    leaves at (1 + e) V (the wall's mass is infinite). Tolerance as the engine's normal-impact
    tests (1 %)."""
    from engine_helpers import one_material_table, run

    from warpdem.engine.contact.models import ContactLaw

    v, e, r = 1.0, 0.5, 0.005
    (wall,) = walls_from_config([{"kind": "stl", "path": str(CUBE), "scale": 1e-3, "material": "m",
                                  "offset": [-0.005, -0.005, -0.010 - 2e-5],
                                  "motion": {"kind": "translation", "velocity": [0, 0, v]}}])
    mt = one_material_table(restitution=e, density=1000.0, youngs_modulus=1.0e7, poisson_ratio=0.3)
    b = ModelBuilder(mt, gravity=(0, 0, 0))
    b.add_sphere(r, "m", (0.0, 0.0, r))
    b.add_wall(wall)
    sim = run(b.finalize(), ContactLaw(), 2e-6, 3000)
    vel = sim.clump("clump_velocity")[0]
    assert vel[2] == pytest.approx((1 + e) * v, rel=0.01)
    assert abs(vel[0]) < 1e-6 and abs(vel[1]) < 1e-6


@pytest.mark.parametrize("path, message", [
    ("missing.stl", "no such file"),
    (".", "has suffix ''"),
    ("adir.stl", "is not a regular file"),
    ("notes.txt", "has suffix '.txt'; allowed: .stl"),
    ("junk.stl", "has 0 triangles"),
    ("bad.stl", "is not a readable STL file"),
    ("open.stl", "is not a closed surface"),
])
def test_shape_stl_path_errors_name_the_field(tmp_path, path, message):
    (tmp_path / "adir.stl").mkdir()
    (tmp_path / "notes.txt").write_text("solid x\nendsolid x\n")
    (tmp_path / "junk.stl").write_bytes(b"\x01" * 90)
    (tmp_path / "bad.stl").write_text("solid x\n  facet normal a b c\n")
    lines = CUBE.read_text().splitlines()
    (tmp_path / "open.stl").write_text("\n".join(lines[:-8] + lines[-1:]) + "\n")   # one face dropped
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        with pytest.raises(ConfigError, match=message) as err:
            spec = build_context(_compose(tmp_path, f"shapes.pellet.path={path}"), None).shapes["pellet"]
            spec.build()
    finally:
        os.chdir(cwd)
    assert str(err.value).startswith("shapes.pellet: shape.stl.path = ")


def test_shape_and_wall_config_errors(tmp_path):
    with pytest.raises(ConfigError, match=r"shapes.pellet: shape.stl.path = None is not a file path"):
        build_context(_compose(tmp_path, "shapes.pellet.path=null"), None)
    with pytest.raises(ConfigError, match="give exactly one of sphere_radius"):
        build_context(_compose(tmp_path, "shapes.pellet.sphere_radius=0.001"), None)
    with pytest.raises(ConfigError, match=r"shape.stl.spheres = 0 is not an integer >= 1"):
        build_context(_compose(tmp_path, "shapes.pellet.spheres=0"), None)
    bad = [
        ([{"kind": "stl", "path": str(tmp_path / "no.stl"), "material": "steel"}],
         r"experiment.walls\[0\]: path = .*no.stl'?: no such file"),
        ([{"kind": "stl", "path": str(CUBE), "material": "steel", "motion": {"kind": "wobble"}}],
         r"experiment.walls\[0\].motion.kind = 'wobble' is not one of static, translation"),
        ([{"kind": "stl", "path": str(CUBE), "material": "steel",
           "motion": {"kind": "translation", "velocity": [0, 1]}}],
         r"experiment.walls\[0\].motion.velocity = \[0, 1\] is not a 3-vector"),
        ([{"kind": "stl", "path": str(CUBE), "material": "steel", "colour": "red"}],
         r"experiment.walls\[0\] has unknown keys \['colour'\]"),
        ([{"kind": "cylinder", "material": "steel", "radius": -1.0}],
         r"experiment.walls\[0\]: wall.cylinder_0.radius = -1.0"),
        ([{"kind": "cone", "material": "steel"}], r"experiment.walls\[0\].kind = 'cone' is not one of stl"),
        ([{"kind": "stl", "path": str(CUBE), "material": "steel",
           "motion": {"kind": "translation", "t_start": 2.0, "t_end": 1.0}}], r"t_end = 1.0 must be >= "),
    ]
    for walls, message in bad:
        with pytest.raises(ConfigError, match=message):
            walls_from_config(walls)
    # a wall's material is checked with the run's other inputs, before any build
    for experiment in ("cylinder_lift", "incline_sliding", "inclined_plate"):
        with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
            cfg = compose(config_name="config", overrides=[
                f"experiment={experiment}", "experiment.walls=[{kind: disc, material: unobtainium, radius: 0.1}]"])
        with pytest.raises(ConfigError, match=r"experiment.walls\[0\].material = 'unobtainium': not a material"):
            make(cfg.experiment).check(build_context(cfg, None))


def test_an_isotropically_scaled_stl_clump_scales_its_mesh_mass_properties():
    """The polydispersity effect scales clumps about their origin by f: an STL clump's mesh
    moments must follow (volume f^3, centroid f, second moment f^5), as the mesh scaled by f."""
    from warpdem.effects.library import _scaled
    from warpdem.shapes.mass import mesh_moments

    f = 1.3
    shape = from_stl(TETRA, spheres=20, scale=1e-3)
    big = _scaled(shape, f, "x")
    vol, centroid, second = mesh_moments(load_closed_stl(TETRA, f * 1e-3))
    assert big.geometry["mesh_volume"] == pytest.approx(vol, rel=EXACT)
    np.testing.assert_allclose(big.geometry["mesh_centroid"], centroid, rtol=EXACT)
    np.testing.assert_allclose(big.geometry["mesh_second_moment"], second, rtol=1e-10, atol=EXACT * np.abs(second).max())
    assert shape.geometry["mesh_volume"] == pytest.approx(A * B * C / 6, rel=EXACT)   # the original is untouched
