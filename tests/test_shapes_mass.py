"""Clump mass properties against closed forms and independent float64 references."""

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from warpdem.errors import ConfigError
from warpdem.shapes.mass import mass_properties, to_principal_frame

RHO = 987.91  # stem density [kg/m^3]

# Tolerances (relative), named so a failure says which promise broke.
EXACT_RTOL = 1e-12            # closed-form paths: round-off only
VOXEL_VOLUME_RTOL = 1e-3      # voxel integration at the defaults vs an exact volume
VOXEL_INERTIA_RTOL = 3e-3     # voxel integration at the defaults vs an exact/quadrature inertia
MONTE_CARLO_RTOL = 1e-2       # vs a Monte-Carlo estimate (its own 1-sigma error is ~1e-3)
CAPSULE_RTOL = 1e-2           # rod at spacing r/5 vs the capsule it converges to (ripple ~0.7 %)


def sphere_inertia(m, r):
    return 0.4 * m * r * r


def monte_carlo_union(centers, radius, density, n_points, seed):
    """Independent float64 estimate for equal spheres: inside iff the nearest centre is within r."""
    centers = np.asarray(centers, float)
    lo = centers.min(axis=0) - radius
    hi = centers.max(axis=0) + radius
    rng = np.random.default_rng(seed)
    p = lo + (hi - lo) * rng.random((n_points, 3))
    dist, _ = cKDTree(centers).query(p)
    q = p[dist <= radius]
    box = float(np.prod(hi - lo))
    vol = box * len(q) / n_points
    com = q.mean(axis=0)
    d = q - com
    s = d.T @ d / n_points * box  # ∫ d d^T dV
    inertia = density * (np.trace(s) * np.eye(3) - s)
    return vol, com, inertia


def axisymmetric_reference(z_centers, radii, density, n=400_001):
    """Union of spheres centred on the z axis as a solid of revolution: 1-D quadrature.

    Profile a(z) = max_i sqrt(r_i^2 - (z - z_i)^2). Returns volume, z_com, I_axial, I_transverse
    (about the COM). Independent of the voxel code.
    """
    z_centers = np.asarray(z_centers, float)
    radii = np.asarray(radii, float)
    z = np.linspace((z_centers - radii).min(), (z_centers + radii).max(), n)
    a2 = np.max(np.clip(radii[:, None] ** 2 - (z[None, :] - z_centers[:, None]) ** 2, 0, None), axis=0)
    area = math.pi * a2
    vol = np.trapezoid(area, z)
    zc = np.trapezoid(area * z, z) / vol
    i_axial = density * np.trapezoid(0.5 * math.pi * a2**2, z)
    i_trans = density * np.trapezoid(0.25 * math.pi * a2**2 + area * (z - zc) ** 2, z)
    return vol, zc, i_axial, i_trans


def test_single_sphere_is_exact():
    r = 3.5e-3
    mp = mass_properties([[1e-3, -2e-3, 5e-3]], [r], RHO)
    m = RHO * 4.0 / 3.0 * math.pi * r**3
    assert mp.method == "analytic-sphere"
    assert mp.mass == pytest.approx(m, rel=EXACT_RTOL)
    assert mp.volume == pytest.approx(m / RHO, rel=EXACT_RTOL)
    np.testing.assert_allclose(mp.com, [1e-3, -2e-3, 5e-3], rtol=EXACT_RTOL)
    np.testing.assert_allclose(mp.inertia_tensor, sphere_inertia(m, r) * np.eye(3), rtol=EXACT_RTOL,
                               atol=EXACT_RTOL * sphere_inertia(m, r))
    np.testing.assert_allclose(mp.principal_axes, np.eye(3))


def test_contained_sphere_adds_nothing():
    big = mass_properties([[0, 0, 0]], [5e-3], RHO)
    with_inner = mass_properties([[0, 0, 0], [1e-3, 1e-3, 0]], [5e-3, 2e-3], RHO)
    assert with_inner.method == "analytic-sphere"
    assert with_inner.n_spheres == 2
    assert with_inner.mass == pytest.approx(big.mass, rel=EXACT_RTOL)


