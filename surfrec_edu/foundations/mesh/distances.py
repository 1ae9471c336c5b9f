"""Distances between points and triangle meshes: exact, Hausdorff, Chamfer.

The exact distance from points to a mesh is found with the
closest-point-on-triangle computation of Ericson [2]_ over candidate
triangles that a k-d tree prunes; the Hausdorff and Chamfer distances
between point sets and meshes follow [3]_ [4]_.

References
----------
.. [2] C. Ericson, *Real-Time Collision Detection*, Morgan Kaufmann, 2004,
   section 5.1.5.
.. [3] P. Cignoni, C. Rocchini and R. Scopigno, "Metro: measuring error on
   simplified surfaces", Computer Graphics Forum 17(2), 1998.
.. [4] H. G. Barrow, J. M. Tenenbaum, R. C. Bolles and H. C. Wolf,
   "Parametric correspondence and chamfer matching", IJCAI 1977.
"""

import itertools

import numpy as np
from scipy.spatial import cKDTree

from ..._validation import as_integer, as_points
from ._core import Mesh, is_mesh_pair, mesh_args
from .geometry import sample_surface

__all__ = [
    "REGION_NAMES",
    "closest_point_on_triangle",
    "closest_points",
    "point_mesh_distance",
    "directed_distances",
    "hausdorff",
    "chamfer",
]


#: Names of the seven regions of :func:`closest_point_on_triangle`, by code.
REGION_NAMES = ("vertex A", "vertex B", "vertex C", "edge AB", "edge BC", "edge CA", "face")


def _dot(u, v):
    return np.einsum("ij,ij->i", u, v)


def _closest_on_segment(p, a, b):
    ab = b - a
    length2 = _dot(ab, ab)
    t = np.divide(_dot(p - a, ab), length2, out=np.zeros(len(p)), where=length2 > 0)
    return a + np.clip(t, 0.0, 1.0)[:, None] * ab


def closest_point_on_triangle(points, a, b, c, *, return_region=False):
    """The point of each triangle closest to each point (Ericson's method).

    The plane of a triangle ABC is cut into seven regions by the lines
    through its edges' endpoints perpendicular to the edges: three vertex
    regions, three edge regions and the face. Which region a point falls in
    is decided by the signs of a few dot products, tested in the order of
    Ericson [2]_ (section 5.1.5): vertex A, vertex B, edge AB, vertex C,
    edge CA, edge BC, and else the face. Then the closest point is the
    vertex, the projection on the edge, or the projection on the plane (its
    barycentric coordinates from the same dot products). Points off the
    plane fall in the region of their projection.

    Parameters
    ----------
    points : array_like, shape (k, d)
        ``d`` = 2 or 3.
    a, b, c : array_like, shape (k, d) or (d,)
        The triangles' corners, one triangle per point (broadcast).
    return_region : bool, optional
        Also return which of the seven regions each point is in.

    Returns
    -------
    closest : ndarray of float64, shape (k, d)
    region : ndarray of int64, shape (k,)
        Only with ``return_region``: codes into :data:`REGION_NAMES`
        (0, 1, 2 vertices A, B, C; 3, 4, 5 edges AB, BC, CA; 6 the face).
        Degenerate (zero-area) triangles are treated as their three edges
        as segments, and get the region of the edge.

    Examples
    --------
    >>> closest_point_on_triangle([[0.2, 0.2, 1.0]], [0, 0, 0], [1, 0, 0], [0, 1, 0])
    array([[0.2, 0.2, 0. ]])
    """
    p = as_points(points, dim=(2, 3), min_points=0)
    k, d = p.shape
    corners = []
    for x, name in ((a, "a"), (b, "b"), (c, "c")):
        x = as_points(np.atleast_2d(x), dim=d, min_points=0, name=name)
        if len(x) not in (1, k):
            raise ValueError(f"{name} must have one row or one per point ({k}), got {len(x)}")
        corners.append(np.broadcast_to(x, (k, d)))
    closest, region = closest_points(p, *corners)
    return (closest, region) if return_region else closest


