"""Tests of surfrec_edu.datasets: analytic shapes, perturbations, real data and its download."""

import functools
import importlib
import http.server
import io as stdio
import shutil
import socket
import tarfile
import threading
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree
from scipy.special import ellipe

from surfrec_edu import datasets as ds
from surfrec_edu.datasets import fetching, stanford

from datafiles import DATA, data_file


# ---------------------------------------------------------------------------
# curves

CURVES = {
    "circle": ds.circle(1.5, center=(0.2, -0.1)),
    "ellipse": ds.ellipse(2.0, 1.0),
    "tall-ellipse": ds.ellipse(0.5, 1.2, center=(1.0, 1.0)),
    "fourier": ds.fourier_curve(seed=4),
    "wild-fourier": ds.fourier_curve(seed=11, n_terms=7, amplitude=0.6, decay=0.5),
}


@pytest.fixture(params=list(CURVES), ids=list(CURVES))
def curve(request):
    return CURVES[request.param]


def test_curve_frame_is_unit_orthogonal_and_outward(curve):
    t = np.linspace(0, 2 * np.pi, 997, endpoint=False)
    tangent, normal = curve.tangent(t), curve.normal(t)
    np.testing.assert_allclose(np.linalg.norm(tangent, axis=1), 1, atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(normal, axis=1), 1, atol=1e-14)
    np.testing.assert_allclose(np.einsum("ij,ij->i", tangent, normal), 0, atol=1e-14)
    p, h = curve.point(t), 1e-4
    assert curve.inside(p - h * normal).all() and not curve.inside(p + h * normal).any()
    # the tangent is the derivative of the point
    step = 1e-6
    finite = (curve.point(t + step) - curve.point(t - step)) / (2 * step)
    np.testing.assert_allclose(finite, curve.derivative(t), atol=1e-7)


def test_curve_curvature_is_the_turning_rate(curve):
    """kappa = d(angle of tangent) / ds, by finite differences."""
    t = np.linspace(0, 2 * np.pi, 501, endpoint=False)
    step = 1e-5
    angle = lambda u: np.unwrap(np.arctan2(*curve.tangent(u).T[::-1]))  # noqa: E731
    turning = (angle(t + step) - angle(t - step)) / (2 * step) / curve.speed(t)
    np.testing.assert_allclose(curve.curvature(t), turning, rtol=1e-5, atol=1e-6)
    # a simple closed counterclockwise curve turns once: total curvature 2 pi
    s = np.linspace(0, 2 * np.pi, 4001)[:-1]
    total = np.sum(curve.curvature(s) * curve.speed(s)) * (2 * np.pi / len(s))
    assert abs(total - 2 * np.pi) < 1e-9


def test_curve_samples_are_even_in_arclength(curve):
    points, normals, t = curve.sample(300)
    assert points.shape == normals.shape == (300, 2) and t.shape == (300,)
    s = curve.arclength(t)
    gaps = np.diff(np.append(s, curve.length))
    np.testing.assert_allclose(gaps, curve.length / 300, rtol=1e-9)
    np.testing.assert_allclose(points, curve.point(t))
    np.testing.assert_allclose(normals, curve.normal(t))
    assert np.all(np.diff(t) > 0) and 0 <= t[0] and t[-1] < 2 * np.pi
    # arc length and its inverse
    np.testing.assert_allclose(curve.parameter_at(s), t, atol=1e-12)


def test_curve_sampling_options(curve):
    _, _, t = curve.sample(40, uniform_in="parameter")
    np.testing.assert_allclose(t, 2 * np.pi * np.arange(40) / 40)
    a, b = curve.sample(50, random=True, seed=5), curve.sample(50, random=True, seed=5)
    np.testing.assert_array_equal(a.points, b.points)
    assert np.all(np.diff(a.t) > 0)
    assert not np.allclose(a.points, curve.sample(50, random=True, seed=6).points)
    with pytest.raises(ValueError, match="at least 3"):
        curve.sample(2)
    with pytest.raises(ValueError, match="uniform_in"):
        curve.sample(10, uniform_in="area")


