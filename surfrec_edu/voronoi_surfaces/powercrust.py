r"""The power crust of Amenta, Choi and Kolluri (2001).

The crust and the cocone select Delaunay triangles of the samples, and
nothing forces the selection to bound a solid. The power crust turns the
question around [1]_ [2]_: approximate the *solid* first, by a union of balls,
and output its boundary, which is then the boundary of a solid by
construction -- closed and watertight even where the sample is noisy or
has holes.

1. **Polar balls.** The poles of every sample (:func:`medial_axis.poles`)
   are the centres of empty balls, one inside and one outside the surface
   for a dense sample; each touches the sample at its boundary. The inner
   balls approximate the solid, the outer ones its complement, and both
   families the medial axis transform.
2. **The power diagram** of the polar balls, whose cells are bounded by
   the planes of equal *power* :math:`|x - c|^2 - r^2`, computed as the
   weighted Delaunay triangulation by lifting each ball to
   :math:`(c, |c|^2 - r^2)` and taking Qhull's lower convex hull one
   dimension up (:func:`power_diagram`).
3. **Labelling** every pole inside or outside by the greedy priority walk of
   the paper (:func:`label_poles`): from the corners of a large box, labelled
   outside, the label spreads along deep intersections of balls (same side)
   and between the two poles of one sample (opposite sides), the most
   confident decision first.
4. **The power crust** is the set of power-diagram faces between an inner
   and an outer cell: the boundary of the union of the inner cells, so a
   closed surface. Each face is dual to a weighted Delaunay edge and its
   vertices are the power vertices of the tetrahedra around that edge; we
   fan-triangulate it (:func:`dual_faces`). The **power shape** is the
   part of the weighted Delaunay triangulation on the inner poles alone
   (dual to the adjacencies of the inner cells): it connects the inner
   poles, which lie near the medial axis, into a medial axis approximation.

Output vertices are the power vertices of the weighted Delaunay
tetrahedra, one per tetrahedron even where several coincide. The boundary
of a union of power cells can be non-manifold where two inner cells meet
only along an edge or at a vertex; with one output vertex per
tetrahedron, such a contact is split automatically (in every tetrahedron the
crossing faces form a single disc), so the triangulated surface is always
a closed 2-manifold.

In the plane everything works the same with circles: the power crust is a
set of closed polygons (edges instead of triangles).

Far poles (the toolchain notes): the positive pole of a sample on the
convex hull is at infinity. Following the paper, the eight corners of an
enlarged bounding box (each pushed out by a different tiny fraction, since
the corners of a box are a degenerate input for Qhull) are added to the
sample before the Delaunay triangulation, so that every sample's Voronoi
cell is bounded and every pole finite; the corners themselves enter the
power diagram as balls of radius zero, labelled outside. Poles outside the box (of flat slivers) are
dropped, near-duplicate poles merged, and Qhull's *coplanar* points (input
points it drops for precision) are counted and refused.

References
----------
.. [1] N. Amenta, S. Choi and R. K. Kolluri, "The power crust", Proc. 6th
   ACM Symposium on Solid Modeling and Applications, 2001, 249--266.
.. [2] N. Amenta, S. Choi and R. K. Kolluri, "The power crust, unions of
   balls, and the medial axis transform", Comput. Geom. 19(2--3), 2001,
   127--153.
.. [3] F. Aurenhammer, "Power diagrams: properties, algorithms and
   applications", SIAM J. Comput. 16(1), 1987, 78--96.
"""

import heapq
from itertools import combinations
from typing import NamedTuple

import numpy as np
from scipy import sparse
from scipy.sparse import csgraph
from scipy.spatial import cKDTree

from ..foundations import voronoi
from .._validation import as_points, as_reconstruction_input, to_unit_box
from .poles import poles as _poles

__all__ = [
    "PERTURBATION",
    "MEMORY_PER_POINT",
    "INSIDE",
    "OUTSIDE",
    "UNLABELLED",
    "power_distance",
    "PowerDiagram",
    "power_diagram",
    "polar_balls",
    "PolarBalls",
    "label_poles",
    "dual_faces",
    "PowerShape",
    "PowerCrust",
    "power_crust",
]

#: Label of a pole inside the surface.
INSIDE = 1
#: Label of a pole outside the surface.
OUTSIDE = -1
#: A pole no rule reached (redundant balls, absent from the power diagram).
UNLABELLED = 0
#: Poles farther than this many box diagonals from the centre are dropped.
_FAR_POLES = 4.0

