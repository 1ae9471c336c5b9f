r"""The cocone algorithm: a surface from one Voronoi diagram.

Amenta, Choi, Dey and Leekha [1]_ simplified the crust: instead of a second
Delaunay triangulation with the poles, they use the Voronoi diagram of the
samples once more. For a sample :math:`p` with pole vector
:math:`v_p = p^+ - p` (an estimate of the surface normal, up to sign), the
*cocone* of :math:`p` is the part of its Voronoi cell near the estimated
tangent plane,

.. math::

    C_p = \{x \in V_p : |\angle(x - p, v_p) - \pi/2| \le \theta\},

the cell minus a double cone of half-angle :math:`\pi/2 - \theta` around the
normal line. A Delaunay triangle is a *candidate* when its dual Voronoi edge
meets the cocones of all three of its vertices; for an
:math:`\varepsilon`-sample with small :math:`\varepsilon` and
:math:`\theta = \pi/8` the candidates contain a surface homeomorphic (and
isotopic) to the sampled one, and lie close to it. The manifold extraction
of :mod:`surfrec_edu.manifold` picks that surface out.

The cocone test is vectorised over all (triangle, vertex) pairs: along the
dual edge :math:`x(t) = a + t\,b` the angle condition
:math:`((x - p)\cdot v)^2 \le \sin^2\theta\,|x - p|^2` is a quadratic
inequality in :math:`t`, solved in closed form on :math:`[0, 1]` (a bounded
edge) or :math:`[0, \infty)` (a ray, for a triangle on the convex hull).

References
----------
.. [1] N. Amenta, S. Choi, T. K. Dey and N. Leekha, "A simple algorithm for
   homeomorphic surface reconstruction", Int. J. Comput. Geom. Appl. 12,
   2002.
"""

from typing import NamedTuple

import numpy as np

from . import manifold
from ..foundations import voronoi
from .._validation import as_number, as_reconstruction_input, to_unit_box
from .poles import poles as _poles

__all__ = ["MEMORY_PER_POINT", "line_meets_cocone", "segment_meets_cocone",
           "dual_edge_lines", "cocone_candidates", "CoconeResult", "cocone"]


def _check_theta(theta):
    """The cocone angle, in (0, pi/2)."""
    return as_number(theta, "theta", low=0, high=np.pi / 2, low_open=True,
                     high_open=True)


#: Peak memory of :func:`cocone` per input point, in bytes, with a safety
#: margin (checked up front: see :func:`_validation.check_memory`).
#: Measured (peak resident memory above the interpreter's, fresh
#: processes): 5.4 kB per point on ellipsoid samples (10,000-100,000 points),
#: 8.4 kB on the open bunny, 9.4 kB on the double torus (30,000); times 1.5,
#: rounded up.
MEMORY_PER_POINT = 14_000




def line_meets_cocone(origin, direction, lo, hi, sites, normals, sin2):
    """Whether ``origin + u * direction``, u in [lo, hi], meets the cocones.

    See :func:`segment_meets_cocone` for the quadratic ``A u^2 + B u + C``.

    ``direction`` has unit length and ``origin`` is the point of the line
    nearest to each site, so ``(origin - site) . direction = 0``: the
    quadratic's coefficients are then of the size of the distance from the
    site to the line, even when the interval reaches far out (Voronoi edges
    of nearly flat tetrahedra end a million diagonals away).

    Parameters
    ----------
    origin, direction : ndarray, shape (k, 3)
    lo, hi : ndarray, shape (k,)
        The interval of ``u``; infinite ends for rays and lines.
    sites, normals : ndarray, shape (k, 3)
    sin2 : float
        ``sin(theta)**2``.

    Returns
    -------
    meets : ndarray of bool, shape (k,)
    """
    a = origin - sites
    av = np.einsum("ij,ij->i", a, normals)
    bv = np.einsum("ij,ij->i", direction, normals)
    A = bv * bv - sin2
    B = 2 * av * bv
    C = av * av - sin2 * np.einsum("ij,ij->i", a, a)
    with np.errstate(invalid="ignore", over="ignore"):
        f_lo = np.where(np.isfinite(lo), A * lo * lo + B * lo + C, np.nan)
        f_hi = np.where(np.isfinite(hi), A * hi * hi + B * hi + C, np.nan)
        meets = (f_lo <= 0) | (f_hi <= 0)
        safe_a = np.where(A > 0, A, 1.0)
        u_star = -B / (2 * safe_a)
        # A convex f: its minimum inside the interval.
        low_minimum = C - B * B / (4 * safe_a) <= 0
        meets |= (A > 0) & (u_star > lo) & (u_star < hi) & low_minimum
        # A concave or linear f: far out on an unbounded interval.
        out_lo, out_hi = np.isneginf(lo), np.isposinf(hi)
        meets |= (A < 0) & (out_lo | out_hi)
        meets |= (A == 0) & ((out_hi & (B < 0)) | (out_lo & (B > 0)))
    return meets