def test_circle_and_ellipse_exact_quantities():
    c = ds.circle(1.5, center=(0.2, -0.1))
    assert abs(c.length - 3 * np.pi) < 1e-12
    np.testing.assert_allclose(c.curvature(np.linspace(0, 6, 7)), 1 / 1.5)
    np.testing.assert_array_equal(c.medial_axis(), [[0.2, -0.1], [0.2, -0.1]])
    np.testing.assert_allclose(c.local_feature_size(np.linspace(0, 6, 7)), 1.5)

    a, b = 2.0, 1.0
    e = ds.ellipse(a, b)
    assert abs(e.length - 4 * a * ellipe(1 - b**2 / a**2)) < 1e-12
    assert abs(e.curvature(0.0) - a / b**2) < 1e-12 and abs(e.curvature(np.pi / 2) - b / a**2) < 1e-12
    # the medial axis ends at the centres of curvature of the ends of the major axis
    ends = e.point(np.array([np.pi, 0.0])) - e.normal(np.array([np.pi, 0.0])) / e.curvature(0.0)
    np.testing.assert_allclose(e.medial_axis(), ends, atol=1e-15)
    np.testing.assert_allclose(e.medial_axis(), [[-(a * a - b * b) / a, 0], [(a * a - b * b) / a, 0]])
    # the local feature size is smallest at the ends of the major axis: the radius of curvature there
    t = np.linspace(0, 2 * np.pi, 2001)
    lfs = e.local_feature_size(t)
    assert abs(lfs.min() - b**2 / a) < 1e-12 and abs(lfs[0] - b**2 / a) < 1e-12
    # every medial ball (centre on the axis, radius = lfs) is empty: no curve point inside
    centres = e.point(t) - lfs[:, None] * e.normal(t)
    distances = np.linalg.norm(e.point(t)[None] - centres[:, None], axis=2)
    assert np.all(distances >= lfs[:, None] - 1e-9)
    tall = ds.ellipse(0.5, 1.2)
    np.testing.assert_allclose(tall.medial_axis()[:, 0], 0.0)
    np.testing.assert_allclose(tall.medial_axis()[1, 1], (1.2**2 - 0.5**2) / 1.2)


def test_fourier_curve_is_star_shaped_and_seeded():
    curve = ds.fourier_curve(seed=8, amplitude=0.4)
    t = np.linspace(0, 2 * np.pi, 5000)
    r = curve.radius(t)
    assert r.min() >= 0.6 - 1e-12 and r.max() <= 1.4 + 1e-12
    assert np.all(np.diff(np.unwrap(np.arctan2(*curve.point(t).T[::-1]))) > 0)  # a polar graph
    same = ds.fourier_curve(seed=8, amplitude=0.4)
    assert same.cos_coefficients == curve.cos_coefficients
    assert ds.fourier_curve(seed=9).cos_coefficients != curve.cos_coefficients
    for bad in (0.0, 1.0, 1.5):
        with pytest.raises(ValueError, match="amplitude"):
            ds.fourier_curve(amplitude=bad)
    with pytest.raises(ValueError, match="sum to less than 1"):
        ds.FourierCurve((2, 3), (0.6, 0.3), (0.2, 0.0))


def test_bad_curve_parameters():
    with pytest.raises(ValueError, match="radius must be a positive"):
        ds.circle(-1.0)
    with pytest.raises(ValueError, match="b must be a positive"):
        ds.ellipse(1.0, 0.0)
    with pytest.raises(ValueError, match="center must be 2"):
        ds.ellipse(2.0, 1.0, center=(0, 0, 0))
    with pytest.raises(ValueError, match="finite"):
        ds.circle().point(np.nan)


# ---------------------------------------------------------------------------
# surfaces

SURFACES = {
    "sphere": ds.sphere(0.7, center=(1.0, 2.0, 3.0)),
    "ellipsoid": ds.ellipsoid(1.5, 1.0, 0.6),
    "torus": ds.torus(1.0, 0.4, center=(0.0, 0.5, 0.0)),
    "double-torus": ds.double_torus(),
}


@pytest.fixture(params=list(SURFACES), ids=list(SURFACES))
def surface(request):
    return SURFACES[request.param]


def test_surface_samples_lie_on_it_with_exact_normals(surface):
    points, normals = surface.sample(1500, seed=2)
    assert points.shape == normals.shape == (1500, 3)
    assert np.all(surface.distance_estimate(points) < 1e-8 * surface.scale)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1, atol=1e-14)
    gradient = surface.gradient(points)
    np.testing.assert_allclose(np.cross(normals, gradient), 0, atol=1e-12 * np.abs(gradient).max())
    assert np.all(np.einsum("ij,ij->i", normals, gradient) > 0)
    h = 1e-4 * surface.scale  # outward: positive outside, negative inside
    assert np.all(surface.implicit(points + h * normals) > 0)
    assert np.all(surface.implicit(points - h * normals) < 0)
    low, high = surface.bounds
    assert np.all(points >= low - 1e-12) and np.all(points <= high + 1e-12)


def test_surface_samples_are_evenly_spread(surface):
    points, _ = surface.sample(2000, seed=3)
    distance, _ = cKDTree(points).query(points, k=2)
    nearest = distance[:, 1]
    assert nearest.max() / nearest.min() < 2.5
    # random sampling is far from even: the reason for farthest-point sampling
    random, _ = surface.sample(2000, seed=3, even=False)
    distance, _ = cKDTree(random).query(random, k=2)
    assert distance[:, 1].max() / distance[:, 1].min() > 10