#: Qhull options of the lifted hull: triangulated output, coplanar points kept track of.
_QHULL_OPTIONS = "Qt Qc"
#: Default relative shrinking of the balls that breaks the power diagram's degeneracy.
PERTURBATION = 1e-6
#: Peak memory of a 3D :func:`power_crust` per input point, in bytes, with a
#: safety margin (checked up front: see :func:`_validation.check_memory`).
#: Measured (peak resident memory above the interpreter's, fresh
#: processes): 8.2-10.3 kB per point on samples of an ellipsoid (10,000-100,000
#: points), the double torus (30,000) and the bunny; times 1.5, rounded up.
#: Symmetric input can need far more (a round torus: quadratic).
MEMORY_PER_POINT = 16_000



# --------------------------------------------------------------- power diagram


def power_distance(x, centers, radii):
    r"""The power of points with respect to balls: :math:`|x - c|^2 - r^2`.

    Negative inside the ball, zero on its sphere, and the squared length of
    a tangent from ``x`` outside it.

    Parameters
    ----------
    x : array_like, shape (n, d)
    centers : array_like, shape (k, d)
    radii : array_like, shape (k,)

    Returns
    -------
    power : ndarray, shape (n, k)

    Examples
    --------
    >>> power_distance([[2.0, 0.0]], [[0.0, 0.0]], [1.0])
    array([[3.]])
    """
    x = as_points(x, min_points=0, name="x")
    centers = as_points(centers, dim=x.shape[1], min_points=0, name="centers")
    radii = np.asarray(radii, dtype=float).reshape(len(centers))
    diff = x[:, None, :] - centers[None, :, :]
    return np.einsum("nkd,nkd->nk", diff, diff) - radii[None, :] ** 2


class PowerDiagram(NamedTuple):
    """The power diagram of weighted points, through its dual (see :func:`power_diagram`).

    Attributes
    ----------
    simplices : ndarray of int64, shape (m, d + 1)
        The weighted Delaunay (regular) triangulation: indices of balls.
    vertices : ndarray, shape (m, d)
        The power vertex of each simplex: the point with the same power
        with respect to its ``d + 1`` balls (the power diagram's vertices).
    neighbors : ndarray of int64, shape (m, d + 1)
        ``neighbors[s, j]``: the simplex across the facet opposite vertex
        ``j`` of simplex ``s``, -1 on the boundary of the triangulation.
    orientation : ndarray of int8, shape (m,)
        Sign of the determinant of each simplex's centres, in the given
        vertex order.
    redundant : ndarray of bool, shape (k,)
        Balls whose power cell is empty: they are in no simplex.
    """

    simplices: np.ndarray
    vertices: np.ndarray
    neighbors: np.ndarray
    orientation: np.ndarray
    redundant: np.ndarray


def _orientation(points, simplices):
    """Sign of each simplex's determinant, by the explicit 2x2 / 3x3 formula."""
    origin = points[simplices[:, 0]]
    e = [(points[simplices[:, k]] - origin).T for k in range(1, simplices.shape[1])]
    if len(e) == 2:
        det = e[0][0] * e[1][1] - e[0][1] * e[1][0]
    else:
        (ax, ay, az), (bx, by, bz), (cx, cy, cz) = e
        det = ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx)
    return np.sign(det).astype(np.int8)


