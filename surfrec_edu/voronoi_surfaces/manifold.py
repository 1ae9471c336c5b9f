"""Manifold extraction: from candidate Delaunay triangles to an oriented surface.

Crust and cocone both end with a set of *candidate triangles*: Delaunay
triangles of the samples that are likely to lie on the surface. The set is
not yet a surface: near the surface a few extra triangles sneak in (slivers
whose four vertices are nearly cospherical contribute two or more triangles
over the same patch), and in badly sampled places triangles are missing.
This module turns the candidates into a surface, in the two steps of Amenta,
Bern and Kamvysselis [1]_ and Amenta, Choi, Dey and Leekha [2]_:

1. **Sharp-edge pruning** (:func:`prune_sharp_edges`). An edge is *sharp*
   when its incident candidates all lie within a wedge of dihedral angle
   less than pi/2 (the largest gap between consecutive candidates around the
   edge exceeds 3 pi/2); an edge with a single candidate is the extreme case
   (gap 2 pi). A smooth closed surface has no sharp edges, so triangles with
   a sharp edge are removed, repeatedly.
2. **Extraction** (:func:`extract_manifold`). Instead of the papers' walk
   over the candidates, the Delaunay *tetrahedra* are flood-filled from
   infinity, crossing only non-candidate triangles; the surface is the
   boundary between the region reached (the outside) and the rest. That
   boundary is closed by construction; the candidates decide where it runs.
   The flood fill is one call to
   :func:`scipy.sparse.csgraph.connected_components`.

Limits of the flood fill. It needs the candidates to *enclose* a region:
on an open surface (a scan with holes, like the base of the Stanford bunny),
or where a single candidate is missing on a closed one, the outside leaks in
and the part of the surface around the leak disappears (the whole surface,
if the leak reaches every interior tetrahedron). :func:`extract_manifold`
detects this (``used_fraction``, the share of samples on the output) and by
default falls back to **the walk** (:func:`walk_manifold`), the papers' own
extraction: from candidate hull triangles, oriented outward, it crosses each
edge to the candidate met first when turning around the edge from the
current triangle toward its outer side, refuses a third triangle at any
edge, and stops at edges with no other candidate -- the holes. The walk's
output is edge-manifold and, when its choices never conflict, consistently
oriented; it may have non-manifold vertices, and full sharp-edge pruning is
not applied before it (on an open surface pruning eats everything from the
rim), only a few rounds against flaps. On dense samples of closed surfaces
the flood fill and the walk return the same oriented surface (tested).
Two repairs of the walk's output are available (the cocone applies both
when it had to walk): :func:`fill_gaps` closes the small gaps the walk
leaves where the first candidate it met was blocked but another fits, and
:func:`remove_pinched_fans` keeps the largest fan at each non-manifold
vertex, so that the result is an oriented 2-manifold with boundary.
Where the outside region of the flood fill pinches (two outside tetrahedra
meeting along an edge or at a vertex of the boundary) the boundary is not a
2-manifold there; such pinches are resolved by moving the tetrahedra around
the pinch to the inside, repeatedly (see :func:`extract_manifold`); this may
put a few non-candidate triangles on the output.

References
----------
.. [1] N. Amenta, M. Bern and M. Kamvysselis, "A new Voronoi-based surface
   reconstruction algorithm", SIGGRAPH 1998.
.. [2] N. Amenta, S. Choi, T. K. Dey and N. Leekha, "A simple algorithm for
   homeomorphic surface reconstruction", Int. J. Comput. Geom. Appl. 12,
   2002.
"""

from typing import NamedTuple

import numpy as np
from scipy import sparse
from scipy.sparse import csgraph

from ..foundations import mesh as _mesh
from ..foundations import voronoi
from .._validation import as_faces, as_number, as_points

__all__ = [
    "triangle_keys",
    "delaunay_triangles",
    "edge_dihedral_gaps",
    "prune_sharp_edges",
    "Extraction",
    "extract_manifold",
    "walk_manifold",
    "fill_gaps",
    "remove_pinched_fans",
]


def triangle_keys(faces, n_vertices):
    """One int64 key per triangle, independent of the order of its corners.

    Parameters
    ----------
    faces : array_like of int, shape (m, 3)
    n_vertices : int
        An upper bound on the vertex indices (``n_vertices ** 3`` must fit in
        int64: up to about two million vertices).

    Returns
    -------
    keys : ndarray of int64, shape (m,)

    Raises
    ------
    TypeError
        If the indices are not integers.
    ValueError
        If an index is negative or not below ``n_vertices``.

    Examples
    --------
    >>> triangle_keys([[2, 0, 1], [0, 1, 2], [0, 1, 3]], 4)
    array([6, 6, 7])
    """
    faces = np.asarray(faces)
    if faces.size and faces.dtype.kind not in "iu":
        raise TypeError(f"triangle_keys needs integer vertex indices, got {faces.dtype}")
    faces = faces.astype(np.int64, copy=False).reshape(-1, 3)
    n = np.int64(n_vertices)
    if n_vertices > 2_000_000:
        raise ValueError(f"too many vertices for int64 triangle keys: {n_vertices}")
    if faces.size and (faces.min() < 0 or faces.max() >= n_vertices):
        raise ValueError(f"triangle_keys: vertex indices must lie in [0, {n_vertices}), "
                         f"got {faces.min()} to {faces.max()}")
    # The corners sorted (smallest, middle, largest), without a row-wise sort.
    a, b, c = faces[:, 0], faces[:, 1], faces[:, 2]
    lo = np.minimum(np.minimum(a, b), c)
    hi = np.maximum(np.maximum(a, b), c)
    return (lo * n + (a + b + c - lo - hi)) * n + hi


