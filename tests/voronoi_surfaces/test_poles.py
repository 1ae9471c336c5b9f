"""The poles module's steps (the search itself is tested in tests/curves/test_medial_axis.py)."""

import numpy as np
import pytest

from surfrec_edu import datasets
from surfrec_edu.curves import medial_axis
from surfrec_edu.foundations import voronoi
from surfrec_edu.voronoi_surfaces import poles as pole_module


def test_medial_axis_re_exports_the_poles():
    assert medial_axis.poles is pole_module.poles
    assert medial_axis.Poles is pole_module.Poles
    assert medial_axis.angle_to_normals is pole_module.angle_to_normals


@pytest.mark.parametrize("seed", range(5))
def test_segment_argmax_is_the_first_largest_per_segment(seed):
    rng = np.random.default_rng(seed)
    sizes = rng.integers(1, 9, size=40)
    indptr = np.r_[0, np.cumsum(sizes)]
    values = rng.integers(0, 5, size=indptr[-1]).astype(float)   # ties on purpose
    position, best = pole_module.segment_argmax(values, indptr)
    for i in range(len(sizes)):
        segment = values[indptr[i]:indptr[i + 1]]
        assert best[i] == segment.max()
        assert position[i] == indptr[i] + int(np.argmax(segment))


def test_hull_normals_point_outward_on_a_convex_sample():
    points = datasets.sphere().sample(300, seed=2).points
    total = pole_module.hull_normals(voronoi.delaunay(points))
    cosine = np.einsum("ij,ij->i", total, points) / (
        np.linalg.norm(total, axis=1) * np.linalg.norm(points, axis=1))
    assert cosine.min() > 0.95


@pytest.mark.parametrize("seed", range(3))
def test_clip_poles_keeps_near_poles_and_bounds_far_ones(seed):
    rng = np.random.default_rng(seed)
    n = 50
    points = rng.normal(size=(n, 3))
    centers = points + rng.normal(size=(n, 3)) * rng.uniform(0.1, 10, size=(n, 1))
    radii = np.linalg.norm(centers - points, axis=1)
    direction = (centers - points) / radii[:, None]
    index = np.where(rng.random(n) < 0.2, -1, np.arange(n))     # some at infinity
    limit = 3.0
    pole, radius, clipped = pole_module.clip_poles(points, index, direction, centers, radii,
                                                    limit)
    assert np.all(radius <= limit)
    assert np.array_equal(clipped, (index < 0) | (radii > limit))
    kept = ~clipped
    assert np.array_equal(pole[kept], centers[index[kept]])
    assert np.allclose(np.linalg.norm(pole - points, axis=1), radius)
    assert np.allclose((pole[clipped] - points[clipped]) / limit, direction[clipped])