def power_diagram(centers, radii, *, perturbation=PERTURBATION, seed=0,
                  max_coplanar=0):
    r"""The power diagram of balls, by lifting to one dimension more.

    Lift each ball :math:`(c, r)` to the point :math:`(c, |c|^2 - r^2)`. A
    non-vertical hyperplane :math:`z = 2 v \cdot x - t` lies below the lift of
    ball :math:`i` exactly when :math:`|v - c_i|^2 - r_i^2 \ge |v|^2 - t`,
    so the facets of the *lower* convex hull of the lifted balls are the
    groups of balls with a common power at a point :math:`v` smaller than
    every other ball's: the weighted Delaunay simplices, and :math:`v` is
    their power vertex, read off the facet's plane (Aurenhammer [3]_). With
    all radii zero this is the Delaunay triangulation
    (:func:`voronoi.delaunay_by_lifting`).

    Parameters
    ----------
    centers : array_like, shape (k, d)
        d = 2 or 3, at least d + 2 balls, not all in a hyperplane.
    radii : array_like, shape (k,)
        Non-negative.
    perturbation : float, optional
        Each radius is shrunk by a random fraction of at most about this
        (seeded: deterministic), see the Notes. 0 switches it off.
    seed : int, optional
        Seed of the perturbation.
    max_coplanar : int, optional
        How many input balls Qhull may drop as *coplanar* with a facet
        (numerically undecidable) before this raises; 0 by default.

    Returns
    -------
    PowerDiagram

    Raises
    ------
    ValueError
        Bad shapes or values, or Qhull failing or dropping more than
        ``max_coplanar`` balls for precision.

    Notes
    -----
    Polar balls are *degenerate* on purpose: every polar ball through a
    sample :math:`s` has power 0 at :math:`s`, and every other one positive
    power (the balls are empty), so all the balls through :math:`s` -- its
    two poles and the poles of its neighbours that are vertices of its
    Voronoi cell -- lift onto the single hyperplane
    :math:`z = 2 s \cdot x - |s|^2`, and the power diagram has a vertex of
    high degree at every sample. Qhull then merges facets, which is slow and,
    with the triangulated output, gives simplices whose projections overlap.
    Shrinking each ball by a tiny random amount (``perturbation = 1e-6``
    moves radii by a millionth) puts the balls in general position: each
    such vertex splits into a few power vertices a millionth of a radius
    apart, invisible in the output.

    Examples
    --------
    >>> pd = power_diagram([[0, 0], [1, 0], [0, 1], [1, 1], [0.5, 0.5]],
    ...                    [0.1, 0.1, 0.1, 0.1, 0.1])
    >>> pd.simplices.shape
    (4, 3)
    >>> bool(pd.redundant.any())
    False
    """
    centers, radii = _balls_input(centers, radii)
    k, d = centers.shape
    # Lift (c, |c|^2 - r^2), in coordinates scaled to a unit box.
    low, high = centers.min(axis=0), centers.max(axis=0)
    shift, scale = (low + high) / 2, float(np.linalg.norm(high - low))
    c = (centers - shift) / scale
    r = radii / scale
    lifted = np.column_stack([c, np.einsum("ij,ij->i", c, c) - r * r])
    if perturbation:
        shrink = np.random.default_rng(seed).random(k)
        lifted[:, d] += 2 * perturbation * shrink * r * r
    hull = _lifted_hull(lifted, max_coplanar)
    # The lower facets, their neighbours among them, and their power
    # vertices: the facet's plane is z = a . x + b with a = 2 v.
    normal = hull.equations[:, :-1]          # outward normals, (f, d + 1)
    lower = normal[:, d] < -1e-12 * np.linalg.norm(normal, axis=1)
    index = np.full(len(lower), -1, dtype=np.int64)
    index[lower] = np.arange(int(lower.sum()))
    simplices = np.asarray(hull.simplices[lower], dtype=np.int64)
    neighbors = index[np.asarray(hull.neighbors[lower])]
    vertices = -normal[lower, :d] / (2 * normal[lower, d:]) * scale + shift
    orientation = _orientation(c, simplices)
    redundant = np.ones(k, dtype=bool)
    redundant[simplices.ravel()] = False
    return PowerDiagram(simplices, vertices, neighbors, orientation,
                        redundant)


def _balls_input(centers, radii):
    """Checked centres (k, d) and radii (k,) of a power diagram."""
    centers = as_points(centers, dim=(2, 3), name="centers")
    k, d = centers.shape
    radii = np.asarray(radii, dtype=float)
    if radii.shape != (k,):
        raise ValueError(f"radii must have shape ({k},), got {radii.shape}")
    if not np.all(np.isfinite(radii)) or np.any(radii < 0):
        raise ValueError("radii must be finite and non-negative")
    if k < d + 2:
        raise ValueError(f"a power diagram in {d}D needs at least {d + 2} "
                         f"balls, got {k}")
    if not np.any(centers.max(axis=0) > centers.min(axis=0)):
        raise ValueError("all centres coincide")
    return centers, radii


def _lifted_hull(lifted, max_coplanar):
    """Qhull's convex hull of the lifted balls, checked."""
    k = len(lifted)
    hull = voronoi.convex_hull(lifted, qhull_options=_QHULL_OPTIONS)
    n_coplanar = len(hull.coplanar)
    if n_coplanar > max_coplanar:
        raise ValueError(
            f"Qhull dropped {n_coplanar} of the {k} balls as coplanar "
            "(numerically undecidable): merge near-duplicate balls first")
    return hull


