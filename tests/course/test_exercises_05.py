"""The self-check of chapter 05's coding exercise accepts right answers only."""

import numpy as np
from scipy.spatial import Delaunay, Voronoi

from surfrec_edu.course import exercises


def my_crust(points):
    """The chapter's solution, restated: Voronoi filtering with scipy."""
    points = np.asarray(points, dtype=float)
    n = len(points)
    triangles = points[Delaunay(points).simplices]          # (m, 3, 2)
    a = triangles[:, 0]
    u, v = triangles[:, 1] - a, triangles[:, 2] - a
    d = 2 * (u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
    uu, vv = (u * u).sum(1), (v * v).sum(1)
    centers = a + np.column_stack([v[:, 1] * uu - u[:, 1] * vv, u[:, 0] * vv - v[:, 0] * uu]) / d[:, None]
    simplices = Delaunay(np.vstack([points, centers])).simplices
    sides = simplices[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    sides = np.sort(sides[(sides < n).all(axis=1)], axis=1)
    return np.unique(sides, axis=0)


def with_scipy_voronoi(points):
    """Another correct route: the Voronoi vertices from scipy.spatial.Voronoi."""
    points = np.asarray(points, dtype=float)
    n = len(points)
    simplices = Delaunay(np.vstack([points, Voronoi(points).vertices])).simplices
    sides = simplices[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    return np.unique(np.sort(sides[(sides < n).all(axis=1)], axis=1), axis=0)


def quiet(func):
    messages = []
    return exercises.check_crust(func, out=messages.append), messages


def test_solution_passes():
    ok, messages = quiet(my_crust)
    assert ok and "all 5 checks passed" in messages[-1]


def test_another_correct_method_passes():
    assert quiet(with_scipy_voronoi)[0]


def test_stub_fails_with_a_reminder():
    def stub(points):
        raise NotImplementedError

    ok, messages = quiet(stub)
    assert not ok and "not written yet" in messages[0]


def test_delaunay_edges_alone_fail():
    def delaunay_edges(points):
        simplices = Delaunay(points).simplices
        sides = simplices[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
        return np.unique(np.sort(sides, axis=1), axis=0)

    ok, messages = quiet(delaunay_edges)
    assert not ok and any("Hint" in m for m in messages)


def test_keeping_edges_with_one_sample_end_fails():
    def one_end(points):
        n = len(points)
        simplices = Delaunay(np.vstack([points, Voronoi(points).vertices])).simplices
        sides = simplices[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
        return np.unique(np.sort(sides[(sides < n).any(axis=1)], axis=1), axis=0)

    assert not quiet(one_end)[0]


def test_repeated_edges_fail():
    def repeated(points):
        edges = my_crust(points)
        return np.vstack([edges, edges[:1, ::-1]])

    assert not quiet(repeated)[0]


def test_the_polygon_of_neighbours_fails():
    def consecutive(points):
        n = len(points)
        return np.column_stack([np.arange(n), (np.arange(n) + 1) % n])

    assert not quiet(consecutive)[0]
