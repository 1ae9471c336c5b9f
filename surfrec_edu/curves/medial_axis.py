"""The medial axis: exact for simple shapes, from Voronoi vertices, and poles.

The medial axis of a closed curve or surface is the set of points with more
than one closest point on it (Blum [1]_); its closure is the set of centres of
the maximal empty balls. It has an *inner* part (inside the solid) and an
*outer* part. Voronoi-based reconstruction rests on one fact and one warning:

* in the plane, the Voronoi vertices of a dense sample of a smooth curve lie
  close to its medial axis (they converge to it as the sample gets denser);
* in space they do not: a flat tetrahedron (a *sliver*) spanned by four
  nearby samples has its circumcentre anywhere, even on the surface. Only the
  *poles* -- for each sample the farthest vertex of its Voronoi cell, and the
  farthest on the other side -- are guaranteed to approach the medial axis
  (Amenta and Bern [2]_), and the vector to a pole approximates the normal.

This module has the exact medial axes the chapters compare with (ellipse,
rectangle, convex polygons; distances to the medial axes of the analytic
surfaces of :mod:`surfrec_edu.datasets`), the 2D Voronoi approximation with
its inner/outer split; :func:`poles` in 2D and 3D (defined in
:mod:`surfrec_edu.voronoi_surfaces.poles`, re-exported here).

References
----------
.. [1] H. Blum, "A transformation for extracting new descriptors of shape",
   in Models for the Perception of Speech and Visual Form, MIT Press, 1967.
.. [2] N. Amenta and M. Bern, "Surface reconstruction by Voronoi
   filtering", Discrete Comput. Geom. 22(4), 1999.
.. [3] N. Amenta, M. Bern and M. Kamvysselis, "A new Voronoi-based surface
   reconstruction algorithm", SIGGRAPH 1998.
.. [4] O. Aichholzer, F. Aurenhammer, D. Alberts and B. Gärtner, "A novel
   type of skeleton for polygons", J. Universal Comput. Sci. 1(12), 1995
   (the straight skeleton; it is the medial axis of a convex polygon).
"""

from typing import NamedTuple

import numpy as np

from ..foundations import voronoi
from .._validation import as_delaunay_input, as_number, as_points, as_positive
# The poles live with the surfaces built on them (chapters 7-9); chapter 3
# introduces them, so they are re-exported here. No cycle: voronoi_surfaces
# .poles imports nothing from curves.
from ..voronoi_surfaces.poles import Poles, angle_to_normals, poles

__all__ = [
    # exact medial axes
    "ellipse_medial_axis",
    "rectangle_medial_axis",
    "convex_polygon_medial_axis",
    "distance_to_segments",
    "sample_segments",
    "distance_to_ellipse",
    "distance_to_medial_axis",
    # the 2D Voronoi approximation
    "VoronoiMedialAxis",
    "voronoi_medial_axis",
    "points_inside",
    "ConvergenceStudy",
    "voronoi_convergence",
    "fit_rate",
    # poles
    "Poles",
    "poles",
    "angle_to_normals",
]


# ------------------------------------------------------------ exact: 2D


def ellipse_medial_axis(a, b, *, center=(0.0, 0.0)):
    """The medial axis of the ellipse ``(x/a)^2 + (y/b)^2 = 1``: one segment.

    The inner medial axis is the part of the major axis between the centres
    of curvature of its two ends, ``+-(a^2 - b^2)/a`` from the centre; the
    outer medial axis of a convex curve is empty. For a circle (``a == b``)
    the segment shrinks to the centre.

    Parameters
    ----------
    a, b : float
        Semi-axes along x and y, positive.
    center : array_like, shape (2,), optional

    Returns
    -------
    segments : ndarray, shape (1, 2, 2)
        One segment, as its two end points.

    Raises
    ------
    ValueError
        If a semi-axis is not positive.

    Examples
    --------
    >>> ellipse_medial_axis(2.0, 1.0)
    array([[[-1.5,  0. ],
            [ 1.5,  0. ]]])
    """
    a, b = as_positive(a, "a"), as_positive(b, "b")
    center = as_points(np.reshape(center, (1, 2)), dim=2, name="center")[0]
    if a >= b:
        half = np.array([(a * a - b * b) / a, 0.0])
    else:
        half = np.array([0.0, (b * b - a * a) / b])
    return np.stack([center - half, center + half])[None]


