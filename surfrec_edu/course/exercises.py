"""Self-checks for the coding exercises of the chapters.

Each coding exercise has a ``check_<name>(func)`` here. It runs the reader's
function on fresh cases (not the ones shown in the chapter), compares the
result with the package's own answer, and prints friendly feedback: what was
expected, what came back and a hint, without revealing the solution. It
returns ``True`` when every case passes, so a test can assert that the
chapter's solution passes its own check and that a stub does not.

A stub that still raises ``NotImplementedError`` gets a reminder, not a
traceback, so a student notebook runs to its end.
"""

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

__all__ = ["Case", "run_checks", "cases_from", "allclose_up_to_order"]


@dataclass
class Case:
    """One test case of a coding exercise.

    Attributes
    ----------
    describe : str
        How the case is named in feedback ("4 random points in the plane").
    args : tuple
        Positional arguments for the reader's function.
    expected : Any
        The right answer.
    compare : callable, optional
        ``compare(got, expected) -> bool``; ``numpy.allclose`` on arrays by
        default.
    hint : str, optional
        Shown when this case fails.
    """

    describe: str
    args: tuple
    expected: Any
    compare: Callable[[Any, Any], bool] | None = None
    hint: str = ""


def _default_compare(got, expected):
    got = np.asarray(got)
    expected = np.asarray(expected)
    return got.shape == expected.shape and np.allclose(got, expected, rtol=1e-7, atol=1e-9)


def allclose_up_to_order(got, expected):
    """True if two arrays hold the same rows, in any order (edges, triangles)."""
    got = np.asarray(got)
    expected = np.asarray(expected)
    if got.shape != expected.shape:
        return False
    return np.allclose(np.sort(np.sort(got, axis=1), axis=0), np.sort(np.sort(expected, axis=1), axis=0))


def cases_from(reference, examples, **tolerance):
    """Cases whose expected answers the reference solution computes.

    Parameters
    ----------
    reference : callable
        The private reference implementation, called as ``reference(*args)``.
    examples : iterable of (str, tuple, str)
        ``(describe, args, hint)`` for each case.
    **tolerance
        ``rtol`` / ``atol`` for :func:`numpy.allclose`; an answer must also
        have the expected shape.

    Returns
    -------
    list of Case
    """
    def same_array(got, want):
        return np.shape(got) == np.shape(want) and np.allclose(got, want, **tolerance)

    return [Case(describe, args, reference(*args), same_array, hint)
            for describe, args, hint in examples]


def _short(value, limit=300):
    text = np.array2string(value, precision=4, threshold=12) if isinstance(value, np.ndarray) else repr(value)
    return text if len(text) <= limit else text[:limit] + " ..."


def run_checks(func, cases, *, name, out=print):
    """Run ``func`` on every case and print feedback.

    Parameters
    ----------
    func : callable
        The reader's function.
    cases : iterable of Case
    name : str
        The exercise's name, used in the feedback.
    out : callable, optional
        Where feedback goes (``print`` by default).

    Returns
    -------
    bool
        True when every case passed.
    """
    cases = list(cases)
    for number, case in enumerate(cases, start=1):
        try:
            got = func(*case.args)
        except NotImplementedError:
            out(f"{name}: not written yet. Replace `raise NotImplementedError` with your code "
                "and run this cell again.")
            return False
        except Exception as error:  # the reader's code failed: say how, gently
            out(f"{name}: case {number} ({case.describe}) raised {type(error).__name__}: {error}")
            if case.hint:
                out(f"  Hint: {case.hint}")
            return False
        compare = case.compare or _default_compare
        try:
            ok = bool(compare(got, case.expected))
        except Exception:
            ok = False
        if not ok:
            out(f"{name}: case {number} ({case.describe}) is not right yet.")
            out(f"  expected: {_short(np.asarray(case.expected) if isinstance(case.expected, (list, tuple)) else case.expected)}")
            out(f"  got:      {_short(got)}")
            if case.hint:
                out(f"  Hint: {case.hint}")
            return False
    out(f"{name}: all {len(cases)} checks passed. Well done!")
    return True


# --------------------------------------------------------------------------
# Chapter 02: Voronoi diagrams and Delaunay triangulations

__all__ += ["check_circumcenter"]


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
    from ..foundations.voronoi import circumcenters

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


# --------------------------------------------------------------------------
# Chapter 14: marching cubes

__all__ += ["check_cube_index"]


def _same_integers(got, expected):
    got = np.asarray(got)
    expected = np.asarray(expected)
    return (got.shape == expected.shape and np.issubdtype(got.dtype, np.integer)
            and np.array_equal(got.astype(np.int64), expected.astype(np.int64)))


