"""Checks of the exercises on curves in the plane (chapters 3-6)."""

import numpy as np

from ... import datasets
from ...curves import crust2d, sampling
from ...curves.alpha_shapes import alpha_filtration
from ...curves.medial_axis import poles
from .checking import Case, run_checks

__all__ = ["check_farthest_vertex_distance", "check_ellipse_lfs", "check_crust",
           "check_gabriel_graph"]


# --------------------------------------------------------------------------
# Chapter 03: the medial axis and poles


def check_farthest_vertex_distance(func, *, out=print):
    """Check a reader's ``farthest_vertex_distance(points)`` (exercise ``ex-03-farthest-vertex``).

    ``func`` takes sites ``points`` of shape (n, d), d = 2 or 3, and returns,
    for every site, the distance to the farthest vertex of its Voronoi cell:
    shape (n,), ``inf`` for the sites on the convex hull (unbounded cells).
    It is run on random sites in the square and the cube, on a curve sample
    and on a torus sample, and compared with :func:`surfrec_edu.medial_axis.poles`.

    Returns
    -------
    bool
        True when every case passes.
    """
    rng = np.random.default_rng(303)
    point_sets = [
        ("12 random sites in the square", rng.random((12, 2)),
         "The vertices of a site's Voronoi cell are the circumcentres of the Delaunay triangles "
         "at that site, and the site lies on each of their circumcircles."),
        ("300 random sites in the square", rng.random((300, 2)),
         "Group the (site, simplex) incidences by site and take the largest circumradius."),
        ("200 samples of an ellipse", datasets.ellipse(2.0, 1.0).sample(200, random=True,
                                                                          seed=3).points,
         "Every sample of a convex curve is on the convex hull: all answers are inf."),
        ("60 random sites in the cube", rng.random((60, 3)),
         "In 3D the simplices are tetrahedra; the same reasoning holds."),
        ("800 samples of a torus", datasets.torus(1.0, 0.4).sample(800, seed=4).points,
         "Sites on the convex hull have unbounded cells: return inf for them "
         "(voronoi.hull_sites finds them)."),
    ]
    cases = []
    for describe, points, hint in point_sets:
        result = poles(points, far=1e12)
        expected = np.where(result.unbounded, np.inf, result.radius_plus)
        cases.append(Case(describe, (points.copy(),), expected, hint=hint))
    return run_checks(func, cases, name="farthest_vertex_distance", out=out)


# --------------------------------------------------------------------------
# Chapter 04: local feature size and r-sampling


def check_ellipse_lfs(func, *, out=print):
    """Check a reader's ``ellipse_lfs(a, b, t)`` (exercise ``ex-04-ellipse-lfs``).

    ``func`` takes the semi-axes ``a`` (along x) and ``b`` (along y) and an
    array of parameters ``t``, and returns the local feature size of the
    ellipse ``(a cos t, b sin t)`` at those points, an array of the shape of
    ``t``. It is compared with the exact
    :meth:`surfrec_edu.datasets.Ellipse.local_feature_size`.

    Returns
    -------
    bool
        True when every case passes.
    """
    rng = np.random.default_rng(404)
    shapes = [
        ("a = 2, b = 1 at the four vertices", 2.0, 1.0, np.array([0, np.pi / 2, np.pi, 3 * np.pi / 2]),
         "At (a, 0) the answer is the radius of curvature b^2 / a; at (0, b) it is b."),
        ("a = 3, b = 1 at random parameters", 3.0, 1.0, rng.uniform(0, 2 * np.pi, 50),
         "The medial axis is the segment between (-(a^2 - b^2)/a, 0) and ((a^2 - b^2)/a, 0): "
         "project the point onto it (clip!) and measure the distance."),
        ("a tall ellipse, a = 0.5, b = 2", 0.5, 2.0, rng.uniform(0, 2 * np.pi, 50),
         "When b > a the major axis is vertical: the medial axis lies on the y axis."),
        ("a circle, a = b = 1.5", 1.5, 1.5, rng.uniform(0, 2 * np.pi, 20),
         "For a circle the medial axis is the centre, so lfs is the radius."),
        ("a thin ellipse, a = 1, b = 0.05, t on a 2-D grid", 1.0, 0.05,
         rng.uniform(0, 2 * np.pi, (4, 5)),
         "Keep the shape of t: work elementwise with NumPy."),
    ]
    cases = []
    for describe, a, b, t, hint in shapes:
        expected = datasets.ellipse(a, b).local_feature_size(t)
        cases.append(Case(describe, (a, b, t.copy()), expected, hint=hint))
    return run_checks(func, cases, name="ellipse_lfs", out=out)