def test_two_disjoint_spheres_parallel_axis():
    c = np.array([[0.0, 0.0, 0.0], [0.02, 0.01, -0.005]])
    r = np.array([0.004, 0.006])
    mp = mass_properties(c, r, RHO)
    assert mp.method == "analytic-disjoint"
    m = RHO * 4.0 / 3.0 * math.pi * r**3
    com = (m[:, None] * c).sum(0) / m.sum()
    expect = np.zeros((3, 3))
    for mi, ri, ci in zip(m, r, c):
        d = ci - com
        expect += sphere_inertia(mi, ri) * np.eye(3) + mi * (d @ d * np.eye(3) - np.outer(d, d))
    assert mp.mass == pytest.approx(m.sum(), rel=EXACT_RTOL)
    np.testing.assert_allclose(mp.com, com, rtol=EXACT_RTOL)
    np.testing.assert_allclose(mp.inertia_tensor, expect, rtol=1e-10, atol=1e-10 * np.abs(expect).max())


def test_touching_spheres_use_exact_path():
    mp = mass_properties([[0, 0, 0], [0.01, 0, 0]], [0.005, 0.005], RHO)
    assert mp.method == "analytic-disjoint"


def lens_volume(r1, r2, d):
    return math.pi * (r1 + r2 - d) ** 2 * (d * d + 2 * d * (r1 + r2) - 3 * (r1 - r2) ** 2) / (12 * d)


def test_two_overlapping_spheres_volume_lens_formula():
    r1, r2, d = 0.005, 0.004, 0.006
    mp = mass_properties([[0, 0, 0], [d, 0, 0]], [r1, r2], RHO)
    assert mp.method == "voxel"
    v = 4.0 / 3.0 * math.pi * (r1**3 + r2**3) - lens_volume(r1, r2, d)
    assert mp.volume == pytest.approx(v, rel=VOXEL_VOLUME_RTOL)
    assert mp.mass == pytest.approx(RHO * v, rel=VOXEL_VOLUME_RTOL)


def test_two_overlapping_equal_spheres_inertia_vs_monte_carlo():
    r, d = 0.004, 0.005
    centers = np.array([[0.0, 0.0, 0.0], [d, 0.0, 0.0]])
    mp = mass_properties(centers, [r, r], RHO)
    vol, com, inertia = monte_carlo_union(centers, r, RHO, 2_000_000, seed=1)
    assert mp.volume == pytest.approx(vol, rel=MONTE_CARLO_RTOL)
    np.testing.assert_allclose(mp.com, com, atol=MONTE_CARLO_RTOL * r)
    np.testing.assert_allclose(np.diag(mp.inertia_tensor), np.diag(inertia), rtol=MONTE_CARLO_RTOL)
    # the exact solid-of-revolution reference is tighter still
    v_ax, _, i_ax, i_tr = axisymmetric_reference([0.0, d], [r, r], RHO)
    np.testing.assert_allclose(mp.principal_moments, [i_ax, i_tr, i_tr], rtol=VOXEL_INERTIA_RTOL)


def test_dense_rod_vs_axisymmetric_quadrature():
    # a long-stem-like rod along z with unequal radii (tapering), 9 spheres, 60 % overlap
    z = np.linspace(-11.5e-3, 11.5e-3, 9)
    radii = np.linspace(3.5e-3, 2.8e-3, 9)
    centers = np.column_stack([np.zeros(9), np.zeros(9), z])
    mp = mass_properties(centers, radii, RHO)
    vol, zc, i_ax, i_tr = axisymmetric_reference(z, radii, RHO)
    assert mp.volume == pytest.approx(vol, rel=VOXEL_VOLUME_RTOL)
    assert mp.com[2] == pytest.approx(zc, abs=VOXEL_VOLUME_RTOL * 23e-3)
    np.testing.assert_allclose(mp.principal_moments, [i_ax, i_tr, i_tr], rtol=VOXEL_INERTIA_RTOL)
    np.testing.assert_allclose(np.abs(mp.principal_axes[:, 0]), [0, 0, 1], atol=1e-9)


