r"""The 3D crust of Amenta, Bern and Kamvysselis (1998).

In the plane, the crust of a sample is the set of Delaunay edges of the
samples together with their Voronoi vertices whose endpoints are both
samples. In space the Voronoi vertices are not all near the medial axis
(flat tetrahedra on the surface have circumcentres right on it), so the 3D
crust adds only the *poles* -- the two farthest Voronoi vertices of each
sample's cell, one on each side of the surface -- and keeps the Delaunay
triangles of samples and poles whose three vertices are samples [1]_.

The candidates then go through three filters, each optional:

* **normal filter**: a triangle survives when its normal makes a small angle
  with the pole vectors (the normal estimates) of its vertices: at most
  ``theta`` at the vertex with the largest triangle angle and ``3 theta / 2``
  at the other two (the paper's heuristic, as stated in the issue; angles
  between lines, since a pole vector points in or out);
* **sharp-edge trimming** (:func:`manifold.prune_sharp_edges`);
* **manifold extraction** (:func:`manifold.extract_manifold`).

Far poles: the positive pole of a sample on the convex hull is at infinity,
and nearly flat tetrahedra have poles very far away; with such points
included Qhull silently drops most of the input. :func:`medial_axis.poles`
replaces them by stand-ins at twice the bounding-box diagonal; poles closer
than ``merge_tol`` times the diagonal to another pole (or to a sample) are
merged, since near-duplicate circumcentres make Qhull fail or stall. Every
*sample* must survive into the second triangulation; this is checked.

References
----------
.. [1] N. Amenta, M. Bern and M. Kamvysselis, "A new Voronoi-based surface
   reconstruction algorithm", SIGGRAPH 1998, 415--421.
"""

from typing import NamedTuple

import numpy as np
from scipy import sparse
from scipy.sparse import csgraph
from scipy.spatial import cKDTree

from . import manifold
from ..foundations import voronoi
from .._validation import as_number, as_reconstruction_input, to_unit_box
from .poles import poles as _poles

__all__ = ["MEMORY_PER_POINT", "pole_set", "crust_candidates", "filter_by_normals", "CrustResult",
           "crust"]


#: Peak memory of :func:`crust` per input point, in bytes, with a safety
#: margin (checked up front: see :func:`_validation.check_memory`).
#: Measured (peak resident memory above the interpreter's, fresh
#: processes): 7.7-8.4 kB per point on samples of an ellipsoid (10,000-100,000
#: points), the double torus (30,000) and the bunny; times 1.5, rounded up.
MEMORY_PER_POINT = 13_000




def pole_set(points, pole_data, *, merge_tol=1e-4):
    """The poles to add to the samples: both poles of every sample, merged.

    Parameters
    ----------
    points : ndarray, shape (n, 3)
    pole_data : medial_axis.Poles
    merge_tol : float, optional
        Poles within ``merge_tol`` times the bounding-box diagonal of each
        other are merged into one (the first); poles that close to a sample
        are dropped.

    Returns
    -------
    poles : ndarray, shape (q, 3)
    """
    candidates = np.vstack([pole_data.plus, pole_data.minus])
    candidates = candidates[np.isfinite(candidates).all(axis=1)]
    diagonal = float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))
    tol = merge_tol * diagonal
    tree = cKDTree(candidates)
    pairs = tree.query_pairs(tol, output_type="ndarray")
    q = len(candidates)
    graph = sparse.coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(q, q))
    _, labels = csgraph.connected_components(graph, directed=False)
    _, first = np.unique(labels, return_index=True)
    merged = candidates[np.sort(first)]
    near_sample = cKDTree(points).query(merged, distance_upper_bound=tol)[0] < np.inf
    return merged[~near_sample]