def test_surface_sampling_is_seeded(surface):
    a, b = surface.sample(200, seed=4), surface.sample(200, seed=4)
    np.testing.assert_array_equal(a.points, b.points)
    assert not np.allclose(a.points, surface.sample(200, seed=5).points)
    with pytest.raises(ValueError, match="at least 4"):
        surface.sample(3)


def marching_cubes_mesh(surface, spacing):
    from skimage.measure import marching_cubes

    low, high = surface.bounds
    axes = [np.arange(lo - 3 * spacing, hi + 4 * spacing, spacing) for lo, hi in zip(low, high)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    vertices, faces, _, _ = marching_cubes(surface.implicit(grid), 0.0, spacing=(spacing,) * 3)
    return vertices + [a[0] for a in axes], faces


@pytest.mark.parametrize("name,spacing", [("sphere", 0.07), ("ellipsoid", 0.08), ("torus", 0.05),
                                          ("double-torus", 0.02)])
def test_genus_from_the_euler_characteristic(name, spacing):
    surface = SURFACES[name]
    vertices, faces = marching_cubes_mesh(surface, spacing)
    edges = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    unique_edges, per_edge = np.unique(edges, axis=0, return_counts=True)
    assert np.all(per_edge == 2)  # a closed surface: chi is meaningful
    chi = len(np.unique(faces)) - len(unique_edges) + len(faces)
    assert chi == 2 - 2 * surface.genus
    # the mesh lies on the surface, and so its area is close to the exact one
    assert np.all(surface.distance_estimate(vertices) < 0.5 * spacing)
    if surface.exact_area is not None:
        a, b, c = (vertices[faces[:, i]] for i in range(3))
        area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum()
        assert abs(area / surface.exact_area - 1) < 0.02


def test_double_torus_genus_is_two():
    assert ds.double_torus().genus == 2 and ds.torus().genus == 1 and ds.sphere().genus == 0
    for bad in (0.0, 0.25, 0.3):
        with pytest.raises(ValueError, match="thickness"):
            ds.double_torus(thickness=bad)


def parametric_area(point, u_range, v_range, n=400):
    """Area of a parametrised surface by Gauss-Legendre quadrature of |p_u x p_v|."""
    x, w = np.polynomial.legendre.leggauss(n)
    (u0, u1), (v0, v1) = u_range, v_range
    u = (u0 + u1) / 2 + (u1 - u0) / 2 * x
    v = (v0 + v1) / 2 + (v1 - v0) / 2 * x
    U, V = np.meshgrid(u, v, indexing="ij")
    h = 1e-6
    pu = (point(U + h, V) - point(U - h, V)) / (2 * h)
    pv = (point(U, V + h) - point(U, V - h)) / (2 * h)
    element = np.linalg.norm(np.cross(pu, pv), axis=-1)
    return (u1 - u0) / 2 * (v1 - v0) / 2 * (w @ element @ w)


@pytest.mark.parametrize("axes", [(1.5, 1.0, 0.6), (1.0, 1.0, 0.5), (2.0, 0.7, 0.7), (1.0, 1.0, 1.0)])
def test_ellipsoid_area_is_exact(axes):
    a, b, c = axes

    def point(theta, phi):
        return np.stack([a * np.sin(theta) * np.cos(phi), b * np.sin(theta) * np.sin(phi),
                         c * np.cos(theta)], -1)

    numeric = parametric_area(point, (0, np.pi), (0, 2 * np.pi))
    assert abs(ds.ellipsoid(*axes).exact_area / numeric - 1) < 1e-8


def test_torus_and_sphere_areas():
    t = ds.torus(1.0, 0.3)
    numeric = parametric_area(t.point, (0, 2 * np.pi), (0, 2 * np.pi), n=100)
    assert abs(t.exact_area / numeric - 1) < 1e-9
    assert ds.sphere(2.0).exact_area == pytest.approx(16 * np.pi)
    assert ds.double_torus().exact_area is None


def test_random_samples_are_uniform_per_area():
    # Archimedes: on a sphere, z is uniform
    points, _ = ds.sphere().sample(40000, seed=0, even=False)
    counts, _ = np.histogram(points[:, 2], bins=8, range=(-1, 1))
    assert np.all(np.abs(counts / 5000 - 1) < 0.06)
    # on a torus the outer half (cos v > 0) holds (pi R + 2 r) / (2 pi R) of the area
    R, r = 1.0, 0.4
    points, _ = ds.torus(R, r).sample(40000, seed=0, even=False)
    outer = np.hypot(points[:, 0], points[:, 1]) > R
    assert abs(outer.mean() - (np.pi * R + 2 * r) / (2 * np.pi * R)) < 0.01
    # an ellipsoid's area element is largest where the normal is along its shortest axis
    e = ds.ellipsoid(1.5, 1.0, 0.6)
    points, normals = e.sample(40000, seed=1, even=False)
    assert abs((points[:, 0] > 0).mean() - 0.5) < 0.01  # symmetric
    sphere_like = e.axes * ds.sphere().sample(40000, seed=1, even=False).points  # not uniform per area
    assert np.mean(np.abs(normals[:, 2]) > 0.9) > np.mean(np.abs(e.normal(sphere_like)[:, 2]) > 0.9)


def test_projection_and_implicit_signs():
    d = ds.double_torus()
    rng = np.random.default_rng(0)
    points, _ = d.sample(300, seed=0)
    moved = points + 0.002 * rng.normal(size=points.shape)
    projected, converged = d.project(moved)
    assert converged.all()
    assert np.all(d.distance_estimate(projected) < 1e-12 * d.scale)
    assert np.linalg.norm(projected - moved, axis=1).max() < 0.02
    assert d.implicit([0.0, 0.0, 0.0]) < 0  # the bridge between the holes is solid
    assert d.implicit([0.7, 0.0, 0.0]) > 0  # a hole
    assert ds.sphere().implicit([[0, 0, 0], [2, 0, 0]]).tolist() == [-1.0, 1.0]
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 3\)"):
        d.implicit([[0.0, 0.0]])
    with pytest.raises(ValueError, match="NaN"):
        d.implicit([[0.0, np.nan, 0.0]])


