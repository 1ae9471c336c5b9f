"""The poles of a sample: the farthest Voronoi vertex on each side.

For a sample of a smooth curve (2D) or surface (3D), the Voronoi cell of
each sample is long and thin across the surface. Its two *poles* -- the
farthest vertex of the cell, and the farthest on the other side -- lie near
the medial axis, and the vector to a pole approximates the normal (Amenta
and Bern [2]_, Amenta, Bern and Kamvysselis [3]_). Chapter 3 introduces them
with the medial axis; chapters 7-9 (crust, cocone, power crust) are built on
them, which is why they live here, with the surfaces.

:func:`poles` is the search, in named steps: :func:`segment_argmax` finds the
largest circumradius per site over the site-to-simplex incidences,
:func:`hull_normals` gives the direction of a pole at infinity, and
:func:`clip_poles` puts a finite stand-in for poles too far away.
``surfrec_edu.curves.medial_axis`` re-exports :class:`Poles`, :func:`poles`
and :func:`angle_to_normals` for readers of chapter 3 (this module imports
nothing from ``curves``, so there is no cycle).

References
----------
.. [2] N. Amenta and M. Bern, "Surface reconstruction by Voronoi
   filtering", Discrete Comput. Geom. 22(4), 1999.
.. [3] N. Amenta, M. Bern and M. Kamvysselis, "A new Voronoi-based surface
   reconstruction algorithm", SIGGRAPH 1998.
"""

from typing import NamedTuple

import numpy as np

from ..foundations import voronoi
from .._validation import as_delaunay_input, as_points, as_positive, to_unit_box

__all__ = ["Poles", "poles", "segment_argmax", "hull_normals", "clip_poles",
           "angle_to_normals"]


class Poles(NamedTuple):
    """The poles of a sample (see :func:`poles`). ``n`` samples in ``d = 2`` or ``3`` dimensions.

    Attributes
    ----------
    plus : ndarray, shape (n, d)
        The positive pole ``p+`` of every sample: the farthest vertex of its
        Voronoi cell. For a sample on the convex hull (unbounded cell) ``p+``
        is at infinity; a finite stand-in is given, ``far`` times the
        bounding-box diagonal from the sample along :attr:`normal_plus`
        (see :attr:`clipped_plus`).
    minus : ndarray, shape (n, d)
        The negative pole ``p-``: the farthest Voronoi vertex ``v`` of the
        cell with ``(v - p) . (p+ - p) < 0``. NaN where there is none
        (possible only for hull samples; :attr:`index_minus` is -1).
    radius_plus, radius_minus : ndarray, shape (n,)
        ``|p+ - p|`` and ``|p- - p|``: the radii of the polar balls (for
        clipped poles, of the stand-in), NaN where there is no ``p-``.
    normal_plus : ndarray, shape (n, d)
        The unit pole vector ``(p+ - p) / |p+ - p|``, the true direction
        even where ``p+`` is at infinity or clipped: the averaged outer normal
        of the hull facets at a hull sample. It approximates the surface
        normal up to sign.
    index_plus, index_minus : ndarray of int64, shape (n,)
        The Delaunay simplex whose circumcentre is the pole (indices into
        ``tri.simplices``, ``centers`` and ``radii``); -1 for a pole at
        infinity or a missing ``p-``.
    unbounded : ndarray of bool, shape (n,)
        Samples on the convex hull: their Voronoi cell is unbounded and
        ``p+`` is at infinity.
    clipped_plus, clipped_minus : ndarray of bool, shape (n,)
        Poles replaced by a stand-in at distance ``far`` times the diagonal
        along their true direction: every ``p+`` at infinity, and poles of
        nearly flat simplices that lie even farther away.
    centers, radii : ndarray, shapes (m, d) and (m,)
        Circumcentres and circumradii of all Delaunay simplices (the Voronoi
        vertices), as computed, for the algorithms built on the poles.
    tri : scipy.spatial.Delaunay
        The Delaunay triangulation of the sample.
    """

    plus: np.ndarray
    minus: np.ndarray
    radius_plus: np.ndarray
    radius_minus: np.ndarray
    normal_plus: np.ndarray
    index_plus: np.ndarray
    index_minus: np.ndarray
    unbounded: np.ndarray
    clipped_plus: np.ndarray
    clipped_minus: np.ndarray
    centers: np.ndarray
    radii: np.ndarray
    tri: object


