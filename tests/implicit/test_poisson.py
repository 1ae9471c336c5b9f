"""Poisson reconstruction: closed surfaces of the right genus, close to the truth."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from surfrec_edu import datasets
from surfrec_edu.foundations import mesh, normals
from surfrec_edu.implicit import poisson
from surface_checks import assert_close_to_surface, assert_closed_manifold_of_genus
from datafiles import data_file

CASES = [  # surface, samples, resolution
    ("ellipsoid", datasets.ellipsoid(), 4000, 64),
    ("torus", datasets.torus(), 6000, 64),
    ("double torus", datasets.double_torus(), 8000, 96),
]


def spacing(points):
    d, _ = cKDTree(points).query(points, k=2)
    return d[:, 1].mean()


@pytest.mark.parametrize("name, surface, n, resolution", CASES, ids=[c[0] for c in CASES])
def test_closed_surfaces_of_genus_0_1_2_within_one_percent(name, surface, n, resolution):
    sample = surface.sample(n, seed=0)
    vertices, faces = poisson.reconstruct(sample.points, sample.normals, resolution=resolution)
    assert_closed_manifold_of_genus(vertices, faces, surface.genus, name)
    assert_close_to_surface(surface, vertices, faces, name, fraction=0.01)


@pytest.mark.parametrize("name, surface, n, resolution", CASES, ids=[c[0] for c in CASES])
def test_gaussian_noise_of_half_the_spacing_stays_within_two_percent(name, surface, n, resolution):
    sample = surface.sample(n, seed=1)
    noisy = datasets.add_noise(sample.points, 0.5 * spacing(sample.points), seed=2)
    vertices, faces = poisson.reconstruct(noisy, sample.normals, resolution=resolution)
    assert_closed_manifold_of_genus(vertices, faces, surface.genus, name)
    assert_close_to_surface(surface, vertices, faces, name, fraction=0.02)


def test_normals_are_estimated_and_oriented_when_omitted():
    surface = datasets.torus()
    sample = surface.sample(5000, seed=3)
    noisy = datasets.add_noise(sample.points, 0.5 * spacing(sample.points), seed=4)
    vertices, faces = poisson.reconstruct(noisy, resolution=64)
    assert_closed_manifold_of_genus(vertices, faces, 1, "torus, estimated normals")
    assert_close_to_surface(surface, vertices, faces, "torus", fraction=0.02)


def test_indicator_is_one_inside_zero_outside_and_half_at_the_samples():
    surface = datasets.ellipsoid()
    sample = surface.sample(3000, seed=5)
    grid = poisson.indicator_function(sample.points, sample.normals, 48)
    chi, origin, h, iso = grid
    nodes = origin + h * np.stack(np.meshgrid(*[np.arange(s) for s in chi.shape],
                                              indexing="ij"), -1).reshape(-1, 3)
    distance = surface.distance_estimate(nodes)
    inside = surface.implicit(nodes) < 0
    far = distance > 4 * h                      # away from the smoothed jump
    assert np.allclose(chi.reshape(-1)[far & inside], 1.0, atol=0.1)
    assert np.allclose(chi.reshape(-1)[far & ~inside], 0.0, atol=0.1)
    assert iso == 0.5
    at_samples = poisson.interpolate(chi, origin, h, sample.points)
    assert abs(at_samples.mean() - 0.5) < 0.02
    assert np.percentile(np.abs(at_samples - 0.5), 95) < 0.1


def test_solver_recovers_a_function_from_its_forward_differences():
    rng = np.random.default_rng(6)
    shape, h = (12, 10, 8), 0.3
    chi = rng.normal(size=shape)
    field = np.stack([(np.roll(chi, -1, axis=a) - chi) / h for a in range(3)])
    solved = poisson.solve_poisson(field, h, smoothing=0.0)
    assert np.allclose(solved, chi - chi.mean(), atol=1e-10)


def test_solver_is_least_squares_for_a_field_that_is_not_a_gradient():
    rng = np.random.default_rng(7)
    field = rng.normal(size=(3, 8, 8, 8))
    solved = poisson.solve_poisson(field, 1.0, smoothing=0.0)

    def residual(chi):
        return sum(np.sum((np.roll(chi, -1, axis=a) - chi - field[a]) ** 2) for a in range(3))

    best = residual(solved)
    for _ in range(5):   # any perturbation makes the fit worse
        assert residual(solved + 1e-3 * rng.normal(size=solved.shape)) > best


def test_trilinear_weights_reproduce_linear_functions():
    rng = np.random.default_rng(8)
    shape = (9, 7, 6)
    coords = rng.uniform(0, np.array(shape) - 1.001, size=(500, 3))
    index, weight = poisson.trilinear_weights(coords, shape)
    assert np.all(weight >= 0) and np.allclose(weight.sum(axis=1), 1.0)
    nodes = np.stack(np.unravel_index(index, shape), axis=-1)      # (n, 8, 3)
    assert np.allclose(np.einsum("nc,ncd->nd", weight, nodes), coords)
    a = np.array([0.3, -1.2, 2.0])
    volume = np.einsum("d,ijkd->ijk", a, np.stack(np.meshgrid(
        *[np.arange(s) for s in shape], indexing="ij"), -1).astype(float)) + 0.7
    assert np.allclose(poisson.interpolate(volume, np.zeros(3), 1.0, coords), coords @ a + 0.7)


def test_sample_weights_are_smaller_where_samples_crowd():
    surface = datasets.ellipsoid()
    points = surface.sample(6000, seed=9).points
    thinned, keep = datasets.nonuniform_subsample(points, density_ratio=8.0, seed=0,
                                                  return_index=True)
    origin, h, shape = poisson.poisson_grid(thinned, 32)
    weights = poisson.sample_weights(thinned, origin, h, shape)
    assert np.all(weights > 0) and np.isclose(weights.mean(), 1.0)
    x = thinned[:, 0]
    dense, sparse = x < np.percentile(x, 20), x > np.percentile(x, 80)
    assert np.median(weights[dense]) < 0.5 * np.median(weights[sparse])


def test_grid_contains_the_points_with_the_padding():
    rng = np.random.default_rng(10)
    points = rng.normal(size=(100, 3)) * [3.0, 1.0, 0.5] + 10.0
    origin, h, shape = poisson.poisson_grid(points, 20, padding=0.1)
    size = np.ptp(points, axis=0).max()
    assert np.isclose(h, size / 20)
    upper = origin + h * (np.array(shape) - 1)
    assert np.all(points.min(axis=0) - origin >= 0.1 * size - 1e-9)
    assert np.all(upper - points.max(axis=0) >= 0.1 * size - 1e-9)


def test_similarity_transform_commutes_with_reconstruction():
    sample = datasets.torus().sample(3000, seed=11)
    v, f = poisson.reconstruct(sample.points, sample.normals, resolution=40)
    moved = 2.5 * sample.points + [1.0, -4.0, 7.0]
    w, g = poisson.reconstruct(moved, sample.normals, resolution=40)
    assert len(g) == len(f)
    assert np.allclose(w, 2.5 * v + [1.0, -4.0, 7.0], atol=1e-8)


def test_merged_bunny_scans_give_a_watertight_bunny_within_1mm():
    data_file("stanford_bunny/data/bun.conf")
    points, oriented = [], []
    for scan in datasets.load_bunny_scans(aligned=True):
        p = scan.world_points()[::3]                 # a third of each scan
        n = normals.estimate_normals(p, k=12)
        points.append(p)
        oriented.append(normals.orient_normals(p, n, toward=-scan.view_direction))
    vertices, faces = poisson.reconstruct(np.concatenate(points), np.concatenate(oriented),
                                          resolution=128)
    assert mesh.is_closed(faces) and mesh.is_edge_manifold(faces)
    reference, ref_faces = datasets.load_bunny().mesh
    reference = reference[np.unique(ref_faces)][::3]     # 11,600 of the 34,834 used
    distance = mesh.point_mesh_distance(reference, vertices, faces)
    assert np.mean(distance < 1e-3) >= 0.99


@pytest.mark.parametrize("bad, match", [
    (lambda p, n: (p, np.where(np.arange(len(n))[:, None] == 5, np.nan, n)), "NaN"),
    (lambda p, n: (p, np.where(np.arange(len(n))[:, None] == 5, 0.0, n)), "zero-length"),
    (lambda p, n: (p, n[:-1]), "one row per point"),
    (lambda p, n: (p[:, :2], n), "3 columns"),
    (lambda p, n: (np.where(np.arange(len(p))[:, None] == 2, np.inf, p), n), "NaN or infinite"),
])
def test_bad_points_or_normals_are_refused(bad, match):
    sample = datasets.ellipsoid().sample(200, seed=12)
    points, normals_ = bad(sample.points, sample.normals)
    with pytest.raises(ValueError, match=match):
        poisson.reconstruct(points, normals_, resolution=16)


@pytest.mark.parametrize("resolution", [3, 0, -8])
def test_resolution_below_four_is_refused(resolution):
    sample = datasets.ellipsoid().sample(200, seed=13)
    with pytest.raises(ValueError, match="resolution must be at least 4"):
        poisson.indicator_function(sample.points, sample.normals, resolution)


def test_non_integer_resolution_and_negative_options_are_refused():
    sample = datasets.ellipsoid().sample(200, seed=14)
    with pytest.raises(TypeError, match="resolution must be an integer"):
        poisson.reconstruct(sample.points, sample.normals, resolution=32.5)
    with pytest.raises(ValueError, match="smoothing"):
        poisson.reconstruct(sample.points, sample.normals, resolution=16, smoothing=-1)
    with pytest.raises(ValueError, match="padding"):
        poisson.reconstruct(sample.points, sample.normals, resolution=16, padding=-0.1)


def test_too_few_points_to_estimate_normals_is_refused():
    points = datasets.ellipsoid().sample(8, seed=15).points
    with pytest.raises(ValueError, match="pass normals"):
        poisson.reconstruct(points, resolution=16, k=12)
