"""Curve reconstruction in the plane: the crust and the NN-crust.

Given samples of an unknown smooth closed curve (or of several), both
algorithms return the polygon that joins each sample to its two neighbours
along the curve, and provably so when the sample is dense enough relative to
the local feature size:

* :func:`crust` is the *Voronoi filtering* of Amenta, Bern and Eppstein [1]_:
  triangulate the samples together with the vertices of their Voronoi
  diagram, and keep the Delaunay edges whose two ends are samples. The
  Voronoi vertices approximate the medial axis, and an edge survives only if
  some circle through its ends avoids the medial axis' stand-ins: a
  parameter-free, locally adaptive filter. Correct for r-samples with
  r < 0.252.
* :func:`nn_crust` is the nearest-neighbour crust of Dey and Kumar [2]_:
  every sample keeps its shortest Delaunay edge, plus its shortest Delaunay
  edge into the half-plane opposite that nearest neighbour. Correct for
  r-samples with r < 1/3.

Both return edges as an ``(m, 2)`` int64 array of indices into ``points``,
each row sorted (``i < j``) and the rows in lexicographic order, so that the
result does not depend on the order of the input.

References
----------
.. [1] N. Amenta, M. Bern and D. Eppstein, "The crust and the beta-skeleton:
   combinatorial curve reconstruction", Graphical Models and Image
   Processing 60(2), 125-135, 1998.
.. [2] T. K. Dey and P. Kumar, "A simple provable algorithm for curve
   reconstruction", Proc. 10th ACM-SIAM Symposium on Discrete Algorithms
   (SODA '99), 893-894, 1999.
"""

from typing import NamedTuple

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from . import sampling
from ..foundations import voronoi
from .._validation import as_delaunay_input, as_edges, to_unit_box

__all__ = [
    "crust",
    "crust_triangulation",
    "clipped_voronoi_vertices",
    "nn_crust",
    "voronoi_filtering",
    "VoronoiFiltering",
    "polygon_edges",
    "edge_difference",
    "union_sampling_ratio",
]

#: Voronoi vertices closer than this (times the bounding-box diagonal of the
#: samples) are merged before the second triangulation: cocircular samples
#: give many copies of one vertex, which Qhull cannot triangulate.
MERGE_TOLERANCE = 1e-9

#: Voronoi vertices farther than this (times the diagonal) from the centre of
#: the samples' bounding box are pulled in to that distance, along the same
#: direction: nearly flat Delaunay triangles on the convex hull have
#: circumcentres arbitrarily far away, and the far points cost Qhull its
#: precision (it then drops samples). Any distance above half the diagonal
#: keeps what such a vertex does (see the Notes of :func:`crust`).
CLIP_DISTANCE = 1.0


class VoronoiFiltering(NamedTuple):
    """Everything the crust computes, for figures and for checking it.

    Attributes
    ----------
    edges : ndarray of int64, shape (m, 2)
        The crust edges (as :func:`crust` returns them).
    voronoi_vertices : ndarray of float64, shape (k, 2)
        The Voronoi vertices of the samples that took part, after merging
        near-duplicates and pulling in the far ones.
    simplices : ndarray of int64, shape (t, 3)
        The Delaunay triangles of the samples and Voronoi vertices together;
        index ``i < n`` is sample ``i``, index ``n + j`` is Voronoi vertex ``j``.
    circle_centers : ndarray of float64, shape (m, 2)
        For each crust edge, the centre of the smallest circle through its
        two ends with no sample and no Voronoi vertex inside. It certifies
        that the edge belongs to the crust.
    circle_radii : ndarray of float64, shape (m,)
        The radii of those circles.
    """

    edges: np.ndarray
    voronoi_vertices: np.ndarray
    simplices: np.ndarray
    circle_centers: np.ndarray
    circle_radii: np.ndarray


# --------------------------------------------------------------------------- helpers


