"""Tests of surfrec_edu.normals: PCA normal estimation and Hoppe's orientation."""

import numpy as np
import pytest

from surfrec_edu import datasets
from surfrec_edu.foundations.normals import _smallest_eigenpairs, angle_errors, estimate_normals, orient_normals


def random_signs(n, seed):
    return np.random.default_rng(seed).choice([-1.0, 1.0], size=(n, 1))


def cube_sample(n, seed=0):
    """Uniform points on the surface of the cube [-1, 1]^3 with their face normals."""
    rng = np.random.default_rng(seed)
    face = rng.integers(0, 6, n)
    axis, sign = face // 2, np.where(face % 2, 1.0, -1.0)
    points = rng.uniform(-1, 1, size=(n, 3))
    points[np.arange(n), axis] = sign
    normals = np.zeros((n, 3))
    normals[np.arange(n), axis] = sign
    return points, normals


# ---------------------------------------------------------------------------
# estimate_normals


def test_exact_on_planes():
    rng = np.random.default_rng(0)
    uv = rng.random((300, 2))
    frame = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    points = uv @ frame[:2] + [1.0, -2.0, 3.0]
    normals, curvature = estimate_normals(points, k=10, return_curvature=True)
    np.testing.assert_allclose(np.abs(normals @ frame[2]), 1.0, atol=1e-10)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-12)
    assert np.all(curvature >= 0) and curvature.max() < 1e-12


@pytest.mark.parametrize("surface", [datasets.ellipsoid(), datasets.torus()], ids=["ellipsoid", "torus"])
def test_small_angle_error_on_smooth_surfaces(surface):
    points, exact = surface.sample(4000, seed=1)
    errors = np.degrees(angle_errors(estimate_normals(points, k=12), exact, oriented=False))
    # measured: median 0.5 deg (ellipsoid) / 1.3 deg (torus), 95th percentile 2.1 / 3.0 deg
    assert np.median(errors) < 2.0
    assert np.percentile(errors, 95) < 5.0
    assert errors.max() < 10.0


def test_error_decreases_with_density():
    surface = datasets.ellipsoid()
    medians = []
    for n in (500, 2000, 8000):
        points, exact = surface.sample(n, seed=2)
        medians.append(np.median(angle_errors(estimate_normals(points, k=12), exact, oriented=False)))
    assert medians[0] > medians[1] > medians[2]


def test_noise_degrades_gracefully_and_larger_k_helps():
    surface = datasets.ellipsoid()
    points, exact = surface.sample(4000, seed=3)
    clean = np.median(angle_errors(estimate_normals(points, k=12), exact, oriented=False))
    medians = []
    for sigma in (0.002, 0.01, 0.02):
        noisy = datasets.add_noise(points, sigma, seed=4)
        medians.append(np.median(angle_errors(estimate_normals(noisy, k=12), exact, oriented=False)))
    assert clean < medians[0] < medians[1] < medians[2]
    assert np.degrees(medians[1]) < 20.0            # noise at ~1/5 of the spacing: still usable
    noisy = datasets.add_noise(points, 0.01, seed=4)
    wide = np.median(angle_errors(estimate_normals(noisy, k=30), exact, oriented=False))
    assert wide < medians[1]


def test_errors_concentrate_near_cube_edges():
    points, exact = cube_sample(6000, seed=5)
    errors = np.degrees(angle_errors(estimate_normals(points, k=12), exact, oriented=False))
    # distance to the nearest edge: the second largest |coordinate| gap to 1
    gaps = np.sort(1.0 - np.abs(points), axis=1)[:, 1]
    spacing = np.sqrt(24.0 / len(points))
    near = gaps < 2.0 * spacing
    assert np.median(errors[~near]) < 1e-6            # flat faces: exact
    assert np.median(errors[near]) > 5.0              # at the edges: blurred toward 45 degrees
    large = errors > 5.0
    assert large.any() and np.all(gaps[large] < 3.0 * spacing)


def test_curvature_is_larger_where_surface_bends_more():
    surface = datasets.ellipsoid(2.0, 1.0, 0.5)
    points, _ = surface.sample(4000, seed=6)
    _, variation = estimate_normals(points, k=12, return_curvature=True)
    tips = np.abs(points[:, 0]) > 1.8          # the tips of the long axis curve most
    middle = np.abs(points[:, 0]) < 0.5
    assert np.median(variation[tips]) > np.median(variation[middle])
    assert np.all((variation >= 0) & (variation <= 1 / 3))