def closest_points(p, a, b, c):
    """The core of :func:`closest_point_on_triangle`, on (k, d) arrays."""
    k = len(p)
    ab, ac = b - a, c - a
    ap, bp, cp = p - a, p - b, p - c
    d1, d2 = _dot(ab, ap), _dot(ac, ap)
    d3, d4 = _dot(ab, bp), _dot(ac, bp)
    d5, d6 = _dot(ab, cp), _dot(ac, cp)
    va = d3 * d6 - d5 * d4  # barycentric weights times twice the squared area
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2

    def ratio(num, den):
        return np.divide(num, den, out=np.zeros(k), where=den != 0)[:, None]

    conditions = [
        (d1 <= 0) & (d2 <= 0),                              # vertex A
        (d3 >= 0) & (d4 <= d3),                             # vertex B
        (vc <= 0) & (d1 >= 0) & (d3 <= 0),                  # edge AB
        (d6 >= 0) & (d5 <= d6),                             # vertex C
        (vb <= 0) & (d2 >= 0) & (d6 <= 0),                  # edge CA
        (va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0),        # edge BC
    ]
    total = va + vb + vc
    candidates = [
        a,
        b,
        a + ratio(d1, d1 - d3) * ab,
        c,
        a + ratio(d2, d2 - d6) * ac,
        b + ratio(d4 - d3, (d4 - d3) + (d5 - d6)) * (c - b),
        a + ratio(vb, total) * ab + ratio(vc, total) * ac,  # the face
    ]
    codes = np.array([0, 1, 3, 2, 5, 4, 6])  # test order -> REGION_NAMES code
    which = np.select(conditions, np.arange(6), default=6)
    closest = np.choose(which[:, None], candidates)
    region = codes[which]

    # Zero-area triangles: the closest of the three edges as segments.
    scale = np.maximum(_dot(ab, ab), _dot(ac, ac))
    flat = total <= 1e-14 * scale**2
    if flat.any():
        closest[flat], region[flat] = _closest_on_edges(
            p[flat], a[flat], b[flat], c[flat])
    return closest, region.astype(np.int64)


def _closest_on_edges(p, a, b, c):
    """The closest point of the three edges of each (flat) triangle, and 3 + edge."""
    options = [_closest_on_segment(p, s, t) for s, t in ((a, b), (b, c), (c, a))]
    gaps = np.stack([_dot(p - q, p - q) for q in options], axis=1)
    best = np.argmin(gaps, axis=1)
    return np.choose(best[:, None], options), 3 + best


def _group_argmin(values, groups, n_groups):
    """For contiguous groups, the index of each group's smallest value."""
    best = np.full(n_groups, np.inf)
    np.minimum.at(best, groups, values)
    hits = np.flatnonzero(values == best[groups])
    _, first = np.unique(groups[hits], return_index=True)
    return hits[first]


