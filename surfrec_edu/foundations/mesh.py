"""Measuring triangle meshes: topology, orientation and distances.

Every later chapter judges a reconstruction with the instruments of this
module, so they are written to be read and tested hard.

**Topology.** A mesh is a pair ``(vertices, faces)``: ``vertices`` an
``(n, 3)`` float array, ``faces`` an ``(m, 3)`` int array of indices into it.
The functions here find its edges and boundary, decide whether it is a
manifold (every edge in at most two faces, the faces around every vertex one
fan), closed (no boundary) and consistently oriented, label its connected
components, and compute its Euler characteristic ``V - E + F`` and, for a
closed orientable surface, its genus. Everything is vectorised over the
*half-edges* of the mesh: face ``f`` traverses the directed edges
``(a, b), (b, c), (c, a)`` of its vertices ``(a, b, c)``; half-edge ``3 f + j``
starts at corner ``j`` of face ``f``.

**Geometry.** Face normals and areas, surface area, signed volume, area-uniform
surface samples.

**Distances.** The exact distance from points to a mesh, found with the
closest-point-on-triangle computation of Ericson [2]_ over candidate
triangles that a k-d tree prunes; the Hausdorff and Chamfer distances between
point sets and meshes [3]_ [4]_.

**Example meshes.** Small builders with known topology (cube, octahedron,
icosphere, torus, Möbius strip, boundaries of voxel sets such as a genus-g
"pretzel"), used by the tests and the chapters.

Wherever a mesh is expected, a :class:`Mesh` or a plain ``(vertices, faces)``
pair is accepted; functions that only need the connectivity take ``faces``
(or a mesh, whose faces they use).

References
----------
.. [1] H. Edelsbrunner and J. Harer, *Computational Topology: An
   Introduction*, American Mathematical Society, 2010.
.. [2] C. Ericson, *Real-Time Collision Detection*, Morgan Kaufmann, 2004,
   section 5.1.5.
.. [3] P. Cignoni, C. Rocchini and R. Scopigno, "Metro: measuring error on
   simplified surfaces", Computer Graphics Forum 17(2), 1998.
.. [4] H. G. Barrow, J. M. Tenenbaum, R. C. Bolles and H. C. Wolf,
   "Parametric correspondence and chamfer matching", IJCAI 1977.
"""

import itertools
from typing import NamedTuple

import numpy as np
from scipy import sparse
from scipy.sparse import csgraph
from scipy.spatial import cKDTree

from .._validation import as_faces, as_points

__all__ = [
    # the mesh type
    "Mesh",
    # topology
    "edges",
    "boundary_edges",
    "boundary_loops",
    "walk_loops",
    "corner_fans",
    "unique_pairs",
    "nonmanifold_edges",
    "nonmanifold_vertices",
    "is_edge_manifold",
    "is_vertex_manifold",
    "is_manifold",
    "is_closed",
    "is_oriented",
    "is_orientable",
    "orient",
    "connected_components",
    "euler_characteristic",
    "genus",
    "summary",
    "closest_points",
    # geometry
    "face_normals",
    "vertex_normals",
    "face_areas",
    "surface_area",
    "triangle_quality",
    "signed_volume",
    "sample_surface",
    "remove_unreferenced",
    "split_nonmanifold_vertices",
    "concatenate",
    # distances
    "REGION_NAMES",
    "closest_point_on_triangle",
    "point_mesh_distance",
    "directed_distances",
    "hausdorff",
    "chamfer",
    # example meshes
    "tetrahedron_mesh",
    "cube_mesh",
    "octahedron_mesh",
    "sphere_mesh",
    "torus_mesh",
    "mobius_mesh",
    "voxel_surface",
    "pretzel_mesh",
]


class Mesh(NamedTuple):
    """A triangle mesh: the pair ``(vertices, faces)``.

    A ``NamedTuple``, so it unpacks like the plain pair
    (``vertices, faces = mesh``) and every function of the package that takes
    a mesh accepts either.

    Attributes
    ----------
    vertices : ndarray of float64, shape (n, 3)
    faces : ndarray of int64, shape (m, 3)
        Indices into ``vertices``.
    """

    vertices: np.ndarray
    faces: np.ndarray


# --------------------------------------------------------------------------- input


def _is_mesh_pair(obj):
    """True for a Mesh, or a 2-sequence of two 2-D arrays ``(vertices, faces)``."""
    if isinstance(obj, Mesh):
        return True
    if isinstance(obj, (tuple, list)) and len(obj) == 2:
        try:
            return all(np.ndim(item) == 2 for item in obj)
        except (ValueError, TypeError):  # ragged nested lists
            return False
    return False


def _mesh_args(vertices, faces=None):
    """Validate a mesh given as ``(vertices, faces)`` or as one Mesh/pair."""
    if faces is None:
        if not _is_mesh_pair(vertices):
            raise TypeError(
                "expected a mesh: a Mesh, a (vertices, faces) pair, or vertices and faces "
                "as two arguments"
            )
        vertices, faces = vertices
    vertices = as_points(vertices, dim=3, min_points=0, name="vertices")
    faces = as_faces(faces, n_vertices=len(vertices))
    return vertices, faces


def _faces_arg(faces):
    """Validate ``faces``; a Mesh or ``(vertices, faces)`` pair gives its faces."""
    if _is_mesh_pair(faces):
        return _mesh_args(faces)[1]
    return as_faces(faces)


# --------------------------------------------------------------------------- topology


def _half_edges(faces):
    """The directed edges of the faces: row ``3 f + j`` goes from corner j to j + 1."""
    return faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)


def _edge_table(faces):
    """Half-edges, unique edges, each half-edge's edge id, faces per edge."""
    half = _half_edges(faces)
    if len(half) == 0:
        empty = np.zeros(0, dtype=np.int64)
        return half, np.zeros((0, 2), dtype=np.int64), empty, empty
    lo = half.min(axis=1)
    hi = half.max(axis=1)
    key = lo * (int(hi.max()) + 1) + hi  # one integer per undirected edge
    _, first, inverse, counts = np.unique(key, return_index=True,
                                          return_inverse=True, return_counts=True)
    unique = np.stack([lo[first], hi[first]], axis=1)
    return half, unique, inverse.reshape(-1), counts