def check_cube_index(func, *, out=print):
    """Check a reader's ``cube_index(volume, level)`` (exercise ``ex-14-cube-index``).

    The function must return, for a volume of shape ``(nx, ny, nz)``, an
    integer array of shape ``(nx - 1, ny - 1, nz - 1)`` whose entry
    ``(i, j, k)`` has bit ``c`` set when the sample at corner ``c`` of that
    cell, ``(i + (c & 1), j + (c >> 1 & 1), k + (c >> 2 & 1))``, is greater
    than ``level``.

    Parameters
    ----------
    func : callable
        ``func(volume, level) -> ndarray``.
    out : callable, optional
        Where feedback goes.

    Returns
    -------
    bool
        True when every case passes.
    """
    from ..scans.marching_cubes import cube_indices

    rng = np.random.default_rng(1414)
    single = np.zeros((2, 2, 2))
    single[1, 0, 1] = 1.0                       # corner 1 + 4 = 5: bit 5, index 32
    tie = np.array([[[0.5, 0.0], [0.0, 0.0]], [[0.0, 0.0], [0.0, 1.0]]])  # corner 0 equals level
    volumes = [
        ("one cell, only corner 5 = (1, 0, 1) above the level", single, 0.5,
         "Corner c sits at offsets (c & 1, c >> 1 & 1, c >> 2 & 1): bit 0 is the offset along "
         "axis 0. Corner (1, 0, 1) is corner 5, so the index is 2**5 = 32."),
        ("one cell with a sample exactly at the level", tie, 0.5,
         "A sample equal to the level counts as below it: use `>`, not `>=`."),
        ("a random 3 x 4 x 5 volume", rng.normal(size=(3, 4, 5)), 0.2,
         "The result has one entry per cell: shape (nx - 1, ny - 1, nz - 1)."),
        ("a random 2 x 3 x 6 volume (different sizes along each axis)",
         rng.normal(size=(2, 3, 6)), -0.3,
         "Check that axis 0 of the volume gives bit 0, axis 1 bit 1 and axis 2 bit 2."),
        ("a volume entirely above the level", rng.uniform(1, 2, size=(3, 3, 3)), 0.0,
         "Every corner positive: every cell has index 255."),
        ("a larger random volume", rng.normal(size=(7, 6, 5)), 0.0,
         "Slices such as volume[1:, :-1, 1:] give one corner of every cell at once."),
    ]
    cases = [Case(describe, (volume, level), cube_indices(volume, level), _same_integers, hint)
             for describe, volume, level, hint in volumes]
    return run_checks(func, cases, name="cube_index", out=out)


# --------------------------------------------------------------------------
# Chapter 01: Measuring reconstructions

__all__ += ["check_count_boundary_loops"]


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
    from ..foundations import mesh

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
# Chapter 03: the medial axis and poles

__all__ += ["check_farthest_vertex_distance"]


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
    from .. import datasets
    from ..curves.medial_axis import poles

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

__all__ += ["check_ellipse_lfs"]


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
    from .. import datasets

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

__all__ += ["check_crust", "check_gabriel_graph"]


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
    from ..curves import crust2d, sampling
    from .. import datasets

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
    from ..curves.alpha_shapes import alpha_filtration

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


# --------------------------------------------------------------------------
# Chapter 11: ICP and the closed-form rigid fit

__all__ += ["check_best_rigid_transform"]


def _same_rigid_motion(got, expected):
    got = np.asarray(got, dtype=float)
    return got.shape == (4, 4) and np.allclose(got, expected, atol=1e-8)


def check_best_rigid_transform(func, *, out=print):
    """Check a reader's ``my_best_rigid_transform(a, b)`` (exercise ``ex-11-kabsch``).

    ``func`` takes corresponding points ``a`` and ``b`` of shape (n, 3) and
    returns the 4x4 rigid motion ``T`` (rotation ``R``, translation ``t``)
    minimising ``sum |R a_i + t - b_i|^2``. It is run on an exact motion, on
    noisy pairs, on a nearly planar set and on a mirrored set (where an
    unguarded SVD returns a reflection), and compared with
    :func:`surfrec_edu.icp.best_rigid_transform`.

    Returns
    -------
    bool
        True when every case passes.
    """
    from scipy.spatial.transform import Rotation

    from ..scans.icp import best_rigid_transform, transform_points

    rng = np.random.default_rng(1101)
    motion = np.eye(4)
    motion[:3, :3] = Rotation.from_rotvec([0.3, -0.5, 0.8]).as_matrix()
    motion[:3, 3] = [0.2, -1.0, 0.5]
    a1 = rng.normal(size=(20, 3))
    a2 = rng.normal(size=(200, 3)) * [2.0, 1.0, 0.5]
    a3 = rng.normal(size=(50, 3)) * [1.0, 1.0, 1e-3]
    a4 = rng.normal(size=(30, 3))
    pairs = [
        ("20 points moved by an exact rigid motion", a1, transform_points(motion, a1),
         "Subtract the centroids first; the rotation comes from the SVD of the 3x3 "
         "cross-covariance of the centred points."),
        ("200 noisy pairs", a2, transform_points(motion, a2) + 0.05 * rng.normal(size=a2.shape),
         "With noise there is no exact answer: return the least-squares one."),
        ("50 nearly coplanar points", a3, transform_points(motion, a3),
         "The smallest singular value is tiny here; the formula still works."),
        ("30 points and their mirror image", a4, a4 * [1.0, 1.0, -1.0] + 0.01 * rng.normal(size=a4.shape),
         "The best orthogonal matrix here is a reflection (det = -1). Flip the sign of the "
         "last column of V, the one of the smallest singular value, to get a rotation."),
    ]
    cases = [Case(describe, (a.copy(), b.copy()), best_rigid_transform(a, b), _same_rigid_motion, hint)
             for describe, a, b, hint in pairs]
    return run_checks(func, cases, name="my_best_rigid_transform", out=out)


# --------------------------------------------------------------------------
# Chapter 07: the crust in three dimensions

__all__ += ["check_triangle_pole_angles"]


def _pole_angles(points, faces, normals):
    p = points[faces]
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    v = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    return np.arccos(np.clip(np.abs(np.einsum("mj,mkj->mk", n, v[faces])), 0.0, 1.0))


