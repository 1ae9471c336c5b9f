"""Moving least squares: the implicit MLS function, the projection, reconstruction."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from surfrec_edu import datasets
from surfrec_edu.foundations import mesh
from surfrec_edu.implicit import hoppe, mls
from surface_checks import (IMPLICIT_SURFACES, assert_close_to_surface,
                            assert_closed_manifold_of_genus, implicit_reconstructions)

reconstruction = implicit_reconstructions(mls.reconstruct)


def test_closed_manifold_of_the_right_genus(reconstruction):
    name, surface, vertices, faces = reconstruction
    assert_closed_manifold_of_genus(vertices, faces, surface.genus, name)


def test_within_one_percent_of_the_true_surface(reconstruction):
    name, surface, vertices, faces = reconstruction
    assert_close_to_surface(surface, vertices, faces, name, fraction=0.01)


@pytest.mark.parametrize("name", list(IMPLICIT_SURFACES))
def test_noise_of_half_the_spacing_stays_within_two_percent(name):
    make, n, resolution = IMPLICIT_SURFACES[name]
    surface = make()
    clean, normals = surface.sample(n, seed=2)
    sigma = 0.5 * hoppe.sample_spacing(clean)
    noisy = datasets.add_noise(clean, sigma, seed=3)
    vertices, faces = mls.reconstruct(noisy, normals, resolution=resolution,
                                      h=3 * hoppe.sample_spacing(clean))
    assert_closed_manifold_of_genus(vertices, faces, surface.genus, name)
    assert_close_to_surface(surface, vertices, faces, name, fraction=0.02)


def test_implicit_is_the_weighted_average_of_plane_distances():
    rng = np.random.default_rng(4)
    points, normals = datasets.ellipsoid().sample(300, seed=4)
    query = points[:20] + rng.normal(scale=0.05, size=(20, 3))
    h = 0.2
    w = mls.weights(query, points, h)
    to_plane = np.einsum("mnd,nd->mn", query[:, None, :] - points[None], normals)
    expected = (w * to_plane).sum(1) / w.sum(1)
    got = mls.implicit(query, points, normals, h=h)
    assert np.allclose(got, expected, atol=1e-6)
    # sign: negative inside, positive outside, away from the surface
    inside = datasets.ellipsoid().implicit(query) < 0
    clear = datasets.ellipsoid().distance_estimate(query) > 0.03
    assert clear.sum() > 5 and np.all((got < 0)[clear] == inside[clear])


def test_implicit_is_smooth_unlike_hoppe():
    """Second differences along a line are small for MLS, spiky for Hoppe."""
    curve = datasets.ellipse(2.0, 1.0)
    points, normals, _ = curve.sample(40)
    s = np.linspace(-0.3, 0.3, 2001)
    line = np.c_[1.7 + 0.0 * s, 0.3 + s]
    step = s[1] - s[0]
    # a wide cutoff (weights below 1e-15 at its edge): no visible truncation
    f_mls = mls.implicit(line, points, normals, h=2 * hoppe.sample_spacing(points),
                         cutoff=6.0)
    f_hoppe = hoppe.signed_distance(line, points, normals, center="sample",
                                    max_distance=np.inf)
    second = lambda f: np.abs(np.diff(f, 2)) / step**2  # noqa: E731
    assert second(f_mls).max() < 50
    assert second(f_hoppe).max() > 100 * second(f_mls).max()


def test_projection_lands_on_the_zero_set_and_is_idempotent():
    rng = np.random.default_rng(5)
    points, normals = datasets.torus().sample(3000, seed=5)
    h = mls.default_bandwidth(points)
    start = points[:300] + rng.normal(scale=0.3 * h, size=(300, 3))
    projected, steps = mls.project(start, points, normals, h=h, return_steps=True)
    assert np.all(np.abs(mls.implicit(projected, points, normals, h=h)) < 1e-5 * h)
    again = mls.project(projected, points, normals, h=h)
    assert np.allclose(again, projected, atol=1e-5 * h)
    assert steps.max() < 20
    # within the curvature bias, of order h^2 / (tube radius 0.4)
    assert datasets.torus().distance_estimate(projected).max() < h**2 / 0.4


def test_projection_denoises():
    surface = datasets.ellipsoid()
    clean, normals = surface.sample(8000, seed=6)
    spacing = hoppe.sample_spacing(clean)
    noisy = datasets.add_noise(clean, 0.5 * spacing, seed=7)
    projected = mls.project(noisy, noisy, normals, h=2.5 * spacing)
    before = surface.distance_estimate(noisy)
    after = surface.distance_estimate(projected)
    assert np.sqrt(np.mean(after**2)) < 0.5 * np.sqrt(np.mean(before**2))


def test_larger_bandwidth_smooths_more():
    """h trades noise against detail: the torus's tube shrinks as h grows."""
    surface = datasets.torus()
    points, normals = surface.sample(3000, seed=8)
    spacing = hoppe.sample_spacing(points)
    errors = []
    for factor in (2, 6):
        q = mls.project(points, points, normals, h=factor * spacing)
        errors.append(np.abs(surface.implicit(q)).mean())
    assert errors[1] > 3 * errors[0]


def test_far_from_the_data_is_undefined_and_no_sheets_appear():
    points, normals = datasets.ellipsoid().sample(1500, seed=9)
    f = mls.implicit([[5.0, 0.0, 0.0], [0.0, 0.0, 0.0]], points, normals)
    assert np.isnan(f[0]) and np.isnan(f[1])       # the centre is > 3h from data
    values, spacing, origin = mls.implicit_grid(points, normals, resolution=48)
    assert 0 < np.isfinite(values).mean() < 0.6
    keep = points[:, 2] > 0                          # open data: a hemisphere
    vertices, faces = mls.reconstruct(points[keep], normals[keep], resolution=48)
    assert len(mesh.boundary_edges(faces)) > 0 and mesh.is_edge_manifold(faces)
    # the surface goes past the rim of the data, but not beyond the cutoff
    h = mls.default_bandwidth(points[keep])
    distance, _ = cKDTree(points[keep]).query(vertices)
    assert distance.max() <= 3.0 * h


@pytest.mark.parametrize("make_input, message", [
    (lambda p, n: (p[:8], None), "too few points"),
    (lambda p, n: (p, np.where(np.arange(len(n))[:, None] == 3, np.nan, n)), "NaN"),
    (lambda p, n: (p, np.where(np.arange(len(n))[:, None] == 5, 0.0, n)), "zero-length"),
    (lambda p, n: (p, n[:-1]), "one row per point"),
])
def test_bad_input_is_refused_clearly(make_input, message):
    points, normals = datasets.ellipsoid().sample(200, seed=10)
    p, n = make_input(points, normals)
    with pytest.raises(ValueError, match=message):
        mls.reconstruct(p, n, resolution=16)
    with pytest.raises(ValueError, match=message):
        mls.project(p[:5], p, n)


def test_bad_parameters_are_refused_clearly():
    points, normals = datasets.ellipsoid().sample(200, seed=11)
    for resolution in (3, 0, -2):
        with pytest.raises(ValueError, match="resolution"):
            mls.reconstruct(points, normals, resolution=resolution)
    with pytest.raises(ValueError, match="h must be"):
        mls.implicit(points, points, normals, h=0.0)
    with pytest.raises(ValueError, match="iterations"):
        mls.project(points, points, normals, iterations=0)
    with pytest.raises(ValueError, match="query"):
        mls.implicit(points[:, :2], points, normals)