# ----------------------------------------------------------------- polar balls


class PolarBalls(NamedTuple):
    """The polar balls of a sample, deduplicated (see :func:`polar_balls`).

    Attributes
    ----------
    centers : ndarray, shape (p, d)
        The distinct poles, then the ``2**d`` box corners.
    radii : ndarray, shape (p,)
        Polar ball radii (0 for the corners).
    sample_poles : ndarray of int64, shape (n, 2)
        For each sample, the indices of its positive and negative pole in
        ``centers`` (-1 where dropped: outside the box, or no ``p-``).
    is_corner : ndarray of bool, shape (p,)
    """

    centers: np.ndarray
    radii: np.ndarray
    sample_poles: np.ndarray
    is_corner: np.ndarray


def _box_corners(points, margin):
    low, high = points.min(axis=0), points.max(axis=0)
    centre, diagonal = (low + high) / 2, float(np.linalg.norm(high - low))
    half = (high - low) / 2 + margin * diagonal
    d = points.shape[1]
    signs = np.array(np.meshgrid(*[[-1.0, 1.0]] * d, indexing="ij")).reshape(d, -1).T
    # The corners of a box are cospherical (and coplanar four by four): a
    # degenerate input that made Qhull's triangulation of the bunny half as
    # slow again. Pushing corner k out by a factor 1 + k / (1000 * 2**d)
    # breaks the degeneracy.
    stretch = 1 + 1e-3 * np.arange(len(signs)) / len(signs)
    return centre + signs * half * stretch[:, None]


def polar_balls(points, *, box_margin=1.0, merge_tol=1e-5):
    """Both polar balls of every sample, with the box corners of the paper.

    The ``2**d`` corners of the bounding box, enlarged by ``box_margin``
    diagonals on every side, join the sample for the Delaunay triangulation,
    so that every sample's Voronoi cell is bounded and both poles are finite
    Voronoi vertices. A Voronoi vertex is the pole of several samples at
    once: the balls are deduplicated by their Delaunay simplex, and balls
    whose centres lie within ``merge_tol`` diagonals of each other merged
    (the larger kept), since near-duplicates make Qhull fail.

    Parameters
    ----------
    points : ndarray, shape (n, d)
        Checked, centred samples.
    box_margin : float, optional
    merge_tol : float, optional

    Returns
    -------
    PolarBalls
    """
    n, d = points.shape
    corners = _box_corners(points, box_margin)
    tri = voronoi.delaunay(np.vstack([points, corners]))
    pole_data = _poles(tri.points, tri=tri, far=1e6)
    index = np.stack([pole_data.index_plus[:n], pole_data.index_minus[:n]], axis=1)
    centres, radii = pole_data.centers, pole_data.radii
    # Drop the poles of nearly flat simplices, far beyond the box (a ball
    # through a sample whose centre is that far is a half-space in effect).
    box_diagonal = float(np.linalg.norm(corners.max(axis=0) - corners.min(axis=0)))
    ok = index >= 0
    near = np.zeros_like(ok)
    near[ok] = np.linalg.norm(centres[index[ok]], axis=1) < _FAR_POLES * box_diagonal
    index = np.where(near, index, -1)
    used, inverse = np.unique(index[index >= 0], return_inverse=True)
    c, r = centres[used], radii[used]
    # Merge near-duplicate centres, keeping the largest ball of each group.
    diagonal = float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))
    pairs = cKDTree(c).query_pairs(merge_tol * diagonal, output_type="ndarray")
    q = len(c)
    graph = sparse.coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])),
                              shape=(q, q))
    n_groups, group = csgraph.connected_components(graph, directed=False)
    order = np.lexsort((-r, group))
    first = order[np.r_[True, group[order][1:] != group[order][:-1]]]
    keep = np.empty(n_groups, dtype=np.int64)
    keep[group[first]] = np.arange(n_groups)
    c, r = c[first], r[first]
    sample_poles = np.full((n, 2), -1, dtype=np.int64)
    sample_poles[index >= 0] = keep[group[inverse]]
    centers = np.vstack([c, corners])
    radii = np.concatenate([r, np.zeros(len(corners))])
    is_corner = np.zeros(len(centers), dtype=bool)
    is_corner[len(c):] = True
    return PolarBalls(centers, radii, sample_poles, is_corner)


# -------------------------------------------------------------------- labelling


