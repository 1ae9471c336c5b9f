"""Hoppe et al. 1992: tangent-plane signed distance, narrow band, reconstruction."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from surfrec_edu import datasets
from surfrec_edu.foundations import mesh
from surfrec_edu.implicit import hoppe
from surface_checks import (assert_close_to_surface, assert_closed_manifold_of_genus,
                            implicit_reconstructions)

reconstruction = implicit_reconstructions(hoppe.reconstruct)


def test_closed_manifold_of_the_right_genus(reconstruction):
    name, surface, vertices, faces = reconstruction
    assert_closed_manifold_of_genus(vertices, faces, surface.genus, name)


def test_within_one_percent_of_the_true_surface(reconstruction):
    name, surface, vertices, faces = reconstruction
    assert_close_to_surface(surface, vertices, faces, name, fraction=0.01)


def test_signed_distance_is_the_distance_to_the_nearest_tangent_plane():
    rng = np.random.default_rng(3)
    points, normals = datasets.ellipsoid().sample(500, seed=3)
    query = points + rng.normal(scale=0.05, size=points.shape)
    f, index = hoppe.signed_distance(query, points, normals, center="sample", radius=10.0,
                                     return_index=True)
    # index is the nearest sample (the Voronoi cell of the query point)
    nearest = np.argmin(np.linalg.norm(query[:, None] - points[None], axis=2), axis=1)
    assert np.array_equal(index, nearest)
    expected = np.einsum("ij,ij->i", query - points[index], normals[index])
    assert np.allclose(f, expected)
    # |f| is at most the distance to the centre, and the sign follows the normal
    assert np.all(np.abs(f) <= np.linalg.norm(query - points[index], axis=1) + 1e-12)
    outward = datasets.ellipsoid().implicit(query) > 0
    far_enough = datasets.ellipsoid().distance_estimate(query) > 0.03
    assert np.all((f > 0)[far_enough] == outward[far_enough])


def test_undefined_far_from_the_data_and_nowhere_near_it():
    points, normals = datasets.torus().sample(2000, seed=4)
    spacing = hoppe.sample_spacing(points)
    near = points + 0.5 * spacing * normals
    far = np.array([[0.0, 0.0, 3.0], [5.0, 0.0, 0.0], [0.0, -4.0, 1.0]])
    f_near = hoppe.signed_distance(near, points, normals)
    f_far = hoppe.signed_distance(far, points, normals)
    assert np.all(np.isfinite(f_near)) and np.all(f_near > 0)
    assert np.all(np.isnan(f_far))


def test_centroids_average_noise_and_normals_are_unit():
    rng = np.random.default_rng(5)
    plane = np.c_[rng.random((400, 2)), 0.01 * rng.normal(size=400)]
    up = np.tile([0.0, 0.0, 2.0], (400, 1))
    centers, normals = hoppe.tangent_planes(plane, up, k=16)
    assert np.allclose(np.linalg.norm(normals, axis=1), 1.0)
    assert np.abs(centers[:, 2]).std() < 0.5 * np.abs(plane[:, 2]).std()


def test_estimated_normals_point_outward():
    points, exact = datasets.ellipsoid().sample(1500, seed=6)
    _, normals = hoppe.tangent_planes(points, k=12)
    assert np.all(np.einsum("ij,ij->i", normals, exact) > 0.9)


def test_works_in_the_plane():
    curve = datasets.ellipse(2.0, 1.0)
    points, normals, _ = curve.sample(300)
    grid = np.stack(np.meshgrid(np.linspace(-2.5, 2.5, 60), np.linspace(-1.5, 1.5, 40)),
                    -1).reshape(-1, 2)
    f = hoppe.signed_distance(grid, points, normals)
    inside = (grid[:, 0] / 2) ** 2 + grid[:, 1] ** 2 < 1
    defined = np.isfinite(f)
    assert defined.any() and not defined.all()
    agree = (f[defined] < 0) == inside[defined]
    assert agree.mean() > 0.97


def test_narrow_band_leaves_the_far_field_undefined():
    points, normals = datasets.ellipsoid().sample(1500, seed=7)
    values, spacing, origin = hoppe.signed_distance_grid(points, normals, resolution=64)
    defined = np.isfinite(values)
    assert 0 < defined.mean() < 0.6
    # the default band, sqrt(3) h + 2 spacing, is found on voxels: up to one
    # voxel diagonal wider
    band = 2 * np.sqrt(3) * spacing[0] + 2 * hoppe.sample_spacing(points)
    grid = origin + spacing * np.argwhere(np.ones_like(values, dtype=bool))
    distance, _ = cKDTree(points).query(grid)
    assert distance[defined.ravel()].max() <= band + 1e-9
    assert np.all(defined.ravel()[distance < 0.5 * band])
    # every cell with a sign change is fully defined (so the output is closed)
    assert mesh.is_closed(hoppe.extract_surface(values, spacing, origin)[1])


def test_extract_surface_drops_cells_with_undefined_corners():
    x = np.linspace(-1, 1, 31)
    r = np.sqrt(x[:, None, None] ** 2 + x[None, :, None] ** 2 + x[None, None, :] ** 2)
    f = r - 0.6
    f[x > 0.3, :, :] = np.nan         # cut the sphere open: no surface where unknown
    vertices, faces = hoppe.extract_surface(f, x[1] - x[0], (-1, -1, -1))
    assert len(faces) > 0 and not mesh.is_closed(faces) and mesh.is_edge_manifold(faces)
    assert vertices[:, 0].max() <= 0.3 + 1e-9
    assert np.allclose(np.linalg.norm(vertices, axis=1), 0.6, atol=0.02)
    assert len(hoppe.extract_surface(np.full((3, 3, 3), np.nan))[1]) == 0


def test_open_data_gives_an_open_surface_without_sheets():
    """A hemisphere of samples: the mesh stays near the samples, with a boundary."""
    points, normals = datasets.ellipsoid().sample(3000, seed=8)
    keep = points[:, 2] > 0
    vertices, faces = hoppe.reconstruct(points[keep], normals[keep], resolution=48)
    assert len(mesh.boundary_edges(faces)) > 0 and mesh.is_edge_manifold(faces)
    assert datasets.ellipsoid().distance_estimate(vertices).max() < 0.05
    assert vertices[:, 2].min() > -0.1


@pytest.mark.parametrize("make_input, message", [
    (lambda p, n: (p[:8], None), "too few points"),
    (lambda p, n: (p, np.where(np.arange(len(n))[:, None] == 3, np.nan, n)), "NaN"),
    (lambda p, n: (p, np.where(np.arange(len(n))[:, None] == 5, 0.0, n)), "zero-length"),
    (lambda p, n: (p, n[:-1]), "one row per point"),
    (lambda p, n: (p[:, :2], n), "columns"),
])
def test_bad_input_is_refused_clearly(make_input, message):
    points, normals = datasets.ellipsoid().sample(200, seed=9)
    p, n = make_input(points, normals)
    with pytest.raises(ValueError, match=message):
        hoppe.reconstruct(p, n, resolution=16)


def test_bad_parameters_are_refused_clearly():
    points, normals = datasets.ellipsoid().sample(200, seed=10)
    for resolution in (3, 0, -5):
        with pytest.raises(ValueError, match="resolution"):
            hoppe.reconstruct(points, normals, resolution=resolution)
    with pytest.raises(TypeError, match="resolution"):
        hoppe.reconstruct(points, normals, resolution=16.5)
    with pytest.raises(ValueError, match="radius"):
        hoppe.signed_distance(points, points, normals, radius=-1.0)
    with pytest.raises(ValueError, match="center"):
        hoppe.tangent_planes(points, normals, center="middle")
    with pytest.raises(ValueError, match="2D"):
        hoppe.signed_distance(points[:, :2], points[:, :2])
    with pytest.raises(ValueError, match="query"):
        hoppe.signed_distance(points[:, :2], points, normals)
