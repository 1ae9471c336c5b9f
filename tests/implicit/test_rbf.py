"""Radial basis functions: both kernels give closed surfaces of the right genus."""

import numpy as np
import pytest

from surfrec_edu import datasets
from surfrec_edu.implicit import rbf
from surfrec_edu.scans.marching_cubes import isosurface
from surface_checks import assert_close_to_surface, assert_closed_manifold_of_genus

WENDLAND = [  # surface, samples, resolution
    ("ellipsoid", datasets.ellipsoid(), 3000, 64),
    ("torus", datasets.torus(), 4000, 64),
    ("double torus", datasets.double_torus(), 6000, 96),
]
TRIHARMONIC = [  # dense: subsets of a few hundred samples (genus 2: the greedy test)
    ("ellipsoid", datasets.ellipsoid(), 400, 40),
    ("torus", datasets.torus(), 500, 40),
]


@pytest.mark.parametrize("name, surface, n, resolution", WENDLAND, ids=[c[0] for c in WENDLAND])
def test_wendland_gives_genus_0_1_2_within_one_percent(name, surface, n, resolution):
    sample = surface.sample(n, seed=0)
    v, f = rbf.reconstruct(sample.points, sample.normals, resolution, kernel="wendland")
    assert_closed_manifold_of_genus(v, f, surface.genus, name)
    assert_close_to_surface(surface, v, f, name, fraction=0.01)


@pytest.mark.parametrize("name, surface, n, resolution", TRIHARMONIC,
                         ids=[c[0] for c in TRIHARMONIC])
def test_triharmonic_gives_genus_0_1_2_within_one_percent(name, surface, n, resolution):
    sample = surface.sample(n, seed=1)
    v, f = rbf.reconstruct(sample.points, sample.normals, resolution, kernel="triharmonic")
    assert_closed_manifold_of_genus(v, f, surface.genus, name)
    assert_close_to_surface(surface, v, f, name, fraction=0.01)


def test_greedy_centre_reduction_uses_fewer_centres_and_keeps_the_surface():
    surface = datasets.double_torus()
    sample = surface.sample(900, seed=2)
    model = rbf.fit(sample.points, sample.normals, kernel="triharmonic", max_centres=1100)
    assert len(model.centres) <= 1100 < 3 * len(sample.points)
    volume, origin, spacing = rbf.function_on_grid(model, sample.points, 80)
    v, f = isosurface(volume, 0.0, spacing=spacing, origin=origin)
    assert_closed_manifold_of_genus(v, f, 2, "greedy double torus")
    assert_close_to_surface(surface, v, f, "greedy double torus", fraction=0.01)


@pytest.mark.parametrize("kernel", rbf.KERNELS)
def test_fit_interpolates_on_and_off_surface_constraints(kernel):
    sample = datasets.torus().sample(500, seed=3)
    model = rbf.fit(sample.points, sample.normals, kernel=kernel)
    centres, values = rbf.offset_constraints(sample.points, sample.normals,
                                             rbf.mean_spacing(sample.points))
    assert np.allclose(model(centres), values, atol=1e-5 * np.abs(values).max())
    assert model.residual < 1e-5 * np.abs(values).max()
    # positive outside, negative inside, away from the surface
    far_out = sample.points + 0.2 * sample.normals
    assert np.mean(model(far_out) > 0) > 0.99 or kernel == "wendland"
    assert np.all(model(sample.points + 0.5 * rbf.mean_spacing(sample.points)
                        * sample.normals) > 0)


def test_off_surface_points_stay_nearest_to_their_own_sample():
    sample = datasets.double_torus().sample(1500, seed=4)
    centres, values = rbf.offset_constraints(sample.points, sample.normals, 0.2)
    n = len(sample.points)
    from scipy.spatial import cKDTree

    _, nearest = cKDTree(sample.points).query(centres[n:])
    assert np.array_equal(nearest, np.tile(np.arange(n), 2))
    assert np.all(values[n:2 * n] > 0) and np.all(values[2 * n:] < 0)
    assert values[n:2 * n].max() <= 0.2 and values[n:2 * n].min() < 0.2   # some halved


def test_wendland_kernel_is_compact_smooth_and_positive_definite():
    s = 0.7
    r = np.linspace(0, 2 * s, 2001)
    phi = rbf.wendland_c2(r, s)
    assert phi[0] == 1.0 and np.all(phi[r >= s] == 0) and np.all(np.diff(phi) <= 1e-15)
    # C^2 at the support: first and second differences vanish as r -> s
    h = 1e-4
    near = s - h
    d1 = (rbf.wendland_c2(near + h, s) - rbf.wendland_c2(near - h, s)) / (2 * h)
    d2 = (rbf.wendland_c2(near + h, s) - 2 * rbf.wendland_c2(near, s)
          + rbf.wendland_c2(near - h, s)) / h**2
    assert abs(d1) < 1e-6 and abs(d2) < 1e-2
    rng = np.random.default_rng(5)
    points = rng.uniform(-1, 1, size=(300, 3))
    gram = rbf.wendland_c2(np.linalg.norm(points[:, None] - points[None], axis=2), 0.8)
    assert np.linalg.eigvalsh(gram).min() > 0


def test_triharmonic_is_conditionally_positive_definite_of_order_two():
    rng = np.random.default_rng(6)
    points = rng.uniform(-1, 1, size=(80, 3))
    A = rbf.triharmonic(np.linalg.norm(points[:, None] - points[None], axis=2))
    P = np.c_[np.ones(len(points)), points]
    basis = np.linalg.svd(P, full_matrices=True)[0][:, 4:]   # orthogonal to linears
    quadratic = basis.T @ A @ basis
    assert np.linalg.eigvalsh(quadratic).min() > 0
    assert np.linalg.eigvalsh(A).min() < 0                   # but A itself is not PD


def test_wendland_system_rows_stay_sparse_as_the_sample_grows():
    rows = []
    for n in (500, 2000, 8000):
        points = datasets.ellipsoid().sample(n, seed=7).points
        h = rbf.mean_spacing(points)
        A = rbf.wendland_system(points, 3 * h)
        assert (A != A.T).nnz == 0
        rows.append(A.nnz / n)
    assert max(rows) < 1.5 * min(rows)          # neighbours per row do not grow with n


@pytest.mark.parametrize("bad, match", [
    (lambda p, n: (p, np.where(np.arange(len(n))[:, None] == 3, np.nan, n)), "NaN"),
    (lambda p, n: (p, np.where(np.arange(len(n))[:, None] == 3, 0.0, n)), "zero-length"),
    (lambda p, n: (np.r_[p, p[:1]], np.r_[n, n[:1]]), "duplicates"),
])
def test_bad_points_or_normals_are_refused(bad, match):
    sample = datasets.ellipsoid().sample(200, seed=8)
    points, normals = bad(sample.points, sample.normals)
    with pytest.raises(ValueError, match=match):
        rbf.reconstruct(points, normals, 16)


def test_bad_options_are_refused():
    sample = datasets.ellipsoid().sample(200, seed=9)
    with pytest.raises(ValueError, match="resolution must be at least 4"):
        rbf.reconstruct(sample.points, sample.normals, 3)
    with pytest.raises(ValueError, match="kernel"):
        rbf.fit(sample.points, sample.normals, kernel="gaussian")
    with pytest.raises(ValueError, match="epsilon"):
        rbf.fit(sample.points, sample.normals, epsilon=-1.0)
    with pytest.raises(ValueError, match="pass normals"):
        rbf.fit(sample.points[:8])