def _delaunay_keeping_samples(points, n_samples):
    """Delaunay triangles of samples plus extra points; every sample a vertex.

    Qhull may leave out points it finds numerically coincident with others
    (its *coplanar* points). For the extra points (Voronoi vertices) that is
    harmless: one of a cluster of nearly equal Voronoi vertices stands for
    all (on 100,000 samples of a smooth curve Qhull drops a few hundred). A
    dropped sample is not, and :func:`voronoi.delaunay` then raises.
    """
    tri = voronoi.delaunay(points, required=n_samples)
    return tri.simplices.astype(np.int64, copy=False)


def _unique_edges(simplices, n_keep=None):
    """The distinct sides of triangles, as sorted rows in lexicographic order.

    With ``n_keep``, only sides whose two ends are both below ``n_keep``.
    """
    sides = simplices[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    if n_keep is not None:
        sides = sides[(sides[:, 0] < n_keep) & (sides[:, 1] < n_keep)]
    return _sorted_unique_rows(sides)


def _sorted_unique_rows(edges):
    """Sort each edge's ends, drop repeats, sort the rows lexicographically."""
    edges = np.sort(np.asarray(edges, dtype=np.int64).reshape(-1, 2), axis=1)
    if len(edges) == 0:
        return edges
    base = int(edges.max()) + 1
    keys = np.unique(edges[:, 0] * base + edges[:, 1])
    return np.column_stack([keys // base, keys % base])


def _merge_close(vertices, tolerance):
    """Replace each cluster of points closer than ``tolerance`` by one of them."""
    if len(vertices) < 2:
        return vertices
    pairs = cKDTree(vertices).query_pairs(tolerance, output_type="ndarray")
    if len(pairs) == 0:
        return vertices
    n = len(vertices)
    graph = coo_matrix((np.ones(len(pairs), dtype=np.int8), (pairs[:, 0], pairs[:, 1])),
                       shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    _, first = np.unique(labels, return_index=True)
    return vertices[np.sort(first)]


def clipped_voronoi_vertices(points, simplices):
    """The Voronoi vertices of the samples, ready to be triangulated with them.

    Circumcentres of the Delaunay triangles, without the non-finite ones of
    degenerate triangles; the far ones pulled in to ``CLIP_DISTANCE``
    diagonals from the centre of the bounding box (same direction); then
    clusters closer than ``MERGE_TOLERANCE`` diagonals merged into one.

    Parameters
    ----------
    points : ndarray, shape (n, 2)
        Checked samples.
    simplices : ndarray of int, shape (t, 3)
        Their Delaunay triangles.

    Returns
    -------
    vertices : ndarray, shape (k, 2)
    """
    centers = voronoi.circumcenters(points, simplices)
    centers = centers[np.isfinite(centers).all(axis=1)]
    low, high = points.min(axis=0), points.max(axis=0)
    diagonal = float(np.linalg.norm(high - low))
    middle = 0.5 * (low + high)
    offset = centers - middle
    distance = np.sqrt((offset * offset).sum(axis=1))
    far = distance > CLIP_DISTANCE * diagonal
    if far.any():
        scale = CLIP_DISTANCE * diagonal / distance[far]
        centers[far] = middle + offset[far] * scale[:, None]
    return _merge_close(centers, MERGE_TOLERANCE * diagonal)


# --------------------------------------------------------------------------- the crust


def voronoi_filtering(points):
    """The crust of a planar sample, with the Voronoi vertices and empty circles.

    Parameters
    ----------
    points : array_like, shape (n, 2)
        The samples: at least 3, no duplicates, not all collinear.

    Returns
    -------
    VoronoiFiltering
        The crust edges and what certifies them (see :class:`VoronoiFiltering`).

    Raises
    ------
    TypeError
        If ``points`` does not hold real numbers.
    ValueError
        If ``points`` is not ``(n, 2)``, has NaN, fewer than 3 points,
        duplicates, or all points on a line.

    See Also
    --------
    crust : the edges alone.

    Examples
    --------
    >>> t = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    >>> result = voronoi_filtering(np.column_stack([np.cos(t), 0.6 * np.sin(t)]))
    >>> len(result.edges), bool(np.all(result.circle_radii > 0))
    (40, True)
    """
    middle, edges, vertices, simplices = crust_triangulation(points)
    local = np.asarray(points, dtype=np.float64) - middle   # checked above
    n = len(local)
    everything = np.vstack([local, vertices])
    centers, radii = _smallest_empty_circles(everything, simplices, edges, n)
    return VoronoiFiltering(edges, vertices + middle, simplices, centers + middle, radii)


def _smallest_empty_circles(everything, simplices, edges, n):
    """For each edge of a Delaunay triangulation, the smallest circle through its ends
    with no point inside.

    The empty circles through the ends of a Delaunay edge are centred on its
    dual Voronoi edge: the segment between the circumcentres of its two
    triangles, or for a convex-hull edge the ray from the circumcentre of its
    one triangle, outward. The smallest is centred at the point of that
    segment (or ray) nearest to the edge's midpoint.
    """
    sides = np.sort(simplices[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    third = simplices[:, [2, 0, 1]].ravel()              # the vertex opposite each side
    owner = np.repeat(np.arange(len(simplices)), 3)
    both = sides[:, 1] < n
    keys = sides[both, 0] * n + sides[both, 1]
    owner, third = owner[both], third[both]
    order = np.argsort(keys, kind="stable")
    keys, owner, third = keys[order], owner[order], third[order]
    wanted = edges[:, 0] * n + edges[:, 1]
    first = np.searchsorted(keys, wanted, side="left")
    count = np.searchsorted(keys, wanted, side="right") - first
    circumcenters = voronoi.circumcenters(everything, simplices)
    c1 = circumcenters[owner[first]]
    p, q = everything[edges[:, 0]], everything[edges[:, 1]]
    m = 0.5 * (p + q)
    # Two triangles: the segment c1 c2.
    second = np.minimum(first + 1, len(keys) - 1)
    c2 = circumcenters[owner[second]]
    span = c2 - c1
    length2 = (span * span).sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        along = np.clip(((m - c1) * span).sum(axis=1) / length2, 0.0, 1.0)
    along[length2 == 0] = 0.0
    center = c1 + along[:, None] * span
    # One triangle (a hull edge): the ray from c1 away from the opposite vertex.
    hull = count == 1
    if hull.any():
        tangent = q[hull] - p[hull]
        normal = np.column_stack([tangent[:, 1], -tangent[:, 0]])
        away = ((p[hull] - everything[third[first[hull]]]) * normal).sum(axis=1)
        normal *= np.where(away < 0, -1.0, 1.0)[:, None]
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        t = np.maximum(((m[hull] - c1[hull]) * normal).sum(axis=1), 0.0)
        center[hull] = c1[hull] + t[:, None] * normal
    return center, np.linalg.norm(center - p, axis=1)


def crust_triangulation(points):
    """The Delaunay triangulation of samples and Voronoi vertices; the crust.

    Parameters
    ----------
    points : array_like, shape (n, 2)
        The samples: at least 3, no duplicates, not all collinear.

    Returns
    -------
    middle : ndarray, shape (2,)
        The centre of the bounding box; the work is done on
        ``points - middle``, which Qhull resolves best.
    edges : ndarray of int64, shape (m, 2)
        The crust edges (as :func:`crust` returns them).
    vertices : ndarray, shape (k, 2)
        The Voronoi vertices, relative to ``middle``.
    simplices : ndarray of int64, shape (t, 3)
        The Delaunay triangles of samples (indices ``< n``) and Voronoi
        vertices (index ``n + j`` is vertex ``j``) together.
    """
    points = as_delaunay_input(points, dim=2)
    n = len(points)
    local, middle, scale = to_unit_box(points)     # exact: any scale works
    tri = voronoi.delaunay(local)
    vertices = clipped_voronoi_vertices(local, tri.simplices)
    simplices = _delaunay_keeping_samples(np.vstack([local, vertices]), n)
    edges = _unique_edges(simplices, n_keep=n)      # both ends samples
    return middle, edges, vertices * scale, simplices


def crust(points):
    """The crust of a planar sample (Amenta, Bern and Eppstein, 1998).

    Triangulate the samples together with the vertices of their Voronoi
    diagram and keep the Delaunay edges whose two ends are both samples. For
    an r-sample of a smooth closed curve with r < 0.252 these are exactly
    the edges between samples adjacent along the curve.

    Parameters
    ----------
    points : array_like, shape (n, 2)
        The samples: at least 3, no duplicates, not all collinear.

    Returns
    -------
    edges : ndarray of int64, shape (m, 2)
        Index pairs into ``points``, each row sorted, rows in lexicographic
        order (so the result does not depend on the input order).

    Raises
    ------
    TypeError
        If ``points`` does not hold real numbers.
    ValueError
        If ``points`` is not ``(n, 2)``, has NaN, fewer than 3 points,
        duplicates, or all points on a line.

    See Also
    --------
    voronoi_filtering : the same, with the Voronoi vertices and empty circles.
    nn_crust : a simpler algorithm with a better sampling bound.

    Notes
    -----
    Two numerical precautions keep Qhull reliable. Voronoi vertices closer
    than ``MERGE_TOLERANCE`` bounding-box diagonals are merged: cocircular
    samples share one Voronoi vertex, which would otherwise appear many
    times. And Voronoi vertices farther than ``CLIP_DISTANCE`` diagonals from
    the middle ``m`` of the bounding box are pulled in to that distance along
    the ray from ``m``. Such a vertex ``v`` is the centre of the empty
    circumcircle ``C`` of a nearly flat Delaunay triangle ``pqr`` whose
    convex-hull side ``pq`` it lies beyond; every circle through ``p`` and
    ``q`` with no sample inside contains the part of ``C`` beyond ``pq``, so
    ``v`` blocks the edge ``pq``. Pulled in to any distance above half the
    diagonal, ``v`` stays inside ``C`` (it moves towards ``m`` by less than
    ``|v - m| - |m - p| <= |v - p|``) and beyond ``pq``, so it still blocks
    it. The function checks that no sample was dropped from the
    triangulation.

    Examples
    --------
    >>> t = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    >>> crust(np.column_stack([np.cos(t), np.sin(t)]))[:3].tolist()
    [[0, 1], [0, 11], [1, 2]]
    """
    return crust_triangulation(points)[1]


# --------------------------------------------------------------------------- the NN-crust


def nn_crust(points, *, return_neighbours=False):
    """The NN-crust of a planar sample (Dey and Kumar, 1999).

    Each sample ``p`` keeps the edge to its nearest neighbour ``q``, and the
    shortest edge ``ps`` to a sample in the half-plane opposite ``q``, that is
    with ``(s - p) . (q - p) < 0`` (its *half-neighbour*). Candidates are the
    Delaunay edges of the samples, which contain both. For an r-sample of a
    smooth closed curve with r < 1/3 the result is exactly the edges between
    samples adjacent along the curve.

    Parameters
    ----------
    points : array_like, shape (n, 2)
        The samples: at least 3, no duplicates, not all collinear.
    return_neighbours : bool, optional
        Also return each sample's nearest neighbour and half-neighbour.

    Returns
    -------
    edges : ndarray of int64, shape (m, 2)
        Index pairs into ``points``, each row sorted, rows in lexicographic
        order.
    nearest : ndarray of int64, shape (n,)
        Only with ``return_neighbours``: the index of each sample's nearest
        neighbour.
    half : ndarray of int64, shape (n,)
        Only with ``return_neighbours``: each sample's half-neighbour, or -1
        where no Delaunay neighbour lies in the opposite half-plane.

    Raises
    ------
    TypeError
        If ``points`` does not hold real numbers.
    ValueError
        If ``points`` is not ``(n, 2)``, has NaN, fewer than 3 points,
        duplicates, or all points on a line.

    Notes
    -----
    Ties between equally long edges are broken by the coordinates of the
    other end (not by its index), so that the result does not depend on the
    order of the input.

    Examples
    --------
    >>> t = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    >>> len(nn_crust(np.column_stack([np.cos(t), 0.5 * np.sin(t)])))
    12
    """
    points, _, _ = to_unit_box(as_delaunay_input(points, dim=2))  # exact
    n = len(points)
    edges = voronoi.delaunay_edges(voronoi.delaunay(points))
    # Every Delaunay edge in both directions, sorted by start, then length,
    # then the other end's coordinates: the first row per start is the
    # nearest neighbour.
    start = np.concatenate([edges[:, 0], edges[:, 1]])
    end = np.concatenate([edges[:, 1], edges[:, 0]])
    vector = points[end] - points[start]
    length = (vector * vector).sum(axis=1)
    order = np.lexsort((points[end, 1], points[end, 0], length, start))
    start, end, vector = start[order], end[order], vector[order]
    first = np.r_[True, start[1:] != start[:-1]]
    nearest = np.empty(n, dtype=np.int64)
    nearest[start[first]] = end[first]
    # The half-neighbour: the first row per start whose direction makes an
    # obtuse angle with the direction to the nearest neighbour.
    towards_nearest = points[nearest[start]] - points[start]
    opposite = (vector * towards_nearest).sum(axis=1) < 0
    start_o, end_o = start[opposite], end[opposite]
    first_o = np.zeros(len(start_o), dtype=bool)
    first_o[:1] = True
    first_o[1:] = start_o[1:] != start_o[:-1]
    half = np.full(n, -1, dtype=np.int64)
    half[start_o[first_o]] = end_o[first_o]
    index = np.arange(n)
    has_half = half >= 0
    result = _sorted_unique_rows(np.vstack([
        np.column_stack([index, nearest]),
        np.column_stack([index[has_half], half[has_half]]),
    ]))
    if return_neighbours:
        return result, nearest, half
    return result


# --------------------------------------------------------------------------- checking


def polygon_edges(sizes):
    """The edges of closed polygons through consecutive samples.

    For samples given curve by curve, each curve's samples in order along it,
    and the curves concatenated: the edges joining consecutive samples of each
    curve, cyclically. This is what a correct reconstruction returns.

    Parameters
    ----------
    sizes : int or sequence of int
        The number of samples on each closed curve (each at least 3).

    Returns
    -------
    edges : ndarray of int64, shape (sum(sizes), 2)
        Sorted rows, in lexicographic order (as :func:`crust` returns them).

    Raises
    ------
    ValueError
        If a curve has fewer than 3 samples.

    Examples
    --------
    >>> polygon_edges([3, 4]).tolist()
    [[0, 1], [0, 2], [1, 2], [3, 4], [3, 6], [4, 5], [5, 6]]
    """
    sizes = np.atleast_1d(np.asarray(sizes))
    if sizes.ndim != 1 or not np.issubdtype(sizes.dtype, np.integer):
        raise TypeError("sizes must be an integer or a sequence of integers")
    if np.any(sizes < 3):
        raise ValueError(f"every closed curve needs at least 3 samples, got sizes {sizes.tolist()}")
    offsets = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    index = np.arange(int(sizes.sum()))
    curve = np.repeat(np.arange(len(sizes)), sizes)
    local = index - offsets[curve]
    following = offsets[curve] + (local + 1) % sizes[curve]
    return _sorted_unique_rows(np.column_stack([index, following]))


def edge_difference(edges, expected):
    """The edges missing from a reconstruction, and the extra ones.

    Parameters
    ----------
    edges, expected : array_like, shape (m, 2) and (k, 2)
        Index pairs, in any order and orientation.

    Returns
    -------
    missing : ndarray of int64, shape (a, 2)
        Edges of ``expected`` that ``edges`` lacks (sorted rows).
    extra : ndarray of int64, shape (b, 2)
        Edges of ``edges`` not in ``expected``.

    Examples
    --------
    >>> missing, extra = edge_difference([[1, 0], [1, 2]], [[0, 1], [2, 0]])
    >>> missing.tolist(), extra.tolist()
    ([[0, 2]], [[1, 2]])
    """
    got = _sorted_unique_rows(as_edges(edges))
    want = _sorted_unique_rows(as_edges(expected, name="expected"))
    if len(got) == 0 or len(want) == 0:
        return want, got
    base = int(max(got.max(), want.max())) + 1
    got_keys = got[:, 0] * base + got[:, 1]
    want_keys = want[:, 0] * base + want[:, 1]
    return want[~np.isin(want_keys, got_keys)], got[~np.isin(got_keys, want_keys)]


def union_sampling_ratio(curves, parameters, *, n_dense=8192):
    r"""Estimate the sampling ratio of several curves sampled together.

    Sampled one at a time (:func:`surfrec_edu.sampling.r_sample`), each curve
    only knows its own medial axis; together they have more of it, between
    them, and the samples may no longer be an r-sample of the union. For a
    point :math:`x` on curve :math:`A` a point of the union's medial axis
    either belongs to :math:`A`'s own medial axis or is at least
    :math:`d(x, B)/2` from :math:`x` for some other curve :math:`B` (it has a
    nearest point on :math:`B` and is no farther from :math:`A`), so

    .. math::

        \mathrm{lfs}(x) \ge \min\bigl(\mathrm{lfs}_A(x),\ \min_{B \ne A} d(x, B)/2\bigr),

    and the largest ratio :math:`d(x, S) / \text{that bound}` over a dense set
    of curve points bounds the union's sampling ratio from above (up to the
    density of that set), with each curve's own ratio from
    :func:`surfrec_edu.sampling.sampling_ratio`.

    Parameters
    ----------
    curves : sequence of datasets.Curve
        Disjoint closed curves.
    parameters : sequence of array_like
        For each curve, the parameters ``t`` of its samples.
    n_dense : int, optional
        Curve points per curve at which the bound is evaluated.

    Returns
    -------
    ratio : float
        At least the largest of the curves' own sampling ratios.

    Raises
    ------
    ValueError
        If the numbers of curves and of parameter arrays differ, or there
        are none.

    Examples
    --------
    >>> from surfrec_edu import datasets
    >>> outer, inner = datasets.circle(2.0), datasets.circle(1.0)
    >>> t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    >>> bool(union_sampling_ratio([outer, inner], [t, t]) > 0.06)   # lfs is 0.5, not 1
    True
    """
    curves, parameters = list(curves), [np.asarray(t, dtype=float).ravel() for t in parameters]
    if not curves or len(curves) != len(parameters):
        raise ValueError("give one array of sample parameters per curve, and at least one curve")
    samples = np.vstack([curve.point(t) for curve, t in zip(curves, parameters)])
    tree = cKDTree(samples)
    grid = np.linspace(0, 2 * np.pi, int(n_dense), endpoint=False)
    dense = [curve.point(grid) for curve in curves]
    worst = max(sampling.sampling_ratio(curve, t) for curve, t in zip(curves, parameters))
    for i, curve in enumerate(curves):
        bound = sampling.local_feature_size(curve, grid)
        for j, other in enumerate(dense):
            if j != i:
                bound = np.minimum(bound, cKDTree(other).query(dense[i])[0] / 2)
        worst = max(worst, float(np.max(tree.query(dense[i])[0] / bound)))
    return worst