# --------------------------------------------------------------------------
# Chapters 05 and 06: the crust and alpha shapes


def _same_edge_set(got, expected):
    got = np.asarray(got)
    if got.ndim != 2 or got.shape[1:] != (2,) or not np.issubdtype(got.dtype, np.integer):
        return False
    if len(got) != len(np.unique(np.sort(got, axis=1), axis=0)):
        return False                                    # an edge listed twice
    return _edge_set(got) == _edge_set(expected)


def _edge_set(edges):
    return set(map(tuple, np.sort(np.asarray(edges).reshape(-1, 2), axis=1).tolist()))


def check_crust(func, *, out=print):
    """Check a reader's ``my_crust(points)`` (exercise ``ex-05-crust``).

    ``func`` takes samples, an array of shape (n, 2), and returns the crust
    edges, an integer array of shape (m, 2) of index pairs into the samples,
    each edge once, in any order and orientation. It is run on fresh samples
    (curve samples dense and sparse, two curves at once, random points) and
    compared with :func:`surfrec_edu.crust2d.crust`.

    Returns
    -------
    bool
        True when every case passes.
    """
    rng = np.random.default_rng(505)
    ellipse = datasets.ellipse(2.0, 1.0)
    wavy = datasets.fourier_curve(55, amplitude=0.4)
    inner = datasets.fourier_curve(56, amplitude=0.2, scale=0.35)
    nested = np.vstack([sampling.r_sample(wavy, 0.2, seed=1)[0],
                        sampling.r_sample(inner, 0.1, seed=2)[0]])
    samples = [
        ("a 0.2-sample of an ellipse", sampling.r_sample(ellipse, 0.2, seed=3)[0],
         "Triangulate the samples together with their Voronoi vertices (the circumcentres "
         "of the samples' Delaunay triangles), then keep the edges between two samples."),
        ("a 0.25-sample of a wavy curve", sampling.r_sample(wavy, 0.25, seed=4)[0],
         "Edges whose ends are both samples have both indices below len(points), if you "
         "stacked the samples first."),
        ("a sparse sample (the crust is not a polygon here)", wavy.sample(9, random=True, seed=5).points,
         "Do not assume the answer is a closed polygon: compute the crust, whatever it is."),
        ("two nested curves", nested,
         "Nothing in the algorithm counts the curves: the same steps work for any number."),
        ("40 random points in the square", rng.random((40, 2)),
         "Each edge once: an edge shared by two triangles must not appear twice."),
    ]
    cases = [Case(describe, (points.copy(),), crust2d.crust(points), _same_edge_set, hint)
             for describe, points, hint in samples]
    return run_checks(func, cases, name="my_crust", out=out)


def check_gabriel_graph(func, *, out=print):
    """Check a reader's ``gabriel_graph(points)`` (exercise ``ex-06-gabriel``).

    ``func`` takes points, an array of shape (n, 2), and returns the edges of
    their Gabriel graph: the pairs whose diametral disc (the disc with the
    pair as a diameter) has no other point strictly inside; an integer array
    of shape (m, 2), each edge once, in any order. It is compared with the
    unattached edges of :func:`surfrec_edu.alpha_shapes.alpha_filtration`.

    Returns
    -------
    bool
        True when every case passes.
    """
    rng = np.random.default_rng(606)
    t = np.sort(rng.uniform(0, 2 * np.pi, 60))
    clusters = np.vstack([rng.normal(c, 0.05, size=(20, 2)) for c in ([0, 0], [1, 0.2], [0.4, 1])])
    samples = [
        ("30 random points in the square", rng.random((30, 2)),
         "Every Gabriel edge is a Delaunay edge: take the Delaunay edges as candidates."),
        ("60 points on a circle, unevenly spaced", np.column_stack([np.cos(t), np.sin(t)]),
         "Test the disc with the edge as diameter: centre the midpoint, radius half the length."),
        ("three clusters", clusters,
         "A point on the circle itself (a right angle) does not count as inside."),
        ("200 random points far from the origin", rng.random((200, 2)) * 10 + [500.0, -300.0],
         "Check the diametral disc against all points, or against the two opposite vertices "
         "of the edge's Delaunay triangles."),
    ]
    cases = []
    for describe, points, hint in samples:
        f = alpha_filtration(points)
        cases.append(Case(describe, (points.copy(),), f.edges[~f.edge_attached], _same_edge_set,
                          hint))
    return run_checks(func, cases, name="gabriel_graph", out=out)