def check_triangle_pole_angles(func, *, out=print):
    """Check a reader's ``triangle_pole_angles(points, faces, normals)`` (``ex-07-pole-angles``).

    ``func`` gets points ``(n, 3)``, triangles ``(m, 3)`` and unit pole
    vectors ``(n, 3)``, and returns the ``(m, 3)`` angles in radians between
    each triangle's normal line and the pole vector line at each corner. It
    is run on a flat triangle with vertical and tilted vectors, vectors of
    either sign, triangles listed in either orientation, and the candidate
    triangles and pole vectors of a crust of a small ellipsoid sample.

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
    from ..voronoi_surfaces import crust3d
    from .. import datasets
    from ..curves.medial_axis import poles

    flat = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    up = np.tile([0.0, 0.0, 1.0], (3, 1))
    tilt = np.array([[0.0, np.sin(0.3), np.cos(0.3)], [np.sin(0.5), 0.0, np.cos(0.5)],
                     [0.0, 0.0, 1.0]])
    one = np.array([[0, 1, 2]])
    rng = np.random.default_rng(707)
    pts = datasets.ellipsoid().sample(400, seed=7).points
    pts = pts - (pts.min(axis=0) + pts.max(axis=0)) / 2
    pole_data = poles(pts)
    candidates, _ = crust3d.crust_candidates(pts, pole_data)
    candidates = rng.permutation(candidates)[:200]
    signs = np.where(rng.random(len(pts)) < 0.5, -1.0, 1.0)[:, None]
    shape_hint = "Return one angle per triangle corner: an array of shape (m, 3)."
    examples = [
        ("a flat triangle with vertical pole vectors", (flat, one, up),
         "The normal of a triangle in the plane z = 0 is vertical: all angles are 0."),
        ("a flat triangle with tilted pole vectors", (flat, one, tilt),
         "The angle between two unit vectors is arccos of their dot product."),
        ("pole vectors pointing down", (flat, one, -tilt),
         "A pole vector may point in or out: compare lines, so use the absolute value "
         "of the dot product."),
        ("the same triangle listed clockwise", (flat, np.array([[0, 2, 1]]), tilt),
         "The orientation of the triangle must not matter either."),
        ("200 crust candidates of an ellipsoid sample, random signs",
         (pts, candidates, pole_data.normal_plus * signs), shape_hint),
    ]
    cases = cases_from(_pole_angles, examples, atol=1e-7)
    return run_checks(func, cases, name="triangle_pole_angles", out=out)


# --------------------------------------------------------------------------
# Chapter 17: Poisson surface reconstruction

__all__ += ["check_staggered_divergence"]


def _staggered_divergence(field, spacing):
    field = np.asarray(field, dtype=float)
    return sum(field[a] - np.roll(field[a], 1, axis=a) for a in range(3)) / spacing


def check_staggered_divergence(func, *, out=print):
    """Check a reader's ``divergence(field, spacing)`` (exercise ``ex-17-divergence``).

    ``field`` has shape ``(3, nx, ny, nz)``; component ``a`` sits half a cell
    along axis ``a`` past the nodes (as in
    :func:`surfrec_edu.poisson.splat_normals`). The divergence at node
    ``i`` is ``sum_a (field[a][i] - field[a][i - e_a]) / spacing`` on a
    periodic grid: the backward difference that pairs with the forward
    difference gradient.

    Parameters
    ----------
    func : callable
        ``func(field, spacing) -> ndarray of shape (nx, ny, nz)``.
    out : callable, optional
        Where feedback goes.

    Returns
    -------
    bool
        True when every case passes.
    """
    rng = np.random.default_rng(1717)
    one = np.zeros((3, 4, 4, 4))
    one[0, 1, 2, 3] = 1.0                        # flux through one face along x
    constant = np.ones((3, 5, 4, 3)) * np.array([1.0, -2.0, 0.5])[:, None, None, None]
    x = np.arange(6)
    ramp = np.zeros((3, 6, 5, 4))
    ramp[1] = np.sin(2 * np.pi * x / 6)[:, None, None] * np.ones((6, 5, 4))
    examples = [
        ("one nonzero x-component at node (1, 2, 3), spacing 1", (one, 1.0),
         "The face value leaves node (1, 2, 3) (+1 there) and enters node (2, 2, 3) (-1 there): "
         "subtract the value half a cell *before* the node, np.roll(f, 1, axis=a)."),
        ("a constant field: divergence zero", (constant, 0.5),
         "What flows into a node equals what flows out of it."),
        ("a y-component varying only along x: divergence zero", (ramp, 0.25),
         "Component a is differenced along axis a only."),
        ("a random field on a 5 x 4 x 6 grid, spacing 0.3", (rng.normal(size=(3, 5, 4, 6)), 0.3),
         "Divide by the spacing; the grid is periodic, so the first node's neighbour is the last."),
        ("a random field on a 7 x 3 x 4 grid, spacing 2", (rng.normal(size=(3, 7, 3, 4)), 2.0),
         "Return one value per node: shape (nx, ny, nz)."),
    ]
    cases = cases_from(_staggered_divergence, examples, atol=1e-9)
    return run_checks(func, cases, name="divergence", out=out)


# --------------------------------------------------------------------------
# Chapter 08: the cocone

__all__ += ["check_cocone_flatness"]


def _cocone_flatness(points, candidates, radius_plus):
    points = np.asarray(points, float)
    candidates = np.asarray(candidates, dtype=np.int64).reshape(-1, 3)
    q = points[candidates]
    a = np.linalg.norm(q[:, 1] - q[:, 2], axis=1)
    b = np.linalg.norm(q[:, 2] - q[:, 0], axis=1)
    c = np.linalg.norm(q[:, 0] - q[:, 1], axis=1)
    area2 = np.linalg.norm(np.cross(q[:, 1] - q[:, 0], q[:, 2] - q[:, 0]), axis=1)
    radius = a * b * c / (2 * area2)                 # R = abc / (4 area)
    widest = np.zeros(len(points))
    np.maximum.at(widest, candidates.ravel(), np.repeat(radius, 3))
    with np.errstate(divide="ignore"):
        return np.where(widest > 0, widest / np.asarray(radius_plus, float), np.inf)


def check_cocone_flatness(func, *, out=print):
    """Check a reader's ``cocone_flatness(points, candidates, radius_plus)`` (``ex-08-flatness``).

    ``func`` gets points ``(n, 3)``, candidate triangles ``(m, 3)`` and the
    polar radii ``|p+ - p|`` ``(n,)``, and returns the ``(n,)`` ratios: the
    largest circumradius of the candidates at each sample over its polar
    radius, ``inf`` at a sample on no candidate. It is run on one
    equilateral triangle, on two triangles of different sizes sharing a
    vertex, and on the cocone candidates and poles of a small ellipsoid
    sample.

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
    from ..voronoi_surfaces import cocone
    from .. import datasets
    from ..curves.medial_axis import poles

    tri = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, np.sqrt(3) / 2, 0], [5, 5, 5]])
    one = np.array([[0, 1, 2]])
    two_pts = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [-3, 0, 0], [0, -3, 0.5]])
    two = np.array([[0, 1, 2], [0, 3, 4]])
    pts = datasets.ellipsoid().sample(400, seed=8).points
    pts = pts - (pts.min(axis=0) + pts.max(axis=0)) / 2
    pole_data = poles(pts)
    mask, edges = cocone.cocone_candidates(pts, pole_data=pole_data)
    candidates = edges.facets[mask]
    rng = np.random.default_rng(808)
    candidates = rng.permutation(candidates)[: len(candidates) // 2]
    examples = [
        ("one equilateral triangle of side 1, and a point on no triangle",
         (tri, one, np.array([1.0, 2.0, 0.5, 1.0])),
         "The circumradius of a triangle with sides a, b, c is abc / (4 area); "
         "a sample on no candidate gets inf."),
        ("two triangles of different sizes sharing vertex 0", (two_pts, two, np.ones(5)),
         "At each sample take the LARGEST circumradius of the candidates around it."),
        ("half of the cocone candidates of a 400-point ellipsoid sample",
         (pts, candidates, pole_data.radius_plus),
         "Divide by the polar radius of the same sample; return one value per point."),
    ]
    cases = cases_from(_cocone_flatness, examples, rtol=1e-7)
    return run_checks(func, cases, name="cocone_flatness", out=out)


# --------------------------------------------------------------------------
# Chapter 10: range images

__all__ += ["check_grid_triangulation"]


def _same_grid_triangles(got, expected):
    """The same triangles as sets of corners, in any order and orientation."""
    got = np.asarray(got)
    if got.ndim != 2 or got.shape[1:] != (3,) or len(got) != len(expected):
        return False
    if len(got) == 0:
        return True
    return allclose_up_to_order(got, expected)


def check_grid_triangulation(func, *, out=print):
    """Check a reader's ``my_triangulate(points)`` (exercise ``ex-10-grid``).

    ``func`` takes a range grid ``points`` of shape (H, W, 3), NaN where a
    cell is empty, and returns the triangles ``(m, 3)`` of its grid
    triangulation, as indices into the valid cells numbered row by row: each
    square with four valid corners split along its shorter diagonal, each
    square with three valid corners one triangle, no discontinuity test.
    Triangles are compared as sets of corners (order and orientation free)
    with :func:`surfrec_edu.range_images.triangulate` with ``max_edge=inf``
    and ``max_angle=None``.

    Returns
    -------
    bool
        True when every case passes.
    """
    from ..scans.range_images import RangeImage, triangulate

    rng = np.random.default_rng(1010)

    def grid(rows, cols, bumps):
        x, y = np.meshgrid(np.arange(cols, dtype=float), np.arange(rows, dtype=float))
        return np.dstack([x, y, bumps * rng.uniform(-1, 1, (rows, cols))])

    full = grid(3, 4, 0.3)
    steep = grid(5, 5, 2.0)
    holes = grid(6, 7, 0.4)
    holes[rng.random((6, 7)) < 0.25] = np.nan
    sparse = grid(3, 3, 0.2)
    sparse[[0, 1, 1, 2], [1, 0, 2, 1]] = np.nan  # a checkerboard: two valid corners per square
    examples = [
        ("a full 3 x 4 grid, gentle bumps", full,
         "Each of the (H-1)(W-1) squares gives two triangles, cut along its shorter diagonal "
         "(measured in 3D); number the valid cells row by row."),
        ("a 5 x 5 grid with large depth changes", steep,
         "Compare the 3D lengths |a - d| and |b - c| of the two diagonals and cut along the shorter."),
        ("a 6 x 7 grid with random holes", holes,
         "A square with exactly three valid corners gives one triangle; vertex i is the i-th valid "
         "cell in row-major order (np.flatnonzero of the valid mask)."),
        ("a grid where no square has three valid corners", sparse,
         "No triangles: return an empty integer array of shape (0, 3)."),
    ]
    cases = []
    for describe, points, hint in examples:
        _, faces = triangulate(RangeImage(points), max_edge=np.inf, max_angle=None)
        cases.append(Case(describe, (points.copy(),), faces, _same_grid_triangles, hint))
    return run_checks(func, cases, name="my_triangulate", out=out)


# --------------------------------------------------------------------------
# Chapter 15: Hoppe's signed distance

__all__ += ["check_tangent_plane_distance"]


def _brute_tangent_distance(query, centers, normals):
    nearest = np.argmin(((query[:, None, :] - centers[None, :, :]) ** 2).sum(-1), axis=1)
    return np.einsum("ij,ij->i", query - centers[nearest], normals[nearest])


def check_tangent_plane_distance(func, *, out=print):
    """Check a reader's ``tangent_plane_distance(query, centers, normals)`` (``ex-15-tangent-distance``).

    ``func`` returns, for query points ``(m, d)``, the signed distance
    ``(x - o_i) . n_i`` to the tangent plane of the nearest centre ``o_i``
    (centres and unit normals ``(n, d)``). It is run on one plane, on random
    planes in 2D and 3D, on query points at the centres themselves, and on
    the samples of an ellipsoid, against a brute-force answer.

    Returns
    -------
    bool
        True when every case passes.
    """
    from .. import datasets

    rng = np.random.default_rng(1515)

    def unit(v):
        return v / np.linalg.norm(v, axis=1, keepdims=True)

    c1 = np.array([[0.0, 0.0, 0.0]])
    n1 = np.array([[0.0, 0.0, 1.0]])
    q1 = np.array([[0.3, -0.2, 0.5], [1.0, 2.0, -0.25]])
    c2, n2 = rng.normal(size=(30, 2)), unit(rng.normal(size=(30, 2)))
    q2 = rng.normal(size=(200, 2)) * 1.5
    c3, n3 = rng.normal(size=(50, 3)), unit(rng.normal(size=(50, 3)))
    q3 = rng.normal(size=(300, 3))
    c4, n4 = datasets.ellipsoid().sample(400, seed=15)
    q4 = c4 + 0.05 * rng.normal(size=c4.shape)
    examples = [
        ("one plane z = 0", (q1, c1, n1),
         "With one centre the answer is the height above its plane: (x - o) . n."),
        ("30 random lines in the plane", (q2, c2, n2),
         "Find the nearest centre of each query point (a k-d tree query), then "
         "take the dot product with that centre's normal."),
        ("50 random planes in space", (q3, c3, n3),
         "Keep the sign: points on the side the normal points to are positive."),
        ("query points at the centres", (c3.copy(), c3, n3),
         "A centre lies on its own plane: the distance there is 0."),
        ("400 ellipsoid samples, noisy queries", (q4, c4, n4),
         "Return one value per query point, an array of shape (m,)."),
    ]
    cases = cases_from(_brute_tangent_distance, examples, atol=1e-9)
    return run_checks(func, cases, name="tangent_plane_distance", out=out)


# --------------------------------------------------------------------------
# Chapter 19: ball pivoting

__all__ += ["check_ball_center"]


def _same_center(got, expected):
    if expected is None:
        return got is None
    if got is None:
        return False
    got = np.asarray(got, dtype=float)
    return got.shape == (3,) and np.allclose(got, expected, rtol=1e-7, atol=1e-9)


def check_ball_center(func, *, out=print):
    """Check a reader's ``ball_center(a, b, c, rho, up)`` (exercise ``ex-19-ball-center``).

    ``func`` gets three points ``a, b, c`` (each shape ``(3,)``), a radius
    ``rho`` and a direction ``up``, and returns the centre ``(3,)`` of the
    ball of radius ``rho`` whose sphere passes through the three points, on
    the side of the triangle's plane that ``up`` points to; or ``None``
    when there is no such ball (the triangle's circumradius exceeds
    ``rho``). It is run on a right triangle in the plane ``z = 0`` with
    ``up`` either way, a tilted triangle in a shifted frame, a ball that
    just fits (centre in the plane), a triangle too big for the ball, and
    random triangles compared with :func:`surfrec_edu.ball_pivoting.ball_centers`.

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
    from ..implicit.ball_pivoting import ball_centers

    def answer(a, b, c, rho, up):
        center = ball_centers(a, b, c, rho, up)[0]
        return None if np.isnan(center[0]) else center

    rng = np.random.default_rng(1919)
    o = np.zeros(3)
    x, y = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    frame = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    shift = rng.normal(size=3)
    tilted = [shift + frame @ p for p in (o, 0.8 * x, 0.3 * x + 0.7 * y)]
    equilateral = [np.array([np.cos(t), np.sin(t), 0.0]) for t in (0, 2 * np.pi / 3, 4 * np.pi / 3)]
    examples = [
        ("a right triangle in z = 0, up = +z", (o, x, y, 1.0, np.array([0.0, 0.0, 1.0])),
         "Start from the circumcentre of the triangle (for a right triangle: the middle of "
         "the hypotenuse), then go along the normal by sqrt(rho**2 - R**2)."),
        ("the same triangle, up = -z", (o, x, y, 1.0, np.array([0.0, 0.0, -1.0])),
         "The centre goes to the side of the plane that `up` points to."),
        ("a tilted triangle in a shifted frame", (*tilted, 0.9, frame @ np.array([0.2, -0.1, 1.0])),
         "Use the triangle's own normal, cross(b - a, c - a), not the z axis."),
        ("a unit equilateral triangle and rho = 1: the ball just fits",
         (*equilateral, 1.0, np.array([0.0, 0.0, 1.0])),
         "When rho equals the circumradius the centre is the circumcentre itself."),
        ("a triangle too big for the ball", (o, 3 * x, 3 * y, 1.0, np.array([0.0, 0.0, 1.0])),
         "Return None when the circumradius is larger than rho: no ball of that radius "
         "touches all three points."),
    ]
    for trial in range(4):
        a, b, c = rng.normal(size=(3, 3)) * 0.4
        examples.append((f"random triangle {trial + 1} with rho = 1.5",
                         (a, b, c, 1.5, rng.normal(size=3)),
                         "Check the circumcentre formula on a triangle that is not axis-aligned."))
    cases = [Case(describe, args, answer(*args), _same_center, hint)
             for describe, args, hint in examples]
    return run_checks(func, cases, name="ball_center", out=out)


# --------------------------------------------------------------------------
# Chapter 13: Curless-Levoy volumetric merging

__all__ += ["check_ray_zero_crossing"]


def _ray_zero_crossing(z, depths, weights):
    """The reference answer: the zero crossing of the weighted average of
    ``z - depth_i`` along a ray, by linear interpolation between samples."""
    z = np.asarray(z, dtype=float)
    depths = np.asarray(depths, dtype=float)
    weights = np.asarray(weights, dtype=float)
    D = (weights[None, :] * (z[:, None] - depths[None, :])).sum(1) / weights.sum()
    k = np.flatnonzero((D[:-1] < 0) & (D[1:] >= 0))[0]
    return float(z[k] - D[k] * (z[k + 1] - z[k]) / (D[k + 1] - D[k]))


def check_ray_zero_crossing(func, *, out=print):
    """Check a reader's ``ray_zero_crossing(z, depths, weights)`` (exercise ``ex-13-zero-crossing``).

    ``func`` takes the sample heights ``z`` along one line of sight
    (increasing, toward the scanner), the depths ``d_i`` at which the scans
    saw the surface on that line and their weights ``w_i``, and returns the
    height where the cumulative signed distance
    ``D(z) = sum_i w_i (z - d_i) / sum_i w_i`` crosses zero, found as
    marching cubes finds it: by linear interpolation between the two samples
    around the sign change. By the chapter's theorem the answer is the
    weighted mean of the depths.

    Returns
    -------
    bool
        True when every case passes.
    """
    rng = np.random.default_rng(1301)
    z = np.linspace(-1.0, 1.0, 21)
    examples = [
        ("one scan at depth 0.3", (z, [0.3], [1.0]),
         "With one scan D(z) = z - d: its zero is the scan's own depth."),
        ("two equal scans at -0.2 and 0.4", (z, [-0.2, 0.4], [1.0, 1.0]),
         "Average the signed distances z - d_i, then find where the average changes sign."),
        ("two scans, the second three times as confident", (z, [0.0, 0.2], [1.0, 3.0]),
         "Weight each distance by w_i and divide by the sum of the weights."),
        ("five noisy scans on a coarse ray", (np.linspace(-1, 1, 6), 0.1 + 0.05 * rng.normal(size=5),
                                            rng.uniform(0.2, 1.0, 5)),
         "Interpolate linearly between the two samples on either side of the sign change."),
        ("samples that are not evenly spaced", (np.sort(rng.uniform(-1, 1, 15)), [0.05, -0.1],
                                                [0.5, 2.0]),
         "Use the actual heights of the two samples around the crossing, not a fixed step."),
    ]

    def close(got, expected):
        return np.ndim(got) == 0 and abs(float(got) - expected) < 1e-9

    cases = [Case(describe, tuple(np.array(a, dtype=float) for a in args),
                  _ray_zero_crossing(*args), close, hint)
             for describe, args, hint in examples]
    return run_checks(func, cases, name="ray_zero_crossing", out=out)


# --------------------------------------------------------------------------
# Chapter 12: zippering range images

__all__ += ["check_merge_walk"]


def _same_triangles(got, expected):
    """The same oriented triangles, in any order (each rotated to its smallest index)."""
    def canon(tris):
        tris = np.asarray(tris, dtype=np.int64).reshape(-1, 3)
        shift = np.argmin(tris, axis=1)
        rolled = np.stack([np.roll(t, -k) for t, k in zip(tris, shift)]) if len(tris) else tris
        return sorted(map(tuple, rolled.tolist()))
    try:
        return canon(got) == canon(expected)
    except (ValueError, TypeError):
        return False


def check_merge_walk(func, *, out=print):
    """Check a reader's ``my_merge_walk(s, a, points)`` (exercise ``ex-12-merge-walk``).

    ``func`` gets a chain ``s`` of vertex indices (in its mesh's boundary
    direction), the facing chain ``a`` (in *its* boundary direction, so
    ``a[-1]`` is near ``s[0]``) and the points, and returns the strip's
    triangles as :func:`surfrec_edu.zipper.merge_walk` does: advance on the
    side whose new cross edge is shorter (ties on ``s``), triangles
    ``(s[i+1], s[i], a'[j])`` and ``(a'[j], a'[j+1], s[i])`` with
    ``a' = a[::-1]``. Cases: two equal chains, chains of different lengths,
    a chain of one vertex (a fan), and two random wavy chains in space.

    Returns
    -------
    bool
        True when every case passes.
    """
    from ..scans.zipper import merge_walk

    rng = np.random.default_rng(1212)

    def band(p, q, wobble=0.0):
        x1, x2 = np.linspace(0, 1, p), np.sort(rng.uniform(0, 1, q))
        x2[0], x2[-1] = 0.0, 1.0
        lower = np.stack([x1, wobble * rng.normal(size=p), np.zeros(p)], axis=1)
        upper = np.stack([x2, 0.3 + wobble * rng.normal(size=q), wobble * rng.normal(size=q)], axis=1)
        points = np.concatenate([lower, upper])
        return np.arange(p), np.arange(p, p + q)[::-1], points

    examples = [
        ("two chains of 5 vertices", band(5, 5),
         "Walk both chains from the same end: s forward and a backward (a[::-1])."),
        ("chains of 7 and 3 vertices", band(7, 3),
         "Compare the two possible new cross edges and advance on the side of the shorter one."),
        ("a chain of one vertex facing 6", band(1, 6),
         "When one chain is used up, keep advancing on the other: a fan."),
        ("two wavy chains of 12 and 9 vertices in space", band(12, 9, wobble=0.05),
         "Orientation matters: advancing on s gives (s[i+1], s[i], a'[j]), on a gives "
         "(a'[j], a'[j+1], s[i])."),
    ]
    cases = [Case(describe, (s.copy(), a.copy(), p.copy()), merge_walk(s, a, p), _same_triangles, hint)
             for describe, (s, a, p), hint in examples]
    return run_checks(func, cases, name="my_merge_walk", out=out)


# --------------------------------------------------------------------------
# Chapter 20: comparing the methods

__all__ += ["check_radius_ratio"]


def check_radius_ratio(func, *, out=print):
    """Check a reader's ``radius_ratio(vertices, faces)`` (exercise ``ex-20-radius-ratio``).

    The function returns the radius ratio ``2 r / R`` of each triangle, shape
    ``(m,)``: 1 for an equilateral triangle, 0 for a degenerate one. It is
    compared with :func:`surfrec_edu.mesh.triangle_quality` on single
    triangles of known shape and on random meshes.

    Parameters
    ----------
    func : callable
        ``func(vertices, faces) -> ndarray``.
    out : callable, optional
        Where feedback goes.

    Returns
    -------
    bool
        True when every case passes.
    """
    from ..foundations.mesh import sphere_mesh, triangle_quality

    rng = np.random.default_rng(2020)
    h = np.sqrt(3) / 2
    one = np.array([[0, 1, 2]])
    right = np.array([[0.0, 0, 0], [3, 0, 0], [0, 4, 0]])        # r = 1, R = 2.5: ratio 0.8
    cases = [
        Case("an equilateral triangle of side 2, far from the origin",
             (np.array([[0.0, 0, 0], [2, 0, 0], [1, 2 * h, 0]]) + 1e3, one), np.array([1.0]),
             hint="For a = b = c the ratio is 1: check the half perimeter s = (a + b + c) / 2."),
        Case("the 3-4-5 right triangle (r = 1, R = 2.5)", (right, one), np.array([0.8]),
             hint="Heron: area^2 = s (s - a)(s - b)(s - c); r = area / s and R = abc / (4 area)."),
        Case("three collinear points", (np.array([[0.0, 0, 0], [1, 0, 0], [3, 0, 0]]), one),
             np.array([0.0]), hint="A flat triangle has zero area, so its ratio is 0."),
        Case("a triangle with two corners at the same point",
             (np.array([[1.0, 2, 3], [1.0, 2, 3], [2, 0, 0]]), one), np.array([0.0]),
             hint="Two equal corners give a zero side: avoid dividing by zero, return 0 (np.where)."),
    ]
    vertices, faces = sphere_mesh(2)
    cases.append(Case("an icosphere (320 triangles)", (vertices, faces), triangle_quality(vertices, faces),
                      hint="Return one value per face, in the order of the faces."))
    points = rng.normal(size=(30, 3))
    random_faces = np.array([rng.choice(30, 3, replace=False) for _ in range(60)])
    cases.append(Case("60 random triangles", (points, random_faces), triangle_quality(points, random_faces),
                      hint="Use 8 (s - a)(s - b)(s - c) / (a b c)."))
    return run_checks(func, cases, name="radius_ratio", out=out)


# --------------------------------------------------------------------------
# Chapter 09: the power crust

__all__ += ["check_power_vertex"]


def _power_vertex(centers, radii):
    c = np.asarray(centers, dtype=float)
    r = np.asarray(radii, dtype=float)
    w = np.einsum("ij,ij->i", c, c) - r * r
    return np.linalg.solve(2 * (c[1:] - c[0]), w[1:] - w[0])


def check_power_vertex(func, *, out=print):
    """Check a reader's ``power_vertex(centers, radii)`` (``ex-09-power-vertex``).

    ``func`` gets the centres ``(d + 1, d)`` and radii ``(d + 1,)`` of
    ``d + 1`` balls in general position (d = 2 or 3) and returns the point
    ``(d,)`` with the same power with respect to all of them. It is run on
    equal circles (the circumcentre), circles of different radii, a circle
    of radius zero, balls in space, and the balls of a weighted Delaunay
    simplex of :func:`powercrust.power_diagram`.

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
    from ..voronoi_surfaces import powercrust

    rng = np.random.default_rng(909)
    triangle = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]])
    centres = rng.uniform(-1, 1, size=(40, 3))
    radii = rng.uniform(0.1, 0.4, size=40)
    diagram = powercrust.power_diagram(centres, radii, perturbation=0.0)
    s = diagram.simplices[7]
    examples = [
        ("three equal circles", (triangle, np.array([0.5, 0.5, 0.5])),
         "With equal radii the powers differ by the same constant: the answer is the "
         "circumcentre."),
        ("three circles of different radii", (triangle, np.array([1.0, 0.2, 0.6])),
         "Subtract the power equations pairwise: |x|^2 cancels and a linear system is left."),
        ("a circle of radius zero (a point)", (triangle + 1.0, np.array([0.0, 0.7, 0.3])),
         "The power of x with respect to a ball is |x - c|^2 - r^2, minus the square of r."),
        ("four balls in space", (rng.uniform(-1, 1, size=(4, 3)), rng.uniform(0, 0.5, 4)),
         "In 3D the system has three equations, one per ball after the first."),
        ("a simplex of a weighted Delaunay triangulation",
         (centres[s], radii[s]), "The answer must have shape (d,)."),
    ]
    cases = cases_from(_power_vertex, examples, rtol=1e-7, atol=1e-9)
    assert np.allclose(cases[-1].expected, diagram.vertices[7])
    return run_checks(func, cases, name="power_vertex", out=out)