def _intersection_depth(ci, ri, cj, rj):
    r"""cos of the angle between the radii at a common point: 1 deep, -1 tangent."""
    d2 = np.einsum("ij,ij->i", ci - cj, ci - cj)
    with np.errstate(divide="ignore", invalid="ignore"):
        cosine = (ri * ri + rj * rj - d2) / (2 * ri * rj)
    return np.clip(np.nan_to_num(cosine, nan=-1.0, posinf=-1.0, neginf=-1.0), -1.0, 1.0)


def _unique_edges(simplices, size):
    """Each edge of the simplices once, as sorted pairs ``(a < b)`` in row order.

    A sparse matrix with one entry per edge incidence, whose duplicates
    SciPy merges (bucketing by row, sorting each short row): faster than a
    global sort of all ``(d + 1) d / 2`` incidences per simplex.
    """
    s = np.sort(simplices, axis=1)
    pairs = list(combinations(range(s.shape[1]), 2))
    lo = np.concatenate([s[:, i] for i, _ in pairs])
    hi = np.concatenate([s[:, j] for _, j in pairs])
    ones = np.ones(len(lo), dtype=np.int8)
    adjacency = sparse.csr_array((ones, (lo, hi)), shape=(size, size))
    adjacency.sum_duplicates()
    rows = np.repeat(np.arange(size), np.diff(adjacency.indptr))
    return rows, adjacency.indices.astype(np.int64)


def _labelling_graph(balls, simplices, points):
    """The two rules of :func:`label_poles` as one weighted adjacency list.

    Returns ``(indptr, target, weight)`` as Python lists (the walk reads
    them one item at a time, and list items are faster than NumPy scalars).
    The entries of pole ``i`` are ``indptr[i]:indptr[i + 1]``; an entry's
    ``target`` is ``2 * j + flip``, ``j`` the other pole and ``flip`` 1 for
    the opposite-poles rule, 0 for a deep intersection.
    """
    c, r = balls.centers, balls.radii
    p = len(c)
    a, b = _unique_edges(simplices, p)
    depth = _intersection_depth(c[a], r[a], c[b], r[b])
    keep = depth > 0                         # deep enough to count
    a, b, depth = a[keep], b[keep], depth[keep]
    both = (balls.sample_poles >= 0).all(axis=1)
    pa, pb = balls.sample_poles[both, 0], balls.sample_poles[both, 1]
    u, v = c[pa] - points[both], c[pb] - points[both]
    norms = np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1)
    beta = -np.einsum("ij,ij->i", u, v) / norms
    distinct = (pa != pb) & (beta > 0)
    pa, pb, beta = pa[distinct], pb[distinct], beta[distinct]
    rows = np.concatenate([a, b, pa, pb])
    target = np.concatenate([2 * b, 2 * a, 2 * pb + 1, 2 * pa + 1])
    weight = np.concatenate([depth, depth, beta, beta])
    order = np.argsort(rows, kind="stable")
    indptr = np.searchsorted(rows[order], np.arange(p + 1))
    return indptr.tolist(), target[order].tolist(), weight[order].tolist()


