"""The self-check of chapter 03's coding exercise accepts right answers only."""

import numpy as np

from surfrec_edu.foundations import voronoi
from surfrec_edu.course import exercises


def farthest_vertex_distance(points):
    """The chapter's solution: the largest circumradius among the simplices at each site."""
    tri = voronoi.delaunay(points)
    radii = voronoi.circumradii(tri.points, tri.simplices)
    indptr, simplices = voronoi.site_voronoi_vertices(tri)
    farthest = np.maximum.reduceat(radii[simplices], indptr[:-1])
    return np.where(voronoi.hull_sites(tri), np.inf, farthest)


def by_a_loop(points):
    """A different correct method: a plain loop over the sites."""
    tri = voronoi.delaunay(points)
    centers = voronoi.circumcenters(tri.points, tri.simplices)
    hull = voronoi.hull_sites(tri)
    out = np.full(len(points), np.inf)
    for i in np.flatnonzero(~hull):
        mine = np.any(tri.simplices == i, axis=1)
        out[i] = np.linalg.norm(centers[mine] - tri.points[i], axis=1).max()
    return out


def quiet(func):
    messages = []
    return exercises.check_farthest_vertex_distance(func, out=messages.append), messages


def test_solution_passes():
    ok, messages = quiet(farthest_vertex_distance)
    assert ok and "all 5 checks passed" in messages[-1]


def test_another_correct_method_passes():
    assert quiet(by_a_loop)[0]


def test_stub_fails_with_a_reminder():
    def stub(points):
        raise NotImplementedError

    ok, messages = quiet(stub)
    assert not ok and "not written yet" in messages[0]


def test_wrong_answers_fail():
    nearest = lambda p: np.where(voronoi.hull_sites(voronoi.delaunay(p)), np.inf,   # noqa: E731
                                 np.minimum.reduceat(*_radii_by_site(p)))
    no_hull = lambda p: np.maximum.reduceat(*_radii_by_site(p))                     # noqa: E731
    for wrong in (nearest, no_hull):
        ok, messages = quiet(wrong)
        assert not ok and "is not right yet" in messages[0]


def _radii_by_site(points):
    tri = voronoi.delaunay(points)
    radii = voronoi.circumradii(tri.points, tri.simplices)
    indptr, simplices = voronoi.site_voronoi_vertices(tri)
    return radii[simplices], indptr[:-1]