def test_bad_surface_parameters():
    with pytest.raises(ValueError, match="must be smaller"):
        ds.torus(1.0, 1.0)
    with pytest.raises(ValueError, match="c must be a positive"):
        ds.ellipsoid(1.0, 1.0, -1.0)


def test_farthest_point_subset():
    points = np.random.default_rng(1).random((3000, 2))
    index = ds.farthest_point_subset(points, 100, seed=0)
    assert len(np.unique(index)) == 100
    chosen = points[index]
    separation = cKDTree(chosen).query(chosen, k=2)[0][:, 1].min()
    covering = cKDTree(chosen).query(points)[0].max()
    assert covering <= separation + 1e-12  # farthest-point sampling: covered within the spacing
    with pytest.raises(ValueError, match="between 1 and"):
        ds.farthest_point_subset(points, 3001)


# ---------------------------------------------------------------------------
# perturbations


def test_add_noise():
    points, normals = ds.sphere().sample(2000, seed=0)
    noisy = ds.add_noise(points, 0.01, seed=1)
    assert abs((noisy - points).std() - 0.01) < 0.001
    np.testing.assert_array_equal(noisy, ds.add_noise(points, 0.01, seed=1))
    assert not np.allclose(noisy, ds.add_noise(points, 0.01, seed=2))
    along = ds.add_noise(points, 0.01, seed=1, normals=3 * normals)
    np.testing.assert_allclose(np.cross(along - points, normals), 0, atol=1e-15)
    assert abs(np.std(np.linalg.norm(along, axis=1) - 1) - 0.01) < 0.001
    with pytest.raises(ValueError, match=r"sigma must lie in \[0, inf\]"):
        ds.add_noise(points, -1.0)
    with pytest.raises(ValueError, match="one row per point"):
        ds.add_noise(points, 0.1, normals=normals[:5])


def test_add_outliers():
    points = np.random.default_rng(0).random((400, 3))
    out = ds.add_outliers(points, 0.1, seed=3, box_scale=2.0)
    assert out.shape == (440, 3)
    np.testing.assert_array_equal(out[:400], points)
    low, high = points.min(0), points.max(0)
    middle, half = (low + high) / 2, (high - low)
    assert np.all(np.abs(out[400:] - middle) <= half)
    assert np.any(np.abs(out[400:] - middle) > (high - low) / 2)  # some outside the original box
    np.testing.assert_array_equal(out, ds.add_outliers(points, 0.1, seed=3, box_scale=2.0))
    with pytest.raises(ValueError, match="fraction"):
        ds.add_outliers(points, -0.1)