def label_poles(balls, simplices, points):
    r"""Label the polar balls inside or outside: the greedy priority walk.

    Every unlabelled pole ``p`` carries two confidences in ``[0, 1]``,
    ``in(p)`` and ``out(p)``. When a neighbour ``q`` is labelled, they grow:

    * **deep intersection** (``q`` a neighbour in the power diagram): with
      :math:`\cos\alpha = (r_p^2 + r_q^2 - |p - q|^2) / (2 r_p r_q)`, the
      cosine of the angle at which the two spheres meet, the confidence that
      ``p`` has ``q``'s label becomes at least :math:`\cos\alpha` (when
      positive). Balls on the same side of a dense sample overlap deeply;
      across the surface they meet at an angle near :math:`\pi`.
    * **opposite poles** (``p`` and ``q`` the two poles of one sample
      ``s``): the confidence that ``p`` has the *other* label becomes at least
      :math:`-\cos` of the angle :math:`p s q`, near 1 since the two poles
      lie on either side of the surface along its normal.

    The unlabelled pole with the largest :math:`|in - out|` is labelled
    next (ties: the lowest index), with the larger of the two. The box
    corners start it, labelled outside; their power-diagram neighbours begin
    with ``out = 1``. This is a walk with a priority queue, the only loop of
    the algorithm. The confidences live in one list, ``score[2 p]`` for
    ``in`` and ``score[2 p + 1]`` for ``out``; a labelled pole's are set
    above any weight, so that no rule touches it again.

    Parameters
    ----------
    balls : PolarBalls
    simplices : ndarray of int, shape (m, d + 1)
        The weighted Delaunay triangulation of the balls.
    points : ndarray, shape (n, d)
        The samples the balls were built from.

    Returns
    -------
    labels : ndarray of int8, shape (p,)
        :data:`INSIDE`, :data:`OUTSIDE` or :data:`UNLABELLED`.
    """
    p = len(balls.radii)
    indptr, target, weight = _labelling_graph(balls, simplices, points)
    done = 2.0                               # above every weight
    score = [0.0] * (2 * p)
    labels = [UNLABELLED] * p
    for i in np.flatnonzero(balls.is_corner).tolist():
        labels[i] = OUTSIDE
        score[2 * i] = score[2 * i + 1] = done
    touching = balls.is_corner[simplices].any(axis=1)
    heap = []
    for j in np.unique(simplices[touching]).tolist():
        if labels[j] == UNLABELLED:
            score[2 * j + 1] = 1.0
            heap.append((-1.0, j))
    heapq.heapify(heap)
    pop, push = heapq.heappop, heapq.heappush
    while heap:
        priority, i = pop(heap)
        s_in, s_out = score[2 * i], score[2 * i + 1]
        if labels[i] != UNLABELLED or -priority != abs(s_in - s_out):
            continue                         # labelled, or a stale entry
        side = 0 if s_in > s_out else 1      # 0: inside, 1: outside
        labels[i] = INSIDE if side == 0 else OUTSIDE
        score[2 * i] = score[2 * i + 1] = done
        start, stop = indptr[i], indptr[i + 1]
        for t, w in zip(target[start:stop], weight[start:stop]):
            t ^= side                        # the confidence this rule raises
            if w > score[t]:
                score[t] = w
                push(heap, (-abs(w - score[t ^ 1]), t >> 1))
    return np.array(labels, dtype=np.int8)


# ---------------------------------------------------------------- dual faces


def dual_faces(diagram, select):
    r"""Triangulated power-diagram faces dual to chosen weighted Delaunay edges.

    In 3D the face dual to an edge ``(i, j)`` is the polygon whose vertices
    are the power vertices of the tetrahedra around the edge, in their
    cyclic order. For each tetrahedron around the edge the next one is the
    neighbour across one of the two facets containing the edge; which one
    is fixed by the tetrahedron's orientation, so the polygon is traversed
    counterclockwise seen from ``j`` (its normal points from ``i`` to ``j``).
    Each polygon is fanned from its first tetrahedron: one triangle
    ``(first, t, next(t))`` per step of the cycle that does not touch
    ``first`` -- vectorised over all polygons at once.

    In 2D the face dual to an edge is the segment joining the power
    vertices of its two triangles, directed with ``i`` on its left.

    Parameters
    ----------
    diagram : PowerDiagram
    select : callable
        ``select(i, j) -> (keep, flip)`` for arrays of ball indices: which
        edges to keep, and where to swap ``i`` and ``j`` (orientation).

    Returns
    -------
    faces : ndarray of int64, shape (f, 3) in 3D or (f, 2) in 2D
        Indices of simplices of ``diagram`` (that is, of power vertices).

    Raises
    ------
    ValueError
        If a selected face is unbounded (an edge on the hull of the centres).
    """
    neighbors = diagram.neighbors
    d = diagram.simplices.shape[1] - 1
    t, corner, vi, vj, sign = _edge_incidences(diagram, select)
    if d == 2:
        other = neighbors[t, corner[:, 2]]
        if np.any(other < 0):
            raise ValueError("a selected power-diagram edge is unbounded: "
                             "the outer balls do not enclose the inner ones")
        first = t < other
        faces = np.stack([t, other], axis=1)[first]
        return np.where((sign[first] > 0)[:, None], faces[:, ::-1], faces)
    # Next tetrahedron around the edge, counterclockwise seen from j.
    nxt = np.where(sign > 0, neighbors[t, corner[:, 2]],
                   neighbors[t, corner[:, 3]])
    if np.any(nxt < 0):
        raise ValueError("a selected power-diagram face is unbounded: "
                         "the outer balls do not enclose the inner ones")
    # Fan each polygon from its first tetrahedron (a stable sort by edge
    # keeps each edge's tetrahedra in increasing order).
    lo, hi = np.minimum(vi, vj), np.maximum(vi, vj)
    key = lo * (int(diagram.redundant.size) + 1) + hi
    order = np.argsort(key, kind="stable")
    key = key[order]
    starts = np.r_[True, key[1:] != key[:-1]] if len(key) else key > 0
    root = np.empty_like(t)
    root[order] = t[order][starts][np.cumsum(starts) - 1]
    inner = (t != root) & (nxt != root)
    return np.stack([root[inner], t[inner], nxt[inner]], axis=1)


