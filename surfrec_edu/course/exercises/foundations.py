"""Checks of the foundations' exercises (chapters 1-2)."""

import numpy as np

from ...foundations import mesh
from ...foundations.voronoi import circumcenters
from .checking import Case, run_checks

__all__ = ["check_count_boundary_loops", "check_circumcenter"]


# --------------------------------------------------------------------------
# Chapter 01: measuring reconstructions


def check_count_boundary_loops(func, *, out=print):
    """Check a reader's ``count_boundary_loops(faces)`` (exercise ``ex-01-boundary-loops``).

    ``func`` takes an ``(m, 3)`` int array of triangles and returns the
    number of boundary loops (closed curves of edges that lie in exactly one
    face) as an int. It is run on meshes with 0, 1, 2 and more holes (a
    closed sphere, a single triangle, a sphere with holes, an open cylinder,
    a Möbius strip, two separate discs, faces in shuffled order and with
    unused vertex numbers) and compared with
    :func:`surfrec_edu.mesh.boundary_loops`.

    Parameters
    ----------
    func : callable
    out : callable, optional
        Where feedback goes.

    Returns
    -------
    bool
        True when every case passes.
    """
    rng = np.random.default_rng(101)
    sphere = mesh.sphere_mesh(2)
    centroids = sphere.vertices[sphere.faces].mean(axis=1)
    far_apart = [int(np.argmax(centroids @ d)) for d in np.eye(3)]
    torus = mesh.torus_mesh(n=12, m=6)
    ring = np.flatnonzero(np.isin(torus.faces, np.arange(6)).any(axis=1))  # faces at u = 0
    cylinder = np.delete(torus.faces, ring, axis=0)
    disc = sphere.faces[centroids[:, 2] > 0.6]
    two_discs = np.vstack([disc, disc + len(sphere.vertices)])
    meshes = [
        ("a closed icosphere", sphere.faces,
         "A closed mesh has no boundary edges at all, so no loops: the answer is 0."),
        ("a single triangle", np.array([[0, 1, 2]]),
         "The three edges of a lone triangle each lie in one face: they form one loop."),
        ("an icosphere with one face removed", sphere.faces[1:],
         "Boundary edges are the edges used by exactly one face."),
        ("an icosphere with three faces far apart removed", np.delete(sphere.faces, far_apart, axis=0),
         "Each hole is one loop: count the connected pieces the boundary edges form, not the "
         "boundary edges themselves."),
        ("an open cylinder (a torus cut along a ring)", cylinder,
         "A cylinder has two boundary circles."),
        ("a Möbius strip", mesh.mobius_mesh(10).faces,
         "A Möbius strip's boundary is a single curve that runs around twice."),
        ("two separate discs", two_discs,
         "Two separate pieces, each with one boundary circle."),
        ("a sphere with holes, faces shuffled, vertices renumbered",
         (3 * rng.permutation(np.delete(sphere.faces, far_apart[:2], axis=0)) + 5),
         "Do not assume the vertex numbers are 0 .. n-1 or that faces come in any order."),
    ]
    cases = []
    for describe, faces, hint in meshes:
        faces = np.asarray(faces, dtype=np.int64)
        expected = len(mesh.boundary_loops(faces))
        cases.append(Case(describe, (faces.copy(),), expected,
                          lambda got, want: int(got) == want and np.ndim(got) == 0, hint))
    return run_checks(func, cases, name="count_boundary_loops", out=out)


# --------------------------------------------------------------------------
# Chapter 02: Voronoi diagrams and Delaunay triangulations


def _close_to_scale(scale):
    def compare(got, expected):
        got = np.asarray(got, dtype=float)
        return got.shape == np.shape(expected) and np.allclose(got, expected, rtol=1e-7,
                                                               atol=1e-9 * scale)
    return compare


def check_circumcenter(func, *, out=print):
    """Check a reader's ``circumcenter(a, b, c)`` (exercise ``ex-02-circumcenter``).

    ``func`` takes three points of the plane, each array_like of shape (2,),
    and returns the centre of the circle through them, shape (2,). It is run
    on triangles of several shapes (right, obtuse, equilateral, tiny, far from
    the origin, listed clockwise) and compared with
    :func:`surfrec_edu.voronoi.circumcenters`.

    Parameters
    ----------
    func : callable
    out : callable, optional
        Where feedback goes.

    Returns
    -------
    bool
        True when every case passes.
    """
    rng = np.random.default_rng(2024)
    triangles = [
        ("a right triangle", [[1.0, 1.0], [5.0, 1.0], [1.0, 4.0]],
         "Thales: a right triangle's circumcentre is the midpoint of its hypotenuse."),
        ("an obtuse triangle", [[0.0, 0.0], [6.0, 0.0], [2.0, 1.0]],
         "The circumcentre of an obtuse triangle lies outside it. Is your point equidistant "
         "from the three vertices, or is it a centroid or incentre?"),
        ("an equilateral triangle", [[0.0, 0.0], [2.0, 0.0], [1.0, np.sqrt(3.0)]],
         "For an equilateral triangle every centre coincides: (1, 1/sqrt(3))."),
        ("the same triangle listed clockwise", [[1.0, 1.0], [1.0, 4.0], [5.0, 1.0]],
         "The answer must not depend on the order of the vertices: check the sign of your "
         "denominator."),
        ("a random triangle", rng.normal(size=(3, 2)).tolist(),
         "Write |x - a|^2 = |x - b|^2 = |x - c|^2 and subtract: two linear equations in x."),
        ("a tiny triangle (size 1e-6)", (1e-6 * rng.random((3, 2))).tolist(),
         "Work with differences b - a and c - a, not with absolute thresholds."),
        ("a triangle far from the origin", (rng.random((3, 2)) + [250.0, -400.0]).tolist(),
         "Solve for the centre relative to one vertex, then add that vertex back."),
    ]
    cases = []
    for describe, vertices, hint in triangles:
        vertices = np.asarray(vertices)
        scale = float(np.ptp(vertices, axis=0).max())
        expected = circumcenters(vertices, [[0, 1, 2]])[0]
        cases.append(Case(describe, tuple(vertices), expected, _close_to_scale(scale), hint))
    return run_checks(func, cases, name="circumcenter", out=out)