def test_smallest_eigenpairs_matches_eigh():
    rng = np.random.default_rng(7)
    X = rng.normal(size=(2000, 12, 3)) * [1.0, 0.5, 0.01]
    X = np.einsum("bij,bkj->bki", np.linalg.qr(rng.normal(size=(2000, 3, 3)))[0], X)
    X -= X.mean(axis=1, keepdims=True)
    C = np.einsum("bki,bkj->bij", X, X)
    C[:5] = np.eye(3)                              # repeated eigenvalues: the fallback
    C[5] = np.diag([2.0, 1.0, 1.0])
    C[6] = 0.0
    values, vectors = _smallest_eigenpairs(C)
    w, v = np.linalg.eigh(C)
    np.testing.assert_allclose(values, w, atol=1e-12 * np.abs(w).max())
    residual = np.einsum("bij,bj->bi", C, vectors) - values[:, :1] * vectors
    assert np.abs(residual).max() < 1e-12 * np.abs(w).max()
    np.testing.assert_allclose(np.linalg.norm(vectors, axis=1), 1.0, atol=1e-12)


@pytest.mark.parametrize(
    "points, k, error, match",
    [
        (np.zeros((10, 3)), 2, ValueError, "at least 3"),
        (np.random.default_rng(0).normal(size=(5, 3)), 6, ValueError, "only 5 points"),
        (np.r_[np.zeros((5, 3)), [[np.nan, 0, 0]]], 3, ValueError, "NaN"),
        (np.zeros((10, 2)), 3, ValueError, "3 columns"),
        (np.zeros((10, 3)), 3.5, TypeError, "integer"),
        (np.zeros((2, 3)), 3, ValueError, "at least 3 points"),
    ],
)
def test_estimate_normals_bad_input(points, k, error, match):
    with pytest.raises(error, match=match):
        estimate_normals(points, k=k)


# ---------------------------------------------------------------------------
# orient_normals


@pytest.mark.parametrize(
    "surface", [datasets.ellipsoid(), datasets.torus(), datasets.sphere()], ids=["ellipsoid", "torus", "sphere"]
)
def test_propagation_orients_consistently_outward(surface):
    points, exact = surface.sample(4000, seed=8)
    unoriented = estimate_normals(points, k=12) * random_signs(len(points), 9)
    oriented = orient_normals(points, unoriented, k=12)
    np.testing.assert_allclose(np.abs(oriented), np.abs(unoriented), atol=1e-15)   # only signs change
    agree = np.einsum("ij,ij->i", oriented, exact) > 0
    # consistent: all agree with the exact outward normals, or all disagree (a global flip)
    assert agree.all() or not agree.any()
    # seeded at the top point turned to +z, Hoppe's choice, which on these closed surfaces is outward
    assert agree.all()


def test_propagation_with_noise():
    surface = datasets.ellipsoid()
    points, exact = surface.sample(4000, seed=10)
    noisy = datasets.add_noise(points, 0.01, seed=11)
    oriented = orient_normals(noisy, estimate_normals(noisy, k=20), k=20)
    agree = np.einsum("ij,ij->i", oriented, exact) > 0
    assert agree.mean() > 0.99


def test_propagation_per_component_and_tree():
    a, na = datasets.sphere(1.0).sample(800, seed=12)
    b, nb = datasets.sphere(0.5, center=(5.0, 0.0, 0.0)).sample(400, seed=13)
    points = np.r_[a, b]
    exact = np.r_[na, nb]
    unoriented = estimate_normals(points, k=10) * random_signs(len(points), 14)
    oriented, parent = orient_normals(points, unoriented, k=10, return_tree=True)
    assert np.all(np.einsum("ij,ij->i", oriented, exact) > 0)     # each component from its own seed
    roots = np.flatnonzero(parent == -1)
    assert len(roots) == 2
    # the roots are the highest point of each sphere
    assert set(roots) == {int(np.argmax(a[:, 2])), 800 + int(np.argmax(b[:, 2]))}
    # the tree: every non-root has a parent in the same component, and no cycles (depth < n)
    assert np.all((parent[: 800] < 800) | (parent[: 800] == -1))
    assert np.all((parent[800:] >= 800) | (parent[800:] == -1))
    node, steps = np.arange(len(points)), 0
    while np.any(node >= 0) and steps <= len(points):
        node = np.where(node >= 0, parent[np.maximum(node, 0)], -1)
        steps += 1
    assert steps <= len(points)


def test_propagation_crosses_curved_regions_last():
    # Hoppe's weight 1 - |n_i . n_j| prefers joining nearly parallel normals
    points, _ = datasets.torus().sample(2000, seed=15)
    normals = estimate_normals(points, k=12)
    _, parent = orient_normals(points, normals, k=12, return_tree=True)
    child = np.flatnonzero(parent >= 0)
    tree_cos = np.abs(np.einsum("ij,ij->i", normals[child], normals[parent[child]]))
    from scipy.spatial import cKDTree

    _, nbr = cKDTree(points).query(points, k=12)
    graph_cos = np.abs(np.einsum("ij,ikj->ik", normals, normals[nbr[:, 1:]]))
    assert np.mean(1 - tree_cos) < np.mean(1 - graph_cos)