def crust_candidates(points, pole_data, *, merge_tol=1e-4):
    """Delaunay triangles of samples and poles whose vertices are all samples.

    Parameters
    ----------
    points : ndarray, shape (n, 3)
        Centred samples.
    pole_data : medial_axis.Poles
    merge_tol : float, optional
        See :func:`pole_set`.

    Returns
    -------
    faces : ndarray of int64, shape (c, 3)
        Sorted vertex indices into ``points``, each triangle once.
    n_poles : int
        Poles added (after merging).
    """
    extra = pole_set(points, pole_data, merge_tol=merge_tol)
    n = len(points)
    # every sample a vertex; of nearly equal poles one may stand for all
    tri = voronoi.delaunay(np.vstack([points, extra]), required=len(points))
    simplices = np.asarray(tri.simplices, dtype=np.int64)
    # The triangle opposite corner j of a tetrahedron is a candidate when its
    # other three corners are samples; it is listed once, from the lower of
    # its two tetrahedra (or its only one, on the hull).
    sample = simplices < n
    neighbor = np.asarray(tri.neighbors, dtype=np.int64)
    first = (neighbor < 0) | (neighbor > np.arange(len(simplices))[:, None])
    tet, j = np.nonzero((sample.sum(axis=1)[:, None] - sample == 3) & first)
    rest = np.array([[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]])
    faces = np.take_along_axis(simplices[tet], rest[j], axis=1)
    keys = np.sort(manifold.triangle_keys(faces, n))
    keys = keys[np.r_[True, keys[1:] != keys[:-1]]] if len(keys) else keys
    faces = np.stack([keys // (n * n), (keys // n) % n, keys % n], axis=1)
    return faces, len(extra)


def filter_by_normals(points, faces, normals, theta=np.pi / 8):
    """Keep triangles whose normal agrees with their vertices' pole vectors.

    Parameters
    ----------
    points : ndarray, shape (n, 3)
    faces : ndarray of int, shape (m, 3)
    normals : ndarray, shape (n, 3)
        Unit pole vectors (``Poles.normal_plus``); sign is ignored.
    theta : float, optional
        At most ``theta`` between the triangle normal and the pole vector of
        the vertex with the largest triangle angle, ``3 theta / 2`` at the
        other two.

    Returns
    -------
    keep : ndarray of bool, shape (m,)
    """
    theta = as_number(theta, "theta", low=0, high=np.pi / 3, low_open=True,
                      high_open=True)
    p = points[faces]                                       # (m, 3, 3)
    normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    cos_to_pole = np.abs(np.einsum("mj,mkj->mk", normal, normals[faces]))
    # Triangle angle at each corner.
    u = p[:, [1, 2, 0]] - p
    v = p[:, [2, 0, 1]] - p
    lengths = np.linalg.norm(u, axis=2) * np.linalg.norm(v, axis=2)
    cos_corner = np.einsum("mkj,mkj->mk", u, v) / lengths
    largest = np.argmin(cos_corner, axis=1)
    limit = np.full(faces.shape, np.cos(1.5 * theta))
    limit[np.arange(len(faces)), largest] = np.cos(theta)
    with np.errstate(invalid="ignore"):
        return (cos_to_pole >= limit).all(axis=1)


class CrustResult(NamedTuple):
    """Stages of :func:`crust` (``return_stages=True``).

    Attributes
    ----------
    faces : ndarray of int64, shape (f, 3)
        The output.
    counts : dict
        Triangles after each stage: ``"candidates"``, ``"normal_filter"``,
        ``"trim"``, ``"manifold"`` (stages that were skipped repeat the
        previous count), and ``"poles"``, the number of poles added.
    candidates, filtered, trimmed : ndarray of int64
        The triangle sets after each stage.
    extraction : manifold.Extraction or None
    """

    faces: np.ndarray
    counts: dict
    candidates: np.ndarray
    filtered: np.ndarray
    trimmed: np.ndarray
    extraction: object


def crust(points, *, normal_filter=True, theta=np.pi / 8, trim=True,
          extract_manifold=True, merge_tol=1e-4, return_stages=False):
    """Reconstruct a surface with the 3D crust (Amenta, Bern, Kamvysselis).

    Parameters
    ----------
    points : array_like, shape (n, 3)
        Samples of a smooth closed surface: at least 5, distinct, not
        coplanar. Centred internally; the output indexes the input.
    normal_filter : bool, optional
        Apply :func:`filter_by_normals` (with ``theta``).
    theta : float, optional
        The normal filter's angle, pi/8 by default.
    trim : bool, optional
        Apply :func:`manifold.prune_sharp_edges`.
    extract_manifold : bool, optional
        Apply :func:`manifold.extract_manifold` (output oriented outward):
        the flood fill over the filtered and trimmed candidates, and when
        that leaks (fewer than 90 % of the samples used: an open surface
        such as the bunny with the holes in its base) the walk over *all*
        the candidates (neither filtered nor trimmed, as both cut holes
        near an open rim, where the pole vectors are unreliable), which
        stops at the holes. ``extraction.method`` says which ran.
    merge_tol : float, optional
        Pole merging tolerance, a fraction of the bounding-box diagonal.
    return_stages : bool, optional
        Return a :class:`CrustResult`.

    Returns
    -------
    faces : ndarray of int64, shape (f, 3)

    Raises
    ------
    TypeError, ValueError
        Fewer than 5 points, duplicates, coplanar points, NaN; Qhull
        dropping a point from the triangulation with the poles.
    MemoryError
        :class:`~surfrec_edu._validation.InsufficientMemoryError`, at once,
        when :data:`MEMORY_PER_POINT` times the number of points is more
        than the memory available.

    Examples
    --------
    >>> from surfrec_edu import datasets, mesh
    >>> points = datasets.ellipsoid().sample(2000, seed=0).points
    >>> faces = crust(points)
    >>> mesh.is_closed(faces), mesh.euler_characteristic(faces)
    (True, 2)
    """
    points = as_reconstruction_input(points, what="crust",
                                     bytes_per_point=MEMORY_PER_POINT)
    if normal_filter:
        theta = as_number(theta, "theta", low=0, high=np.pi / 3,
                          low_open=True, high_open=True)
    centred, _, _ = to_unit_box(points)     # exact, so any scale works
    tri = voronoi.delaunay(centred)
    pole_data = _poles(centred, tri=tri)
    # Candidates: Delaunay triangles of samples and poles, all three samples.
    candidates, n_poles = crust_candidates(centred, pole_data,
                                           merge_tol=merge_tol)
    counts = {"poles": n_poles, "candidates": len(candidates)}
    filtered = candidates
    if normal_filter:
        keep = filter_by_normals(centred, candidates, pole_data.normal_plus,
                                 theta)
        filtered = candidates[keep]
    counts["normal_filter"] = len(filtered)
    trimmed = filtered
    if trim:
        trimmed = filtered[manifold.prune_sharp_edges(centred, filtered)]
    counts["trim"] = len(trimmed)
    faces, extraction = trimmed, None
    if extract_manifold:
        # Where the flood fill leaks (an open surface), walk over all the
        # candidates: the normal filter cuts holes near an open rim.
        extraction = manifold.extract_manifold(
            tri, trimmed, method="auto", min_used=0.9,
            walk_candidates=candidates)
        faces = extraction.faces
    counts["manifold"] = len(faces)
    if return_stages:
        return CrustResult(faces, counts, candidates, filtered, trimmed,
                           extraction)
    return faces
