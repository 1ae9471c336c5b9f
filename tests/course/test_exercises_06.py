"""The self-check of chapter 06's coding exercise accepts right answers only."""

import numpy as np
from scipy.spatial import Delaunay, cKDTree

from surfrec_edu.course import exercises


def gabriel_graph(points):
    """The chapter's solution, restated: Delaunay edges with an empty diametral disc."""
    points = np.asarray(points, dtype=float)
    simplices = Delaunay(points).simplices
    edges = np.unique(np.sort(simplices[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1), axis=0)
    p, q = points[edges[:, 0]], points[edges[:, 1]]
    nearest, _ = cKDTree(points).query((p + q) / 2)
    return edges[nearest >= 0.5 * np.linalg.norm(p - q, axis=1) * (1 - 1e-9)]


def by_opposite_angles(points):
    """Another correct route: both angles opposite the edge are at most 90 degrees."""
    points = np.asarray(points, dtype=float)
    tri = Delaunay(points)
    bad = set()
    edges = set()
    for simplex in tri.simplices:
        for k in range(3):
            i, j, o = simplex[k], simplex[(k + 1) % 3], simplex[(k + 2) % 3]
            edge = (min(i, j), max(i, j))
            edges.add(edge)
            if np.dot(points[i] - points[o], points[j] - points[o]) < -1e-12:
                bad.add(edge)
    return np.array(sorted(edges - bad))


def quiet(func):
    messages = []
    return exercises.check_gabriel_graph(func, out=messages.append), messages


def test_solution_passes():
    ok, messages = quiet(gabriel_graph)
    assert ok and "all 4 checks passed" in messages[-1]


def test_another_correct_method_passes():
    assert quiet(by_opposite_angles)[0]


def test_stub_fails_with_a_reminder():
    def stub(points):
        raise NotImplementedError

    ok, messages = quiet(stub)
    assert not ok and "not written yet" in messages[0]


def test_all_delaunay_edges_fail():
    def delaunay_edges(points):
        simplices = Delaunay(points).simplices
        return np.unique(np.sort(simplices[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1), axis=0)

    ok, messages = quiet(delaunay_edges)
    assert not ok and any("Hint" in m for m in messages)


def test_a_disc_too_small_fails():
    def half_radius(points):
        points = np.asarray(points, dtype=float)
        simplices = Delaunay(points).simplices
        edges = np.unique(np.sort(simplices[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1), axis=0)
        p, q = points[edges[:, 0]], points[edges[:, 1]]
        nearest, _ = cKDTree(points).query((p + q) / 2)
        return edges[nearest >= 0.25 * np.linalg.norm(p - q, axis=1)]

    assert not quiet(half_radius)[0]