# --------------------------------------------------------------------------
# Chapter 18: moving least squares

__all__ += ["check_imls"]


def _dense_imls(query, points, normals, h):
    d2 = ((query[:, None, :] - points[None, :, :]) ** 2).sum(-1)
    w = np.exp(-d2 / h**2)
    to_plane = np.einsum("mnd,nd->mn", query[:, None, :] - points[None], normals)
    return (w * to_plane).sum(1) / w.sum(1)


def check_imls(func, *, out=print):
    """Check a reader's ``imls(query, points, normals, h)`` (exercise ``ex-18-imls``).

    ``func`` returns, for query points ``(m, d)``, the implicit MLS value
    ``sum_i w_i (x - p_i) . n_i / sum_i w_i`` with Gaussian weights
    ``w_i = exp(-|x - p_i|^2 / h^2)`` (no cutoff), for samples and unit
    normals ``(n, d)``. It is run on one plane, on a circle in 2D (inside,
    outside, at the samples), with a small and a large bandwidth, and on a
    noisy ellipsoid sample, against a dense computation.

    Returns
    -------
    bool
        True when every case passes.
    """
    from .. import datasets

    rng = np.random.default_rng(1818)
    t = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    circle = np.c_[np.cos(t), np.sin(t)]
    ring = np.c_[np.cos(t[::7]), np.sin(t[::7])] * rng.uniform(0.8, 1.2, (9, 1))
    plane = np.c_[rng.random((20, 2)), np.zeros(20)]
    up = np.tile([0.0, 0.0, 1.0], (20, 1))
    above = np.c_[rng.random((5, 2)), rng.normal(size=5)]
    ell, ell_n = datasets.ellipsoid().sample(300, seed=18)
    noisy = datasets.add_noise(ell, 0.02, seed=19)
    examples = [
        ("20 samples of the plane z = 0", (above, plane, up, 0.3),
         "With every normal (0, 0, 1) and every sample at z = 0, the value is the "
         "height z of the query point, whatever the weights."),
        ("a circle, points inside and outside", (ring, circle, circle, 0.2),
         "Weight each sample's plane distance (x - p_i) . n_i by exp(-|x - p_i|^2 / h^2) "
         "and divide by the sum of the weights."),
        ("the circle's own samples, small h", (circle[:10], circle, circle, 0.01),
         "At a sample with a tiny h only its own plane counts: the value is about 0."),
        ("a large bandwidth", (ring, circle, circle, 5.0),
         "No cutoff: every sample contributes."),
        ("a noisy ellipsoid sample", (noisy[:50], noisy, ell_n, 0.15),
         "Return one value per query point, an array of shape (m,)."),
    ]
    cases = cases_from(_dense_imls, examples, rtol=1e-7, atol=1e-9)
    return run_checks(func, cases, name="imls", out=out)