def rectangle_medial_axis(width, height, *, center=(0.0, 0.0)):
    """The medial axis of an axis-parallel rectangle: five segments.

    Each corner is joined along its angle bisector to the nearer of two
    points on the long middle line, half the short side in from the short
    sides; the fifth segment joins those two points (it is empty for a
    square, which gives four segments meeting at the centre).

    Parameters
    ----------
    width, height : float
        Side lengths along x and y, positive.
    center : array_like, shape (2,), optional

    Returns
    -------
    segments : ndarray, shape (5, 2, 2), or (4, 2, 2) for a square

    Examples
    --------
    >>> rectangle_medial_axis(4.0, 2.0)[-1]     # the middle segment
    array([[-1.,  0.],
           [ 1.,  0.]])
    """
    w, h = as_positive(width, "width"), as_positive(height, "height")
    center = as_points(np.reshape(center, (1, 2)), dim=2, name="center")[0]
    swap = h > w
    if swap:
        w, h = h, w
    d = h / 2
    left, right = np.array([-w / 2 + d, 0.0]), np.array([w / 2 - d, 0.0])
    corners = np.array([[-w / 2, -h / 2], [-w / 2, h / 2], [w / 2, -h / 2], [w / 2, h / 2]])
    segments = [[corners[0], left], [corners[1], left], [corners[2], right], [corners[3], right]]
    if w > h:
        segments.append([left, right])
    segments = np.array(segments)
    if swap:
        segments = segments[..., ::-1]
    return segments + center


def convex_polygon_medial_axis(vertices):
    """The medial axis of a convex polygon, as its straight skeleton.

    For a convex polygon every point of the medial axis is equidistant from
    two or more edge *lines*, so the medial axis is the straight skeleton
    [4]_: shrink the polygon by moving every edge inward at unit speed; the
    vertices slide along the angle bisectors, and whenever an edge shrinks to
    a point that point becomes a node of the skeleton and the two
    neighbouring edges become adjacent. The bisector traces are the
    skeleton's segments. Each step finds the edge that collapses first from
    the three edge lines around it (a 3-by-3 linear system for the meeting
    point and the time), for all edges at once.

    Parameters
    ----------
    vertices : array_like, shape (k, 2)
        The polygon's corners in order (either orientation), strictly convex
        (no three consecutive corners collinear), ``k >= 3``.

    Returns
    -------
    segments : ndarray, shape (s, 2, 2)
        The skeleton's segments (zero-length ones left out): ``2k - 3`` for
        a polygon in general position.

    Raises
    ------
    ValueError
        If the polygon has fewer than 3 corners, repeated corners, or is not
        strictly convex.

    Examples
    --------
    >>> convex_polygon_medial_axis([[0, 0], [2, 0], [0, 2]]).shape  # bisectors
    (3, 2, 2)
    """
    v, normal, offset = _convex_polygon_lines(vertices)
    k = len(v)
    active = list(range(k))
    start = {e: v[(e + 1) % k] for e in range(k)}  # corner after edge e
    segments = []
    while len(active) > 3:
        # The edge whose two neighbouring lines meet its own line first.
        a = np.asarray(active)
        triples = np.stack([np.roll(a, 1), a, np.roll(a, -1)], axis=1)
        points, times = _meet(normal, offset, triples)
        times = np.where(times >= -1e-12, times, np.inf)
        i = int(np.argmin(times))
        prev, e = int(triples[i, 0]), int(triples[i, 1])
        x = points[i]
        segments += [[start[prev], x], [start[e], x]]
        start[prev] = x
        active.pop(i)
    # The last three lines meet in one point, the last node.
    x, _ = _meet(normal, offset, np.asarray(active)[None])
    segments += [[start[e], x[0]] for e in active]
    segments = np.array(segments, dtype=float)
    size = np.linalg.norm(v.max(axis=0) - v.min(axis=0))
    length = np.linalg.norm(segments[:, 1] - segments[:, 0], axis=1)
    return segments[length > 1e-12 * size]