def point_mesh_distance(points, vertices, faces=None, *, return_closest=False,
                        max_pairs=2**18):
    """The exact distance from each point to a triangle mesh.

    For each point, the distance to the nearest triangle, computed exactly
    with :func:`closest_point_on_triangle` over the triangles that could be
    nearest:

    1. a k-d tree over the triangles' centroids finds each point's nearest
       centroid; the exact distance ``u`` to that centroid's triangle bounds
       the answer from above;
    2. a triangle of circumradius-like radius ``r`` (the largest distance
       from its centroid to a corner) has all its points within ``r`` of its
       centroid, so a triangle nearer than ``u`` has its centroid within
       ``u + R`` of the point, ``R`` the largest ``r`` of the mesh. The tree
       lists those candidates;
    3. the exact distance to every candidate; the smallest wins.

    Points are processed in chunks of at most ``max_pairs`` (point, candidate)
    pairs to bound the memory. Few candidates survive near the surface or
    far from it; points near the centre of a round shape (nearly
    equidistant from everything) and meshes with a few huge triangles among
    small ones make many.

    Parameters
    ----------
    points : array_like, shape (k, 3)
    vertices : array_like, shape (n, 3), or Mesh
    faces : array_like, shape (m, 3), optional
        Omitted when ``vertices`` is a :class:`Mesh` or a pair.
    return_closest : bool, optional
        Also return the closest points and their triangles.
    max_pairs : int, optional
        Chunk size, in (point, candidate triangle) pairs.

    Returns
    -------
    distances : ndarray of float64, shape (k,)
    closest : ndarray of float64, shape (k, 3)
        Only with ``return_closest``: the nearest point of the mesh.
    face_index : ndarray of int64, shape (k,)
        Only with ``return_closest``: the triangle it lies on (the first one,
        by candidate order, when several tie, e.g. at a shared edge).

    Raises
    ------
    ValueError
        If the mesh has no faces, or the input is malformed.

    Examples
    --------
    >>> square = Mesh(np.array([[0., 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]),
    ...               np.array([[0, 1, 2], [0, 2, 3]]))
    >>> point_mesh_distance([[0.5, 0.5, 2.0], [2.0, 0.5, 0.0]], square)
    array([2., 1.])
    """
    vertices, faces = mesh_args(vertices, faces)
    points = as_points(points, dim=3, min_points=0)
    max_pairs = as_integer(max_pairs, "max_pairs", minimum=1)
    if len(faces) == 0:
        raise ValueError("point_mesh_distance needs a mesh with faces")
    corners = vertices[faces]                                # (m, 3, 3)
    centroids = corners.mean(axis=1)
    R = np.linalg.norm(corners - centroids[:, None], axis=2).max()
    tree = cKDTree(centroids)

    # 1. An upper bound from the triangle of the nearest centroid.
    _, nearest = tree.query(points)
    closest = closest_points(points, *corners[nearest].transpose(1, 0, 2))[0]
    distance = np.linalg.norm(points - closest, axis=1)
    face_index = nearest.astype(np.int64)

    # 2. Candidates within u + R (a hair more, for rounding), in chunks.
    slack = 1e-12 * (1 + np.abs(points).max(initial=0))
    reach = distance + R * (1 + 1e-9) + slack
    for point, face in _candidate_pairs(tree, points, reach, max_pairs):
        # 3. Exact distances to every candidate; keep each point's nearest.
        q = closest_points(points[point],
                           *corners[face].transpose(1, 0, 2))[0]
        gap = np.linalg.norm(points[point] - q, axis=1)
        best = _group_argmin(gap, point - point[0], point[-1] - point[0] + 1)
        best = best[gap[best] < distance[point[best]]]
        winner = point[best]
        distance[winner] = gap[best]
        closest[winner] = q[best]
        face_index[winner] = face[best]
    return (distance, closest, face_index) if return_closest else distance


def _candidate_pairs(tree, points, reach, max_pairs):
    """(point, face) index pairs within ``reach``, in chunks of <= max_pairs.

    Each chunk is a run of consecutive points (at least one), all of whose
    candidate pairs it holds; the point indices are non-decreasing.
    """
    counts = tree.query_ball_point(points, reach, return_length=True)
    cumulative = np.cumsum(counts)
    start = 0
    while start < len(points):
        done = cumulative[start - 1] if start else 0
        stop = int(np.searchsorted(cumulative, done + max_pairs, side="right"))
        chunk = np.arange(start, max(stop, start + 1))
        lists = tree.query_ball_point(points[chunk], reach[chunk],
                                      return_sorted=False)
        point = np.repeat(chunk, counts[chunk])
        face = np.fromiter(itertools.chain.from_iterable(lists),
                           dtype=np.int64, count=len(point))
        if len(point):
            yield point, face
        start = chunk[-1] + 1


def _as_geometry(x, name):
    """A point set (ndarray) or a mesh (Mesh), validated."""
    if is_mesh_pair(x):
        return Mesh(*mesh_args(x))
    return as_points(x, dim=(2, 3), name=name)


def _sample_points(x, samples, seed):
    """The points a directed distance is measured from."""
    if isinstance(x, Mesh):
        if samples is None:
            return x.vertices[np.unique(x.faces)]
        return sample_surface(x, n=samples, seed=seed)[0]
    return x