def hull_normals(tri):
    """Per site, the sum of the outward unit normals of its hull facets.

    Parameters
    ----------
    tri : scipy.spatial.Delaunay
        A Delaunay triangulation of ``n`` points in ``d = 2`` or ``3``.

    Returns
    -------
    total : ndarray, shape (n, d)
        Zero for a site inside the hull.
    """
    points = np.asarray(tri.points, dtype=float)
    simplices = np.asarray(tri.simplices, dtype=np.int64)
    n, d = points.shape
    k = d + 1
    s, j = np.nonzero(np.asarray(tri.neighbors) == -1)
    facets = simplices[s[:, None], (j[:, None] + np.arange(1, k)) % k]
    q = points[facets]                                   # (f, d, d)
    if d == 2:
        tangent = q[:, 1] - q[:, 0]
        normal = np.stack([tangent[:, 1], -tangent[:, 0]], axis=1)
    else:
        normal = np.cross(q[:, 1] - q[:, 0], q[:, 2] - q[:, 0])
    # Outward: away from the centroid, which is inside the hull (on
    # coplanar hull points the boundary simplex can be flat, so its
    # opposite vertex does not tell the side).
    outward = np.einsum("ij,ij->i", normal, q[:, 0] - points.mean(axis=0))
    normal *= np.where(outward < 0, -1.0, 1.0)[:, None]
    length = np.linalg.norm(normal, axis=1, keepdims=True)
    # Flat hull facets (Qhull's 'Qt' on coplanar points) take no part.
    normal = np.divide(normal, length, out=np.zeros_like(normal),
                       where=length > 0)
    total = np.zeros((n, d))
    owners = facets.ravel()
    for axis in range(d):
        weights = np.repeat(normal[:, axis], d)
        total[:, axis] = np.bincount(owners, weights=weights, minlength=n)
    return total


def segment_argmax(values, indptr):
    """Per CSR segment, the position of the (first) largest value, and it.

    Parameters
    ----------
    values : ndarray, shape (m,)
    indptr : ndarray of int, shape (n + 1,)
        Segment ``i`` is ``values[indptr[i]:indptr[i + 1]]``, non-empty.

    Returns
    -------
    position : ndarray of int, shape (n,)
    best : ndarray, shape (n,)
    """
    starts = indptr[:-1]
    best = np.maximum.reduceat(values, starts)
    site = np.repeat(np.arange(len(starts)), np.diff(indptr))
    position = np.arange(len(values))
    hit = np.where(values == best[site], position, len(values))
    return np.minimum.reduceat(hit, starts), best


def _pole_input(points, far, tri):
    """Check the arguments of :func:`poles`; the triangulation, made or reused."""
    points = as_delaunay_input(points)
    n, d = points.shape
    if n < d + 2:
        raise ValueError(f"poles need at least {d + 2} points in {d}D, got {n}")
    far = as_positive(far, "far")
    if tri is None:
        tri = voronoi.delaunay(points)
    elif not (hasattr(tri, "points") and np.shape(tri.points) == points.shape
              and np.array_equal(tri.points, points)):
        raise ValueError("tri must be the Delaunay triangulation of these "
                         "points (voronoi.delaunay(points))")
    return points, far, tri


def _plus_directions(points, tri, centers, index_plus, hull):
    """Unit vectors to p+: to the pole inside, the hull normal on the hull."""
    direction = np.empty(points.shape)
    inner = ~hull
    direction[inner] = centers[index_plus[inner]] - points[inner]
    direction[hull] = hull_normals(tri)[hull]
    length = np.linalg.norm(direction, axis=1)
    lost = hull & ~(length > 0)          # every hull facet at the site is flat
    if lost.any():                       # then outward from the centroid
        direction[lost] = points[lost] - points.mean(axis=0)
        length[lost] = np.linalg.norm(direction[lost], axis=1)
    return direction / length[:, None]