def _convex_polygon_lines(vertices):
    """Checked corners (counter-clockwise), inward edge normals and offsets.

    Edge ``e`` (from corner ``e`` to ``e + 1``) lies on the line
    ``normal[e] . x = offset[e]``; moved inward by ``t`` it is
    ``normal[e] . x = offset[e] + t``.
    """
    v = as_points(vertices, dim=2, min_points=3, name="vertices")
    edge = np.roll(v, -1, axis=0) - v
    length = np.linalg.norm(edge, axis=1)
    if np.any(length == 0):
        raise ValueError("vertices repeats a corner (an edge of length 0)")
    area = voronoi.polygon_area(v)
    if area < 0:
        v = v[::-1]
        edge = np.roll(v, -1, axis=0) - v
        length = np.linalg.norm(edge, axis=1)
    after = np.roll(edge, -1, axis=0)
    turn = edge[:, 0] * after[:, 1] - edge[:, 1] * after[:, 0]
    if area == 0 or np.any(turn <= 1e-12 * length * np.roll(length, -1)):
        raise ValueError("vertices must form a strictly convex polygon "
                         "(no reflex or straight corners)")
    normal = np.stack([-edge[:, 1], edge[:, 0]], axis=1) / length[:, None]
    offset = np.einsum("ij,ij->i", normal, v)
    return v, normal, offset


def _meet(normal, offset, triples):
    """Where and when three moving edge lines meet (inf where parallel)."""
    rows = np.concatenate([normal[triples], -np.ones(triples.shape + (1,))],
                          axis=2)
    rhs = offset[triples]
    det = np.linalg.det(rows)
    ok = np.abs(det) > 1e-14
    solution = np.full((len(triples), 3), np.inf)
    if ok.any():
        solution[ok] = np.linalg.solve(rows[ok], rhs[ok][..., None])[..., 0]
    return solution[:, :2], solution[:, 2]