def delaunay_triangles(tri):
    """The triangles of a 3D Delaunay triangulation, each with its two tetrahedra.

    Parameters
    ----------
    tri : scipy.spatial.Delaunay
        Three-dimensional.

    Returns
    -------
    faces : ndarray of int64, shape (k, 3)
        Sorted vertex indices, each triangle once.
    tetrahedra : ndarray of int64, shape (k, 2)
        The two tetrahedra sharing it; the second is -1 on the convex hull.

    Examples
    --------
    >>> tri = voronoi.delaunay([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1.2]])
    >>> faces, tets = delaunay_triangles(tri)
    >>> len(faces), int(np.sum(tets[:, 1] >= 0))
    (7, 1)
    """
    edges = voronoi.voronoi_edges(tri)
    return edges.facets.astype(np.int64), edges.simplices.astype(np.int64)


def _incidence_angles(points, faces):
    """Per (face, edge) incidence: edge id, angle around the edge; edges; sort order."""
    m = len(faces)
    a = faces.ravel()
    b = faces[:, [1, 2, 0]].ravel()
    c = faces[:, [2, 0, 1]].ravel()
    n = np.int64(max(len(points), 1))
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    keys, inverse = np.unique(lo * n + hi, return_inverse=True)
    inverse = inverse.reshape(-1)
    edges = np.stack([keys // n, keys % n], axis=1).astype(np.int64)
    if m == 0:
        return inverse, np.zeros(0), edges, np.zeros(0, np.int64)
    # A frame per incidence, built from the edge alone (so every triangle at
    # the same edge uses the same frame), and the angle of the third vertex.
    p, q = points[edges[inverse, 0]], points[edges[inverse, 1]]
    axis = q - p
    length = np.linalg.norm(axis, axis=1, keepdims=True)
    # (an edge between coincident points has no direction: any frame will do)
    axis = np.where(length > 0, axis / np.where(length > 0, length, 1.0), [[0.0, 0, 1]])
    helper = np.where(np.abs(axis[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]])
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(axis, u)
    w = points[c] - p
    angle = np.arctan2(np.einsum("ij,ij->i", w, v), np.einsum("ij,ij->i", w, u))
    order = np.lexsort((angle, inverse))
    return inverse, angle, edges, order


def _max_gaps(edge_sorted, angle_sorted):
    """Largest angular gap per run of equal edge ids (input sorted by edge, angle)."""
    k = len(edge_sorted)
    start = np.r_[0, np.flatnonzero(np.diff(edge_sorted)) + 1]
    last = np.r_[start[1:], k] - 1
    nxt = np.arange(1, k + 1)
    nxt[last] = start                          # wrap around within each edge
    gaps = angle_sorted[nxt] - angle_sorted
    gaps[last] += 2 * np.pi
    return edge_sorted[start], np.maximum.reduceat(gaps, start)


def edge_dihedral_gaps(points, faces):
    """For each edge of a triangle set, the largest angular gap around it.

    Around an edge ``ab`` each incident triangle ``abc`` is a half-plane; its
    direction is the angle of ``c`` projected onto the plane perpendicular to
    ``ab``. The gaps between consecutive directions (and the wrap-around gap)
    add up to 2 pi; the largest is returned. One triangle: 2 pi.

    Parameters
    ----------
    points : array_like, shape (n, 3)
    faces : array_like of int, shape (m, 3)

    Returns
    -------
    edges : ndarray of int64, shape (e, 2)
        Sorted vertex pairs.
    gap : ndarray, shape (e,)
        In radians, in ``(0, 2 pi]``.
    face_edges : ndarray of int64, shape (m, 3)
        Row ``i``: the indices into ``edges`` of the edges ``(f0, f1)``,
        ``(f1, f2)``, ``(f2, f0)`` of face ``i``.

    Examples
    --------
    >>> from surfrec_edu.mesh import tetrahedron_mesh
    >>> t = tetrahedron_mesh()
    >>> edges, gap, _ = edge_dihedral_gaps(t.vertices, t.faces[:2])
    >>> np.round(np.degrees(gap), 1).tolist()   # the shared edge: 360 - 70.5
    [289.5, 360.0, 360.0, 360.0, 360.0]
    """
    points = as_points(points, dim=3, min_points=0)
    faces = as_faces(faces, n_vertices=len(points))
    inverse, angle, edges, order = _incidence_angles(points, faces)
    gap = np.zeros(len(edges))
    if len(order):
        ids, g = _max_gaps(inverse[order], angle[order])
        gap[ids] = g
    return edges, gap, inverse.reshape(len(faces), 3)


def _as_max_gap(max_gap):
    """The sharpness threshold, in (pi, 2 pi)."""
    return as_number(max_gap, "max_gap", low=np.pi, high=2 * np.pi,
                     low_open=True, high_open=True)


def prune_sharp_edges(points, faces, *, max_gap=1.5 * np.pi, max_rounds=100_000):
    """Remove triangles with a sharp edge, repeatedly, until none is left.

    An edge is sharp when the largest dihedral gap between its incident
    triangles exceeds ``max_gap`` (default 3 pi/2: all its triangles lie
    within a wedge narrower than pi/2). Every edge with a single triangle
    is sharp. Removing triangles can make other edges sharp, so the test is
    repeated on the survivors; after the first round only the edges of
    removed triangles are re-examined (the angles around an edge are
    computed once).

    Parameters
    ----------
    points : array_like, shape (n, 3)
    faces : array_like of int, shape (m, 3)
    max_gap : float, optional
        In radians, in ``(pi, 2 pi)``.
    max_rounds : int, optional
        A safety bound on the number of rounds.

    Returns
    -------
    keep : ndarray of bool, shape (m,)
        The surviving triangles.

    Raises
    ------
    ValueError
        If ``max_gap`` is out of range.

    Examples
    --------
    >>> from surfrec_edu.mesh import octahedron_mesh, tetrahedron_mesh
    >>> o = octahedron_mesh()          # dihedral angles 109.5 degrees: no sharp edge
    >>> bool(prune_sharp_edges(o.vertices, o.faces).all())
    True
    >>> bool(prune_sharp_edges(o.vertices, o.faces[:7]).any())   # open: eaten from the rim
    False
    >>> t = tetrahedron_mesh()         # dihedral angles 70.5 degrees: all sharp
    >>> bool(prune_sharp_edges(t.vertices, t.faces).any())
    False
    """
    max_gap = _as_max_gap(max_gap)
    points = as_points(points, dim=3, min_points=0)
    faces = as_faces(faces, n_vertices=len(points))
    if len(faces) == 0:
        return np.ones(0, dtype=bool)
    inverse, angle, edges, order = _incidence_angles(points, faces)
    return _prune_rounds(inverse, angle, len(edges), order, max_gap, max_rounds)


def _prune_rounds(inverse, angle, n_edges, order, max_gap, rounds):
    """The pruning loop of :func:`prune_sharp_edges` on precomputed incidences.

    Each round removes the triangles with a sharp edge; later rounds look
    only at the incidences of the edges of the triangles just removed (each
    edge's incidences are one run of the sorted order), so a round costs
    what it touches. Returns ``keep``, one bool per face.
    """
    e_sorted, a_sorted, f_sorted = inverse[order], angle[order], order // 3
    face_edges = inverse.reshape(-1, 3)
    keep = np.ones(len(face_edges), dtype=bool)
    run_start = np.searchsorted(e_sorted, np.arange(n_edges + 1))
    active = np.arange(len(e_sorted))            # incidences to look at, sorted
    for _ in range(rounds):
        active = active[keep[f_sorted[active]]]
        if not len(active):
            break
        ids, gap = _max_gaps(e_sorted[active], a_sorted[active])
        sharp_edge = np.zeros(n_edges, dtype=bool)
        sharp_edge[ids[gap > max_gap]] = True
        removed = np.unique(f_sorted[active[sharp_edge[e_sorted[active]]]])
        if not len(removed):
            break
        keep[removed] = False
        edges = np.unique(face_edges[removed].ravel())
        lo, hi = run_start[edges], run_start[edges + 1]
        length = hi - lo
        offset = np.repeat(lo - np.r_[0, np.cumsum(length)[:-1]], length)
        active = np.arange(int(length.sum())) + offset
    return keep


class Extraction(NamedTuple):
    """The result of :func:`extract_manifold`.

    Attributes
    ----------
    faces : ndarray of int64, shape (f, 3)
        The surface, oriented with normals toward the outside region
        (positive signed volume for a closed output).
    outside : ndarray of bool, shape (t,)
        Per tetrahedron of the triangulation: reached from infinity.
    used_fraction : float
        Fraction of the sites that are vertices of ``faces``; a value far
        below 1 means the flood fill leaked (open or undersampled surface).
    n_unmatched : int
        Candidate triangles that are not triangles of the triangulation
        (ignored).
    n_pinch_rounds : int
        Rounds of pinch repair that were needed (0 on clean input).
    method : str
        ``"flood"`` or ``"walk"``: which extraction produced ``faces``.
    flood_used_fraction : float
        ``used_fraction`` of the flood fill (which ``method="auto"`` tries
        first; 0 when ``method="walk"`` skipped it). For ``"auto"`` it is
        measured before any pinch repair.
    """

    faces: np.ndarray
    outside: np.ndarray
    used_fraction: float
    n_unmatched: int
    n_pinch_rounds: int
    method: str = "flood"
    flood_used_fraction: float = float("nan")


def _boundary(faces, tets, outside, simplices, points):
    """Triangles between the outside and the rest, oriented toward the outside."""
    side0 = outside[tets[:, 0]]
    side1 = np.where(tets[:, 1] >= 0, outside[np.maximum(tets[:, 1], 0)], True)
    on = side0 != side1
    f = faces[on]
    inner_tet = np.where(side0[on], tets[on, 1], tets[on, 0])
    # The inner tetrahedron's vertex opposite the face: the one not in f.
    corners = simplices[inner_tet]
    opposite = corners[~(corners[:, :, None] == f[:, None, :]).any(axis=2)]
    a, b, c = points[f[:, 0]], points[f[:, 1]], points[f[:, 2]]
    det = np.einsum("ij,ij->i", np.cross(b - a, c - a), points[opposite] - a)
    f = f.copy()
    flip = det > 0                       # normal points into the inner tetrahedron
    f[flip] = f[flip][:, [0, 2, 1]]
    return f, on


def _sorted_keys(keys):
    """``keys`` sorted, each value once (a sort: faster than np.unique's hashing here)."""
    keys = np.sort(keys)
    return keys[np.r_[True, keys[1:] != keys[:-1]]] if len(keys) else keys


def _candidate_mask(candidates, faces, n, lookup=None):
    """A boolean mask over ``faces`` from a mask or a triangle list; and the unmatched count.

    ``lookup``: a dict in which the sorted keys of ``faces`` are kept for the
    next call with the same ``faces``.
    """
    candidates = np.asarray(candidates)
    if candidates.dtype == bool:
        if candidates.shape != (len(faces),):
            raise ValueError(f"a candidate mask needs shape ({len(faces)},), got {candidates.shape}")
        return candidates.copy(), 0
    cand = as_faces(candidates.reshape(-1, 3) if candidates.size else np.zeros((0, 3), int),
                    n_vertices=n, name="candidates")
    if lookup is not None and "order" in lookup:
        keys, order = lookup["keys"], lookup["order"]
    else:
        keys = triangle_keys(faces, n)
        order = np.argsort(keys)
        keys = keys[order]
        if lookup is not None:
            lookup.update(keys=keys, order=order)
    ckeys = _sorted_keys(triangle_keys(cand, n))
    pos = np.searchsorted(keys, ckeys)
    found = (pos < len(keys)) & (keys[np.minimum(pos, len(keys) - 1)] == ckeys)
    mask = np.zeros(len(faces), dtype=bool)
    mask[order[pos[found]]] = True
    return mask, int(np.sum(~found))


def extract_manifold(tri, candidates, *, method="auto", min_used=0.9,
                     max_pinch_rounds=50, triangles=None, prune_rounds=3,
                     walk_candidates=None):
    """The boundary of the outside region, flood-filled across non-candidates.

    Parameters
    ----------
    tri : scipy.spatial.Delaunay
        A 3D Delaunay triangulation of the samples.
    candidates : array_like
        Either a boolean mask over the triangles of
        :func:`delaunay_triangles` ``(tri)`` (shape (k,)), or an integer
        array of triangles, shape (c, 3), with vertex indices into
        ``tri.points`` (triangles that are not Delaunay triangles of ``tri``
        are ignored and counted).
    method : {"auto", "flood", "walk"}, optional
        ``"flood"``: the flood fill from infinity (closed surfaces).
        ``"walk"``: :func:`walk_manifold` from the candidate hull triangles
        (open surfaces too). ``"auto"`` (default): the flood fill, and the
        walk instead when the flood fill leaked (it used fewer than
        ``min_used`` of the samples).
    min_used : float, optional
        The leak threshold of ``"auto"``.
    prune_rounds : int, optional
        Sharp-edge pruning rounds before the walk.
    walk_candidates : array_like, optional
        Other candidates for the walk (same forms as ``candidates``), e.g.
        the crust's before full sharp-edge trimming; ``candidates`` by default.
    max_pinch_rounds : int, optional
        Rounds of pinch repair: where the output has an edge in more than two
        triangles or a vertex whose triangles form more than one fan, the
        outside tetrahedra at that edge or vertex are moved to the inside
        and the boundary recomputed.
    triangles : tuple of ndarray, optional
        ``delaunay_triangles(tri)`` if already computed (or the ``facets``
        and ``simplices`` of ``voronoi.voronoi_edges(tri)``).

    Returns
    -------
    Extraction
        ``faces`` (oriented outward), ``outside``, ``used_fraction``,
        ``n_unmatched``, ``n_pinch_rounds``.

    Raises
    ------
    ValueError
        If ``tri`` is not 3D, or ``candidates`` has the wrong shape.

    Notes
    -----
    Tetrahedra are the nodes of a graph, with an extra node for infinity;
    two are joined when they share a non-candidate triangle (a hull triangle
    joins its tetrahedron to infinity). The outside region is the component
    of infinity. Its boundary is a closed surface made of candidates. On an
    open surface the region leaks through the holes (see the module notes).

    Examples
    --------
    >>> from surfrec_edu import datasets
    >>> points = datasets.ellipsoid().sample(300, seed=0).points
    >>> tri = voronoi.delaunay(points)
    >>> faces, tets = delaunay_triangles(tri)
    >>> hull = tets[:, 1] < 0        # a convex sample: the hull is it
    >>> result = extract_manifold(tri, hull)
    >>> _mesh.is_closed(result.faces), result.used_fraction
    (True, 1.0)
    """
    points = np.asarray(tri.points, dtype=float)
    if points.ndim != 2 or points.shape[1] != 3:
        raise ValueError("extract_manifold needs a 3D triangulation")
    if method not in ("auto", "flood", "walk"):
        raise ValueError("method must be 'auto', 'flood' or 'walk', "
                         f"got {method!r}")
    simplices = np.asarray(tri.simplices, dtype=np.int64)
    n, t = len(points), len(simplices)
    if triangles is None:
        faces, tets = delaunay_triangles(tri)
    else:
        faces, tets = (np.asarray(a, dtype=np.int64) for a in triangles)
    lookup = {}
    mask, n_unmatched = _candidate_mask(candidates, faces, n, lookup)
    outside, out_faces, rounds = np.zeros(t, dtype=bool), faces[:0], 0
    if method != "walk":
        # Flood from infinity across non-candidates; repair pinches.
        leak = min_used if method == "auto" else None
        outside, out_faces, rounds = _flood_and_repair(
            points, simplices, faces, tets, mask, leak, max_pinch_rounds)
    used = _used_fraction(out_faces, n)
    flood = Extraction(out_faces, outside, used, n_unmatched, rounds,
                       "flood", used)
    if method == "flood" or (method == "auto" and used >= min_used):
        return flood
    # The walk, seeded by the candidate hull triangles oriented outward.
    if walk_candidates is not None:
        mask = _candidate_mask(walk_candidates, faces, n, lookup)[0]
    hull = mask & (tets[:, 1] < 0)
    seeds, _ = _boundary(faces[hull], tets[hull], np.zeros(t, dtype=bool),
                         simplices, points)
    walked = _walk(points, faces[mask], seeds, 1.5 * np.pi, prune_rounds)
    return Extraction(walked, outside, _used_fraction(walked, n),
                      n_unmatched, 0, "walk", used)


def _used_fraction(faces, n):
    """The fraction of the ``n`` vertices that ``faces`` uses."""
    used = np.zeros(n, dtype=bool)
    used[faces.ravel()] = True
    return float(used.mean())


def flood_fill(tets, blocked, n_tets):
    """The tetrahedra reached from infinity across unblocked triangles.

    Parameters
    ----------
    tets : ndarray of int64, shape (k, 2)
        The two tetrahedra of each triangle (-1: infinity, on the hull).
    blocked : ndarray of bool, shape (k,)
        The triangles the flood may not cross (the candidates).
    n_tets : int

    Returns
    -------
    outside : ndarray of bool, shape (n_tets,)
    """
    inf = n_tets                                     # the node at infinity
    other = np.where(tets[:, 1] >= 0, tets[:, 1], inf)
    open_ = ~blocked
    graph = sparse.coo_matrix(
        (np.ones(int(open_.sum())), (tets[open_, 0], other[open_])),
        shape=(n_tets + 1, n_tets + 1))
    labels = csgraph.connected_components(graph, directed=False)[1]
    return labels[:n_tets] == labels[inf]


def _flood_and_repair(points, simplices, faces, tets, mask, leak, max_rounds):
    """Flood fill, then seal the outside tetrahedra at pinches and repeat.

    ``leak``: stop after the first fill if it used fewer than this fraction
    of the samples (the walk takes over). Returns ``outside``, the boundary
    faces and the number of repair rounds.
    """
    n, t = len(points), len(simplices)
    blocked = mask.copy()
    rounds = 0
    while True:
        outside = flood_fill(tets, blocked, t)
        out_faces, _ = _boundary(faces, tets, outside, simplices, points)
        if leak is not None and rounds == 0 \
                and _used_fraction(out_faces, n) < leak:
            break            # leaked: no point repairing pinches, walk instead
        if len(out_faces):
            bad_edges = _mesh.nonmanifold_edges(out_faces)
            bad_vertices = _mesh.nonmanifold_vertices(out_faces)
        else:
            bad_edges, bad_vertices = np.zeros((0, 2), int), np.zeros(0, int)
        if (len(bad_edges) == 0 and len(bad_vertices) == 0) \
                or rounds >= max_rounds:
            break
        rounds += 1
        # Move the outside tetrahedra touching a pinch to the inside: block
        # every triangle of those tetrahedra, so that they form regions of
        # their own, cut off from infinity.
        pinch = np.zeros(n, dtype=bool)
        pinch[np.asarray(bad_edges, dtype=np.int64).ravel()] = True
        pinch[np.asarray(bad_vertices, dtype=np.int64).ravel()] = True
        touching = outside & pinch[simplices].any(axis=1)
        second = (tets[:, 1] >= 0) & touching[np.maximum(tets[:, 1], 0)]
        blocked |= touching[tets[:, 0]] | second
    return outside, out_faces, rounds


def walk_manifold(points, faces, seeds, *, max_gap=1.5 * np.pi,
                  prune_rounds=3):
    """The walk of Amenta et al.: grow an oriented surface over the candidates.

    Starting from each seed triangle (oriented with its normal toward the
    outside), the walk crosses every edge of the current triangle to the
    candidate met *first when turning around the edge from the current
    triangle toward its outer side*: the next triangle bounding the outside.
    That neighbour is oriented consistently (it traverses the shared edge the
    other way) and queued. A triangle is not added when one of its edges
    already has two surface triangles, so the output is edge-manifold; at an
    edge with no other candidate the walk stops: a boundary. Unlike the
    flood fill of :func:`extract_manifold`, the walk works on open surfaces.

    Before walking, triangles with sharp edges are pruned for
    ``prune_rounds`` rounds only (flaps a few triangles deep go, while the
    rim of a real hole is eaten back by at most that many rings).

    Parameters
    ----------
    points : array_like, shape (n, 3)
    faces : array_like of int, shape (m, 3)
        The candidate triangles.
    seeds : array_like of int, shape (s, 3)
        Oriented triangles (normal = right-hand rule toward the outside),
        each one of ``faces`` up to orientation; typically candidates on the
        convex hull, oriented outward. Each seed not yet reached starts a
        new component.
    max_gap : float, optional
        The sharpness threshold of :func:`prune_sharp_edges`.
    prune_rounds : int, optional
        Rounds of sharp-edge pruning before walking (0: none).

    Returns
    -------
    faces : ndarray of int64, shape (f, 3)
        Oriented consistently, edge-manifold; may have boundary edges and,
        rarely, non-manifold vertices (check with
        :func:`surfrec_edu.mesh.is_vertex_manifold`). Where the walk met
        itself with clashing orientations (possible on messy candidates),
        the clashing triangles are dropped, leaving a small hole.

    Examples
    --------
    >>> from surfrec_edu.mesh import octahedron_mesh, is_closed, is_oriented
    >>> o = octahedron_mesh()
    >>> out = walk_manifold(o.vertices, o.faces[:, ::-1], o.faces[:1])
    >>> len(out), is_closed(out), is_oriented(out)
    (8, True, True)
    """
    points = as_points(points, dim=3, min_points=0)
    faces = as_faces(faces, n_vertices=len(points))
    seeds = as_faces(seeds, n_vertices=len(points), name="seeds")
    max_gap = _as_max_gap(max_gap)
    return _walk(points, faces, seeds, max_gap, prune_rounds)


def _walk(points, faces, seeds, max_gap, prune_rounds):
    """:func:`walk_manifold` on checked arrays, in its named steps."""
    if len(faces) == 0:
        return np.zeros((0, 3), np.int64)
    faces, inverse, angle, edges, order = _pruned_incidences(
        points, faces, max_gap, prune_rounds)
    if len(faces) == 0:
        return np.zeros((0, 3), np.int64)
    succ, pred = _neighbours_around_edges(inverse, order)
    increasing, forward = _turning_sense(points, faces, edges, inverse)
    seed_face, seed_flip, found = _seed_faces(points, faces, seeds)
    state, out = _grow(len(faces), len(edges), seed_face, seed_flip, found,
                       succ, pred, angle, increasing, forward, inverse,
                       2 * np.pi - max_gap)
    out = np.asarray(out, dtype=np.int64)
    result = faces[out].copy()
    flip = np.asarray([state[f] == 2 for f in out.tolist()], dtype=bool)
    result[flip] = result[flip][:, [0, 2, 1]]
    return _drop_clashes(result, len(points))


def _pruned_incidences(points, faces, max_gap, prune_rounds):
    """The edge incidences of ``faces`` after ``prune_rounds`` of pruning."""
    inverse, angle, edges, order = _incidence_angles(points, faces)
    if not prune_rounds:
        return faces, inverse, angle, edges, order
    # Prune with the same incidences (one angle computation for both).
    keep = _prune_rounds(inverse, angle, len(edges), order, max_gap,
                         prune_rounds)
    if keep.all():
        return faces, inverse, angle, edges, order
    kept_faces = np.flatnonzero(keep)
    kept_inc = np.flatnonzero(np.repeat(keep, 3))   # incidences of kept faces
    inc_renumber = np.full(3 * len(faces), -1)
    inc_renumber[kept_inc] = np.arange(len(kept_inc))
    order = inc_renumber[order[keep[order // 3]]]
    return (faces[kept_faces], inverse[kept_inc], angle[kept_inc], edges,
            order)


def _neighbours_around_edges(inverse, order):
    """Per incidence, the next and previous incidence around its edge."""
    k = len(order)
    e_sorted = inverse[order]
    start = np.r_[0, np.flatnonzero(np.diff(e_sorted)) + 1]
    last = np.r_[start[1:], k] - 1
    succ_pos = np.arange(1, k + 1)
    succ_pos[last] = start
    pred_pos = np.arange(-1, k - 1)
    pred_pos[start] = last
    rank = np.empty(k, np.int64)
    rank[order] = np.arange(k)
    return order[succ_pos[rank]], order[pred_pos[rank]]


def _turning_sense(points, faces, edges, inverse):
    """Per incidence (face f, slot j: edge f[j] -> f[j+1]): whether turning
    toward the face's normal increases the angle, and whether the face
    traverses its edge from the lower to the higher index."""
    a = faces.ravel()
    b = faces[:, [1, 2, 0]].ravel()
    forward = a < b
    p, q = points[edges[inverse, 0]], points[edges[inverse, 1]]
    axis = q - p
    fv = points[faces]
    normal = np.cross(fv[:, 1] - fv[:, 0], fv[:, 2] - fv[:, 0])
    normal = np.repeat(normal, 3, axis=0)
    third = points[faces[:, [2, 0, 1]].ravel()] - p
    along = np.einsum("ij,ij->i", third, axis) / np.einsum("ij,ij->i", axis,
                                                           axis)
    third -= along[:, None] * axis
    # Turning toward the normal increases the angle when
    # normal . (axis x third) > 0.
    increasing = np.einsum("ij,ij->i", normal, np.cross(axis, third)) > 0
    return increasing, forward


def _seed_faces(points, faces, seeds):
    """Per seed: its face, whether it is the face flipped, whether found."""
    m = len(faces)
    keys = triangle_keys(faces, len(points))
    key_order = np.argsort(keys)
    seed_keys = triangle_keys(seeds, len(points))
    pos = np.searchsorted(keys[key_order], seed_keys)
    pos = np.minimum(pos, m - 1)
    seed_face = key_order[pos]
    found = keys[seed_face] == seed_keys
    # Is the seed's orientation that of the face as given? Compare cyclic
    # order.
    seed_flip = []
    rows = zip(faces[seed_face].tolist(), seeds.tolist(), found.tolist())
    for face, seed, ok in rows:
        j = face.index(seed[0]) if ok else 0
        seed_flip.append(ok and face[(j + 1) % 3] != seed[1])
    return seed_face, seed_flip, found


def _grow(m, n_edges, seed_face, seed_flip, found, succ, pred, angle,
          increasing, forward, inverse, min_wedge):
    """The walk itself: a breadth of faces from each seed, in Python lists.

    Returns the state per face (0 unvisited, 1 as given, 2 flipped) and the
    faces in the order the walk added them.
    """
    succ_l, pred_l = succ.tolist(), pred.tolist()
    ang_l, two_pi = angle.tolist(), 2 * np.pi
    inc_l, fwd_l, edge_l = increasing.tolist(), forward.tolist(), \
        inverse.tolist()
    state = [0] * m
    edge_uses = [0] * n_edges
    out = []
    for f0, flip0, ok in zip(seed_face.tolist(), seed_flip, found.tolist()):
        if not ok or state[f0]:
            continue
        if any(edge_uses[edge_l[3 * f0 + j]] >= 2 for j in range(3)):
            continue
        state[f0] = 2 if flip0 else 1
        for j in range(3):
            edge_uses[edge_l[3 * f0 + j]] += 1
        out.append(f0)
        queue = [f0]
        while queue:
            f = queue.pop()
            flipped = state[f] == 2
            for j in range(3):
                i = 3 * f + j
                up = inc_l[i] != flipped       # turn toward increasing angles?
                g_inc = succ_l[i] if up else pred_l[i]
                # Skip neighbours folded onto the outer side (a wedge
                # narrower than min_wedge: a sharp fold, not a surface).
                while g_inc != i:
                    turn = (ang_l[g_inc] - ang_l[i]) if up \
                        else (ang_l[i] - ang_l[g_inc])
                    if turn % two_pi >= min_wedge:
                        break
                    g_inc = succ_l[g_inc] if up else pred_l[g_inc]
                g = g_inc // 3
                if g == f or state[g]:
                    continue                   # a boundary edge, or visited
                # Consistent orientation: g traverses the edge against f.
                g_flipped = fwd_l[g_inc] == (fwd_l[i] != flipped)
                e0, e1, e2 = edge_l[3 * g], edge_l[3 * g + 1], edge_l[3 * g + 2]
                if edge_uses[e0] >= 2 or edge_uses[e1] >= 2 \
                        or edge_uses[e2] >= 2:
                    continue
                state[g] = 2 if g_flipped else 1
                edge_uses[e0] += 1
                edge_uses[e1] += 1
                edge_uses[e2] += 1
                out.append(g)
                queue.append(g)
    return state, out


def _drop_clashes(result, n):
    """Drop pairs of triangles that traverse a shared edge the same way.

    Where two walked triangles met with clashing orientations, dropping both
    leaves the output consistently oriented, with a small hole there.
    """
    for _ in range(10):
        n = np.int64(n)
        half = np.concatenate([result[:, 0] * n + result[:, 1],
                               result[:, 1] * n + result[:, 2],
                               result[:, 2] * n + result[:, 0]])
        _, inverse, counts = np.unique(half, return_inverse=True,
                                       return_counts=True)
        clash = counts[inverse.reshape(-1)] > 1
        if not clash.any():
            break
        bad = np.zeros(len(result), dtype=bool)
        bad[np.flatnonzero(clash) % len(result)] = True
        result = result[~bad]
    return result


def remove_pinched_fans(faces, *, max_rounds=10):
    """Make a surface vertex-manifold: at a pinched vertex keep its largest fan.

    Around a vertex of a surface the triangles form one fan, each reached
    from the next across an edge at the vertex. The walk can meet itself at
    a vertex without sharing an edge there (a "bow tie"): two or more fans.
    The triangles of every fan but the largest are removed (ties: the fan
    listed first), repeatedly, since a removal can pinch a neighbour.

    Parameters
    ----------
    faces : array_like of int, shape (m, 3)
    max_rounds : int, optional
        A safety bound on the rounds.

    Returns
    -------
    faces : ndarray of int64, shape (k, 3)
        A subset of the rows of ``faces``, in their order.

    Examples
    --------
    >>> bow_tie = [[0, 1, 2], [0, 2, 3], [0, 4, 5]]     # two fans at vertex 0
    >>> remove_pinched_fans(bow_tie).tolist()
    [[0, 1, 2], [0, 2, 3]]
    """
    faces = as_faces(faces)
    for _ in range(max_rounds):
        if len(faces) == 0:
            break
        labels = _mesh.corner_fans(faces)
        fans, corner_fan = _mesh.unique_pairs(faces.ravel(), labels)   # (vertex, fan)
        vertex, count = np.unique(fans[:, 0], return_counts=True)
        pinched = np.isin(fans[:, 0], vertex[count > 1])
        if not pinched.any():
            break
        size = np.bincount(corner_fan, minlength=len(fans))
        order = np.lexsort((np.arange(len(fans)), -size, fans[:, 0]))
        largest = np.r_[True, fans[order[1:], 0] != fans[order[:-1], 0]]
        keep_fan = np.zeros(len(fans), dtype=bool)
        keep_fan[order[largest]] = True
        drop = (pinched & ~keep_fan)[corner_fan].reshape(-1, 3).any(axis=1)
        faces = faces[~drop]
    return faces


def fill_gaps(points, faces, candidates, *, max_edge=None,
              max_turn=np.pi / 2, max_rounds=100):
    """Close the gaps a walk left in an oriented surface, with candidates.

    The walk of :func:`walk_manifold` crosses each edge to *one* candidate;
    when that one is blocked (its other edges already have two triangles)
    it leaves the edge open, and small holes remain where other candidates
    would fit. This step adds candidates at the boundary, greedily, as long
    as the surface stays an oriented edge-manifold without new pinches:

    * a candidate is tried at a boundary edge ``u -> v`` as the triangle
      ``(v, u, w)`` (so it traverses the edge the other way);
    * it must not reuse a half-edge of the surface, its third vertex ``w``
      must be new or on the boundary, and when ``w`` is already on the
      surface the triangle must close an *ear* (share a second boundary
      edge), so no vertex gets a second fan;
    * it must not fold: the angle between its normal and the normal of each
      surface triangle it meets is at most ``max_turn``;
    * its edges are at most ``max_edge`` long.

    Each round takes the moves closing the most edges first (a whole
    triangular hole, then ears, then new vertices), flattest first, and
    rounds repeat until nothing fits. Holes with no fitting candidate stay
    open: real boundaries, or places the sample does not determine.

    Parameters
    ----------
    points : array_like, shape (n, 3)
    faces : array_like of int, shape (m, 3)
        An oriented edge-manifold surface (e.g. the walk's output).
    candidates : array_like of int, shape (c, 3)
        Triangles that may be added (any corner order).
    max_edge : float, optional
        The longest edge allowed; by default 3 times the median edge length
        of ``faces``.
    max_turn : float, optional
        In radians, in ``(0, pi)``.
    max_rounds : int, optional
        A safety bound on the rounds.

    Returns
    -------
    faces : ndarray of int64, shape (m + a, 3)
        ``faces`` followed by the ``a`` added triangles, oriented
        consistently.

    Raises
    ------
    ValueError
        If ``max_turn`` is out of range.

    Examples
    --------
    >>> from surfrec_edu.mesh import octahedron_mesh, is_closed, is_oriented
    >>> o = octahedron_mesh()
    >>> holed = o.faces[1:]                      # one triangle missing
    >>> filled = fill_gaps(o.vertices, holed, o.faces[:1, ::-1])
    >>> len(filled), is_closed(filled), is_oriented(filled)
    (8, True, True)
    """
    max_turn = as_number(max_turn, "max_turn", low=0, high=np.pi,
                         low_open=True, high_open=True)
    points = as_points(points, dim=3, min_points=0)
    faces = as_faces(faces, n_vertices=len(points))
    candidates = as_faces(candidates, n_vertices=len(points),
                          name="candidates")
    if len(faces) == 0 or len(candidates) == 0:
        return faces
    if max_edge is None:
        e = _mesh.edges(faces)
        length = np.linalg.norm(points[e[:, 0]] - points[e[:, 1]], axis=1)
        max_edge = 3.0 * float(np.median(length))
    cand, used = _gap_candidates(points, faces, candidates, max_edge)
    if len(cand) == 0:
        return faces
    # The surface near the candidates, as half-edges -> triangle.
    near = np.zeros(len(points), dtype=bool)
    near[cand.ravel()] = True
    out = faces[near[faces].any(axis=1)].tolist()
    half = {}
    for i, (a, b, c) in enumerate(out):
        half[a, b] = half[b, c] = half[c, a] = i
    third = {}                         # undirected edge -> third vertices
    for a, b, c in cand.tolist():
        for x, y, z in ((a, b, c), (b, c, a), (a, c, b)):
            third.setdefault((x, y), []).append(z)
    added = []
    for _ in range(max_rounds):
        moves = _gap_moves(points, out, half, third, used,
                           np.cos(max_turn))
        if not _apply_moves(moves, out, half, used, added):
            break
    if not added:
        return faces
    return np.vstack([faces, np.asarray(added, dtype=np.int64)])


def _gap_candidates(points, faces, candidates, max_edge):
    """The candidates a move may use, and which vertices count as used.

    Vectorised preselection: vertices on the boundary or not yet used are
    the only ones a move can touch; keep the new candidates with two of
    them and no edge longer than ``max_edge``.
    """
    n = len(points)
    loose = np.ones(n, dtype=bool)
    loose[faces.ravel()] = False
    loose[_mesh.boundary_edges(faces).ravel()] = True
    new = ~np.isin(triangle_keys(candidates, n), triangle_keys(faces, n))
    q = points[candidates]
    longest = np.linalg.norm(q - q[:, [1, 2, 0]], axis=2).max(axis=1)
    select = new & (loose[candidates].sum(axis=1) >= 2) & (longest <= max_edge)
    cand = np.unique(np.sort(candidates[select], axis=1), axis=0)
    used = ~loose
    used[faces.ravel()] = True
    return cand, used


def _unit_normal(points, a, b, c):
    """The unit normal of triangle abc; zero for a degenerate one."""
    m = np.cross(points[b] - points[a], points[c] - points[a])
    length = np.linalg.norm(m)
    return m / length if length > 0 else m


def _gap_moves(points, out, half, third, used, cos_max):
    """The moves that fit, best first: (-edges closed, -flatness, u, v, w)."""
    boundary = [(u, v) for (u, v) in half if (v, u) not in half]
    on_boundary = {x for edge in boundary for x in edge}
    moves = []
    for u, v in boundary:
        for w in third.get((min(u, v), max(u, v)), ()):
            if (u, w) in half or (w, v) in half:
                continue
            closes = 1 + ((w, u) in half) + ((v, w) in half)
            if used[w] and (closes == 1 or w not in on_boundary):
                continue
            normal = _unit_normal(points, v, u, w)
            if not normal.any():
                continue                      # no area: not a gap filler
            met = [half[u, v]] + [half[e] for e in ((w, u), (v, w))
                                  if e in half]
            flat = min(float(normal @ _unit_normal(points, *out[j]))
                       for j in met)
            if flat >= cos_max:
                moves.append((-closes, -flat, u, v, w))
    moves.sort()
    return moves


def _apply_moves(moves, out, half, used, added):
    """Add the moves that still fit, in order; the number added."""
    progress = 0
    for _, _, u, v, w in moves:
        if (u, v) not in half or (v, u) in half or (u, w) in half \
                or (w, v) in half:
            continue                         # an earlier move took an edge
        closes = 1 + ((w, u) in half) + ((v, w) in half)
        if used[w] and closes == 1:
            continue
        i = len(out)
        out.append([v, u, w])
        half[v, u] = half[u, w] = half[w, v] = i
        used[w] = True
        added.append([v, u, w])
        progress += 1
    return progress