def _edge_incidences(diagram, select):
    """The selected (simplex, edge) incidences, simplex-major.

    Returns the simplex ``t``, its corners ``(i, j, ...)`` in the local
    order of the edge, the balls ``vi``, ``vj`` (after ``select``'s flips),
    and the sign of the orientation of ``(i, j, ...)`` in ``t``.
    """
    simplices = diagram.simplices
    if simplices.shape[1] == 3:
        # (i, j, opposite) for the three edges.
        local = np.array([[1, 2, 0], [0, 2, 1], [0, 1, 2]])
        parity = np.array([1, -1, 1])
    else:
        # (i, j, a, b) for the six edges, with the parity of the permutation.
        local = np.array([[0, 1, 2, 3], [0, 2, 3, 1], [0, 3, 1, 2],
                          [1, 2, 0, 3], [1, 3, 2, 0], [2, 3, 0, 1]])
        parity = np.ones(6, dtype=np.int64)
    vi = simplices[:, local[:, 0]].ravel()
    vj = simplices[:, local[:, 1]].ravel()
    keep, flip = select(vi, vj)
    chosen = np.flatnonzero(keep)
    t, which = chosen // len(local), chosen % len(local)
    flip = np.asarray(flip)[chosen]
    sign = diagram.orientation[t] * parity[which] * np.where(flip, -1, 1)
    return t, local[which], vi[chosen], vj[chosen], sign


# ---------------------------------------------------------------- power crust


class PowerShape(NamedTuple):
    """The power shape: the weighted Delaunay simplices on inner poles only.

    Attributes
    ----------
    vertices : ndarray, shape (k, d)
    faces : ndarray of int64, shape (f, 3) in 3D or (f, 2) in 2D
    """

    vertices: np.ndarray
    faces: np.ndarray


class PowerCrust(NamedTuple):
    """The result of :func:`power_crust`.

    Attributes
    ----------
    vertices : ndarray, shape (k, d)
        Power vertices on the surface (in the input's coordinates).
    faces : ndarray of int64, shape (f, 3) in 3D, (f, 2) in 2D
        The power crust: triangles oriented outward (3D), or edges with the
        inside on their left (2D); indices into ``vertices``.
    poles : ndarray, shape (p, d)
        Centres of the polar balls, then the box corners.
    pole_radii : ndarray, shape (p,)
    pole_labels : ndarray of int8, shape (p,)
        :data:`INSIDE` (1), :data:`OUTSIDE` (-1) or :data:`UNLABELLED` (0).
    power_shape : PowerShape
        The medial axis approximation: the triangles (3D) or edges (2D) of
        the weighted Delaunay triangulation whose vertices are all inner
        poles; ``vertices`` are the inner poles' centres.
    sample_poles : ndarray of int64, shape (n, 2)
        Indices into ``poles`` of each sample's ``p+`` and ``p-`` (-1: none).
    is_corner : ndarray of bool, shape (p,)
        The box corners.
    diagram : PowerDiagram
        The power diagram of the polar balls, in the unit box of
        :func:`surfrec_edu._validation.to_unit_box` (centred and scaled).
    counts : dict
        Sizes of the stages.
    """

    vertices: np.ndarray
    faces: np.ndarray
    poles: np.ndarray
    pole_radii: np.ndarray
    pole_labels: np.ndarray
    power_shape: PowerShape
    sample_poles: np.ndarray
    is_corner: np.ndarray
    diagram: PowerDiagram
    counts: dict

    @property
    def inner(self):
        """Mask of the inner poles, shape (p,)."""
        return self.pole_labels == INSIDE