def clip_poles(points, index, direction, centers, radii, limit):
    """Poles at distance at most ``limit``: far ones get a stand-in.

    Parameters
    ----------
    points : ndarray, shape (n, d)
    index : ndarray of int, shape (n,)
        The simplex whose circumcentre is the pole; -1 for none (a pole at
        infinity along ``direction`` if ``direction`` is given, else NaN).
    direction : ndarray, shape (n, d)
        Unit vectors from the samples toward their poles.
    centers, radii : ndarray, shapes (m, d) and (m,)
    limit : float

    Returns
    -------
    pole : ndarray, shape (n, d)
    radius : ndarray, shape (n,)
    clipped : ndarray of bool, shape (n,)
    """
    has = index >= 0
    radius = np.where(has, radii[np.maximum(index, 0)], np.inf)
    clipped = radius > limit
    radius = np.minimum(radius, limit)
    pole = points + radius[:, None] * direction
    exact = has & ~clipped
    pole[exact] = centers[index[exact]]
    return pole, radius, clipped


def poles(points, *, far=2.0, tri=None):
    r"""The poles of every sample: the farthest Voronoi vertex on each side.

    For a sample :math:`p` with Voronoi cell :math:`V_p` (Amenta, Bern and
    Kamvysselis [3]_, Amenta and Bern [2]_):

    * the positive pole :math:`p^+` is the vertex of :math:`V_p` farthest
      from :math:`p`; if :math:`V_p` is unbounded (:math:`p` on the convex
      hull), :math:`p^+` is at infinity in the direction of the average
      outer normal of the hull facets at :math:`p`;
    * the negative pole :math:`p^-` is the vertex of :math:`V_p` farthest from
      :math:`p` among those with :math:`(v - p)\cdot(p^+ - p) < 0`.

    The vertices of :math:`V_p` are the circumcentres of the Delaunay
    simplices at :math:`p`, and :math:`p` lies on each of their
    circumspheres, so *the distance from p to a Voronoi vertex of its cell
    is that simplex's circumradius*. Both poles are therefore a largest
    circumradius among the simplices at :math:`p` (the second over a
    half-space); the search runs over the site-to-simplex incidences in
    compressed sparse row form (:func:`voronoi.site_voronoi_vertices`),
    one ``np.maximum.reduceat`` per pole, with no loop over samples.

    Parameters
    ----------
    points : array_like, shape (n, d)
        Samples of a curve (d = 2) or surface (d = 3): at least ``d + 2``,
        distinct, not all collinear/coplanar.
    far : float, optional
        Poles farther than ``far`` times the bounding-box diagonal of the
        sample from their sample -- every :math:`p^+` at infinity, and the
        poles of nearly flat simplices -- are replaced by a stand-in at that
        distance along the true direction (a sphere through the sample of
        that radius stands in for the half-space). Downstream Delaunay
        triangulations that include the poles stay well conditioned (Qhull
        drops points when poles lie 1e5 diagonals away). Default 2.
    tri : scipy.spatial.Delaunay, optional
        The triangulation ``voronoi.delaunay(points)`` if already computed
        (it is reused, not recomputed).

    Returns
    -------
    Poles
        ``plus``, ``minus``, ``radius_plus``, ``radius_minus``,
        ``normal_plus``, ``index_plus``, ``index_minus``, ``unbounded``,
        ``clipped_plus``, ``clipped_minus``, ``centers``, ``radii``, ``tri``.

    Raises
    ------
    TypeError
        If the coordinates are not real numbers.
    ValueError
        Fewer than ``d + 2`` points, duplicates, collinear or coplanar
        points, NaN, ``far`` not positive, or a ``tri`` of other points.

    Notes
    -----
    The theorem behind it (Amenta and Bern [2]_): for an r-sample of a
    smooth surface with ``r < 1``, the angle between the pole vector
    :math:`p^+ - p` and the surface normal at :math:`p` is at most
    :math:`2 \arcsin(r / (1 - r))`, so ``normal_plus`` estimates the normal
    up to sign; and both poles lie near the medial axis, unlike the other
    Voronoi vertices.

    Examples
    --------
    >>> from surfrec_edu import datasets
    >>> points, normals = datasets.sphere().sample(400, seed=0)
    >>> result = poles(points)
    >>> bool(np.all(result.unbounded))  # a convex surface: all on the hull
    True
    >>> angle = angle_to_normals(result.normal_plus, normals)
    >>> bool(np.degrees(angle).max() < 10)
    True
    """
    if tri is None:                 # in the unit box (exact), mapped back
        return _poles_at_any_scale(points, far)
    points, far, tri = _pole_input(points, far, tri)
    n, d = points.shape
    centers, radii = voronoi.circumspheres(points, tri.simplices)
    indptr, incident = voronoi.site_voronoi_vertices(tri)
    site = np.repeat(np.arange(n), np.diff(indptr))
    r = radii[incident]
    r = np.where(np.isfinite(r), r, -np.inf)        # flat simplices: no vertex

    # p+: the largest circumradius at each site; on the hull, a direction.
    hull = voronoi.hull_sites(tri)
    position, _ = segment_argmax(r, indptr)
    index_plus = np.where(hull, -1, incident[position])
    direction = _plus_directions(points, tri, centers, index_plus, hull)

    # p-: the largest circumradius among the vertices on the other side.
    offset = centers[incident] - points[site]
    below = np.einsum("ij,ij->i", offset, direction[site]) < 0
    position, best = segment_argmax(np.where(below, r, -np.inf), indptr)
    has_minus = best > -np.inf
    last = len(incident) - 1
    index_minus = np.where(has_minus, incident[np.minimum(position, last)], -1)

    # Stand-ins for poles farther than `far` diagonals.
    limit = far * float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))
    plus, radius_plus, clipped_plus = clip_poles(
        points, index_plus, direction, centers, radii, limit)
    toward = _minus_directions(points, centers, index_minus, has_minus)
    minus, radius_minus, clipped_minus = clip_poles(
        points, index_minus, toward, centers, radii, limit)
    minus[~has_minus], radius_minus[~has_minus] = np.nan, np.nan
    clipped_minus &= has_minus
    return Poles(plus, minus, radius_plus, radius_minus, direction,
                 index_plus, index_minus, hull, clipped_plus, clipped_minus,
                 centers, radii, tri)