def _edge_neighbours(inverse):
    """Pairs of half-edges on the same undirected edge (consecutive, chained)."""
    order = np.argsort(inverse, kind="stable")
    same = inverse[order[1:]] == inverse[order[:-1]]
    return order[:-1][same], order[1:][same]


def edges(faces):
    """The unique undirected edges of a triangle mesh.

    Parameters
    ----------
    faces : array_like, shape (m, 3)
        Triangles as vertex indices (or a :class:`Mesh`).

    Returns
    -------
    edges : ndarray of int64, shape (k, 2)
        Each edge once, as ``(i, j)`` with ``i < j``; rows sorted
        lexicographically.

    Raises
    ------
    TypeError, ValueError
        If ``faces`` is not an ``(m, 3)`` array of vertex indices.

    Examples
    --------
    >>> edges([[0, 1, 2], [0, 2, 3]])
    array([[0, 1],
           [0, 2],
           [0, 3],
           [1, 2],
           [2, 3]])
    """
    return _edge_table(_faces_arg(faces))[1]


def boundary_edges(faces):
    """The edges used by exactly one face.

    Parameters
    ----------
    faces : array_like, shape (m, 3)

    Returns
    -------
    edges : ndarray of int64, shape (k, 2)
        Sorted rows ``(i, j)``, ``i < j``, as :func:`edges`.

    Examples
    --------
    >>> boundary_edges([[0, 1, 2], [0, 2, 3]])
    array([[0, 1],
           [0, 3],
           [1, 2],
           [2, 3]])
    """
    _, unique, _, counts = _edge_table(_faces_arg(faces))
    return unique[counts == 1]


def boundary_loops(faces):
    """The boundary of a mesh as closed loops of vertices.

    The boundary edges are walked from vertex to vertex until each walk
    returns to its start. On a mesh whose boundary vertices each touch
    exactly two boundary edges (true for a manifold surface with boundary)
    the loops are the boundary curves, each found once. Where two loops
    touch at a vertex the split of the walk at that vertex is one of several
    possible ones.

    Parameters
    ----------
    faces : array_like, shape (m, 3)

    Returns
    -------
    loops : list of ndarray of int64
        One array of vertex indices per loop, in walking order, the first
        vertex not repeated at the end. Empty for a closed mesh.

    Examples
    --------
    >>> [loop.tolist() for loop in boundary_loops([[0, 1, 2], [0, 2, 3]])]
    [[0, 1, 2, 3]]
    """
    return walk_loops(boundary_edges(faces), directed=False)


def walk_loops(boundary, *, directed):
    """Closed walks along boundary edges, each edge used once.

    ``boundary`` is (k, 2). Undirected: an edge may be walked either way.
    Directed: only from its first vertex to its second (half-edges, for
    :func:`surfrec_edu.zipper.directed_boundary_loops`). A walk that finds
    no unused edge at a vertex (only on non-manifold input) stops there.
    """
    if len(boundary) == 0:
        return []
    # For each vertex, the edges leaving it (a CSR-style table); undirected
    # edges leave both their ends.
    ends = boundary[:, 0] if directed else boundary.ravel()
    order = np.argsort(ends, kind="stable")
    starts = np.searchsorted(ends[order], np.arange(int(boundary.max()) + 2))
    if not directed:
        order = order // 2
    used = np.zeros(len(boundary), dtype=bool)
    loops = []
    for first in range(len(boundary)):
        if used[first]:
            continue
        used[first] = True
        start, current = (int(v) for v in boundary[first])
        loop = [start]
        while current != start:
            loop.append(current)
            leaving = order[starts[current]:starts[current + 1]]
            unused = leaving[~used[leaving]]
            if len(unused) == 0:
                break
            edge = int(unused[0])
            used[edge] = True
            a, b = boundary[edge]
            current = int(b if directed or a == current else a)
        loops.append(np.array(loop, dtype=np.int64))
    return loops


def nonmanifold_edges(faces):
    """The edges shared by more than two faces.

    Parameters
    ----------
    faces : array_like, shape (m, 3)

    Returns
    -------
    edges : ndarray of int64, shape (k, 2)
        Sorted rows, as :func:`edges`.

    Examples
    --------
    >>> nonmanifold_edges([[0, 1, 2], [0, 1, 3], [0, 1, 4]])
    array([[0, 1]])
    """
    _, unique, _, counts = _edge_table(_faces_arg(faces))
    return unique[counts > 2]


def is_edge_manifold(faces):
    """True when every edge is shared by at most two faces.

    Parameters
    ----------
    faces : array_like, shape (m, 3)

    Returns
    -------
    bool

    Examples
    --------
    >>> is_edge_manifold([[0, 1, 2], [0, 1, 3]])
    True
    >>> is_edge_manifold([[0, 1, 2], [0, 1, 3], [0, 1, 4]])  # a fin
    False
    """
    return bool(np.all(_edge_table(_faces_arg(faces))[3] <= 2))


def corner_fans(faces):
    """Label the corners (face, vertex) by the fan of faces around the vertex.

    Two corners of one vertex are joined when their faces share an edge at
    that vertex; each connected group is a fan. Returns labels of shape (3 m,),
    corner ``3 f + j`` being vertex ``faces[f, j]``.
    """
    half, _, inverse, _ = _edge_table(faces)
    n = len(half)
    h1, h2 = _edge_neighbours(inverse)
    def after(h):
        return h - h % 3 + (h % 3 + 1) % 3  # the corner at the end of half-edge h
    reverse = half[h1, 0] == half[h2, 1]  # the two faces traverse the edge oppositely
    a = np.concatenate([h1, after(h1)])
    b = np.concatenate([np.where(reverse, after(h2), h2), np.where(reverse, h2, after(h2))])
    graph = sparse.coo_matrix((np.ones(len(a)), (a, b)), shape=(n, n))
    return csgraph.connected_components(graph, directed=False)[1]