def capsule(length_total, radius, density):
    """Cylinder of height H = L - 2r with hemispherical caps: mass, I_axial, I_transverse."""
    h = length_total - 2 * radius
    m_cyl = density * math.pi * radius**2 * h
    m_hemi = density * 2.0 / 3.0 * math.pi * radius**3
    i_ax = 0.5 * m_cyl * radius**2 + 2 * 0.4 * m_hemi * radius**2
    i_tr = m_cyl * (h * h / 12 + radius**2 / 4) + 2 * m_hemi * (0.4 * radius**2 + h * h / 4 + 3 * h * radius / 8)
    return m_cyl + 2 * m_hemi, i_ax, i_tr


def test_thin_rod_converges_to_capsule():
    # The union of spheres along a segment is a capsule with ripples of depth ~ s^2 / (8 r)
    # between centres (spacing s): the deficit must shrink like s^2 towards the capsule.
    length, r = 20e-3, 1.5e-3
    m_cap, i_ax, i_tr = capsule(length, r, RHO)
    errors = []
    for spacing in (2 * r, r, r / 2, r / 5):
        n = int(round((length - 2 * r) / spacing)) + 1
        x = np.linspace(-(length / 2 - r), length / 2 - r, n)
        centers = np.column_stack([x, np.zeros(n), np.zeros(n)])
        mp = mass_properties(centers, np.full(n, r), RHO)
        err = max(abs(mp.mass / m_cap - 1), *np.abs(mp.principal_moments / [i_ax, i_tr, i_tr] - 1))
        errors.append(err)
    assert errors[0] > errors[1] > errors[2] > errors[3]
    assert errors[2] / errors[3] > 4.0  # s^2 convergence between s = r/2 and r/5 (ideal 6.25)
    assert errors[-1] < CAPSULE_RTOL


def test_flat_raft_vs_monte_carlo():
    r = 0.75e-3
    xs = np.arange(-4, 5) * 1.2e-3
    ys = np.arange(-2, 3) * 1.2e-3
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    keep = (gx / 5.5e-3) ** 2 + (gy / 3e-3) ** 2 <= 1.0
    centers = np.column_stack([gx[keep], gy[keep], np.zeros(keep.sum())])
    # rotate the raft off the axes so products of inertia are exercised
    th = 0.4
    rot = np.array([[math.cos(th), -math.sin(th), 0], [math.sin(th), math.cos(th), 0], [0, 0, 1]])
    centers = centers @ rot.T
    mp = mass_properties(centers, np.full(len(centers), r), 785.36)
    vol, com, inertia = monte_carlo_union(centers, r, 785.36, 1_000_000, seed=2)
    assert mp.volume == pytest.approx(vol, rel=MONTE_CARLO_RTOL)
    np.testing.assert_allclose(mp.com, com, atol=MONTE_CARLO_RTOL * r)
    np.testing.assert_allclose(mp.inertia_tensor, inertia, rtol=0,
                               atol=MONTE_CARLO_RTOL * np.abs(inertia).max())
    # thin plate: the largest moment is about the normal, and Izz ≈ Ixx + Iyy for a flat body
    np.testing.assert_allclose(np.abs(mp.principal_axes[:, 2]), [0, 0, 1], atol=1e-6)


@pytest.mark.parametrize("case", ["sphere", "lens"])
def test_voxel_error_converges_with_resolution(case):
    if case == "sphere":
        centers, radii = [[0.0, 0.0, 0.0]], [5e-3]
        vol = 4.0 / 3.0 * math.pi * 5e-3**3
        i_ref = sphere_inertia(RHO * vol, 5e-3)
        i_ref = np.array([i_ref] * 3)
    else:
        centers, radii = [[0.0, 0.0, 0.0], [0.0, 0.0, 6e-3]], [5e-3, 4e-3]
        vol = 4.0 / 3.0 * math.pi * (5e-3**3 + 4e-3**3) - lens_volume(5e-3, 4e-3, 6e-3)
        _, _, i_ax, i_tr = axisymmetric_reference([0.0, 6e-3], radii, RHO)
        i_ref = np.array([i_ax, i_tr, i_tr])
    errors = []
    for v in (4, 8, 16):
        mp = mass_properties(centers, radii, RHO, method="voxel", voxels_per_min_radius=v)
        errors.append(max(abs(mp.volume / vol - 1), *np.abs(mp.principal_moments / i_ref - 1)))
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < errors[0] / 4  # at least first order; the bias term is second order
    mp = mass_properties(centers, radii, RHO, method="voxel")
    assert abs(mp.volume / vol - 1) < VOXEL_VOLUME_RTOL
    np.testing.assert_allclose(mp.principal_moments, i_ref, rtol=VOXEL_INERTIA_RTOL)