def test_nonuniform_subsample():
    points = np.column_stack([np.linspace(0, 1, 100000), np.zeros(100000)])
    kept, index = ds.nonuniform_subsample(points, axis=0, density_ratio=10, seed=0, return_index=True)
    np.testing.assert_array_equal(kept, points[index])
    assert np.all(np.diff(index) > 0)
    # kept with probability 10^-x: the expected count of each tenth is 10^4 times its mean
    counts, edges = np.histogram(kept[:, 0], bins=10, range=(0, 1))
    a, b = edges[:-1], edges[1:]
    expected = 10000 * (10.0**-a - 10.0**-b) / ((b - a) * np.log(10))
    assert np.all(np.abs(counts / expected - 1) < 0.1)
    with pytest.raises(ValueError, match="axis"):
        ds.nonuniform_subsample(points, axis=2)
    with pytest.raises(ValueError, match="density_ratio"):
        ds.nonuniform_subsample(points, density_ratio=0.5)


def test_remove_duplicates_exact():
    points = np.array([[0, 0, 0], [1, 0, 0], [0, 0, 0], [2, 0, 0], [1, 0, 0], [0, 0, 0]], dtype=float)
    with pytest.warns(UserWarning, match="merged 3 duplicate point"):
        unique, index, inverse = ds.remove_duplicates(points, return_index=True, return_inverse=True)
    np.testing.assert_array_equal(unique, [[0, 0, 0], [1, 0, 0], [2, 0, 0]])  # input order
    np.testing.assert_array_equal(index, [0, 1, 3])
    np.testing.assert_array_equal(unique[inverse], points)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        np.testing.assert_array_equal(ds.remove_duplicates(unique), unique)  # no warning


def test_remove_duplicates_within_tolerance():
    rng = np.random.default_rng(0)
    base = rng.random((50, 2)) * 100
    jittered = base + rng.uniform(-1e-9, 1e-9, base.shape)
    points = np.concatenate([base, jittered, [[500.0, 500.0], [500.0, 500.0 + 4e-9]]])
    with pytest.warns(UserWarning, match="merged 51 duplicate point.* closer than"):
        unique, inverse = ds.remove_duplicates(points, tol=1e-8, return_inverse=True)
    assert len(unique) == 51
    assert np.abs(unique[inverse] - points).max() < 1e-8
    with pytest.raises(ValueError, match="tol"):
        ds.remove_duplicates(points, tol=-1)


def test_remove_duplicates_makes_input_acceptable():
    from surfrec_edu._validation import check_unique

    points = np.repeat(np.random.default_rng(2).random((10, 3)), 2, axis=0)
    with pytest.raises(ValueError, match="remove_duplicates"):
        check_unique(points)
    with pytest.warns(UserWarning):
        check_unique(ds.remove_duplicates(points))


# ---------------------------------------------------------------------------
# real data


SCAN_SIZES = {"bun000": 40256, "bun045": 40097, "bun090": 30379, "bun180": 40251, "bun270": 31701,
              "top2": 38298, "top3": 36023, "bun315": 35336, "chin": 37738, "ear_back": 32193}


@pytest.fixture(scope="module")
def bunny():
    data_file("stanford_bunny/reconstruction/bun_zipper.ply")
    return ds.load_bunny()


@pytest.fixture(scope="module")
def scans():
    data_file("stanford_bunny/data/bun.conf")
    return ds.load_bunny_scans(), ds.load_bunny_scans(aligned=False)


def test_load_bunny(bunny):
    points, (vertices, faces) = bunny
    assert points.shape == (35947, 3) and points.dtype == np.float64
    assert faces.shape == (69451, 3) and faces.dtype == np.int64
    np.testing.assert_array_equal(points, vertices)
    assert bunny.vertices is vertices and bunny.faces is faces
    again = ds.load_bunny()
    again.points[:] = 0  # a fresh copy each call: the cache stays intact
    np.testing.assert_array_equal(ds.load_bunny().points, vertices)


def test_bunny_scans_in_conf_order(scans):
    aligned, raw = scans
    assert [s.name for s in aligned] == list(SCAN_SIZES) == [s.name for s in raw]
    for scan in aligned:
        assert scan.shape == (400, 512) and int(scan.valid.sum()) == SCAN_SIZES[scan.name]
        np.testing.assert_array_equal(scan.pose, np.eye(4))
    assert sum(int(s.valid.sum()) for s in aligned) == 362272


def test_aligned_scans_lie_on_the_zippered_bunny(bunny, scans):
    """Median distance to bun_zipper.ply below 0.7 mm for every scan: the quaternion convention is right."""
    tree = cKDTree(bunny.points)
    aligned, raw = scans
    for scan, unaligned in zip(aligned, raw):
        assert np.median(tree.query(scan.valid_points())[0]) < 0.0007, scan.name
        # the same points, moved by the pose
        np.testing.assert_allclose(unaligned.world_points(), scan.valid_points(), atol=1e-12)
    # a scan taken 45 degrees round the turntable is far off before alignment
    bun045 = raw[[s.name for s in raw].index("bun045")]
    assert np.median(tree.query(bun045.valid_points())[0]) > 0.01