def segment_meets_cocone(start, step, sites, normals, theta, *, ray=None):
    r"""Whether the segments ``start + t * step`` meet the cocones of ``sites``.

    The cocone of site :math:`p` with unit normal estimate :math:`v` is the
    set of :math:`x` with :math:`|\angle(x - p, v) - \pi/2| \le \theta`,
    i.e. :math:`((x - p)\cdot v)^2 \le \sin^2\theta\, |x - p|^2`. On the
    line :math:`x(u) = o + u\,b` (:math:`|b| = 1`, :math:`o` the point of the
    line nearest :math:`p`, so :math:`(o - p)\cdot b = 0`) this is
    :math:`f(u) = A u^2 + B u + C \le 0` with
    :math:`A = (b\cdot v)^2 - \sin^2\theta`,
    :math:`B = 2\,(o - p)\cdot v\;b\cdot v` and
    :math:`C = ((o-p)\cdot v)^2 - \sin^2\theta\,|o-p|^2`. It holds
    somewhere on the interval when it holds at an end, or at the minimum of
    a convex :math:`f` inside the interval, or far out on an unbounded
    interval when :math:`f` is concave.

    Parameters
    ----------
    start, step : array_like, shape (k, 3)
        The segments run over ``t`` in ``[0, 1]`` (``[0, inf)`` where ``ray``).
    sites, normals : array_like, shape (k, 3)
        The cocone apex and a unit normal estimate per segment.
    theta : float
        The cocone angle, in ``(0, pi/2)``.
    ray : array_like of bool, shape (k,), optional
        Which segments are rays.

    Returns
    -------
    meets : ndarray of bool, shape (k,)
        False for segments with NaN coordinates or zero length.

    Examples
    --------
    >>> up = [[0, 0, 1.0]]
    >>> bool(segment_meets_cocone([[1, 0, 1.0]], [[0, 0, -2.0]], [[0, 0, 0.0]], up, np.pi / 8)[0])
    True
    >>> bool(segment_meets_cocone([[0.1, 0, 1.0]], [[0, 0, 1.0]], [[0, 0, 0.0]], up, np.pi / 8)[0])
    False
    """
    theta = _check_theta(theta)
    start, step = np.asarray(start, float), np.asarray(step, float)
    sites, normals = np.asarray(sites, float), np.asarray(normals, float)
    ray = np.zeros(len(start), bool) if ray is None else np.asarray(ray, bool)
    length = np.linalg.norm(step, axis=1)
    ok = np.isfinite(start).all(axis=1) & np.isfinite(step).all(axis=1) & (length > 0)
    direction = np.divide(step, length[:, None], out=np.zeros_like(step), where=ok[:, None])
    shift = np.einsum("ij,ij->i", sites - start, direction)     # start + shift * b is nearest
    origin = start + shift[:, None] * direction
    lo = -shift
    hi = np.where(ray, np.inf, length - shift)
    return ok & line_meets_cocone(origin, direction, lo, hi, sites, normals,
                                  np.sin(theta) ** 2)


def cocone_candidates(points, theta=np.pi / 8, *, tri=None, pole_data=None):
    """The cocone candidates: the mask over the Delaunay triangles.

    The dual Voronoi edge of a Delaunay triangle lies on the line through
    the triangle's circumcentre along its normal; only its extent comes from
    the circumcentres of the two tetrahedra (or, on the hull, a ray). The
    line is computed from the triangle itself, which keeps the test exact in
    practice for the nearly flat tetrahedra of the convex hull, whose
    circumcentres lie arbitrarily far away; an exactly flat tetrahedron (no
    circumcentre) leaves its edges unbounded on that side.

    Parameters
    ----------
    points : array_like, shape (n, 3)
        Centred samples (as accepted by :func:`voronoi.delaunay`).
    theta : float, optional
        The cocone angle.
    tri, pole_data : optional
        ``voronoi.delaunay(points)`` and ``medial_axis.poles(points, tri=tri)``
        when already computed.

    Returns
    -------
    mask : ndarray of bool, shape (k,)
        Over the triangles of ``manifold.delaunay_triangles(tri)``.
    edges : voronoi.VoronoiEdges
        The triangles (``edges.facets``) with their dual Voronoi edges.
    """
    theta = _check_theta(theta)
    if tri is None:
        tri = voronoi.delaunay(points)
    if pole_data is None:
        pole_data = _poles(points, tri=tri)
    points = np.asarray(tri.points, float)
    edges = voronoi.voronoi_edges(tri)
    f = edges.facets
    centre, normal, lo, hi = dual_edge_lines(points, edges)
    # A candidate: its dual Voronoi edge meets the cocones of all 3 corners.
    sin2 = np.sin(theta) ** 2
    mask = np.isfinite(centre).all(axis=1)
    for corner in range(3):
        site = f[:, corner]
        mask &= line_meets_cocone(centre, normal, lo, hi, points[site],
                                  pole_data.normal_plus[site], sin2)
    return mask, edges