def unique_pairs(first, second):
    """Unique rows of the integer pairs ``(first, second)``, sorted, and the inverse."""
    width = int(second.max()) + 1 if len(second) else 1
    keys, inverse = np.unique(first * width + second, return_inverse=True)
    return np.stack([keys // width, keys % width], axis=1), inverse.reshape(-1)


def nonmanifold_vertices(faces):
    """The vertices whose faces do not form a single fan.

    Around a vertex of a surface the faces form one fan: a disc (inside) or
    a half-disc (on the boundary), each face reached from the next across an
    edge at the vertex. A vertex where two or more fans meet (a "bow tie",
    two cones touching at their tips) is not manifold even when every edge
    is.

    Parameters
    ----------
    faces : array_like, shape (m, 3)

    Returns
    -------
    vertices : ndarray of int64, shape (k,)
        Sorted vertex indices.

    Examples
    --------
    >>> nonmanifold_vertices([[0, 1, 2], [0, 3, 4]])  # two triangles touching at 0
    array([0])
    """
    faces = _faces_arg(faces)
    if len(faces) == 0:
        return np.zeros(0, dtype=np.int64)
    fans, _ = unique_pairs(faces.ravel(), corner_fans(faces))
    vertex, count = np.unique(fans[:, 0], return_counts=True)
    return vertex[count > 1]


def is_vertex_manifold(faces):
    """True when the faces around every vertex form a single fan.

    Parameters
    ----------
    faces : array_like, shape (m, 3)

    Returns
    -------
    bool

    See Also
    --------
    nonmanifold_vertices : the offending vertices.

    Examples
    --------
    >>> is_vertex_manifold([[0, 1, 2], [0, 2, 3]])
    True
    >>> is_vertex_manifold([[0, 1, 2], [0, 3, 4]])  # a bow tie
    False
    """
    return len(nonmanifold_vertices(faces)) == 0


def is_manifold(faces):
    """True when the mesh is edge-manifold and vertex-manifold: a surface.

    Then every point has a neighbourhood that is a disc or a half-disc.

    Parameters
    ----------
    faces : array_like, shape (m, 3)

    Returns
    -------
    bool
    """
    faces = _faces_arg(faces)
    return is_edge_manifold(faces) and is_vertex_manifold(faces)


def is_closed(faces):
    """True when the mesh is edge-manifold and has no boundary edges.

    Every edge then lies in exactly two faces. An empty mesh is closed
    (vacuously): check ``len(faces)`` where that matters. A closed mesh may
    still have non-manifold vertices; see :func:`is_vertex_manifold`.

    Parameters
    ----------
    faces : array_like, shape (m, 3)

    Returns
    -------
    bool

    Examples
    --------
    >>> is_closed(tetrahedron_mesh().faces)
    True
    >>> is_closed(tetrahedron_mesh().faces[:3])
    False
    """
    return bool(np.all(_edge_table(_faces_arg(faces))[3] == 2))


def is_oriented(faces):
    """True when the faces are consistently oriented.

    Every interior edge is traversed in opposite directions by its two faces
    (so each directed edge occurs at most once). A mesh with an edge in more
    than two faces is never oriented.

    Parameters
    ----------
    faces : array_like, shape (m, 3)

    Returns
    -------
    bool

    Examples
    --------
    >>> is_oriented([[0, 1, 2], [0, 2, 3]])
    True
    >>> is_oriented([[0, 1, 2], [0, 3, 2]])  # the second face flipped
    False
    """
    half, _, inverse, counts = _edge_table(_faces_arg(faces))
    if np.any(counts > 2):
        return False
    h1, h2 = _edge_neighbours(inverse)
    return bool(np.all(half[h1, 0] == half[h2, 1]))


def _orientation_sheets(faces):
    """Components of the orientation double cover of an edge-manifold mesh.

    Node ``f`` is face f as given, node ``m + f`` face f flipped. Across each
    interior edge the two faces agree (traverse it oppositely) or disagree;
    copies that would be consistently oriented next to each other are joined.
    Returns the face components and the labels of the 2 m nodes.
    """
    m = len(faces)
    half, _, inverse, _ = _edge_table(faces)
    h1, h2 = _edge_neighbours(inverse)
    f1, f2 = h1 // 3, h2 // 3
    agree = half[h1, 0] == half[h2, 1]
    a = np.concatenate([f1, f1 + m])
    b = np.concatenate([np.where(agree, f2, f2 + m),
                        np.where(agree, f2 + m, f2)])
    cover = sparse.coo_matrix((np.ones(len(a)), (a, b)), shape=(2 * m, 2 * m))
    sheets = csgraph.connected_components(cover, directed=False)[1]
    graph = sparse.coo_matrix((np.ones(len(f1)), (f1, f2)), shape=(m, m))
    components = csgraph.connected_components(graph, directed=False)[1]
    return components, sheets


def _require_edge_manifold(faces, what):
    bad = nonmanifold_edges(faces)
    if len(bad):
        raise ValueError(
            f"{what} needs an edge-manifold mesh: not manifold: {len(bad)} edge(s) lie in more "
            f"than two faces (first: {tuple(int(v) for v in bad[0])})"
        )


def is_orientable(faces):
    """True when the faces can be oriented consistently (by flipping some).

    Decided on the orientation double cover: a connected edge-manifold mesh
    is orientable exactly when its two copies, "as given" and "flipped",
    stay apart. A Möbius strip is not orientable; neither is a mesh with an
    edge in more than two faces (returns False).

    Parameters
    ----------
    faces : array_like, shape (m, 3)

    Returns
    -------
    bool

    Examples
    --------
    >>> is_orientable([[0, 1, 2], [0, 3, 2]])  # not oriented, but orientable
    True
    >>> is_orientable(mobius_mesh().faces)
    False
    """
    faces = _faces_arg(faces)
    if not is_edge_manifold(faces):
        return False
    m = len(faces)
    _, sheets = _orientation_sheets(faces)
    return bool(np.all(sheets[:m] != sheets[m:]))


def orient(faces, *, vertices=None):
    """Orient every component of a mesh consistently.

    In each connected component the face with the smallest index keeps its
    orientation and every other face is flipped or kept so that each interior
    edge is traversed in opposite directions by its two faces. The
    consistent choice is read off the orientation double cover (a breadth-first
    labelling by :func:`scipy.sparse.csgraph.connected_components` of "face as
    given" and "face flipped" nodes). When vertex positions are known, every
    closed component is then turned so that its signed volume is positive
    (normals pointing out of the region it bounds; for a shell nested inside
    another that is not the outward side of the solid between them).

    Parameters
    ----------
    faces : array_like, shape (m, 3), or Mesh
        A :class:`Mesh` also supplies ``vertices``.
    vertices : array_like, shape (n, 3), optional
        Vertex positions, for turning closed components outward.

    Returns
    -------
    faces : ndarray of int64, shape (m, 3)
        The same triangles, some with two corners swapped.

    Raises
    ------
    ValueError
        If an edge lies in more than two faces, or a component is not
        orientable (it contains a Möbius strip).

    Examples
    --------
    >>> orient([[0, 1, 2], [0, 3, 2]])
    array([[0, 1, 2],
           [0, 2, 3]])
    """
    if _is_mesh_pair(faces):
        vertices, faces = _mesh_args(faces)
    elif vertices is not None:
        vertices, faces = _mesh_args(vertices, faces)
    else:
        faces = as_faces(faces)
    _require_edge_manifold(faces, "orient")
    m = len(faces)
    if m == 0:
        return faces.copy()
    components, sheets = _orientation_sheets(faces)
    twisted = sheets[:m] == sheets[m:]
    if twisted.any():
        bad = int(components[np.flatnonzero(twisted)[0]])
        raise ValueError(
            f"not orientable: component {bad} ({int(np.sum(components == bad))} faces) "
            "contains a Möbius strip, so no consistent orientation exists"
        )
    _, first = np.unique(components, return_index=True)  # smallest face of each component
    keep = sheets[first[components]]
    flip = sheets[m:] == keep
    oriented = faces.copy()
    oriented[flip] = oriented[flip][:, [0, 2, 1]]
    if vertices is not None:
        volume = np.bincount(components, weights=_volume_terms(vertices, oriented))
        _, _, inverse, counts = _edge_table(oriented)
        has_boundary = np.zeros(m, dtype=bool)
        np.logical_or.at(has_boundary, np.arange(3 * m) // 3, counts[inverse] == 1)
        open_component = np.bincount(components, weights=has_boundary) > 0
        turn = ((volume < 0) & ~open_component)[components]
        oriented[turn] = oriented[turn][:, [0, 2, 1]]
    return oriented


def connected_components(faces, *, connectivity="edge"):
    """Label the connected components of a mesh, one label per face.

    Parameters
    ----------
    faces : array_like, shape (m, 3)
    connectivity : {"edge", "vertex"}, optional
        ``"edge"`` (default): two faces are connected when they share an
        edge, the components of the surface as a 2-manifold. ``"vertex"``:
        sharing a vertex suffices, so two cones touching at their tips are
        one component. The two agree on vertex-manifold meshes.

    Returns
    -------
    labels : ndarray of int64, shape (m,)
        Component labels ``0 .. k - 1``, numbered in order of each
        component's first face. ``labels.max() + 1`` components.

    Raises
    ------
    ValueError
        For an unknown ``connectivity``.

    Examples
    --------
    >>> connected_components([[0, 1, 2], [3, 4, 5], [1, 2, 6]])
    array([0, 1, 0])
    """
    faces = _faces_arg(faces)
    m = len(faces)
    if connectivity == "edge":
        _, _, inverse, _ = _edge_table(faces)
        h1, h2 = _edge_neighbours(inverse)
        graph = sparse.coo_matrix((np.ones(len(h1)), (h1 // 3, h2 // 3)), shape=(m, m))
        labels = csgraph.connected_components(graph, directed=False)[1]
    elif connectivity == "vertex":
        # A bipartite graph: face f is node f, vertex v is node m + v.
        n = m + (int(faces.max()) + 1 if m else 0)
        rows = np.repeat(np.arange(m), 3)
        graph = sparse.coo_matrix((np.ones(3 * m), (rows, m + faces.ravel())), shape=(n, n))
        labels = csgraph.connected_components(graph, directed=False)[1][:m]
    else:
        raise ValueError(f"connectivity must be 'edge' or 'vertex', got {connectivity!r}")
    # Renumber in order of first appearance (csgraph already does for "edge").
    _, first, inverse = np.unique(labels, return_index=True, return_inverse=True)
    rank = np.argsort(np.argsort(first))
    return rank[inverse.reshape(-1)].astype(np.int64)


def euler_characteristic(faces):
    """The Euler characteristic ``V - E + F`` of a triangle mesh.

    Only vertices that some face uses are counted, so unreferenced vertices
    in the array do not change it.

    Parameters
    ----------
    faces : array_like, shape (m, 3)

    Returns
    -------
    int

    Examples
    --------
    >>> euler_characteristic(cube_mesh().faces)  # 8 - 18 + 12
    2
    """
    faces = _faces_arg(faces)
    n_vertices = len(np.unique(faces))
    n_edges = len(edges(faces))
    return n_vertices - n_edges + len(faces)


def genus(faces, *, per_component=False):
    """The genus of a closed orientable surface mesh, summed over components.

    For each connected component, a closed orientable surface,
    ``chi_i = V_i - E_i + F_i = 2 - 2 g_i`` (Euler–Poincaré); the genus of the
    mesh is ``sum_i g_i = sum_i (2 - chi_i) / 2``. Two disjoint spheres have
    genus 0, not the ``(2 - 4) / 2 = -1`` the formula gives for the whole.

    Parameters
    ----------
    faces : array_like, shape (m, 3)
    per_component : bool, optional
        Return one genus per component (in the order of
        :func:`connected_components`) instead of the sum.

    Returns
    -------
    int, or ndarray of int64 of shape (k,)

    Raises
    ------
    ValueError
        Saying why the genus is not defined: the mesh is not manifold (an
        edge in more than two faces, or a vertex where several fans meet),
        not closed (it has boundary edges), or not orientable.

    Examples
    --------
    >>> genus(torus_mesh().faces)
    1
    """
    faces = _faces_arg(faces)
    _require_edge_manifold(faces, "genus")
    pinched = nonmanifold_vertices(faces)
    if len(pinched):
        raise ValueError(
            f"genus needs a surface: not manifold: {len(pinched)} vertex(es) "
            f"where several fans of faces meet (first: {int(pinched[0])})"
        )
    boundary = boundary_edges(faces)
    if len(boundary):
        raise ValueError(
            f"genus needs a closed surface: not closed: {len(boundary)} "
            f"boundary edge(s) in {len(boundary_loops(faces))} loop(s)"
        )
    if not is_orientable(faces):
        raise ValueError("genus needs an orientable surface: not orientable")
    labels = connected_components(faces)
    k = int(labels.max()) + 1 if len(labels) else 0
    # V_i: distinct vertices per component; E_i = 3 F_i / 2 on a closed mesh.
    corner_label = np.repeat(labels, 3)
    used, _ = unique_pairs(corner_label, faces.ravel())
    v = np.bincount(used[:, 0], minlength=k)
    f = np.bincount(labels, minlength=k)
    chi = v - 3 * f // 2 + f
    g = (2 - chi) // 2
    return g.astype(np.int64) if per_component else int(g.sum())


def summary(vertices, faces=None):
    """The facts about a mesh the chapters and the CLI report.

    Parameters
    ----------
    vertices : array_like, shape (n, 3), or Mesh
    faces : array_like, shape (m, 3), optional
        Omitted when ``vertices`` is a :class:`Mesh` or a pair.

    Returns
    -------
    dict
        ``n_vertices`` (all rows of ``vertices``), ``n_unreferenced_vertices``,
        ``n_faces``, ``n_edges``, ``n_boundary_edges``, ``n_boundary_loops``,
        ``n_components`` (edge-connected), ``edge_manifold``,
        ``vertex_manifold``, ``closed``, ``oriented``, ``orientable``,
        ``euler_characteristic``, ``genus`` (None unless the mesh is a closed
        orientable surface), ``area``, ``volume`` (the signed volume, None
        unless closed and oriented).

    Examples
    --------
    >>> info = summary(torus_mesh())
    >>> info["closed"], info["euler_characteristic"], info["genus"]
    (True, 0, 1)
    """
    vertices, faces = _mesh_args(vertices, faces)
    labels = connected_components(faces)
    edge_manifold = is_edge_manifold(faces)
    vertex_manifold = is_vertex_manifold(faces)
    closed = is_closed(faces)
    oriented = is_oriented(faces)
    orientable = is_orientable(faces)
    surface = closed and edge_manifold and vertex_manifold and orientable
    return {
        "n_vertices": len(vertices),
        "n_unreferenced_vertices": len(vertices) - len(np.unique(faces)),
        "n_faces": len(faces),
        "n_edges": len(edges(faces)),
        "n_boundary_edges": len(boundary_edges(faces)),
        "n_boundary_loops": len(boundary_loops(faces)),
        "n_components": int(labels.max()) + 1 if len(labels) else 0,
        "edge_manifold": edge_manifold,
        "vertex_manifold": vertex_manifold,
        "closed": closed,
        "oriented": oriented,
        "orientable": orientable,
        "euler_characteristic": euler_characteristic(faces),
        "genus": genus(faces) if surface else None,
        "area": surface_area(vertices, faces),
        "volume": signed_volume(vertices, faces) if closed and oriented else None,
    }


# --------------------------------------------------------------------------- geometry


def face_normals(vertices, faces=None, *, normalize=True):
    """The normal of every triangle, by the right-hand rule on its corners.

    Parameters
    ----------
    vertices : array_like, shape (n, 3), or Mesh
    faces : array_like, shape (m, 3), optional
    normalize : bool, optional
        Unit normals (default); a degenerate triangle gets the zero vector.
        With ``False``, the cross products ``(b - a) x (c - a)``, whose length
        is twice the area.

    Returns
    -------
    normals : ndarray of float64, shape (m, 3)

    Examples
    --------
    >>> face_normals([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    array([[0., 0., 1.]])
    """
    vertices, faces = _mesh_args(vertices, faces)
    a, b, c = (vertices[faces[:, j]] for j in range(3))
    normals = np.cross(b - a, c - a)
    if normalize:
        length = np.linalg.norm(normals, axis=1, keepdims=True)
        normals = np.divide(normals, length, out=np.zeros_like(normals), where=length > 0)
    return normals


def vertex_normals(vertices, faces=None):
    """Area-weighted unit normals at the vertices.

    Each vertex gets the sum of the cross products ``(b - a) x (c - a)`` of
    the triangles around it (each twice the triangle's area, along its
    normal), normalised: the usual vertex normal of a mesh, and the
    normal of a range image's cell from its triangulation.

    Parameters
    ----------
    vertices : array_like, shape (n, 3), or Mesh
    faces : array_like, shape (m, 3), optional

    Returns
    -------
    normals : ndarray of float64, shape (n, 3)
        Zero for a vertex that no face uses (or whose faces' normals cancel).

    Examples
    --------
    >>> vertex_normals([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])[0]
    array([0., 0., 1.])
    """
    vertices, faces = _mesh_args(vertices, faces)
    cross = face_normals(vertices, faces, normalize=False)
    corners = faces.reshape(-1)
    summed = np.stack([np.bincount(corners, weights=np.repeat(cross[:, axis], 3),
                                   minlength=len(vertices)) for axis in range(3)], axis=1)
    summed = summed.astype(np.float64, copy=False)   # (no faces: bincount gives int zeros)
    length = np.linalg.norm(summed, axis=1, keepdims=True)
    return np.divide(summed, length, out=np.zeros_like(summed), where=length > 0)


def face_areas(vertices, faces=None):
    """The area of every triangle.

    Parameters
    ----------
    vertices : array_like, shape (n, 3), or Mesh
    faces : array_like, shape (m, 3), optional

    Returns
    -------
    areas : ndarray of float64, shape (m,)
    """
    return 0.5 * np.linalg.norm(face_normals(vertices, faces, normalize=False), axis=1)


def surface_area(vertices, faces=None):
    """The total area of a mesh.

    Parameters
    ----------
    vertices : array_like, shape (n, 3), or Mesh
    faces : array_like, shape (m, 3), optional

    Returns
    -------
    float

    Examples
    --------
    >>> float(surface_area(cube_mesh()))
    6.0
    """
    return float(face_areas(vertices, faces).sum())


def triangle_quality(vertices, faces=None):
    """The radius ratio of each triangle: 2 r / R, 1 for equilateral, 0 for degenerate.

    ``r`` is the inradius and ``R`` the circumradius; the ratio is a standard
    measure of triangle shape (slivers and needles score near 0).

    Parameters
    ----------
    vertices : array_like, shape (n, 3), or Mesh
    faces : array_like, shape (m, 3), optional

    Returns
    -------
    ndarray of float64, shape (m,)
        In ``[0, 1]``.

    Examples
    --------
    >>> v = np.array([[0, 0, 0], [1, 0, 0], [0.5, np.sqrt(3) / 2, 0], [3, 0, 0]])
    >>> triangle_quality(v, np.array([[0, 1, 2], [0, 1, 3]])).round(6)
    array([1., 0.])
    """
    vertices, faces = _mesh_args(vertices, faces)
    p = vertices[faces]
    a = np.linalg.norm(p[:, 1] - p[:, 2], axis=1)
    b = np.linalg.norm(p[:, 2] - p[:, 0], axis=1)
    c = np.linalg.norm(p[:, 0] - p[:, 1], axis=1)
    # 2r/R = 8 (s-a)(s-b)(s-c) / (abc), with s the half perimeter.
    s = (a + b + c) / 2
    product = a * b * c
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = 8 * (s - a) * (s - b) * (s - c) / product
    return np.clip(np.where(product > 0, ratio, 0.0), 0.0, 1.0)


def _volume_terms(vertices, faces):
    a, b, c = (vertices[faces[:, j]] for j in range(3))
    return np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0


def signed_volume(vertices, faces=None):
    """The signed volume enclosed by a closed, oriented mesh.

    The sum over faces of the signed volumes of the tetrahedra joining the
    origin to each face, ``a . (b x c) / 6`` (divergence theorem). Positive
    when the faces are oriented outward (counter-clockwise seen from
    outside), negative when inward. For a mesh that is not closed the value
    depends on the origin and means little.

    Parameters
    ----------
    vertices : array_like, shape (n, 3), or Mesh
    faces : array_like, shape (m, 3), optional

    Returns
    -------
    float

    Examples
    --------
    >>> round(signed_volume(cube_mesh()), 12)
    1.0
    """
    vertices, faces = _mesh_args(vertices, faces)
    return float(_volume_terms(vertices, faces).sum())


def sample_surface(vertices, faces=None, n=1000, *, seed=0):
    """Points drawn uniformly (by area) from the surface of a mesh.

    A triangle is chosen with probability proportional to its area, then a
    point uniformly inside it: with ``r1, r2`` uniform in [0, 1] and
    ``s = sqrt(r1)``, the point ``(1 - s) a + s (1 - r2) b + s r2 c``.

    Parameters
    ----------
    vertices : array_like, shape (n, 3), or Mesh
    faces : array_like, shape (m, 3), optional
    n : int, optional
        How many points.
    seed : int or numpy.random.Generator, optional

    Returns
    -------
    points : ndarray of float64, shape (n, 3)
    face_index : ndarray of int64, shape (n,)
        The triangle each point lies on.

    Raises
    ------
    ValueError
        If the mesh has no area to sample from, or ``n`` is negative.
    """
    vertices, faces = _mesh_args(vertices, faces)
    n = int(n)
    if n < 0:
        raise ValueError(f"n must be non-negative, got {n}")
    areas = face_areas(vertices, faces)
    total = areas.sum()
    if not total > 0:
        raise ValueError("the mesh has no area to sample from (no faces, or all degenerate)")
    rng = np.random.default_rng(seed)
    face_index = rng.choice(len(faces), size=n, p=areas / total)
    r1, r2 = rng.random((2, n, 1))
    s = np.sqrt(r1)
    a, b, c = (vertices[faces[face_index, j]] for j in range(3))
    points = (1 - s) * a + s * (1 - r2) * b + s * r2 * c
    return points, face_index.astype(np.int64)


def remove_unreferenced(vertices, faces=None):
    """Drop the vertices no face uses, renumbering the faces.

    Parameters
    ----------
    vertices : array_like, shape (n, 3), or Mesh
    faces : array_like, shape (m, 3), optional

    Returns
    -------
    Mesh
        Kept vertices in their original order.

    Examples
    --------
    >>> remove_unreferenced([[0, 0, 0], [9, 9, 9], [1, 0, 0], [0, 1, 0]], [[0, 2, 3]]).faces
    array([[0, 1, 2]])
    """
    vertices, faces = _mesh_args(vertices, faces)
    used, inverse = np.unique(faces, return_inverse=True)
    return Mesh(vertices[used], inverse.reshape(faces.shape).astype(np.int64))


def split_nonmanifold_vertices(vertices, faces=None):
    """Give each fan of faces around a vertex its own copy of the vertex.

    A vertex where two fans meet (a bow tie) becomes two vertices at the same
    position, one per fan, so the mesh becomes vertex-manifold. Edges in
    more than two faces are left as they are. Unreferenced vertices are
    dropped.

    Parameters
    ----------
    vertices : array_like, shape (n, 3), or Mesh
    faces : array_like, shape (m, 3), optional

    Returns
    -------
    Mesh
    """
    vertices, faces = _mesh_args(vertices, faces)
    if len(faces) == 0:
        return Mesh(vertices[:0], faces.copy())
    labels = corner_fans(faces)
    fans, inverse = unique_pairs(faces.ravel(), labels)  # one new vertex per fan
    return Mesh(vertices[fans[:, 0]], inverse.reshape(faces.shape).astype(np.int64))


def concatenate(meshes):
    """Put several meshes into one (a disjoint union; nothing is merged).

    Parameters
    ----------
    meshes : iterable of Mesh or (vertices, faces)

    Returns
    -------
    Mesh
    """
    vertices, faces, offset = [], [], 0
    for item in meshes:
        v, f = _mesh_args(item)
        vertices.append(v)
        faces.append(f + offset)
        offset += len(v)
    if not vertices:
        return Mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64))
    return Mesh(np.concatenate(vertices), np.concatenate(faces))


# --------------------------------------------------------------------------- distances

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
        pf = p[flat]
        af, bf, cf = a[flat], b[flat], c[flat]
        options = [_closest_on_segment(pf, s, t)
                   for s, t in ((af, bf), (bf, cf), (cf, af))]
        gaps = np.stack([_dot(pf - q, pf - q) for q in options], axis=1)
        best = np.argmin(gaps, axis=1)
        closest[flat] = np.choose(best[:, None], options)
        region[flat] = 3 + best
    return closest, region.astype(np.int64)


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
    vertices, faces = _mesh_args(vertices, faces)
    points = as_points(points, dim=3, min_points=0)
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
    counts = tree.query_ball_point(points, reach, return_length=True)
    cumulative = np.cumsum(counts)
    start = 0
    while start < len(points):
        # the longest run of points from `start` with at most max_pairs pairs
        done = cumulative[start - 1] if start else 0
        stop = int(np.searchsorted(cumulative, done + max_pairs, side="right"))
        chunk = np.arange(start, max(stop, start + 1))
        lists = tree.query_ball_point(points[chunk], reach[chunk],
                                      return_sorted=False)
        lengths = counts[chunk]
        pair_point = np.repeat(np.arange(len(chunk)), lengths)
        pair_face = np.fromiter(itertools.chain.from_iterable(lists),
                                dtype=np.int64, count=int(lengths.sum()))
        # 3. Exact distances to every candidate; keep each point's nearest.
        p = points[chunk][pair_point]
        q = closest_points(p, *corners[pair_face].transpose(1, 0, 2))[0]
        gap = np.linalg.norm(p - q, axis=1)
        best = _group_argmin(gap, pair_point, len(chunk))
        winner = chunk[pair_point[best]]
        better = gap[best] < distance[winner]
        winner, best = winner[better], best[better]
        distance[winner] = gap[best]
        closest[winner] = q[best]
        face_index[winner] = pair_face[best]
        start = chunk[-1] + 1
    return (distance, closest, face_index) if return_closest else distance


def _as_geometry(x, name):
    """A point set (ndarray) or a mesh (Mesh), validated."""
    if _is_mesh_pair(x):
        return Mesh(*_mesh_args(x))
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
        raise ValueError(f"a and b must have the same dimension, not {da}, {db}")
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
    >>> round(chamfer([[0, 0], [1, 0]], [[0, 0], [1, 0], [1, 5]]), 6)  # (0 + 5/3) / 2
    0.833333
    """
    ab = directed_distances(a, b, samples=samples, seed=seed)
    ba = directed_distances(b, a, samples=samples, seed=seed)
    if squared:
        ab, ba = ab**2, ba**2
    return float((ab.mean() + ba.mean()) / 2)


# --------------------------------------------------------------------------- example meshes
#
# Small builders with known topology for tests and chapters. Every closed one
# is oriented outward (positive signed volume).


def tetrahedron_mesh():
    """A regular tetrahedron inscribed in the unit sphere (4 vertices, 4 faces).

    Returns
    -------
    Mesh
    """
    vertices = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]) / np.sqrt(3)
    faces = np.array([[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]])
    return Mesh(vertices.astype(float), faces)


def cube_mesh(*, size=1.0):
    """The cube ``[0, size]^3``, two triangles per side (8 vertices, 12 faces).

    Returns
    -------
    Mesh
    """
    return voxel_surface(np.ones((1, 1, 1), dtype=bool), spacing=size)


def octahedron_mesh():
    """The regular octahedron with vertices ``±e_i`` (6 vertices, 8 faces).

    Returns
    -------
    Mesh
    """
    vertices = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]],
                        dtype=float)
    faces = []
    for x in (0, 1):
        for y in (2, 3):
            for z in (4, 5):
                face = [x, y, z]
                # outward when (x, y, z) has an even number of minus signs
                if (x + (y - 2) + (z - 4)) % 2:
                    face = [x, z, y]
                faces.append(face)
    return Mesh(vertices, np.array(faces))


def sphere_mesh(subdivisions=2, *, radius=1.0, center=(0.0, 0.0, 0.0)):
    """An icosphere: the icosahedron, each triangle split into four, repeatedly.

    Each subdivision puts a vertex on every edge's midpoint (one per edge,
    found with :func:`edges`) and pushes every vertex onto the sphere.

    Parameters
    ----------
    subdivisions : int, optional
        0 gives the icosahedron (12 vertices, 20 faces); each step multiplies
        the faces by 4: ``20 * 4**s`` faces, ``10 * 4**s + 2`` vertices.
    radius : float, optional
    center : array_like, shape (3,), optional

    Returns
    -------
    Mesh
        Vertices on the sphere, faces oriented outward.
    """
    subdivisions = int(subdivisions)
    if subdivisions < 0:
        raise ValueError(f"subdivisions must be non-negative, got {subdivisions}")
    t = (1 + np.sqrt(5)) / 2
    vertices = np.array([[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0],
                         [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
                         [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]], dtype=float)
    faces = np.array([[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11],
                      [1, 5, 9], [5, 11, 4], [11, 10, 2], [10, 7, 6], [7, 1, 8],
                      [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9],
                      [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]])
    vertices /= np.linalg.norm(vertices, axis=1, keepdims=True)
    for _ in range(subdivisions):
        half, unique, inverse, _ = _edge_table(faces)
        midpoints = vertices[unique].mean(axis=1)
        midpoints /= np.linalg.norm(midpoints, axis=1, keepdims=True)
        mid = len(vertices) + inverse.reshape(-1, 3)  # mid[f, j]: midpoint of edge j of f
        a, b, c = faces.T
        ab, bc, ca = mid.T
        faces = np.concatenate([np.stack(x, axis=1) for x in
                                ((a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca))])
        vertices = np.concatenate([vertices, midpoints])
    center = np.asarray(center, dtype=float)
    return Mesh(center + radius * vertices, faces.astype(np.int64))


def torus_mesh(R=1.0, r=0.4, n=32, m=16):
    """A torus of revolution as a parametric grid (genus 1).

    The point at angles ``(u, v)`` is
    ``((R + r cos v) cos u, (R + r cos v) sin u, r sin v)``; ``n`` steps in
    ``u`` around the axis, ``m`` in ``v`` around the tube, each grid square
    cut into two triangles.

    Parameters
    ----------
    R, r : float, optional
        Radius of the centre circle and of the tube, ``0 < r < R``.
    n, m : int, optional
        Grid size, each at least 3 (``n * m`` vertices, ``2 n m`` faces).

    Returns
    -------
    Mesh
        Closed, oriented outward, genus 1.

    Raises
    ------
    ValueError
        If ``n`` or ``m`` is below 3 or the radii are not ``0 < r < R``.
    """
    if int(n) < 3 or int(m) < 3:
        raise ValueError(f"n and m must be at least 3, got n={n}, m={m}")
    if not 0 < r < R:
        raise ValueError(f"the radii must satisfy 0 < r < R, got R={R}, r={r}")
    n, m = int(n), int(m)
    u = 2 * np.pi * np.arange(n) / n
    v = 2 * np.pi * np.arange(m) / m
    U, V = np.meshgrid(u, v, indexing="ij")
    vertices = np.stack([(R + r * np.cos(V)) * np.cos(U), (R + r * np.cos(V)) * np.sin(U),
                         r * np.sin(V)], axis=-1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n), np.arange(m), indexing="ij")
    i, j = i.ravel(), j.ravel()
    p00, p10 = i * m + j, (i + 1) % n * m + j
    p01, p11 = i * m + (j + 1) % m, (i + 1) % n * m + (j + 1) % m
    faces = np.concatenate([np.stack([p00, p10, p11], axis=1), np.stack([p00, p11, p01], axis=1)])
    return Mesh(vertices, faces)


def mobius_mesh(n=24, *, radius=1.0, width=0.4):
    """A Möbius strip: a band with a half twist (not orientable, one boundary loop).

    Parameters
    ----------
    n : int, optional
        Segments around the strip (at least 3); ``2 n`` vertices and faces.
    radius, width : float, optional

    Returns
    -------
    Mesh
    """
    n = int(n)
    if n < 3:
        raise ValueError(f"n must be at least 3, got {n}")
    u = 2 * np.pi * np.arange(n) / n
    s = np.array([-0.5, 0.5]) * width
    U, S = np.meshgrid(u, s, indexing="ij")
    rho = radius + S * np.cos(U / 2)
    vertices = np.stack([rho * np.cos(U), rho * np.sin(U), S * np.sin(U / 2)],
                        axis=-1).reshape(-1, 2, 3)
    i = np.arange(n)
    lo, hi = 2 * i, 2 * i + 1
    nlo, nhi = 2 * ((i + 1) % n), 2 * ((i + 1) % n) + 1
    # The last segment joins the first with the two sides exchanged: the twist.
    last = i == n - 1
    nlo, nhi = np.where(last, 1, nlo), np.where(last, 0, nhi)
    faces = np.concatenate([np.stack([lo, nlo, nhi], axis=1), np.stack([lo, nhi, hi], axis=1)])
    return Mesh(vertices.reshape(-1, 3), faces)


def voxel_surface(occupied, *, spacing=1.0, origin=(0.0, 0.0, 0.0)):
    """The boundary surface of a union of cubes (voxels), triangulated.

    Voxel ``(i, j, k)`` is the cube ``origin + spacing * ([i, i+1] x [j, j+1] x
    [k, k+1])``. Every square between an occupied voxel and an empty one
    (or the outside) becomes two triangles, oriented outward; corners are
    shared, so the surface is closed. It is a manifold unless two voxels
    touch only along an edge or at a corner (then edges with four faces, or
    pinched vertices, appear: a natural source of non-manifold meshes).

    Parameters
    ----------
    occupied : array_like of bool, shape (nx, ny, nz)
    spacing : float, optional
    origin : array_like, shape (3,), optional

    Returns
    -------
    Mesh
        Signed volume ``spacing**3 * occupied.sum()``.
    """
    occupied = np.asarray(occupied, dtype=bool)
    if occupied.ndim != 3:
        raise ValueError(f"occupied must be a 3-D boolean array, got shape {occupied.shape}")
    padded = np.pad(occupied, 1)
    shape = np.array(padded.shape) + 1  # grid corners of the padded voxels
    def corner(x, y, z):
        return (x * shape[1] + y) * shape[2] + z
    faces = []
    unit = np.eye(3, dtype=np.int64)
    for axis in range(3):
        # step[i] = padded[i + 1] - padded[i] along the axis: -1 where an occupied
        # voxel has an empty one after it (outward normal +axis), +1 the reverse.
        step = np.diff(padded.astype(np.int8), axis=axis)
        e1, e2 = unit[(axis + 1) % 3], unit[(axis + 2) % 3]  # e1 x e2 = +e_axis
        for sign in (-1, 1):
            base = np.argwhere(step == sign) + unit[axis]  # the square between the two
            quad = [base, base + e1, base + e1 + e2, base + e2]  # counter-clockwise about +axis
            if sign == 1:
                quad = quad[::-1]
            q = [corner(*p.T) for p in quad]
            faces.append(np.stack([q[0], q[1], q[2]], axis=1))
            faces.append(np.stack([q[0], q[2], q[3]], axis=1))
    faces = np.concatenate(faces)
    if len(faces) == 0:
        return Mesh(np.zeros((0, 3)), faces.astype(np.int64))
    index = np.arange(np.prod(shape))
    grid = np.stack(np.unravel_index(index, tuple(shape)), axis=1) - 1  # undo the padding
    vertices = np.asarray(origin, dtype=float) + spacing * grid
    return remove_unreferenced(vertices, faces)


def pretzel_mesh(genus=2, *, spacing=1.0):
    """A closed surface of any genus: a slab of voxels with ``genus`` holes.

    The slab is 3 voxels wide, ``2 genus + 1`` long and 1 thick; the holes go
    through it at every other voxel along its length.

    Parameters
    ----------
    genus : int, optional
        At least 0 (``genus=0`` is a box).
    spacing : float, optional

    Returns
    -------
    Mesh
        Closed, manifold, oriented outward, of the given genus.
    """
    genus = int(genus)
    if genus < 0:
        raise ValueError(f"genus must be non-negative, got {genus}")
    occupied = np.ones((3, 2 * genus + 1, 1), dtype=bool)
    occupied[1, 1::2, 0] = False
    return voxel_surface(occupied, spacing=spacing)
