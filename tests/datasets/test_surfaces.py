"""Tests of surfrec_edu.datasets.surfaces: samples on the surface, exact normals, genus, areas."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from surfrec_edu import datasets as ds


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