def directed_distances(a, b, *, samples=None, seed=0):
    """The distance from each point of ``a`` to the set ``b``.

    Parameters
    ----------
    a, b : ndarray of shape (n, d), or Mesh or (vertices, faces)
        Point sets (``d`` = 2 or 3) or triangle meshes (3D).
    samples : int, optional
        When ``a`` is a mesh: measure from this many area-uniform samples of
        its surface (seeded) instead of from its vertices (the vertices that
        faces use).
    seed : int, optional
        Seed of the surface samples.

    Returns
    -------
    distances : ndarray of float64, shape (k,)
        From each point of ``a`` (or each vertex or sample) to the nearest
        point of ``b``: of the point set by a k-d tree, of the mesh's
        triangles exactly by :func:`point_mesh_distance`.

    Raises
    ------
    ValueError
        If the dimensions differ or an input is malformed.
    """
    a = _as_geometry(a, "a")
    b = _as_geometry(b, "b")
    da, db = (x.vertices.shape[1] if isinstance(x, Mesh) else x.shape[1]
              for x in (a, b))
    if da != db:
        raise ValueError("a and b must have the same dimension, "
                         f"not {da}, {db}")
    source = _sample_points(a, samples, seed)
    if isinstance(b, Mesh):
        return point_mesh_distance(source, b)
    return cKDTree(b).query(source)[0]


def hausdorff(a, b, *, samples=None, seed=0, return_directed=False):
    """The (symmetric) Hausdorff distance between two point sets or meshes.

    ``H(A, B) = max(h(A, B), h(B, A))`` with the directed distance
    ``h(A, B) = max over a in A of min over b in B of |a - b|``: the farthest
    any point of one set is from the other. One far outlier decides it.

    Exact for point sets. Where a mesh is the target ``B``, distances go to
    its surface exactly. Where a mesh is the source ``A``, the maximum is
    taken over its vertices, or over ``samples`` surface samples (the Metro
    approach [3]_): a lower bound on the Hausdorff distance of the surface,
    which can peak inside a triangle.

    Parameters
    ----------
    a, b : ndarray of shape (n, d), or Mesh or (vertices, faces)
    samples : int, optional
        Surface samples per mesh (seeded; each mesh sampled independently of
        the other, so ``hausdorff(a, b) == hausdorff(b, a)``).
    seed : int, optional
    return_directed : bool, optional
        Also return ``h(A, B)`` and ``h(B, A)``.

    Returns
    -------
    float, or (float, float, float) with ``return_directed``

    Examples
    --------
    >>> hausdorff([[0, 0], [1, 0]], [[0, 0], [1, 0], [1, 5]])
    5.0
    """
    ab = directed_distances(a, b, samples=samples, seed=seed).max(initial=0.0)
    ba = directed_distances(b, a, samples=samples, seed=seed).max(initial=0.0)
    h = float(max(ab, ba))
    return (h, float(ab), float(ba)) if return_directed else h


def chamfer(a, b, *, samples=None, seed=0, squared=False):
    """The Chamfer distance between two point sets or meshes.

    The mean of the two directed mean distances,

    ``C(A, B) = ( mean_a d(a, B) + mean_b d(b, A) ) / 2``,

    in units of length (not squared, unless ``squared``), so that
    ``C(A, B) <= H(A, B)`` always: an average error where Hausdorff is the
    worst one. Which points the means run over is as in :func:`hausdorff`.
    (Learning papers often *add* the two means of *squared* distances; that
    is ``2 * chamfer(a, b, squared=True)``.)

    Parameters
    ----------
    a, b : ndarray of shape (n, d), or Mesh or (vertices, faces)
    samples : int, optional
        Surface samples per mesh (seeded).
    seed : int, optional
    squared : bool, optional
        Average squared distances instead.

    Returns
    -------
    float

    Examples
    --------
    >>> a, b = [[0, 0], [1, 0]], [[0, 0], [1, 0], [1, 5]]
    >>> round(chamfer(a, b), 6)  # (0 + 5/3) / 2
    0.833333
    """
    ab = directed_distances(a, b, samples=samples, seed=seed)
    ba = directed_distances(b, a, samples=samples, seed=seed)
    if squared:
        ab, ba = ab**2, ba**2
    return float((ab.mean() + ba.mean()) / 2)