def _poles_at_any_scale(points, far):
    """:func:`poles` computed in the unit box, positions and radii mapped back.

    Sums of squares of coordinates near 1e150 overflow and near 1e-150
    underflow; in the unit box of :func:`_validation.to_unit_box` (an exact
    power-of-two scale) they do neither, and the poles are the same.
    """
    tri = voronoi.delaunay(points)  # checks the points once
    points = tri.points
    unit, centre, scale = to_unit_box(points)
    tri._points = unit              # the same triangulation, in the unit box
    try:
        result = poles(unit, far=far, tri=tri)
    finally:
        tri._points = points
    return result._replace(
        plus=result.plus * scale + centre, minus=result.minus * scale + centre,
        radius_plus=result.radius_plus * scale,
        radius_minus=result.radius_minus * scale,
        centers=result.centers * scale + centre, radii=result.radii * scale)


def _minus_directions(points, centers, index_minus, has_minus):
    """Unit vectors from the samples to their p- (zero where there is none)."""
    toward = np.zeros(points.shape)
    toward[has_minus] = centers[index_minus[has_minus]] - points[has_minus]
    length = np.linalg.norm(toward, axis=1, keepdims=True)
    return np.divide(toward, length, out=toward, where=length > 0)


def angle_to_normals(vectors, normals, *, oriented=False):
    """Angles between vectors and normals, in radians (unsigned lines by default).

    Parameters
    ----------
    vectors, normals : array_like, shape (n, d)
        Any non-zero lengths.
    oriented : bool, optional
        False (default): the angle between the *lines*, in ``[0, pi/2]``
        (a pole vector may point in or out). True: between the directions,
        in ``[0, pi]``.

    Returns
    -------
    angle : ndarray, shape (n,)

    Examples
    --------
    >>> np.degrees(angle_to_normals([[0, -1], [1, 1]], [[0, 1], [1, 0]])).round(6)
    array([ 0., 45.])
    """
    vectors = as_points(vectors, min_points=0, name="vectors")
    normals = as_points(normals, min_points=0, name="normals")
    if vectors.shape != normals.shape:
        raise ValueError(f"vectors and normals must have the same shape, got {vectors.shape} "
                         f"and {normals.shape}")
    u = vectors / np.linalg.norm(vectors, axis=1, keepdims=True)
    v = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    cosine = np.einsum("ij,ij->i", u, v)
    if not oriented:
        cosine = np.abs(cosine)
    return np.arccos(np.clip(cosine, -1.0, 1.0))