def test_orientation_toward_viewpoint_and_direction():
    points, exact = datasets.sphere().sample(1000, seed=16)
    unoriented = estimate_normals(points, k=10) * random_signs(len(points), 17)
    out = orient_normals(points, unoriented, viewpoint=(0.0, 0.0, 0.0))
    assert np.all(np.einsum("ij,ij->i", out, -points) >= 0)     # all face the centre
    up = orient_normals(points, unoriented, toward=(0.0, 0.0, 2.0))
    assert np.all(up[:, 2] >= 0)
    visible = points[:, 2] > 0.3   # a scanner above sees the top cap: outward = toward it
    assert np.all(np.einsum("ij,ij->i", up[visible], exact[visible]) > 0)


def test_orientation_fails_across_thin_sheets():
    # two parallel sheets closer than the neighbourhood: propagation mixes them up
    # (a failure mode Hoppe et al. discuss); the scanner direction does not.
    rng = np.random.default_rng(18)
    uv = rng.uniform(-1, 1, size=(2000, 2))
    top = np.c_[uv[:1000], np.full(1000, 0.02)]
    bottom = np.c_[uv[1000:], np.full(1000, -0.02)]
    points = np.r_[top, bottom]
    exact = np.r_[np.tile([0, 0, 1.0], (1000, 1)), np.tile([0, 0, -1.0], (1000, 1))]
    normals = estimate_normals(points, k=12)
    oriented = orient_normals(points, normals, k=12)
    agree = np.einsum("ij,ij->i", oriented, exact) > 0
    assert 0.3 < agree.mean() < 0.7                 # one sheet is wrong: no consistent outward choice


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(normals=np.zeros((10, 3))), "zero-length"),
        (dict(normals=np.ones((9, 3))), "one row per point"),
        (dict(toward=(0, 0, 1), viewpoint=(0, 0, 0)), "at most one"),
        (dict(toward=(0, 0, 0)), "zero vector"),
        (dict(viewpoint=(0, np.nan, 0)), "finite"),
        (dict(k=2), "at least 3"),
    ],
)
def test_orient_normals_bad_input(kwargs, match):
    points = np.random.default_rng(0).normal(size=(10, 3))
    normals = kwargs.pop("normals", np.tile([0.0, 0.0, 1.0], (10, 1)))
    with pytest.raises(ValueError, match=match):
        orient_normals(points, normals, **kwargs)


def test_angle_errors():
    a = np.array([[0, 0, 1.0], [1, 0, 0], [0, 2.0, 0]])
    b = np.array([[0, 0, -3.0], [1, 1, 0], [0, 1.0, 0]])
    np.testing.assert_allclose(angle_errors(a, b), [np.pi, np.pi / 4, 0.0], atol=1e-12)
    np.testing.assert_allclose(angle_errors(a, b, oriented=False), [0.0, np.pi / 4, 0.0], atol=1e-12)


# ---------------------------------------------------------------- regressions (issue #7)

@pytest.mark.parametrize("scale", [2.0 ** 600, 1e200, 1e-200, 2.0 ** -600, 2.0 ** -1040])
def test_huge_and_tiny_coordinates_give_the_same_normals(scale):
    """At 1e200 the squared distances overflowed and the k-d tree query raised IndexError."""
    rng = np.random.default_rng(3)
    points = rng.random((60, 3)) * [1, 1, 0.05]
    reference = estimate_normals(points, k=8)
    normals = estimate_normals(points * scale, k=8)
    assert np.allclose(np.abs(np.einsum("ij,ij->i", normals, reference)), 1.0)
    oriented = orient_normals(points * scale, normals, k=8)
    assert np.allclose(np.abs(np.einsum("ij,ij->i", oriented, reference)), 1.0)
    viewed = orient_normals(points * scale, normals, viewpoint=[0.5 * scale, 0.5 * scale, scale])
    assert (viewed[:, 2] > 0).all()


def test_ordinary_coordinates_are_not_rescaled():
    """The power-of-two rescaling only touches extreme input: ordinary results stay bit for bit."""
    from surfrec_edu.foundations.normals import _rescaled

    points = np.random.default_rng(4).normal(size=(10, 3)) * 1e6
    assert _rescaled(points) is points
    assert np.abs(_rescaled(points * 1e200)).max() < 1.0