def distance_to_segments(points, segments):
    """Distance from each point to the nearest of a set of segments.

    Parameters
    ----------
    points : array_like, shape (n, d)
    segments : array_like, shape (s, 2, d)
        End points; a segment with equal ends is a point.

    Returns
    -------
    distance : ndarray, shape (n,)

    Notes
    -----
    Vectorised over points and segments at once (memory ``n * s``), in
    chunks of points; fine for the few segments of an exact medial axis.

    Examples
    --------
    >>> distance_to_segments([[0, 1], [3, 0]], [[[-1, 0], [1, 0]]])
    array([1., 2.])
    """
    points = as_points(points, min_points=0)
    segments = np.asarray(segments, dtype=float)
    if segments.ndim != 3 or segments.shape[1] != 2 or segments.shape[2] != points.shape[1]:
        raise ValueError(
            f"segments must have shape (s, 2, {points.shape[1]}), got {segments.shape}"
        )
    if len(segments) == 0:
        raise ValueError("segments is empty: there is nothing to measure the distance to")
    a, direction = segments[:, 0], segments[:, 1] - segments[:, 0]
    length2 = np.einsum("ij,ij->i", direction, direction)
    safe = np.where(length2 > 0, length2, 1.0)
    out = np.empty(len(points))
    chunk = max(1, 2_000_000 // max(len(segments), 1))
    for lo in range(0, len(points), chunk):
        p = points[lo:lo + chunk, None, :] - a[None]                      # (c, s, d)
        u = np.clip(np.einsum("csd,sd->cs", p, direction) / safe, 0, 1)
        u = np.where(length2 > 0, u, 0.0)
        gap = p - u[..., None] * direction
        out[lo:lo + chunk] = np.sqrt(np.einsum("csd,csd->cs", gap, gap).min(axis=1))
    return out


def sample_segments(segments, spacing):
    """Points along segments, at most ``spacing`` apart (for Hausdorff distances).

    Parameters
    ----------
    segments : array_like, shape (s, 2, d)
    spacing : float
        Positive.

    Returns
    -------
    points : ndarray, shape (k, d)
        Both end points of every segment and evenly spaced points between.

    Examples
    --------
    >>> sample_segments([[[0, 0], [1, 0]]], 0.5)
    array([[0. , 0. ],
           [0.5, 0. ],
           [1. , 0. ]])
    """
    segments = np.asarray(segments, dtype=float)
    if segments.ndim != 3 or segments.shape[1] != 2:
        raise ValueError(f"segments must have shape (s, 2, d), got {segments.shape}")
    spacing = as_positive(spacing, "spacing")
    length = np.linalg.norm(segments[:, 1] - segments[:, 0], axis=1)
    counts = np.maximum(1, np.ceil(length / spacing).astype(int))
    owner = np.repeat(np.arange(len(segments)), counts + 1)
    within = np.arange(len(owner)) - np.repeat(np.cumsum(counts + 1) - (counts + 1), counts + 1)
    u = within / counts[owner]
    return segments[owner, 0] + u[:, None] * (segments[owner, 1] - segments[owner, 0])


def distance_to_ellipse(points, a, b, *, iterations=80):
    r"""Distance from plane points to the ellipse curve ``(x/a)^2 + (y/b)^2 = 1``.

    The closest point :math:`(a^2 x/(a^2 + s), b^2 y/(b^2 + s))` is found by
    bisection on the Lagrange parameter :math:`s` (the robust method of
    Eberly), for all points at once. A degenerate ellipse with ``b == 0`` is
    the segment ``[-a, a] x {0}``.

    Parameters
    ----------
    points : array_like, shape (n, 2)
    a, b : float
        Semi-axes, ``a >= b >= 0``, ``a > 0``.

    Returns
    -------
    distance : ndarray, shape (n,)

    Examples
    --------
    >>> distance_to_ellipse([[0, 0], [3, 0], [0, 2]], 2.0, 1.0)
    array([1., 1., 1.])
    """
    points = as_points(points, dim=2, min_points=0)
    a, b = float(a), float(b)
    if not (a > 0 and a >= b >= 0):
        raise ValueError(f"distance_to_ellipse needs a >= b >= 0 and a > 0, got a={a}, b={b}")
    x, y = np.abs(points[:, 0]), np.abs(points[:, 1])
    if b == 0:
        return np.hypot(x - np.minimum(x, a), y)
    # Eberly: F(s) = (a x / (s + a^2))^2 + (b y / (s + b^2))^2 - 1 is decreasing on
    # s > -b^2 (when y > 0); its root gives the closest point.
    distance = np.empty(len(points))
    on_axis = y == 0
    # Points on the major axis: inside the evolute's cusp the nearest points are off the
    # axis (x0 = a^2 x / (a^2 - b^2)); otherwise the vertex (a, 0).
    xa = x[on_axis]
    cusp = xa < (a * a - b * b) / a
    x0 = np.where(cusp, a * a * xa / np.where(a > b, a * a - b * b, 1.0), a)
    y0 = np.where(cusp, b * np.sqrt(np.clip(1 - (x0 / a) ** 2, 0, None)), 0.0)
    distance[on_axis] = np.hypot(x0 - xa, y0)
    xs, ys = x[~on_axis], y[~on_axis]
    low = -b * b + b * ys                          # F(low) >= 0
    high = -b * b + np.sqrt((a * xs) ** 2 + (b * ys) ** 2)   # F(high) <= 0
    for _ in range(iterations):
        mid = 0.5 * (low + high)
        f = (a * xs / (mid + a * a)) ** 2 + (b * ys / (mid + b * b)) ** 2 - 1
        low = np.where(f > 0, mid, low)
        high = np.where(f > 0, high, mid)
    s = 0.5 * (low + high)
    distance[~on_axis] = np.hypot(a * a * xs / (s + a * a) - xs, b * b * ys / (s + b * b) - ys)
    return distance


def _ellipsoid_medial_axis_distance(points, axes, center):
    order = np.argsort(-np.asarray(axes))            # a >= b >= c along permuted axes
    a, b, c = np.asarray(axes, dtype=float)[order]
    p = (points - center)[:, order]
    # The medial axis is the elliptic disk in the plane of the two longest axes with
    # semi-axes (a^2 - c^2)/a and (b^2 - c^2)/b (a segment or a point if some vanish).
    A, B = (a * a - c * c) / a, (b * b - c * c) / b
    if A == 0:                                      # a sphere: the centre
        return np.linalg.norm(p, axis=1)
    inside = (p[:, 0] / A) ** 2 + ((p[:, 1] / B) ** 2 if B > 0 else np.where(p[:, 1] == 0, 0, np.inf)) <= 1
    planar = np.where(inside, 0.0, distance_to_ellipse(p[:, :2], A, B))
    return np.hypot(p[:, 2], planar)


def distance_to_medial_axis(shape, points):
    """Distance from points to the exact medial axis of an analytic shape.

    Parameters
    ----------
    shape : datasets.Ellipse, datasets.Circle, datasets.Sphere, datasets.Ellipsoid or datasets.Torus
        A shape from :mod:`surfrec_edu.datasets` with a known medial axis:

        * ellipse (circle): the segment between the centres of curvature of
          the ends of the major axis (the centre); no outer part;
        * sphere: the centre;
        * ellipsoid with semi-axes ``a >= b >= c``: the elliptic disk in the
          plane of the two longest axes with semi-axes ``(a^2 - c^2)/a`` and
          ``(b^2 - c^2)/b`` (the centres of curvature of the vertices);
        * torus: the core circle (inner part) and the axis of revolution
          (outer part: its points are equidistant from the whole inner rim).
    points : array_like, shape (n, 2) or (n, 3)

    Returns
    -------
    distance : ndarray, shape (n,)

    Raises
    ------
    TypeError
        For a shape whose medial axis is not known here.

    Examples
    --------
    >>> from surfrec_edu import datasets
    >>> distance_to_medial_axis(datasets.torus(1.0, 0.25), [[1.0, 0, 0.5], [0, 0, 0.3]])
    array([0.5, 0. ])
    """
    # datasets builds the ellipse's medial axis with this module: importing
    # it here, not at the top, avoids an import cycle.
    from .. import datasets

    if isinstance(shape, datasets.Ellipse):
        points = as_points(points, dim=2, min_points=0)
        return distance_to_segments(points, shape.medial_axis()[None])
    if not isinstance(shape, (datasets.Sphere, datasets.Ellipsoid, datasets.Torus)):
        raise TypeError(f"the medial axis of {type(shape).__name__} is not known exactly here")
    points = as_points(points, dim=3, min_points=0)
    if isinstance(shape, datasets.Sphere):
        return np.linalg.norm(points - np.asarray(shape.center), axis=1)
    if isinstance(shape, datasets.Ellipsoid):
        return _ellipsoid_medial_axis_distance(points, shape.axes, np.asarray(shape.center))
    if isinstance(shape, datasets.Torus):
        p = points - np.asarray(shape.center)
        rho = np.hypot(p[:, 0], p[:, 1])
        return np.minimum(np.hypot(rho - shape.R, p[:, 2]), rho)


# --------------------------------------------------- 2D Voronoi approximation


def points_inside(points, polygons):
    """Which points lie inside a region bounded by one or more closed polygons.

    Even-odd rule: a point is inside when it lies inside an odd number of the
    polygons (so a polygon inside another bounds a hole). Uses
    ``matplotlib.path.Path.contains_points`` per polygon.

    Parameters
    ----------
    points : array_like, shape (n, 2)
    polygons : array_like, shape (k, 2), or a list of such arrays
        Closed polygons, vertices in order (the last joined to the first).

    Returns
    -------
    inside : ndarray of bool, shape (n,)

    Examples
    --------
    >>> square = [[0, 0], [1, 0], [1, 1], [0, 1]]
    >>> points_inside([[0.5, 0.5], [2, 2]], square)
    array([ True, False])
    """
    from matplotlib.path import Path

    points = as_points(points, dim=2, min_points=0)
    inside = np.zeros(len(points), dtype=bool)
    for polygon in _as_polygons(polygons):
        inside ^= Path(polygon).contains_points(points)
    return inside


def _as_polygons(polygons):
    if isinstance(polygons, np.ndarray) and polygons.ndim == 2:
        polygons = [polygons]
    elif not isinstance(polygons, (list, tuple)) or (
        len(polygons) and np.ndim(polygons[0]) == 1
    ):
        polygons = [polygons]
    out = [as_points(p, dim=2, min_points=3, name="polygon") for p in polygons]
    if not out:
        raise ValueError("polygons is empty")
    return out


class VoronoiMedialAxis(NamedTuple):
    """The Voronoi vertices of a curve sample, split into inner and outer.

    Attributes
    ----------
    vertices : ndarray, shape (m, 2)
        All Voronoi vertices (the circumcentres of the Delaunay triangles).
    radii : ndarray, shape (m,)
        Their circumradii: the radii of the empty circles, which approximate
        the medial balls.
    inside : ndarray of bool, shape (m,)
        True for vertices inside the curve (the inner medial axis).
    simplices : ndarray of int, shape (m, 3)
        The Delaunay triangles, indices into the sample.
    """

    vertices: np.ndarray
    radii: np.ndarray
    inside: np.ndarray
    simplices: np.ndarray

    @property
    def inner(self):
        """The inner Voronoi vertices, shape (k, 2)."""
        return self.vertices[self.inside]

    @property
    def outer(self):
        """The outer Voronoi vertices, shape (m - k, 2)."""
        return self.vertices[~self.inside]


def voronoi_medial_axis(points, *, inside=None):
    """The Voronoi vertices of a closed-curve sample: the 2D medial axis.

    Parameters
    ----------
    points : array_like, shape (n, 2), or a list of such arrays
        Samples of one closed curve in order along it, or a list with one
        such array per component (curves with several components).
    inside : callable, optional
        ``inside(points) -> bool array``, e.g. ``curve.inside`` of an
        analytic curve. By default the sample polygon(s) decide, with the
        even-odd rule (:func:`points_inside`).

    Returns
    -------
    VoronoiMedialAxis
        ``vertices``, ``radii``, ``inside``, ``simplices``; properties
        ``inner`` and ``outer``.

    Raises
    ------
    TypeError, ValueError
        As :func:`surfrec_edu.voronoi.delaunay` (fewer than 3 points,
        duplicates, collinear points ...).

    Examples
    --------
    >>> from surfrec_edu import datasets
    >>> points = datasets.ellipse(2.0, 1.0).sample(400).points
    >>> ma = voronoi_medial_axis(points)
    >>> bool(np.all(np.abs(ma.inner[:, 1]) < 1e-6))   # on the major axis
    True
    """
    polygons = _as_polygons(points)
    all_points = as_delaunay_input(np.concatenate(polygons), dim=2)
    tri = voronoi.delaunay(all_points)
    centers, radii = voronoi.circumspheres(all_points, tri.simplices)
    finite = np.all(np.isfinite(centers), axis=1)
    centers, radii = centers[finite], radii[finite]
    simplices = np.asarray(tri.simplices[finite], dtype=np.int64)
    if inside is None:
        flags = points_inside(centers, polygons)
    else:
        flags = np.asarray(inside(centers), dtype=bool)
        flags = flags.reshape(len(centers))
    return VoronoiMedialAxis(centers, radii, flags, simplices)


class ConvergenceStudy(NamedTuple):
    """How close the inner Voronoi vertices come to an exact medial axis (see :func:`voronoi_convergence`).

    Attributes
    ----------
    sizes : ndarray of int, shape (k,)
        Sample counts.
    max_distance, median_distance : ndarray, shape (k,)
        Over the inner Voronoi vertices, their distance to the exact medial axis.
    coverage : ndarray, shape (k,)
        The other direction: the largest distance from a point of the exact
        medial axis to the nearest inner Voronoi vertex.
    """

    sizes: np.ndarray
    max_distance: np.ndarray
    median_distance: np.ndarray
    coverage: np.ndarray


def voronoi_convergence(curve, sizes, *, seed=0, jitter=0.8):
    """Distance from the inner Voronoi vertices of ``n`` samples to the exact medial axis.

    For each ``n``, ``n`` samples evenly spaced in arc length and each moved
    along the curve by a random fraction (up to ``jitter / 2``) of the
    spacing -- the jitter breaks the mirror symmetry that would put the
    Voronoi vertices of an ellipse exactly on its axis.

    Parameters
    ----------
    curve : datasets.Ellipse
        A curve whose exact medial axis is known (``curve.medial_axis()``).
    sizes : sequence of int
        Sample counts, each at least 8.
    seed : int, optional
    jitter : float, optional
        In ``[0, 1)``.

    Returns
    -------
    ConvergenceStudy

    Examples
    --------
    >>> from surfrec_edu import datasets
    >>> study = voronoi_convergence(datasets.ellipse(2.0, 1.0), [100, 400])
    >>> bool(study.max_distance[1] < study.max_distance[0] / 4)
    True
    """
    from scipy.spatial import cKDTree

    if not hasattr(curve, "medial_axis"):
        raise TypeError(f"the exact medial axis of {type(curve).__name__} is not known")
    jitter = as_number(jitter, "jitter", low=0, high=1, high_open=True)
    sizes = np.asarray(sizes, dtype=int)
    if sizes.ndim != 1 or len(sizes) == 0 or sizes.min() < 8:
        raise ValueError("sizes must be a non-empty list of sample counts, each at least 8")
    segments = curve.medial_axis()[None]
    axis_length = float(np.linalg.norm(segments[0, 1] - segments[0, 0]))
    rng = np.random.default_rng(seed)
    out = np.zeros((3, len(sizes)))
    for i, n in enumerate(sizes):
        s = (np.arange(n) + jitter * (rng.random(n) - 0.5)) * (curve.length / n)
        points = curve.point(curve.parameter_at(s))
        inner = voronoi_medial_axis(points, inside=getattr(curve, "inside", None)).inner
        distance = distance_to_segments(inner, segments)
        out[0, i], out[1, i] = distance.max(), np.median(distance)
        axis_points = sample_segments(segments, max(axis_length, 1e-300) / 2000)
        out[2, i] = cKDTree(inner).query(axis_points)[0].max()
    return ConvergenceStudy(sizes, out[0], out[1], out[2])


def fit_rate(x, y):
    """The slope of the least-squares line through ``(log x, log y)``: the rate ``y ~ x^slope``.

    Parameters
    ----------
    x, y : array_like, shape (k,)
        Positive, ``k >= 2``.

    Returns
    -------
    slope : float
    intercept : float
        ``log y ~ slope log x + intercept``.

    Examples
    --------
    >>> slope, _ = fit_rate([10, 100, 1000], [1.0, 0.01, 0.0001])
    >>> round(slope, 6)
    -2.0
    """
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if x.shape != y.shape or x.ndim != 1 or len(x) < 2:
        raise ValueError("x and y must be 1-D arrays of the same length, at least 2")
    if np.any(x <= 0) or np.any(y <= 0):
        raise ValueError("x and y must be positive for a log-log fit")
    slope, intercept = np.polyfit(np.log(x), np.log(y), 1)
    return float(slope), float(intercept)