def test_aligned_view_directions_look_at_the_surface(bunny, scans):
    """Lines of sight travel against the zippered mesh's outward normals where a scan sees it."""
    points, (vertices, faces) = bunny
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    face_normals = np.cross(b - a, c - a)
    vertex_normals = np.zeros_like(vertices)
    for i in range(3):
        np.add.at(vertex_normals, faces[:, i], face_normals)
    used = np.linalg.norm(vertex_normals, axis=1) > 0
    tree = cKDTree(vertices[used])
    normals = vertex_normals[used] / np.linalg.norm(vertex_normals[used], axis=1, keepdims=True)
    for scan in scans[0]:
        np.testing.assert_allclose(np.linalg.norm(scan.view_direction), 1.0)
        _, nearest = tree.query(scan.valid_points())
        assert np.median(normals[nearest] @ scan.view_direction) < -0.5, scan.name


def test_unaligned_scans_carry_the_conf_poses(scans):
    from surfrec_edu.scans.range_images import read_stanford_conf

    poses = read_stanford_conf(data_file("stanford_bunny/data/bun.conf"))
    for aligned, raw in zip(*scans):
        np.testing.assert_array_equal(raw.pose, poses[raw.name])
        np.testing.assert_array_equal(raw.view_direction, [0, 0, -1])
        np.testing.assert_allclose(aligned.view_direction, poses[raw.name][:3, :3] @ [0, 0, -1])


def test_scans_are_parsed_once(scans):
    before = stanford._cached_scan.cache_info()
    again = ds.load_bunny_scans()
    after = stanford._cached_scan.cache_info()
    assert after.misses == before.misses and after.hits == before.hits + 10
    again[0].points[:] = 0
    assert np.isfinite(ds.load_bunny_scans()[0].points).any()


@pytest.mark.parametrize("name,shape", [("fandisk", (6475, 12946)), ("rocker-arm", (10044, 20088)),
                                        ("armadillo", (25002, 50000)), ("stanford-bunny", (35947, 69451))])
def test_load_model(name, shape):
    data_file(ds.MODELS[name])
    vertices, faces = ds.load_model(name)
    assert (len(vertices), len(faces)) == shape
    assert faces.max() < len(vertices)


def test_load_powercrust_sample():
    data_file("powercrust_samples/knot.pts")
    assert ds.load_powercrust_sample("hotdogs").shape == (1748, 3)
    assert ds.load_powercrust_sample("knot").shape == (1281, 3)


def test_unknown_names():
    with pytest.raises(ValueError, match="unknown model 'cow'.*fandisk"):
        ds.load_model("cow")
    with pytest.raises(ValueError, match="unknown sample"):
        ds.load_powercrust_sample("bagels")
    with pytest.raises(ValueError, match="unknown data file"):
        ds.fetch("stanford_bunny/data/bun999.ply")


def test_packaged_checksums_cover_every_remote_file():
    sums = fetching._checksums()
    assert set(ds.REMOTE_FILES) <= set(sums)
    shared = DATA / "SHA256SUMS.txt"
    if shared.is_file():
        assert (Path(ds.__file__).parents[1] / "data" / "SHA256SUMS.txt").read_text() == shared.read_text()


# ---------------------------------------------------------------------------
# finding and downloading files


class QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@pytest.fixture
def server(tmp_path):
    """A local HTTP server over tmp_path/www; yields (folder, base URL)."""
    root = tmp_path / "www"
    root.mkdir()
    httpd = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0), functools.partial(QuietHandler, directory=str(root)))
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield root, f"http://127.0.0.1:{httpd.server_address[1]}/"
    httpd.shutdown()
    httpd.server_close()
    thread.join()


@pytest.fixture
def fresh(tmp_path, monkeypatch):
    """An empty SURFREC_DATA and an empty cache; yields (data folder, cache folder)."""
    data, cache = tmp_path / "data", tmp_path / "cache"
    data.mkdir()
    monkeypatch.setenv("SURFREC_DATA", str(data))
    monkeypatch.setenv("SURFREC_CACHE", str(cache))
    return data, cache


def add_bytes(tar, name, payload):
    info = tarfile.TarInfo(name)
    info.size = len(payload)
    tar.addfile(info, stdio.BytesIO(payload))


def build_bunny_archive(path, *, corrupt=False, extra=()):
    """bunny.tar.gz as Stanford lays it out (bunny/...), with two of the shared files."""
    with tarfile.open(path, "w:gz", compresslevel=1) as tar:
        for relative in ("reconstruction/bun_zipper.ply", "data/bun.conf"):
            payload = data_file(f"stanford_bunny/{relative}").read_bytes()
            if corrupt and relative.endswith(".ply"):
                payload = payload.replace(b"0.0", b"0.1", 1)
            add_bytes(tar, f"bunny/{relative}", payload)
        for member in extra:
            tar.addfile(member[0], member[1])


