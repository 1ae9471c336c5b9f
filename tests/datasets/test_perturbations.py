"""Tests of surfrec_edu.datasets.perturbations: noise, outliers, uneven density, duplicates."""

import warnings

import numpy as np
import pytest

from surfrec_edu import datasets as ds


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
