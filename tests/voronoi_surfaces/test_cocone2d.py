"""The 2D cocone (voronoi_surfaces.cocone2d) that chapter 8's figure draws.

It lives with the course tests because chapter 8's picture is its only
user; the properties are those of the algorithm, on generated curves.
"""

import functools

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.collections import LineCollection

from surfrec_edu import datasets
from surfrec_edu.course import plotting
from surfrec_edu.curves import sampling
from surfrec_edu.voronoi_surfaces.cocone2d import cocone_edges


def _edge_set(edges):
    return {tuple(sorted(e)) for e in np.asarray(edges).tolist()}


@functools.lru_cache(maxsize=None)
def _random_curve_sample(seed, r=0.2):
    """An r-sample of a random smooth closed curve and its polygon's edges."""
    curve = datasets.fourier_curve(seed, amplitude=0.3)
    points, t = sampling.r_sample(curve, r, seed=seed)
    order = np.argsort(t)
    return points, _edge_set(np.c_[order, np.roll(order, -1)])


@pytest.mark.parametrize("seed", range(4))
def test_a_dense_sample_of_a_smooth_curve_gives_its_polygon(seed):
    points, polygon = _random_curve_sample(seed)
    edges, poles = cocone_edges(points, np.pi / 8)
    assert _edge_set(edges) == polygon
    assert edges.dtype == np.int64 and edges.shape[1] == 2
    assert poles.normal_plus.shape == points.shape


@pytest.mark.parametrize("seed", range(3))
def test_the_edges_do_not_change_under_a_similarity(seed):
    rng = np.random.default_rng(seed)
    points = datasets.fourier_curve(seed + 10, amplitude=0.3).sample(60).points
    angle = rng.uniform(0, 2 * np.pi)
    rotation = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    moved = rng.uniform(0.01, 100) * points @ rotation.T + rng.normal(size=2) * 10
    theta = rng.uniform(0.1, 0.6)
    assert _edge_set(cocone_edges(moved, theta).edges) == \
        _edge_set(cocone_edges(points, theta).edges)


def test_a_wider_cocone_keeps_every_edge_a_narrower_one_keeps():
    points = datasets.fourier_curve(7, amplitude=0.3).sample(25).points
    narrow = _edge_set(cocone_edges(points, 0.2).edges)
    wide = _edge_set(cocone_edges(points, 1.2).edges)
    assert narrow <= wide


@pytest.mark.parametrize("theta, error", [(0.0, ValueError), (np.pi / 2, ValueError),
                                          (-0.1, ValueError), (np.nan, ValueError),
                                          ("pi/8", TypeError)])
def test_a_bad_angle_is_refused(theta, error):
    points = datasets.ellipse(2.0, 1.0).sample(20).points
    with pytest.raises(error, match="theta"):
        cocone_edges(points, theta)


def test_bad_points_are_refused():
    with pytest.raises(ValueError):
        cocone_edges(np.zeros((5, 3)), np.pi / 8)


def test_the_figure_draws_the_edges_the_algorithm_returns():
    points, _ = _random_curve_sample(3)
    edges = cocone_edges(points, np.pi / 8).edges
    ax = plotting.plot_cocone_2d(points, np.pi / 8)
    drawn = [c for c in ax.collections if isinstance(c, LineCollection)
             and c.get_label() == "edges whose dual meets both cocones"]
    assert len(drawn) == 1
    segments = np.asarray(drawn[0].get_segments())
    assert np.allclose(segments, points[edges])
    plt.close(ax.figure)