# --------------------------------------------------------------------------
# Chapter 16: Radial basis functions

__all__ += ["check_triharmonic_system"]


def _triharmonic_system(centres):
    centres = np.asarray(centres, dtype=float)
    n = len(centres)
    r = np.linalg.norm(centres[:, None] - centres[None], axis=2)
    P = np.c_[np.ones(n), centres]
    return np.block([[r**3, P], [P.T, np.zeros((4, 4))]])


def check_triharmonic_system(func, *, out=print):
    """Check a reader's ``triharmonic_system(centres)`` (exercise ``ex-16-system``).

    The function must return the ``(n + 4) x (n + 4)`` matrix
    ``[[A, P], [P^T, 0]]`` with ``A[i, j] = |c_i - c_j|^3`` and
    ``P = [1, x, y, z]`` (one row per centre), whose solution gives the
    triharmonic weights and the linear polynomial.

    Parameters
    ----------
    func : callable
        ``func(centres) -> ndarray``, centres of shape ``(n, 3)``.
    out : callable, optional
        Where feedback goes.

    Returns
    -------
    bool
        True when every case passes.
    """
    rng = np.random.default_rng(1616)
    examples = [
        ("two centres one unit apart", np.array([[0.0, 0, 0], [1.0, 0, 0]]),
         "A[i, j] is the distance cubed: 1 for these two centres, 0 on the diagonal."),
        ("the 4 corners of a tetrahedron", np.array([[0.0, 0, 0], [1.0, 0, 0],
                                                     [0, 1.0, 0], [0, 0, 1.0]]),
         "The polynomial block P has a column of ones, then x, y, z."),
        ("6 random centres", rng.normal(size=(6, 3)),
         "The matrix is symmetric: the lower left block is P transposed, the lower "
         "right 4 x 4 block is zero."),
        ("20 random centres, scaled by 5", 5 * rng.random((20, 3)),
         "Return shape (n + 4, n + 4)."),
    ]
    cases = cases_from(_triharmonic_system, [(d, (c,), h) for d, c, h in examples],
                       rtol=1e-9, atol=1e-9)
    return run_checks(func, cases, name="triharmonic_system", out=out)