def test_download_checksum_and_load(server, fresh, monkeypatch, capsys):
    root, url = server
    data, cache = fresh
    build_bunny_archive(root / "bunny.tar.gz")
    (root / "common" / "data").mkdir(parents=True)  # raw files, as on raw.githubusercontent.com
    shutil.copy(data_file("common-3d-test-models/fandisk.obj"), root / "common" / "data" / "fandisk.obj")
    monkeypatch.setitem(ds.BASE_URLS, "stanford", url)
    monkeypatch.setitem(ds.BASE_URLS, "common-3d-test-models", url + "common/")

    points, (vertices, faces) = ds.load_bunny()
    assert points.shape == (35947, 3) and faces.shape == (69451, 3)
    target = cache / "stanford_bunny" / "reconstruction" / "bun_zipper.ply"
    assert target.is_file() and (cache / "stanford_bunny" / "data" / "bun.conf").is_file()
    assert ds.fetch("stanford_bunny/reconstruction/bun_zipper.ply") == target
    assert "downloading" in capsys.readouterr().out  # stdout: a notebook cell must not write stderr

    vertices, faces = ds.load_model("fandisk")
    assert vertices.shape == (6475, 3)
    assert (cache / "common-3d-test-models" / "fandisk.obj").is_file()
    assert list(data.iterdir()) == []  # nothing is ever written under SURFREC_DATA
    assert not [p for p in cache.rglob("*") if p.name.endswith(".part")]  # no leftovers

    (root / "bunny.tar.gz").unlink()  # from now on the cache answers, not the server
    assert ds.load_bunny().points.shape == (35947, 3)


def test_corrupted_download_is_rejected(server, fresh, monkeypatch):
    root, url = server
    _, cache = fresh
    build_bunny_archive(root / "bunny.tar.gz", corrupt=True)
    monkeypatch.setitem(ds.BASE_URLS, "stanford", url)
    with pytest.raises(ds.ChecksumError, match="bun_zipper.ply .*SHA-256 .*nothing was saved"):
        ds.load_bunny()
    assert not (cache / "stanford_bunny" / "reconstruction" / "bun_zipper.ply").exists()
    assert not [p for p in cache.rglob("*") if p.is_file() and p.suffix != ".conf"]


def test_corrupted_local_files_are_rejected(fresh):
    data, cache = fresh
    target = data / "stanford_bunny" / "data" / "bun.conf"
    target.parent.mkdir(parents=True)
    target.write_bytes(data_file("stanford_bunny/data/bun.conf").read_bytes().replace(b"bun000", b"bun001"))
    with pytest.raises(ds.ChecksumError, match="bun.conf: SHA-256 .* does not match"):
        ds.fetch("stanford_bunny/data/bun.conf")
    cached = cache / "powercrust_samples" / "knot.pts"
    cached.parent.mkdir(parents=True)
    cached.write_text("0 0 0\n")
    with pytest.raises(ds.ChecksumError, match="delete it"):
        ds.load_powercrust_sample("knot")


def test_archive_members_cannot_escape_the_cache(server, fresh, monkeypatch, tmp_path):
    root, url = server
    _, cache = fresh
    escape = tarfile.TarInfo("../escaped.txt")
    escape.size = 3
    absolute = tarfile.TarInfo(str(tmp_path / "absolute.txt"))
    absolute.size = 3
    link = tarfile.TarInfo("bunny/reconstruction/bun_zipper_res4.ply")
    link.type, link.linkname = tarfile.SYMTYPE, "/etc/passwd"
    build_bunny_archive(root / "bunny.tar.gz", extra=[(escape, stdio.BytesIO(b"bad")),
                                                      (absolute, stdio.BytesIO(b"bad")),
                                                      (link, None)])
    monkeypatch.setitem(ds.BASE_URLS, "stanford", url)
    assert ds.fetch("stanford_bunny/data/bun.conf").is_file()
    assert not (cache.parent / "escaped.txt").exists() and not (tmp_path / "absolute.txt").exists()
    assert not (cache / "stanford_bunny" / "reconstruction" / "bun_zipper_res4.ply").exists()
    with pytest.raises(ds.DataUnavailableError, match="has no member bunny/reconstruction/bun_zipper_res4"):
        ds.fetch("stanford_bunny/reconstruction/bun_zipper_res4.ply")