def test_chunking_does_not_change_the_result():
    centers = np.array([[0, 0, 0], [3e-3, 1e-3, 0], [6e-3, 0, 1e-3]], float)
    radii = np.array([2.5e-3, 2e-3, 2.5e-3])
    a = mass_properties(centers, radii, RHO)
    b = mass_properties(centers, radii, RHO, max_chunk_voxels=2000)
    assert b.mass == pytest.approx(a.mass, rel=1e-12)
    np.testing.assert_allclose(b.inertia_tensor, a.inertia_tensor, rtol=0, atol=1e-12 * np.abs(a.inertia_tensor).max())


def test_principal_frame_is_right_handed_and_diagonalises():
    rng = np.random.default_rng(7)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    body = np.array([[-6e-3, 0, 0], [-2e-3, 0, 0], [2e-3, 0, 0], [6e-3, 0, 0], [0, 2.5e-3, 0]])
    radii = np.array([2.5e-3, 2.5e-3, 2.5e-3, 2.5e-3, 2e-3])
    centers = body @ q.T + np.array([0.01, -0.02, 0.03])
    mp = mass_properties(centers, radii, RHO)
    axes = mp.principal_axes
    assert np.linalg.det(axes) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(axes.T @ axes, np.eye(3), atol=1e-12)
    assert np.all(np.diff(mp.principal_moments) >= 0)
    recon = axes @ np.diag(mp.principal_moments) @ axes.T
    np.testing.assert_allclose(recon, mp.inertia_tensor, atol=1e-12 * mp.principal_moments.max())
    # the smallest-moment axis is the long axis of the rod
    assert abs(axes[:, 0] @ q[:, 0]) == pytest.approx(1.0, abs=1e-3)
    local = to_principal_frame(centers, mp)
    again = mass_properties(local, radii, RHO)
    np.testing.assert_allclose(again.com, 0.0, atol=VOXEL_VOLUME_RTOL * 6e-3)  # new grid, new discretisation
    off = again.inertia_tensor - np.diag(np.diag(again.inertia_tensor))
    assert np.abs(off).max() < 1e-3 * mp.principal_moments.max()
    np.testing.assert_allclose(np.diag(again.inertia_tensor), mp.principal_moments,
                               rtol=VOXEL_INERTIA_RTOL)


@pytest.mark.parametrize("kwargs, field", [
    (dict(centers=[[0, 0]], radii=[1e-3], density=1000), "centers"),
    (dict(centers=[[0, 0, 0]], radii=[1e-3, 2e-3], density=1000), "radii"),
    (dict(centers=[[0, 0, 0]], radii=[-1e-3], density=1000), "radii[0]"),
    (dict(centers=[[0, 0, np.nan]], radii=[1e-3], density=1000), "centers"),
    (dict(centers=[[0, 0, 0]], radii=[1e-3], density=0.0), "density"),
    (dict(centers=[[0, 0, 0]], radii=[1e-3], density=1000, voxels_per_min_radius=1), "voxels_per_min_radius"),
    (dict(centers=[[0, 0, 0]], radii=[1e-3], density=1000, method="mc"), "method"),
])
def test_bad_input_names_the_field(kwargs, field):
    with pytest.raises(ConfigError, match=field.replace("[", r"\[").replace("]", r"\]")):
        mass_properties(**kwargs)


def test_too_large_grid_is_refused():
    # a huge sphere overlapping a tiny one forces a fine grid over a big box
    with pytest.raises(ConfigError, match="voxels_per_min_radius"):
        mass_properties([[0, 0, 0], [0.5, 0, 0]], [0.5, 1e-4], RHO, voxels_per_min_radius=12)