def _inner_simplices(diagram, inside):
    """Triangles (3D) or edges (2D) of the weighted Delaunay triangulation on inner balls.

    The facet opposite corner ``j`` of a simplex is taken when its other
    corners are inner balls, from the lower-numbered of its two simplices;
    the facets come out with sorted corners, in lexicographic order.
    """
    simplices, neighbors = diagram.simplices, diagram.neighbors
    m, k = simplices.shape
    ins = inside[simplices]
    first = (neighbors < 0) | (neighbors > np.arange(m)[:, None])
    s, j = np.nonzero((ins.sum(axis=1)[:, None] - ins == k - 1) & first)
    rest = np.array([[c for c in range(k) if c != i] for i in range(k)])
    faces = np.sort(np.take_along_axis(simplices[s], rest[j], axis=1), axis=1)
    size = np.int64(len(inside))
    key = faces[:, 0] * size + faces[:, 1]
    if k == 4:
        key = key * size + faces[:, 2]
    order = np.argsort(key, kind="stable")
    key = key[order]
    first = order[np.r_[True, key[1:] != key[:-1]]] if len(key) else order
    return faces[first]


def _compact(vertices, faces):
    """The vertices ``faces`` uses, in their order, and ``faces`` renumbered."""
    used = np.zeros(len(vertices), dtype=bool)
    used[faces.ravel()] = True
    renumber = np.cumsum(used) - 1
    return vertices[used], renumber[faces].astype(np.int64)


def power_crust(points, *, box_margin=1.0, merge_tol=1e-5):
    """Reconstruct the boundary of a solid with the power crust.

    Amenta, Choi and Kolluri (2001).

    Parameters
    ----------
    points : array_like, shape (n, d)
        Samples of a closed surface (d = 3) or closed curve (d = 2): at
        least 5, distinct, not coplanar (collinear). Centred internally;
        the output is in the input's coordinates.
    box_margin : float, optional
        The box whose corners start the labelling extends this many
        bounding-box diagonals beyond the sample on every side.
    merge_tol : float, optional
        Poles closer than this many diagonals are merged.

    Returns
    -------
    PowerCrust
        ``vertices``, ``faces`` (the surface), ``poles``, ``pole_radii``,
        ``pole_labels``, ``power_shape`` and the stages.

    Raises
    ------
    TypeError, ValueError
        Fewer than 5 points, duplicates, coplanar (collinear) points, NaN;
        Qhull failing or dropping balls.
    MemoryError
        :class:`~surfrec_edu._validation.InsufficientMemoryError`, at once,
        when :data:`MEMORY_PER_POINT` times the number of points is more
        than the memory available.

    Examples
    --------
    >>> from surfrec_edu import datasets, mesh
    >>> points = datasets.ellipsoid().sample(2000, seed=0).points
    >>> pc = power_crust(points)
    >>> mesh.is_closed(pc.faces), mesh.euler_characteristic(pc.faces)
    (True, 2)
    """
    points = as_reconstruction_input(points, what="power_crust", dim=(2, 3),
                                     bytes_per_point=MEMORY_PER_POINT)
    centred, shift, scale = to_unit_box(points)   # exact, so any scale works
    balls = polar_balls(centred, box_margin=box_margin, merge_tol=merge_tol)
    diagram = power_diagram(balls.centers, balls.radii)
    labels = label_poles(balls, diagram.simplices, centred)
    inside = labels == INSIDE

    def crossing(i, j):
        keep = inside[i] != inside[j]
        return keep, ~inside[i]              # orient from inside to outside

    # The crust: the power faces between inner and outer balls.
    crust_faces = dual_faces(diagram, crossing)
    vertices, faces = _compact(diagram.vertices * scale + shift, crust_faces)
    centers = balls.centers * scale + shift
    shape = PowerShape(*_compact(centers, _inner_simplices(diagram, inside)))
    counts = _stage_counts(len(points), balls, diagram, labels, faces, shape)
    return PowerCrust(vertices, faces, centers, balls.radii * scale,
                      labels, shape, balls.sample_poles, balls.is_corner,
                      diagram, counts)


def _stage_counts(n, balls, diagram, labels, faces, shape):
    """What each stage of :func:`power_crust` produced."""
    return {
        "samples": n,
        "poles": int((~balls.is_corner).sum()),
        "redundant_poles": int(diagram.redundant.sum()),
        "weighted_delaunay_simplices": int(len(diagram.simplices)),
        "inner_poles": int((labels == INSIDE).sum()),
        "outer_poles": int((labels == OUTSIDE).sum()),
        "unlabelled_poles": int((labels == UNLABELLED).sum()),
        "crust_faces": int(len(faces)),
        "power_shape_faces": int(len(shape.faces)),
    }