def closed_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_offline_error_says_what_to_do(fresh, monkeypatch):
    _, cache = fresh
    monkeypatch.setitem(ds.BASE_URLS, "stanford", f"http://127.0.0.1:{closed_port()}/pub/")
    with pytest.raises(ds.DataUnavailableError) as caught:
        ds.load_bunny_scans()
    message = str(caught.value)
    assert isinstance(caught.value, FileNotFoundError)
    assert "stanford_bunny/data/bun.conf is not available" in message
    assert "/pub/bunny.tar.gz" in message and "extract its member bunny/data/bun.conf" in message
    assert str(cache / "stanford_bunny" / "data" / "bun.conf") in message
    assert "set the environment variable SURFREC_DATA" in message
    assert not [p for p in cache.rglob("*") if p.is_file()]
    with pytest.raises(ds.DataUnavailableError, match="downloading is switched off"):
        ds.fetch("powercrust_samples/knot.pts", download=False)


def test_cache_inside_the_data_folder_is_refused(fresh, monkeypatch):
    data, _ = fresh
    monkeypatch.setenv("SURFREC_CACHE", str(data / "cache"))
    with pytest.raises(ds.DataUnavailableError, match="inside SURFREC_DATA"):
        ds.fetch("powercrust_samples/knot.pts")
    assert list(data.iterdir()) == []


def test_cache_dir_default(monkeypatch, tmp_path):
    monkeypatch.delenv("SURFREC_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert ds.cache_dir() == tmp_path / "surfrec_edu"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert ds.cache_dir() == Path.home() / ".cache" / "surfrec_edu"
    monkeypatch.delenv("SURFREC_DATA", raising=False)
    assert ds.data_dir() is None


def test_stretched_surface():
    base = ds.torus(1.0, 0.4)
    shear = [[1.25, 0.15, 0.0], [0.0, 0.85, 0.1], [0.0, 0.0, 1.0]]
    surface = ds.Stretched(base, shear)
    sample = surface.sample(500, seed=2)
    assert surface.genus == 1
    assert np.abs(surface.implicit(sample.points)).max() < 1e-9 * surface.scale
    # The image of a base point is on the stretched surface; normals follow A^-T.
    p = base.sample(50, seed=3).points
    assert np.abs(surface.implicit(p @ np.asarray(shear).T)).max() < 1e-9
    assert np.allclose(np.linalg.norm(sample.normals, axis=1), 1.0)
    axes = ds.stretched(base, (1.0, 0.5, 2.0))
    assert np.allclose(axes.bounds, base.bounds * np.array([1.0, 0.5, 2.0]))
    with pytest.raises(ValueError, match="invertible"):
        ds.Stretched(base, np.zeros((3, 3)))
    with pytest.raises(ValueError, match="positive"):
        ds.stretched(base, (1.0, -1.0, 1.0))


# ---------------------------------------------------------------------------
# the package's map


SUBMODULES = ["curves", "surfaces", "random_shapes", "perturbations", "catalogue", "fetching", "stanford"]


def test_every_public_name_resolves_and_every_submodule_is_reexported():
    assert len(ds.__all__) == len(set(ds.__all__))
    for name in ds.__all__:
        assert getattr(ds, name) is not None, name
    for module_name in SUBMODULES:
        module = importlib.import_module(f"surfrec_edu.datasets.{module_name}")
        for name in module.__all__:
            assert name in ds.__all__, f"datasets.{module_name}.{name} is missing from datasets.__all__"
            assert getattr(ds, name) is getattr(module, name), name
    defined = {name for module_name in SUBMODULES
               for name in importlib.import_module(f"surfrec_edu.datasets.{module_name}").__all__}
    assert set(ds.__all__) == defined  # nothing in __all__ that no submodule defines


def test_ellipse_medial_axis_is_the_one_of_medial_axis():
    from surfrec_edu.curves.medial_axis import ellipse_medial_axis

    rng = np.random.default_rng(7)
    for _ in range(20):
        a, b = rng.uniform(0.2, 3.0, size=2)
        center = rng.normal(size=2)
        segment = ds.ellipse(a, b, center=center).medial_axis()
        assert segment.shape == (2, 2)
        np.testing.assert_array_equal(segment, ellipse_medial_axis(a, b, center=center)[0])
        # the ends are the centres of curvature at the ends of the major axis
        t = 0.0 if a >= b else np.pi / 2
        curve = ds.ellipse(a, b, center=center)
        tip = curve.point(np.array([t, t + np.pi]))
        centres = tip - curve.normal(np.array([t, t + np.pi])) / curve.curvature(np.array([t, t + np.pi]))[:, None]
        np.testing.assert_allclose(np.sort(segment, axis=0), np.sort(centres, axis=0), atol=1e-12)