def dual_edge_lines(points, edges):
    """The dual Voronoi edges of Delaunay triangles, as lines and intervals.

    Parameters
    ----------
    points : ndarray, shape (n, 3)
    edges : voronoi.VoronoiEdges
        The triangles (``edges.facets``) and their dual Voronoi edges.

    Returns
    -------
    centre, normal : ndarray, shape (k, 3)
        Each triangle's circumcentre and unit normal: the edge lies on
        ``centre + u * normal``.
    lo, hi : ndarray, shape (k,)
        Its interval of ``u`` (infinite ends for rays, and on both sides
        for an exactly flat tetrahedron).
    """
    f = edges.facets
    q0, q1, q2 = points[f[:, 0]], points[f[:, 1]], points[f[:, 2]]
    a, b = q1 - q0, q2 - q0
    axb = np.cross(a, b)
    area2 = np.einsum("ij,ij->i", axb, axb)
    with np.errstate(invalid="ignore", divide="ignore"):
        centre = q0 + (np.einsum("ij,ij->i", a, a)[:, None] * np.cross(b, axb)
                       + np.einsum("ij,ij->i", b, b)[:, None] * np.cross(axb, a)
                       ) / (2 * area2[:, None])
        normal = axb / np.sqrt(area2)[:, None]
    with np.errstate(invalid="ignore"):
        u0 = np.einsum("ij,ij->i", edges.start - centre, normal)
        u1 = np.einsum("ij,ij->i", edges.end - centre, normal)
        ray_sign = np.einsum("ij,ij->i", edges.direction, normal)
    u1 = np.where(edges.bounded, u1, np.where(ray_sign > 0, np.inf, -np.inf))
    lo, hi = np.fmin(u0, u1), np.fmax(u0, u1)
    unknown = np.isnan(u0) | np.isnan(u1)          # an exactly flat tetrahedron
    lo = np.where(unknown, -np.inf, lo)
    hi = np.where(unknown, np.inf, hi)
    return centre, normal, lo, hi


class CoconeResult(NamedTuple):
    """Stages of :func:`cocone` (``return_stages=True``).

    Attributes
    ----------
    faces : ndarray of int64, shape (f, 3)
    candidates : ndarray of int64, shape (c, 3)
        The cocone candidates before extraction.
    n_delaunay_triangles : int
    extraction : manifold.Extraction or None
    """

    faces: np.ndarray
    candidates: np.ndarray
    n_delaunay_triangles: int
    extraction: object


def cocone(points, theta=np.pi / 8, *, extract_manifold=True, repair=True,
           return_stages=False):
    """Reconstruct a surface with the cocone algorithm (Amenta et al. 2002).

    Parameters
    ----------
    points : array_like, shape (n, 3)
        Samples of a smooth closed surface: at least 5, distinct, not
        coplanar. They are centred internally (the output indexes the input).
    theta : float, optional
        The cocone angle, in ``(0, pi/2)``; the paper's pi/8 by default.
    extract_manifold : bool, optional
        True (default): the manifold extraction of
        :func:`manifold.extract_manifold`. False: all the candidates.
    repair : bool, optional
        When the extraction had to walk (an open or undersampled surface):
        close the walk's small gaps with candidates
        (:func:`manifold.fill_gaps`) and keep one fan at each pinched vertex
        (:func:`manifold.remove_pinched_fans`). The output is then an
        oriented 2-manifold, possibly with boundary. Default True.
    return_stages : bool, optional
        Return a :class:`CoconeResult` instead of the faces.

    Returns
    -------
    faces : ndarray of int64, shape (f, 3)
        Triangles into ``points``; with extraction, oriented outward.

    Raises
    ------
    TypeError, ValueError
        Fewer than 5 points, duplicates, coplanar points, NaN, or ``theta``
        out of range.
    MemoryError
        :class:`~surfrec_edu._validation.InsufficientMemoryError`, at once,
        when :data:`MEMORY_PER_POINT` times the number of points is more
        than the memory available.

    Examples
    --------
    >>> from surfrec_edu import datasets, mesh
    >>> points = datasets.ellipsoid().sample(2000, seed=0).points
    >>> faces = cocone(points)
    >>> mesh.is_closed(faces), mesh.euler_characteristic(faces)
    (True, 2)
    """
    theta = _check_theta(theta)
    points = as_reconstruction_input(points, what="cocone",
                                     bytes_per_point=MEMORY_PER_POINT)
    centred, _, _ = to_unit_box(points)     # exact, so any scale works
    tri = voronoi.delaunay(centred)
    mask, edges = cocone_candidates(centred, theta, tri=tri)
    candidates = edges.facets[mask].astype(np.int64)
    extraction = None
    faces = candidates
    if extract_manifold:
        extraction = manifold.extract_manifold(
            tri, mask, triangles=(edges.facets, edges.simplices))
        faces = extraction.faces
        if repair and extraction.method == "walk":
            faces = manifold.fill_gaps(centred, faces, candidates)
            faces = manifold.remove_pinched_fans(faces)
    if return_stages:
        return CoconeResult(faces, candidates, len(edges.facets), extraction)
    return faces
