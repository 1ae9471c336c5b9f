"""Marching cubes: a triangle mesh of a level set of a sampled function.

Lorensen and Cline's algorithm [1]_ visits every cell (cube) of a regular
grid, labels its eight corners *positive* (value above the level) or
*negative*, and looks the resulting 8-bit *case* up in a table of 256
triangulations, each a few triangles whose vertices lie on the cube's edges.
A vertex is placed on an edge by linear interpolation of the two corner
values; a grid edge is shared by up to four cells, and every cell that meets
it uses the same vertex, so the triangles join into one mesh.

The table is not typed in. It is **derived** here from the cube's symmetries:
the 48 symmetries of the cube (24 rotations, each with or without a
reflection) and, for Lorensen and Cline's original table, the exchange of
positive and negative corners ("complement"). Only one triangulation per
class of cases is built, from a single rule, and the symmetries carry it to
the other members of the class.

The rule decides the one real choice in the construction: on a face whose
positive corners are diagonally opposite (an *ambiguous* face), the level
curve on the face either separates the two positive corners or joins them.
Lorensen and Cline's table separates them in the cases with at most four
positive corners and fills the others in by complementing, which separates
the *negative* corners instead. Two neighbouring cells may then decide their
shared face differently and leave a hole (Dürst's observation [2]_). The
table ``method="resolved"`` separates the positive corners on
*every* ambiguous face, a rule that depends on the face alone, so the two
cells sharing a face always agree; the surface it gives for a level set that
stays inside the volume is a closed 2-manifold. ``method="decider"``
makes the choice per face from the values instead, with the
asymptotic decider of Nielson and Hamann [3]_ (join the positive corners
when the bilinear interpolant's saddle is positive): the result is again
closed, follows the trilinear interpolant on the faces, and is the same for
``f`` at ``c`` and ``-f`` at ``-c``. A few of its polygons cannot be
triangulated without a diagonal on a face and get a vertex inside the cell.

The faces do not settle everything. In a cell where two corners of one sign
are opposite through the body and the faces leave them apart (Lorensen and
Cline's cases 4, 6, 7, 10 and 12 with some face choices; case 13 has a
variant of its own), the trilinear interpolant may still join them by a
tunnel through the cell: Chernyaev's *interior* ambiguity [4]_. The default
``method="trilinear"`` decides it too: slicing the cell by planes along the
last axis, the interpolant on each slice is bilinear, and two of the
cell's patches are joined inside exactly when, on some slice strictly
between the faces, the slice's decider joins them, a test on the maximum
of a quadratic (:func:`_interior_joins`). Such a cell
(:func:`tunnel_cells`) gets a *tube* between the two polygons instead of
two disks, through a ring of vertices inside the cell, so that the tube
shares no edge with the next cell's triangles. The surface then has, cell by
cell, the topology of the level set of the trilinear interpolant, as
Chernyaev's Marching Cubes 33 and Lewiner et al.'s implementation of it
[5]_ (scikit-image's ``marching_cubes``) set out to; ``method="decider"``
stops at the faces, and its Euler characteristic is 2 higher per tunnel.

Conventions
-----------
Corners
    Corner ``c`` (0 to 7) of the cell at grid point ``(i, j, k)`` is the grid
    point ``(i + c & 1, j + (c >> 1) & 1, k + (c >> 2) & 1)``: bit ``a`` of
    ``c`` is the corner's offset along array axis ``a``.
Case
    Bit ``c`` of a cell's case index is set when the value at corner ``c`` is
    greater than the level. A value equal to the level counts as negative.
Edges
    Cube edge ``e = 4 a + r`` (0 to 11) runs along axis ``a`` (see
    :data:`EDGES`); a triangle is three cube edges.
Orientation
    Triangles are ordered counter-clockwise seen from the positive side:
    their normals point toward **increasing** values. For a signed distance
    that is negative inside, they point outward.
Coordinates
    Vertex coordinates follow the array's axis order:
    ``origin + spacing * (i, j, k)``.

References
----------
.. [1] W. E. Lorensen and H. E. Cline, "Marching cubes: a high resolution 3D
   surface construction algorithm", SIGGRAPH 1987, 163-169.
.. [2] M. J. Dürst, "Letters: additional reference to marching cubes",
   Computer Graphics 22(2), 1988, 72-73.
.. [3] G. M. Nielson and B. Hamann, "The asymptotic decider: resolving the
   ambiguity in marching cubes", IEEE Visualization 1991, 83-91.
.. [4] E. V. Chernyaev, "Marching cubes 33: construction of topologically
   correct isosurfaces", CERN report CN 95-17, 1995.
.. [5] T. Lewiner, H. Lopes, A. W. Vieira and G. Tavares, "Efficient
   implementation of marching cubes' cases with topological guarantees",
   Journal of Graphics Tools 8(2), 2003, 1-15.
"""

import itertools
from functools import lru_cache
from typing import NamedTuple

import numpy as np

from .._validation import _as_numeric_array

__all__ = [
    "CORNERS",
    "EDGES",
    "FACES",
    "EDGE_MIDPOINTS",
    "CENTRE",
    "LORENSEN_CLINE_CASES",
    "Symmetries",
    "CaseClasses",
    "cube_symmetries",
    "transform_cases",
    "case_classes",
    "burnside_count",
    "ambiguous_faces",
    "case_polygons",
    "triangulate_case",
    "case_table",
    "decider_table",
    "cube_indices",
    "interior_ambiguous_cells",
    "tunnel_cells",
    "tunnel_ring",
    "isosurface",
    "marching_cubes",
    "resample_trilinear",
    "sample_implicit",
    "ambiguity_example",
]

# --------------------------------------------------------------------------- the cube

#: Corner offsets, shape (8, 3): corner ``c`` sits at ``(c & 1, c >> 1 & 1, c >> 2 & 1)``.
CORNERS = np.array([[c & 1, (c >> 1) & 1, (c >> 2) & 1] for c in range(8)], dtype=np.int64)


def _make_edges():
    edges = []
    for axis in range(3):
        others = [b for b in range(3) if b != axis]
        for r in range(4):
            start = ((r & 1) << others[0]) | ((r >> 1) << others[1])
            edges.append((start, start | (1 << axis)))
    return np.array(edges, dtype=np.int64)


#: Cube edges as corner pairs, shape (12, 2). Edge ``4 a + r`` runs along axis ``a``
#: from the corner without bit ``a`` to the corner with it.
EDGES = _make_edges()

#: Edge midpoints in the unit cube, shape (12, 3): where a vertex goes in drawings of the table.
EDGE_MIDPOINTS = CORNERS[EDGES].mean(axis=1)


def _make_faces():
    faces = []
    for axis in range(3):
        b, c = [d for d in range(3) if d != axis]
        for side in (0, 1):
            base = side << axis
            cycle = [base, base | (1 << b), base | (1 << b) | (1 << c), base | (1 << c)]
            faces.append(cycle)
    return np.array(faces, dtype=np.int64)


#: Cube faces, shape (6, 4): face ``2 a + s`` holds the corners whose bit ``a`` is ``s``,
#: listed around the face. Its outward normal is ``(2 s - 1)`` times unit vector ``a``.
FACES = _make_faces()

#: The index standing for a vertex inside the cell, at the mean of its polygon's
#: vertices, in triangles of :func:`decider_table` (cube edges are 0 to 11).
#: A tube's ring (:func:`tunnel_ring`) uses ``CENTRE + 1, CENTRE + 2, ...``.
CENTRE = 12

_EDGE_OF = {frozenset(map(int, pair)): e for e, pair in enumerate(EDGES)}
_FACE_NORMALS = np.array([(2 * (f % 2) - 1) * np.eye(3)[f // 2] for f in range(6)])
# The 4 cube edges of each face, in order around it: edge i joins FACES[f][i] and FACES[f][i + 1].
_FACE_EDGES = np.array([[_EDGE_OF[frozenset((int(cyc[i]), int(cyc[(i + 1) % 4])))] for i in range(4)]
                        for cyc in FACES])
# _COFACIAL[e1, e2]: the two cube edges lie on a common face of the cube.
_COFACIAL = np.zeros((12, 12), dtype=bool)
for _edges in _FACE_EDGES:
    _COFACIAL[np.ix_(_edges, _edges)] = True


#: Lorensen and Cline's 15 cases, by their number, as case indices (corners in
#: :data:`CORNERS` numbering); each is the representative :func:`case_classes` picks.
#: 0 none, 1 one corner, 2 an edge, 3 a face diagonal, 4 a body diagonal,
#: 5 three corners of a face, 6 an edge and the corner opposite it across the cube,
#: 7 three corners pairwise on face diagonals, 8 a face, 9 a corner and its three
#: neighbours, 10 two opposite edges, 11 and 14 a mirror pair of three-edge paths
#: (which one is called 11 depends on the handedness of the drawing; here {0, 1, 3, 4}),
#: 12 three corners of a face and one more, 13 four corners, no two adjacent.
LORENSEN_CLINE_CASES = (0, 0b1, 0b11, 0b110, 0b11000, 0b111, 0b11001, 0b10110, 0b1111,
                        0b10111, 0b111100, 0b11011, 0b11110, 0b1101001, 0b11101)

# --------------------------------------------------------------------------- symmetries


class Symmetries(NamedTuple):
    """Symmetries of the cube as permutations of its corners and edges.

    Attributes
    ----------
    corners : ndarray of int64, shape (g, 8)
        ``corners[s, c]`` is the corner that symmetry ``s`` moves corner ``c`` to.
    edges : ndarray of int64, shape (g, 12)
        The same for the cube edges.
    det : ndarray of int64, shape (g,)
        +1 for a rotation, -1 for a symmetry that includes a reflection.
    matrices : ndarray of int64, shape (g, 3, 3)
        The orthogonal maps of the centred cube ``[-1, 1]^3`` (signed
        permutation matrices).
    """

    corners: np.ndarray
    edges: np.ndarray
    det: np.ndarray
    matrices: np.ndarray


@lru_cache(maxsize=None)
def _symmetries(reflections):
    corner_maps, edge_maps, dets, matrices = [], [], [], []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1, -1), repeat=3):
            matrix = np.zeros((3, 3), dtype=np.int64)
            for row, (col, sign) in enumerate(zip(perm, signs)):
                matrix[row, col] = sign
            det = int(round(np.linalg.det(matrix)))
            if det < 0 and not reflections:
                continue
            centred = 2 * CORNERS - 1                       # corners of [-1, 1]^3
            moved = (centred @ matrix.T + 1) // 2           # back to {0, 1}^3
            cmap = moved[:, 0] + 2 * moved[:, 1] + 4 * moved[:, 2]
            emap = [_EDGE_OF[frozenset((int(cmap[a]), int(cmap[b])))] for a, b in EDGES]
            corner_maps.append(cmap)
            edge_maps.append(emap)
            dets.append(det)
            matrices.append(matrix)
    # Keep the identity first.
    return Symmetries(np.array(corner_maps, dtype=np.int64), np.array(edge_maps, dtype=np.int64),
                      np.array(dets, dtype=np.int64), np.array(matrices, dtype=np.int64))


def cube_symmetries(*, reflections=True):
    """The symmetry group of the cube, acting on corners and edges.

    A symmetry of the cube ``[-1, 1]^3`` is a signed permutation of the three
    axes: ``3! * 2**3 = 48`` of them, of which the 24 with determinant +1 are
    rotations. Listed with the identity first.

    Parameters
    ----------
    reflections : bool, optional
        Include the 24 symmetries with a reflection (default), or give only
        the rotations.

    Returns
    -------
    Symmetries
        Named tuple ``(corners, edges, det, matrices)``, each with one row per
        symmetry.

    Examples
    --------
    >>> len(cube_symmetries().corners), len(cube_symmetries(reflections=False).corners)
    (48, 24)
    """
    return _symmetries(bool(reflections))


def transform_cases(cases, corner_map):
    """Apply a corner permutation to case indices.

    Parameters
    ----------
    cases : int or array_like of int
        Case indices, 0 to 255.
    corner_map : array_like, shape (8,)
        Corner ``c`` goes to ``corner_map[c]`` (one row of
        :attr:`Symmetries.corners`).

    Returns
    -------
    int or ndarray of int64
        The case whose positive corners are the images of the given case's.

    Examples
    --------
    >>> rotations = cube_symmetries(reflections=False).corners
    >>> sorted({int(transform_cases(1, g)) for g in rotations})  # one positive corner
    [1, 2, 4, 8, 16, 32, 64, 128]
    """
    cases = np.asarray(cases, dtype=np.int64)
    corner_map = np.asarray(corner_map, dtype=np.int64)
    out = np.zeros_like(cases)
    for c in range(8):
        out |= ((cases >> c) & 1) << corner_map[c]
    return int(out) if out.ndim == 0 else out


class CaseClasses(NamedTuple):
    """The 256 cases grouped into classes of equivalent cases.

    Attributes
    ----------
    representatives : ndarray of int64, shape (k,)
        One case per class: the one with the fewest positive corners, then
        the smallest index. Classes are sorted by representative's number of
        positive corners, then index.
    labels : ndarray of int64, shape (256,)
        The class of every case (an index into ``representatives``).
    sizes : ndarray of int64, shape (k,)
        How many cases each class holds.
    """

    representatives: np.ndarray
    labels: np.ndarray
    sizes: np.ndarray


def _popcount(cases):
    cases = np.asarray(cases, dtype=np.int64)
    return sum((cases >> c) & 1 for c in range(8))


@lru_cache(maxsize=None)
def _classes(reflections, complement):
    corner_maps = cube_symmetries(reflections=reflections).corners
    all_cases = np.arange(256)
    images = np.stack([transform_cases(all_cases, g) for g in corner_maps])      # (g, 256)
    if complement:
        images = np.concatenate([images, 255 - images])
    # A case's class is identified by its best member (fewest positives, then smallest).
    key = _popcount(images) * 256 + images
    best = images[np.argmin(key, axis=0), all_cases]
    reps = np.unique(best)
    reps = reps[np.lexsort((reps, _popcount(reps)))]
    labels = _relabel(best, reps)
    sizes = np.bincount(labels, minlength=len(reps))
    return CaseClasses(reps.astype(np.int64), labels.astype(np.int64), sizes.astype(np.int64))


def _relabel(best, reps):
    position = np.full(256, -1, dtype=np.int64)
    position[reps] = np.arange(len(reps))
    return position[best]


def case_classes(*, reflections=False, complement=True):
    """Group the 256 cases into classes under the cube's symmetries.

    Two cases are equivalent when a symmetry of the cube moves the positive
    corners of one onto those of the other, or (with ``complement``) onto its
    negative corners. With rotations and complement, as Lorensen and Cline
    counted, there are 15 classes (the empty cube among them); with
    reflections as well, 14 (their cases 11 and 14 are mirror images);
    rotations alone give 23, all 48 symmetries 22.

    Parameters
    ----------
    reflections : bool, optional
        Use all 48 symmetries instead of the 24 rotations.
    complement : bool, optional
        Treat a case and its complement (signs exchanged) as equivalent.

    Returns
    -------
    CaseClasses
        Named tuple ``(representatives, labels, sizes)``.

    Examples
    --------
    >>> len(case_classes().representatives)
    15
    """
    return _classes(bool(reflections), bool(complement))


def burnside_count(*, reflections=False, complement=True):
    """Count the classes of cases with Burnside's lemma, without listing them.

    The number of orbits of a finite group ``G`` acting on a set ``X`` is the
    average number of points a group element fixes,
    ``|X / G| = (1 / |G|) sum_g |Fix(g)|``. A corner permutation with ``k``
    cycles fixes the ``2**k`` cases that are constant on each cycle; composed
    with the complement it fixes the ``2**k`` cases that alternate along each
    cycle, which exist only if every cycle has even length.

    Parameters
    ----------
    reflections, complement : bool, optional
        As :func:`case_classes`.

    Returns
    -------
    int

    Examples
    --------
    >>> burnside_count(), burnside_count(complement=False)
    (15, 23)
    """
    corner_maps = cube_symmetries(reflections=reflections).corners
    total = 0
    for g in corner_maps:
        lengths = _cycle_lengths(g)
        total += 2 ** len(lengths)
        if complement and all(n % 2 == 0 for n in lengths):
            total += 2 ** len(lengths)
    order = len(corner_maps) * (2 if complement else 1)
    assert total % order == 0
    return total // order


def _cycle_lengths(permutation):
    seen, lengths = set(), []
    for start in range(len(permutation)):
        if start in seen:
            continue
        n, c = 0, start
        while c not in seen:
            seen.add(c)
            c = int(permutation[c])
            n += 1
        lengths.append(n)
    return lengths


# --------------------------------------------------------------------------- one case


def _check_case(case):
    if isinstance(case, (bool, np.bool_)) or not isinstance(case, (int, np.integer)):
        raise TypeError(f"case must be an integer from 0 to 255, got {case!r}")
    if not 0 <= int(case) <= 255:
        raise ValueError(f"case must be from 0 to 255, got {case}")
    return int(case)


def ambiguous_faces(case):
    """The faces of the cube whose positive corners are diagonally opposite.

    Parameters
    ----------
    case : int
        0 to 255.

    Returns
    -------
    list of int
        Face indices (rows of :data:`FACES`).

    Examples
    --------
    >>> ambiguous_faces(0b1001)  # corners 0 and 3, opposite on face z = 0
    [4]
    """
    case = _check_case(case)
    out = []
    for f, cycle in enumerate(FACES):
        signs = [(case >> int(c)) & 1 for c in cycle]
        if signs in ([1, 0, 1, 0], [0, 1, 0, 1]):
            out.append(f)
    return out


def _face_choices(cases=range(256)):
    """Every case with every choice on its ambiguous faces.

    Yields
    ------
    case : int
    joined : frozenset of int
        The ambiguous faces on which the positive corners are joined.
    mask : int
        Bit ``f`` set for each face ``f`` in ``joined``.
    """
    for case in cases:
        faces = ambiguous_faces(case)
        for choice in itertools.product((False, True), repeat=len(faces)):
            joined = frozenset(f for f, join in zip(faces, choice) if join)
            yield case, joined, sum(1 << f for f in joined)


def _face_segments(case, face, separate_positive):
    """Directed level-curve segments on one face: pairs of cube edges.

    Each segment ``(e1, e2)`` runs so that, seen from outside the cube, the
    positive corners are on its left (then the surface's normal, by the
    right-hand rule, points toward the positive side).
    """
    cycle = FACES[face]                  # the face's 4 corners, in order
    edges = _FACE_EDGES[face]            # edge i joins cycle[i], cycle[i + 1]
    signs = [(case >> int(c)) & 1 for c in cycle]
    crossed = [i for i in range(4) if signs[i] != signs[(i + 1) % 4]]
    pairs = []       # (face edge i, face edge j, a point on the positive side)
    if len(crossed) == 2:
        positive = [CORNERS[cycle[i]] for i in range(4) if signs[i]]
        pairs.append((crossed[0], crossed[1], np.mean(positive, axis=0)))
    elif len(crossed) == 4:
        # Ambiguous: join the two crossings next to each corner we cut off.
        cut = 1 if separate_positive else 0
        for i in range(4):
            if signs[i] == cut:
                a, b = (i - 1) % 4, i
                corner = CORNERS[cycle[i]].astype(float)
                mid = EDGE_MIDPOINTS[edges[[a, b]]].mean(axis=0)
                # the positive side: toward the corner, or away from it
                ref = corner if separate_positive else 2 * mid - corner
                pairs.append((a, b, ref))
    segments = []
    for a, b, ref in pairs:
        e1, e2 = int(edges[a]), int(edges[b])
        p, q = EDGE_MIDPOINTS[e1], EDGE_MIDPOINTS[e2]
        left = np.cross(_FACE_NORMALS[face], q - p)  # seen from outside
        if np.dot(left, ref - 0.5 * (p + q)) < 0:
            e1, e2 = e2, e1
        segments.append((e1, e2))
    return segments


def case_polygons(case, *, separate="positive", joined=()):
    """The closed polygons in which a case's surface meets the cube's boundary.

    On every face the level curve is one segment (two crossed edges) or two
    (four crossed edges, an ambiguous face). Every crossed cube edge lies on
    two faces, so the segments link up into closed polygons; each polygon
    will be filled with triangles.

    Parameters
    ----------
    case : int
        0 to 255.
    separate : {"positive", "negative"}, optional
        On an ambiguous face, cut off the two positive corners (default) or
        the two negative ones.
    joined : iterable of int, optional
        Faces on which the positive corners are joined (the negative ones
        cut off) whatever ``separate`` says: the asymptotic decider's choice
        per face.

    Returns
    -------
    list of list of int
        Each polygon as cube edges in order, starting from its smallest edge,
        oriented counter-clockwise seen from the positive side.

    Examples
    --------
    >>> case_polygons(1)  # corner 0 alone: a triangle around it
    [[0, 8, 4]]
    """
    case = _check_case(case)
    if separate not in ("positive", "negative"):
        raise ValueError("separate must be 'positive' or 'negative', "
                         f"got {separate!r}")
    joined = {int(f) for f in joined}
    following = {}
    for face in range(6):
        cut_positive = separate == "positive" and face not in joined
        for e1, e2 in _face_segments(case, face, cut_positive):
            assert e1 not in following, "two segments leave one edge"
            following[e1] = e2
    polygons, seen = [], set()
    for start in sorted(following):
        if start in seen:
            continue
        polygon, e = [], start
        while e not in seen:
            seen.add(e)
            polygon.append(e)
            e = following[e]
        assert e == start, "the segments do not close up"
        polygons.append(polygon)
    return polygons


def _triangulate_polygon(polygon):
    """Triangles filling a polygon of cube edges, no diagonal on a cube face.

    A diagonal joining two edges of one face could be used by the cell on
    the other side of that face too, and the edge would then have four
    triangles. Fans are tried first (from each vertex in turn), then every
    triangulation.
    """
    n = len(polygon)
    for s in range(n):
        p = polygon[s:] + polygon[:s]
        if not any(_COFACIAL[p[0], p[j]] for j in range(2, n - 1)):
            return [(p[0], p[j], p[j + 1]) for j in range(1, n - 1)]

    def fill(i, j):
        # Triangulate the chain polygon[i..j]; its closing side (i, j) is
        # already an edge. Try each apex k, recursing on both sides.
        if j - i < 2:
            return []
        for k in range(i + 1, j):
            if (k - i > 1 and _COFACIAL[polygon[i], polygon[k]]) or \
               (j - k > 1 and _COFACIAL[polygon[k], polygon[j]]):
                continue
            left, right = fill(i, k), fill(k, j)
            if left is not None and right is not None:
                return left + [(polygon[i], polygon[k], polygon[j])] + right
        return None

    triangles = fill(0, n - 1)
    if triangles is None:
        raise RuntimeError(f"no triangulation of {polygon} avoids the faces")
    return triangles


def _fill(polygon):
    """Triangles filling one polygon: no diagonal on a face, else a fan from the centre."""
    try:
        return _triangulate_polygon(polygon)
    except RuntimeError:
        # No triangulation avoids the faces (large polygons that joins on
        # several faces make): fan from a vertex inside the cell.
        n = len(polygon)
        return [(polygon[i], polygon[(i + 1) % n], CENTRE) for i in range(n)]


def triangulate_case(case, *, separate="positive", joined=(), tunnel=None):
    """The triangles of one case, built directly from its boundary polygons.

    Parameters
    ----------
    case : int
        0 to 255.
    separate : {"positive", "negative"}, optional
        As :func:`case_polygons`.
    joined : iterable of int, optional
        As :func:`case_polygons`.
    tunnel : (int, int), optional
        Two corners of one sign that the cube's surface keeps apart (in
        different patches) but the cell's inside joins: the two polygons
        that bound their patches towards a patch of the other sign become
        the ends of a tube instead of two disks. The tube passes through a
        ring of vertices inside the cell, ``CENTRE + 1, CENTRE + 2, ...``
        (:func:`tunnel_ring` says where), so that none of its edges can be
        an edge of the next cell's triangles.

    Returns
    -------
    ndarray of int64, shape (k, 3)
        Each row three cube edges (vertex positions on them), oriented with
        normals toward the positive corners. No triangle has a side joining
        two edges of one cube face except a side of a polygon. A polygon
        that cannot be triangulated so (only with ``joined`` faces) is
        fanned from :data:`CENTRE`, a vertex inside the cell.

    Raises
    ------
    ValueError
        For a ``tunnel`` that no tube can make (corners of different signs,
        already joined on the surface, or with no patch of the other sign
        touching both).

    Examples
    --------
    >>> triangulate_case(0b11).tolist()  # corners 0 and 1: a quadrilateral, two triangles
    [[4, 5, 9], [4, 9, 8]]
    >>> len(triangulate_case(0b10000001, tunnel=(0, 7)))  # case 4: a tube from corner 0 to 7
    12
    """
    if tunnel is not None:
        return _tunnel(*_tunnel_arguments(case, tunnel, joined, separate))[0].copy()
    triangles = []
    for polygon in case_polygons(case, separate=separate, joined=joined):
        triangles += _fill(polygon)
    return np.array(triangles, dtype=np.int64).reshape(-1, 3)


# --------------------------------------------------------------------------- the table


def _carry(triangles, symmetry_edges, det, complement=False):
    """Move a triangulation by a symmetry (and the complement)."""
    moved = symmetry_edges[triangles]
    if (det < 0) != complement:   # a reflection or the complement (not both)
        moved = moved[:, ::-1]    # reverses the orientation
    return moved


@lru_cache(maxsize=None)
def _table(method):
    if method == "resolved":
        # One rule on every face: all 48 symmetries keep it, the complement
        # does not.
        sym = cube_symmetries(reflections=True)
        classes = case_classes(reflections=True, complement=False)
        flips = (False,)
    elif method == "naive":
        # Lorensen and Cline: rotations, and the complement for the cases
        # with more positive than negative corners.
        sym = cube_symmetries(reflections=False)
        classes = case_classes(reflections=False, complement=True)
        flips = (False, True)
    else:
        raise ValueError(f"unknown method {method!r}")
    reps = [int(r) for r in classes.representatives]
    canonical = {r: triangulate_case(r, separate="positive") for r in reps}
    table = [None] * 256
    for flip in flips:                  # first every case a symmetry reaches
        for r in reps:
            for s, g in enumerate(sym.corners):   # the identity first
                image = int(transform_cases(r, g))
                case = 255 - image if flip else image
                if table[case] is None:
                    table[case] = _carry(canonical[r], sym.edges[s],
                                         sym.det[s], flip)
    assert all(t is not None for t in table)
    return tuple(table)


METHODS = ("trilinear", "decider", "resolved", "naive")


def _check_method(method):
    if not isinstance(method, str) or method not in METHODS:
        raise ValueError("method must be 'trilinear', 'decider', 'resolved' or 'naive', "
                         f"got {method!r}")
    return method


def case_table(*, method="resolved"):
    """The 256-entry triangle table, derived from the cube's symmetries.

    One triangulation is built per class of cases (:func:`triangulate_case`
    on the class's representative), and each case of the class receives the
    representative's triangles moved by the first symmetry that carries the
    representative onto it.

    Parameters
    ----------
    method : {"resolved", "naive"}, optional
        ``"resolved"`` (default): classes under all 48 symmetries (22 of
        them), each triangulated by separating the positive corners on every
        ambiguous face, so the table keeps that rule in every case.
        ``"naive"``: Lorensen and Cline's table, 15 classes under the
        rotations and the complement; a case with more positive than negative
        corners gets the complement's triangles, which separate its
        *negative* corners on ambiguous faces. It can leave holes.

    Returns
    -------
    tuple of 256 ndarray of int64, each of shape (k, 3)
        ``case_table()[case]`` lists the triangles of ``case`` as cube edges,
        oriented with normals toward increasing values.

    Raises
    ------
    ValueError
        For an unknown method, or ``"decider"`` and ``"trilinear"``, whose
        tables depend on the values (see :func:`decider_table`).

    Examples
    --------
    >>> table = case_table()
    >>> len(table), len(table[0]), len(table[1]), len(table[0b11])
    (256, 0, 1, 2)
    """
    if _check_method(method) in ("decider", "trilinear"):
        raise ValueError(f"the {method!r} table depends on the values as well as the "
                         "case: see decider_table() and tunnel_cells()")
    return tuple(t.copy() for t in _table(method))


def _ambiguity_masks():
    """Bit f of entry ``case``: face f of the case is ambiguous."""
    return np.array([sum(1 << f for f in ambiguous_faces(case))
                     for case in range(256)], dtype=np.int64)


def decider_table():
    """Triangles for every case and every choice on its ambiguous faces.

    Entry ``64 * case + mask`` holds the triangles of ``case`` when the
    positive corners are joined on the faces whose bit is set in ``mask``
    and cut off on its other ambiguous faces (bits of faces that are not
    ambiguous must be 0; those entries are empty). ``mask = 0`` is the
    resolved table's choice. The asymptotic decider picks the mask of each
    cell from its values. Where joins on several faces make a polygon that
    no triangulation without diagonals on the faces fills (116 of the 656
    entries), it is fanned from a vertex inside the cell, :data:`CENTRE`.

    Returns
    -------
    tuple of 16384 ndarray of int64, each of shape (k, 3)

    Examples
    --------
    >>> table = decider_table()
    >>> len(table[64 * 0b1001]), len(table[64 * 0b1001 + (1 << 4)])  # face 4
    (2, 4)
    """
    return tuple(t.copy() for t in _decider_table())


@lru_cache(maxsize=None)
def _decider_table():
    masks = _ambiguity_masks()
    empty = np.zeros((0, 3), dtype=np.int64)
    table = [empty] * (256 * 64)
    resolved = _table("resolved")
    for case, joined, mask in _face_choices():
        assert mask & ~masks[case] == 0
        table[64 * case + mask] = (resolved[case] if not joined else
                                   triangulate_case(case, joined=joined))
    return tuple(table)


@lru_cache(maxsize=None)
def _padded_table(method):
    rings = {}
    if method in ("decider", "trilinear"):
        table = list(_decider_table())
        if method == "trilinear":           # the tubes, after the 256 * 64 entries
            for triangles, ring in _tunnel_table()[1]:
                rings[len(table)] = ring
                table.append(triangles)
    else:
        table = _table(method)
    counts = np.array([len(t) for t in table], dtype=np.int64)
    padded = np.full((len(table), int(counts.max()), 3), -1, dtype=np.int64)
    # The vertices inside the cell: slot 0 the centre, at the mean of the
    # other corners of the triangles that use it; slots 1, 2, ... a tube's
    # ring (CENTRE + 1, ...), each at the midpoint of two edge vertices.
    slots = 1 + max((len(ring) for ring in rings.values()), default=0)
    inside = np.full((len(table), slots, 12), -1, dtype=np.int64)
    for key, triangles in enumerate(table):
        padded[key, :len(triangles)] = triangles
        around = triangles[(triangles == CENTRE).any(axis=1)]
        ring = np.unique(around[around != CENTRE])
        inside[key, 0, :len(ring)] = ring
        if key in rings:
            inside[key, 1:1 + len(rings[key]), :2] = rings[key]
    return padded, counts, inside


_AMBIGUITY = _ambiguity_masks()

# --------------------------------------------------------------------------- the grid


def _check_volume(volume):
    volume = _as_numeric_array(volume, "volume")
    if volume.ndim != 3:
        raise ValueError(f"volume must be a 3D array, got shape {volume.shape}")
    if min(volume.shape) < 2:
        raise ValueError(f"volume must be at least 2 x 2 x 2 samples, got shape {volume.shape}")
    if not np.issubdtype(volume.dtype, np.floating) or volume.dtype == np.float16:
        volume = volume.astype(np.float64 if volume.dtype != np.float16 else np.float32)
    if not np.isfinite(volume).all():
        bad = np.argwhere(~np.isfinite(volume))
        raise ValueError(
            f"volume contains NaN or infinite values ({len(bad)} samples, first at index "
            f"{tuple(int(i) for i in bad[0])})"
        )
    return volume


def _check_level(level, dtype):
    if isinstance(level, (bool, np.bool_)) or not np.isscalar(level) or not np.isreal(level):
        raise TypeError(f"level must be a real number, got {level!r}")
    level = float(level)
    if not np.isfinite(level):
        raise ValueError(f"level must be finite, got {level}")
    return dtype.type(level)


def _check_triple(values, name, *, positive):
    array = _as_numeric_array(values, name)
    if array.ndim == 0:
        array = np.repeat(array, 3)
    if array.shape != (3,):
        raise ValueError(f"{name} must be a number or 3 numbers, got shape {array.shape}")
    array = array.astype(np.float64)
    if not np.isfinite(array).all():
        raise ValueError(f"{name} must be finite, got {array.tolist()}")
    if positive and (array <= 0).any():
        raise ValueError(f"{name} must be positive, got {array.tolist()}")
    return array


def _unit_scale(values):
    """Rows of values times the power of two that brings each row's largest |value| into [0.5, 1).

    The deciders' products of values neither overflow nor underflow then,
    and their signs do not change: scaling by a power of two is exact.
    """
    exponent = np.frexp(np.abs(values).max(axis=1))[1]
    return np.ldexp(values, -exponent[:, None])


def _decider_masks(flat, level, base, case_of, strides):
    """The asymptotic decider's choice on the ambiguous faces of some cells.

    On an ambiguous face with values (minus the level) ``v0 .. v3`` around
    it, the positive corners ``v0, v2`` are joined when the bilinear
    interpolant's saddle value is positive, that is when
    ``v0 v2 > v1 v3`` (``v1 v3 > v0 v2`` if ``v1, v3`` are the positive
    pair). The test uses the face's four values only, in the same order from
    both cells that share the face, so the two always agree.
    """
    masks = np.zeros(len(base), dtype=np.int64)
    ambiguous = _AMBIGUITY[case_of]
    todo = np.flatnonzero(ambiguous)
    if len(todo) == 0:
        return masks
    corner_offsets = CORNERS @ strides                        # (8,)
    values = flat[base[todo][:, None] + corner_offsets].astype(np.float64)
    values -= float(level)
    for face in range(6):
        v = _unit_scale(values[:, FACES[face]])
        diagonal = v[:, 0] * v[:, 2] - v[:, 1] * v[:, 3]
        joined = np.where(v[:, 0] > 0, diagonal > 0, diagonal < 0)
        joined &= (ambiguous[todo] >> face) & 1 == 1
        masks[todo] |= joined.astype(np.int64) << face
    return masks


def _case_index(positive):
    """Case index of every cell from the corner signs, one axis at a time."""
    s = positive.view(np.uint8)
    a = s[:-1] | (s[1:] << 1)            # bits 0-1: offset along axis 0
    b = a[:, :-1] | (a[:, 1:] << 2)      # bits 0-3: offsets along axes 0, 1
    return b[:, :, :-1] | (b[:, :, 1:] << 4)   # bits 0-7


def _active_cells(positive):
    """The cells the level set crosses (case neither 0 nor 255).

    Parameters
    ----------
    positive : ndarray of bool, shape (nx, ny, nz)
        ``volume > level``.

    Returns
    -------
    case_of : ndarray of uint8, shape (m,)
    base : ndarray of int64, shape (m,)
        The flat grid index of each cell's corner 0.
    strides : ndarray of int64, shape (3,)
        Of the flat grid, along each axis.
    """
    nx, ny, nz = positive.shape
    cases = _case_index(positive).ravel()
    active = np.flatnonzero(cases - np.uint8(1) < 254)   # (uint8: 0 - 1 wraps to 255)
    i, rest = np.divmod(active, (ny - 1) * (nz - 1))
    j, k = np.divmod(rest, nz - 1)
    return cases[active], (i * ny + j) * nz + k, np.array([ny * nz, nz, 1], dtype=np.int64)


def _crossed_edges(positive):
    """The grid edges whose ends have different signs, as sorted edge numbers.

    Edge ``axis * n_grid + g`` runs along ``axis`` from grid point ``g``
    (flat index). Listed axis by axis, each in grid order: sorted, unique.
    """
    n_grid = positive.size
    numbers = []
    for axis in range(3):
        crossed = np.zeros(positive.shape, dtype=bool)
        start = [slice(None)] * 3
        end = [slice(None)] * 3
        start[axis], end[axis] = slice(0, -1), slice(1, None)
        np.not_equal(positive[tuple(start)], positive[tuple(end)], out=crossed[tuple(start)])
        numbers.append(axis * n_grid + np.flatnonzero(crossed))
    return np.concatenate(numbers)


def _decided_keys(flat, level, case_of, base, strides):
    """``64 * case + mask`` of each cell: its case and the decider's face choices."""
    return 64 * case_of.astype(np.int64) + _decider_masks(flat, level, base, case_of, strides)


def _corner_indices(base, shape):
    """Grid indices ``(i, j, k)`` from flat indices, shape (m, 3)."""
    return np.stack(np.unravel_index(base, shape), axis=1).astype(np.int64)


def cube_indices(volume, level=0.0):
    """The case index (0 to 255) of every cell of a volume.

    Parameters
    ----------
    volume : array_like, shape (nx, ny, nz)
        Samples on a regular grid, at least 2 along every axis.
    level : float, optional

    Returns
    -------
    ndarray of uint8, shape (nx - 1, ny - 1, nz - 1)
        Bit ``c`` of entry ``(i, j, k)`` is set when
        ``volume[i + (c & 1), j + (c >> 1 & 1), k + (c >> 2 & 1)] > level``.

    Raises
    ------
    TypeError, ValueError
        As :func:`marching_cubes`.

    Examples
    --------
    >>> cube = np.zeros((2, 2, 2)); cube[1, 0, 0] = 1.0   # corner 1 positive
    >>> cube_indices(cube, 0.5).ravel().tolist()
    [2]
    """
    volume = _check_volume(volume)
    level = _check_level(level, volume.dtype)
    return _case_index(volume > level)


@lru_cache(maxsize=None)
def _interior_table():
    """Entry ``64 * case + mask`` (masks as in :func:`decider_table`): two
    corners of one sign, opposite through the body, apart on the surface;
    or Lorensen and Cline's case 13."""
    flags = np.zeros(256 * 64, dtype=bool)
    case_13 = LORENSEN_CLINE_CASES[13]
    for case, joined, mask in _face_choices(range(1, 255)):
        sign = [(case >> c) & 1 for c in range(8)]
        patch = _surface_patches(case, joined)
        flags[64 * case + mask] = case in (case_13, 255 - case_13) or any(
            sign[c] == sign[7 - c] and patch[c] != patch[7 - c] for c in range(4))
    return flags


def interior_ambiguous_cells(volume, level=0.0):
    """The cells where the trilinear interpolant may tunnel through the cell.

    With the faces decided by the asymptotic decider, a cell is listed when
    two of its corners of the same sign are opposite through the body
    (corners ``c`` and ``7 - c``) and no path of same-sign corners along
    the cube's edges and joined face diagonals connects them (Lorensen and
    Cline's cases 4, 6, 7, 10 and 12 with some face choices). The trilinear
    interpolant may then join them by a tunnel through the cell, or not,
    depending on the values inside (Chernyaev's interior ambiguity). Cells
    of case 13 (four corners, no two adjacent), whose interior Chernyaev
    tests in one of its face configurations, are all listed: a superset.
    :func:`tunnel_cells` lists those of them where the interpolant does make
    the tunnel; there ``method="trilinear"`` draws a tube and
    ``method="decider"``, which decides only faces, does not.

    Parameters
    ----------
    volume : array_like, shape (nx, ny, nz)
    level : float, optional

    Returns
    -------
    ndarray of int64, shape (m, 3)
        The grid index ``(i, j, k)`` of corner 0 of each such cell.

    Raises
    ------
    TypeError, ValueError
        As :func:`marching_cubes`.

    Examples
    --------
    >>> cube = -np.ones((2, 2, 2)); cube[0, 0, 0] = cube[1, 1, 1] = 1.0  # case 4
    >>> interior_ambiguous_cells(cube).tolist()
    [[0, 0, 0]]
    """
    volume = _check_volume(volume)
    level = _check_level(level, volume.dtype)
    case_of, base, strides = _active_cells(volume > level)
    hit = _interior_table()[_decided_keys(volume.reshape(-1), level, case_of, base, strides)]
    return _corner_indices(base[hit], volume.shape)


# --------------------------------------------------------------------------- inside the cell: tunnels


def _surface_patches(case, joined=()):
    """The patch of the cube's surface each corner lies in, given the face choices.

    The level curves cut the cube's surface into patches, each of one sign:
    corners of one sign are in one patch when a path of cube edges and face
    diagonals with ends of that sign joins them. An ambiguous face joins its
    positive diagonal when it is in ``joined``, its negative diagonal
    otherwise.

    Returns
    -------
    ndarray of int64, shape (8,)
        For each corner, the smallest corner of its patch.
    """
    sign = [(case >> c) & 1 for c in range(8)]
    parent = list(range(8))

    def root(c):
        while parent[c] != c:
            c = parent[c]
        return c

    def join(a, b):
        a, b = root(int(a)), root(int(b))
        parent[max(a, b)] = min(a, b)

    for a, b in EDGES:
        if sign[a] == sign[b]:
            join(a, b)
    for face in ambiguous_faces(case):
        positive = face in joined
        join(*[c for c in FACES[face] if sign[c] == positive])
    return np.array([root(c) for c in range(8)], dtype=np.int64)


def _loop_sides(case, joined):
    """Each boundary polygon with the patches on its two sides.

    Returns
    -------
    list of (polygon, positive patch, negative patch)
        Patches as :func:`_surface_patches` labels them. Every crossed edge
        of a polygon has its positive corner in the one patch and its
        negative corner in the other.
    """
    patch = _surface_patches(case, joined)
    sides = []
    for polygon in case_polygons(case, joined=joined):
        a, b = EDGES[polygon[0]]
        plus, minus = (a, b) if (case >> int(a)) & 1 else (b, a)
        sides.append((polygon, int(patch[plus]), int(patch[minus])))
    return sides


def _tube_loops(case, joined, tunnel):
    """The two polygons a tube joining ``tunnel``'s patches runs between, and the others.

    Two patches of one sign can only be joined through the cell by a tube
    (an annulus) whose ends are their boundary polygons towards a patch of
    the other sign that touches both.
    """
    a, b = (int(c) for c in tunnel)
    if not (0 <= a <= 7 and 0 <= b <= 7):
        raise ValueError(f"tunnel must be two corners (0 to 7), got {tunnel!r}")
    if (case >> a) & 1 != (case >> b) & 1:
        raise ValueError(f"a tunnel joins corners of one sign; corners {a} and {b} differ")
    patch = _surface_patches(case, joined)
    if patch[a] == patch[b]:
        raise ValueError(f"corners {a} and {b} are already joined on the cube's surface")
    positive = (case >> a) & 1
    sides = _loop_sides(case, joined)
    ends = {}                  # patch of the other sign -> {our patch: polygon}
    for k, (_, plus, minus) in enumerate(sides):
        mine, other = (plus, minus) if positive else (minus, plus)
        if mine in (patch[a], patch[b]):
            ends.setdefault(other, {})[mine] = k
    shared = [pair for pair in ends.values() if len(pair) == 2]
    if len(shared) != 1:
        raise ValueError(f"no tube joins the patches of corners {a} and {b} in case {case}")
    k1, k2 = shared[0][patch[a]], shared[0][patch[b]]
    rest = [polygon for k, (polygon, _, _) in enumerate(sides) if k not in (k1, k2)]
    return sides[k1][0], sides[k2][0], rest


def _strip_path(first, second):
    """A strip of triangles between two polygons, as its rungs.

    Walks ``first`` forwards and ``second`` backwards (so that both keep
    their direction as boundaries of the strip), each at its own even pace,
    one step at a time along whichever polygon is behind; of the ``n``
    starting offsets on ``second``, the one with the shortest total rung
    length (edge midpoints standing for the vertices) is kept.

    Returns
    -------
    rungs : list of (int, int)
        ``(i, j)``: position ``i`` of ``first`` joined to position ``j`` of
        ``back`` (indices taken modulo the lengths), from the first rung
        round to it again, each one step along one polygon. No rung repeats
        (for polygons of 3 or more vertices, an even pace never goes
        round one polygon while the other stands still).
    back : list of int
        ``second`` reversed.
    """
    back = second[::-1]
    m, n = len(first), len(back)
    pace, i, j = [(0, 0)], 0, 0
    while (i, j) != (m, n):
        if j == n or (i < m and (i + 1) * n <= (j + 1) * m):
            i += 1
        else:
            j += 1
        pace.append((i, j))
    best = None
    for shift in range(n):
        rungs = [(i, j + shift) for i, j in pace]
        length = sum(float(np.linalg.norm(EDGE_MIDPOINTS[first[i % m]] - EDGE_MIDPOINTS[back[j % n]]))
                     for i, j in rungs[:-1])
        if best is None or length < best[0] - 1e-12:
            best = (length, rungs)
    rungs = best[1]
    assert len({(i % m, j % n) for i, j in rungs[:-1]}) == m + n, "a rung repeats"
    return rungs, back


@lru_cache(maxsize=None)
def _tunnel(case, joined, tunnel):
    """Triangles and ring of a case whose ``tunnel`` patches a tube joins (cached)."""
    first, second, rest = _tube_loops(case, joined, tunnel)
    if len(first) > len(second):
        first, second = second, first     # the ring as small as the smaller end
    rungs, back = _strip_path(first, second)
    m, n = len(first), len(back)
    ring = [CENTRE + 1 + i for i in range(m)]
    # ring vertex i halfway between first[i] and its partner on the other end
    partner = {}
    for i, j in rungs:
        partner.setdefault(i % m, back[j % n])
    ring_edges = np.array([(first[i], partner[i]) for i in range(m)], dtype=np.int64)
    triangles = []
    for i in range(m):                    # the band from the first end to the ring
        p, q, r, s = first[i], first[(i + 1) % m], ring[i], ring[(i + 1) % m]
        triangles += [(p, q, r), (q, s, r)]
    for (i, j), (k, l) in zip(rungs, rungs[1:]):   # the strip from the ring to the other end
        if k > i:
            triangles.append((ring[i % m], ring[k % m], back[j % n]))
        else:
            triangles.append((ring[i % m], back[l % n], back[j % n]))
    for polygon in rest:
        triangles += _fill(polygon)
    return np.array(triangles, dtype=np.int64), ring_edges


def tunnel_ring(case, tunnel, *, joined=()):
    """The vertices inside the cell through which a tunnel's tube passes.

    Parameters
    ----------
    case : int
    tunnel : (int, int)
        Two corners of one sign, in different patches of the cube's surface.
    joined : iterable of int, optional
        Faces on which the positive corners are joined (see
        :func:`case_polygons`).

    Returns
    -------
    ndarray of int64, shape (k, 2)
        Vertex ``CENTRE + 1 + i`` of :func:`triangulate_case`'s tube is the
        midpoint of the vertices on cube edges ``ring[i]``: one on each end
        of the tube.

    Raises
    ------
    ValueError
        If no tube can join the two corners' patches.
    """
    return _tunnel(*_tunnel_arguments(case, tunnel, joined))[1].copy()


def _tunnel_arguments(case, tunnel, joined, separate="positive"):
    """``(case, joined, tunnel)`` as :func:`_tunnel` caches them: checked, the
    joined faces those ambiguous faces on which the positive corners are joined."""
    case = _check_case(case)
    if separate not in ("positive", "negative"):
        raise ValueError(f"separate must be 'positive' or 'negative', got {separate!r}")
    faces = set(ambiguous_faces(case))
    joined = faces if separate == "negative" else {int(f) for f in joined} & faces
    return case, frozenset(joined), tuple(int(c) for c in tunnel)


@lru_cache(maxsize=None)
def _tunnel_table():
    """Every tube a cell can hold, after the decider's face choices.

    Returns
    -------
    codes : ndarray of int64, sorted
        ``(64 * case + mask) * 64 + 8 * a + b`` for the patches of corners
        ``a < b`` (each the smallest corner of its patch) that a tube can
        join.
    entries : list of (triangles, ring)
        In the order of ``codes``: :func:`triangulate_case` and
        :func:`tunnel_ring` of that tunnel.
    """
    found = []
    for case, joined, mask in _face_choices(range(1, 255)):
        roots = sorted(set(_surface_patches(case, joined).tolist()))
        for a, b in itertools.combinations(roots, 2):
            if (case >> a) & 1 != (case >> b) & 1:
                continue
            try:
                entry = _tunnel(case, joined, (a, b))
            except ValueError:          # no patch of the other sign touches both
                continue
            found.append(((64 * case + mask) * 64 + 8 * a + b, entry))
    found.sort(key=lambda item: item[0])
    return np.array([code for code, _ in found], dtype=np.int64), [entry for _, entry in found]


@lru_cache(maxsize=None)
def _patch_table():
    """Row ``64 * case + mask``: :func:`_surface_patches` of that case and choice."""
    table = np.tile(np.arange(8, dtype=np.int64), (256 * 64, 1))
    for case, joined, mask in _face_choices():
        table[64 * case + mask] = _surface_patches(case, joined)
    return table


def _interior_joins(values):
    """Pairs of corners that the trilinear interpolant joins through the inside of a cell.

    Cut the cell by the planes ``z = t`` (along array axis 2). On each
    plane the interpolant is bilinear, with the values of the four vertical
    edges' interpolants at ``t`` as corners. The set where a sign holds is
    connected in 3D exactly when it is on the slices and from one slice to
    the next, and a slice joins two diagonally opposite vertical edges of
    that sign, with the other two of the other sign, when its saddle has
    their sign: when ``det(t) = f_i f_j - f_e f_g > 0`` (the decider,
    :func:`_decider_masks`, on the slice). At ``t = 0`` and ``t = 1`` that is
    the decider of the bottom and top faces, and neighbouring vertical
    edges are joined by the side faces; what only the inside can add is a
    slice strictly between where both edges have the sign, where ``det``,
    a quadratic in ``t``, peaks above 0.

    Parameters
    ----------
    values : ndarray of float64, shape (n, 8)
        Each cell's corner values minus the level.

    Returns
    -------
    ndarray of int64, shape (n, 2)
        Two corners of one sign (one on each of the two vertical edges)
        joined inside the cell; ``-1`` where the inside joins nothing.
    """
    out = np.full((len(values), 2), -1, dtype=np.int64)
    values = _unit_scale(values)          # the tests are homogeneous in the values
    for sign in (1.0, -1.0):
        w = sign * values
        if sign < 0:       # a value at the level counts as negative
            w[w == 0] = np.finfo(np.float64).tiny
        a, b = w[:, :4], w[:, 4:]                 # bottom and top of vertical edge c
        s = b - a
        with np.errstate(divide="ignore", invalid="ignore"):
            root = -a / s
        lo = np.where(a > 0, 0.0, np.where(b > 0, root, np.inf))     # where edge c has the sign
        hi = np.where(b > 0, 1.0, np.where(a > 0, root, -np.inf))
        for (i, j), (e, g) in (((0, 3), (1, 2)), ((1, 2), (0, 3))):
            A = s[:, i] * s[:, j] - s[:, e] * s[:, g]
            B = a[:, i] * s[:, j] + a[:, j] * s[:, i] - a[:, e] * s[:, g] - a[:, g] * s[:, e]
            C = a[:, i] * a[:, j] - a[:, e] * a[:, g]
            with np.errstate(divide="ignore", invalid="ignore"):
                t = -B / (2 * A)                  # where det(t) = C + B t + A t^2 peaks
                hit = ((A < 0) & (t > np.maximum(lo[:, i], lo[:, j]))
                       & (t < np.minimum(hi[:, i], hi[:, j])) & (C + t * (B + A * t) > 0))
            hit &= out[:, 0] < 0
            out[hit, 0] = np.where(a[hit, i] > 0, i, i + 4)
            out[hit, 1] = np.where(a[hit, j] > 0, j, j + 4)
    return out


def _tunnel_keys(flat, level, base, key, strides):
    """Table keys with the tunnels of the cells whose inside joins two patches.

    ``key`` holds ``64 * case + mask`` of every active cell; a cell where
    :func:`_interior_joins` finds two corners in different patches gets
    ``256 * 64 + t`` instead, ``t`` its tube in :func:`_tunnel_table`.
    Returns the new keys and the indices of those cells.
    """
    codes, _ = _tunnel_table()
    owner = codes // 64
    possible = np.zeros(256 * 64, dtype=bool)
    possible[owner] = True
    todo = np.flatnonzero(possible[key])
    if len(todo) == 0:
        return key, todo
    values = flat[base[todo][:, None] + CORNERS @ strides].astype(np.float64) - float(level)
    joins = _interior_joins(values)
    todo, joins = todo[joins[:, 0] >= 0], joins[joins[:, 0] >= 0]
    roots = _patch_table()[key[todo]]
    a = np.take_along_axis(roots, joins[:, :1], axis=1)[:, 0]
    b = np.take_along_axis(roots, joins[:, 1:], axis=1)[:, 0]
    code = key[todo] * 64 + 8 * np.minimum(a, b) + np.maximum(a, b)
    index = np.minimum(np.searchsorted(codes, code), len(codes) - 1)
    tube = (a != b) & (codes[index] == code)
    key = key.copy()
    key[todo[tube]] = 256 * 64 + index[tube]
    return key, todo[tube]


def tunnel_cells(volume, level=0.0):
    """The cells through whose inside the trilinear interpolant makes a tunnel.

    A cell is listed when two of its corners of one sign lie in different
    patches of the cube's surface (the faces decided by the asymptotic
    decider) and the trilinear interpolant of the cell's eight values joins
    them through the inside (:func:`_interior_joins`). There
    ``method="trilinear"`` puts a tube where ``method="decider"`` puts two
    disks, and the Euler characteristic of its surface is 2 lower per cell.
    Every such cell is among :func:`interior_ambiguous_cells`.

    Parameters
    ----------
    volume : array_like, shape (nx, ny, nz)
    level : float, optional

    Returns
    -------
    ndarray of int64, shape (m, 3)
        The grid index ``(i, j, k)`` of corner 0 of each such cell.

    Raises
    ------
    TypeError, ValueError
        As :func:`marching_cubes`.

    Examples
    --------
    >>> cube = np.full((2, 2, 2), -0.2); cube[0, 0, 0] = cube[1, 1, 1] = 1.0  # case 4
    >>> tunnel_cells(cube).tolist()      # the centre value is (2 - 6 * 0.2) / 8 > 0
    [[0, 0, 0]]
    >>> cube[cube < 0] = -1.0
    >>> tunnel_cells(cube).tolist()
    []
    """
    volume = _check_volume(volume)
    level = _check_level(level, volume.dtype)
    case_of, base, strides = _active_cells(volume > level)
    flat = volume.reshape(-1)
    key = _decided_keys(flat, level, case_of, base, strides)
    _, cells = _tunnel_keys(flat, level, base, key, strides)
    return _corner_indices(base[cells], volume.shape)


def isosurface(volume, level=0.0, *, spacing=(1.0, 1.0, 1.0),
               origin=(0.0, 0.0, 0.0), method="trilinear"):
    """A triangle mesh of the level set ``{volume = level}``.

    Every cell's case index is computed at once; the active cells (neither
    all positive nor all negative) look their triangles up in
    :func:`case_table` (or :func:`decider_table`); each triangle corner, a
    cube edge, becomes a global grid-edge number. The crossed grid edges,
    listed axis by axis in grid order, are sorted already: one vertex each,
    shared by every cell around it, which each corner finds by binary
    search. Vertices are then placed by linear interpolation of the two
    values on their edge.

    Parameters
    ----------
    volume : array_like, shape (nx, ny, nz)
        Samples of a function on a regular grid, at least 2 along every axis,
        finite. Integer volumes are converted to float64; float32 volumes are
        used as they are (and ``level`` is rounded to float32).
    level : float, optional
        The level of the surface. A level outside the range of the values
        gives an empty mesh, not an error.
    spacing : float or array_like, shape (3,), optional
        The grid step along each array axis, positive.
    origin : array_like, shape (3,), optional
        The position of sample ``volume[0, 0, 0]``.
    method : {"trilinear", "decider", "resolved", "naive"}, optional
        How ambiguities are decided. ``"trilinear"`` (default): the surface
        in every cell has the topology of the level set of the trilinear
        interpolant of its eight values, on the faces (the asymptotic
        decider) and inside (a tube where the inside joins two corners that
        the faces keep apart, :func:`tunnel_cells`), as in Chernyaev's
        Marching Cubes 33 and Lewiner et al.'s implementation of it
        (scikit-image). ``"decider"``: the faces only, never a tube
        (:func:`decider_table`). ``"resolved"``: the positive corners are
        always separated on ambiguous faces (:func:`case_table`), whatever
        the values, which can change the topology of busy fields. All three
        give, for a level set that does not reach the volume's boundary, a
        closed 2-manifold. ``"naive"`` (Lorensen and Cline's table) can
        leave holes next to ambiguous faces.

    Returns
    -------
    vertices : ndarray of float64, shape (n, 3)
        ``origin + spacing * p`` for the interpolated grid position ``p`` of
        each vertex; one vertex per crossed grid edge (no duplicates), and
        with ``"trilinear"`` and ``"decider"`` a few inside cells (after the
        edge vertices): centres of large polygons, and the rings of tubes.
    faces : ndarray of int64, shape (m, 3)
        Indices into ``vertices``, counter-clockwise seen from the side of
        larger values: the normals point toward increasing values (outward
        for a signed distance that is negative inside).

    Raises
    ------
    TypeError
        If the volume or level is not real numbers.
    ValueError
        If the volume is not 3D, smaller than 2 x 2 x 2, or holds NaN or
        infinite values; if the level is not finite; if a spacing is not
        positive; for an unknown method.

    Notes
    -----
    A sample equal to the level counts as negative. If it is the end of a
    crossed edge, the vertex of that edge lands on the sample, and the
    vertices of the other crossed edges at that sample land there too: they
    stay distinct vertices (the mesh stays a combinatorial manifold) with the
    same position, and triangles between them have zero area.

    ``"trilinear"`` and ``"decider"`` differ only in the cells of
    :func:`tunnel_cells`, where each tube lowers the Euler characteristic by
    2. ``"resolved"`` can differ either way on busy fields: its face choices
    ignore the values.

    Examples
    --------
    >>> x = np.linspace(-1, 1, 20)
    >>> field = np.sqrt((x[:, None, None]**2 + x[None, :, None]**2 + x[None, None, :]**2)) - 0.6
    >>> vertices, faces = isosurface(field, spacing=x[1] - x[0], origin=(-1, -1, -1))
    >>> bool(np.allclose(np.linalg.norm(vertices, axis=1), 0.6, atol=0.02))
    True
    """
    volume = _check_volume(volume)
    level = _check_level(level, volume.dtype)
    spacing = _check_triple(spacing, "spacing", positive=True)
    origin = _check_triple(origin, "origin", positive=False)
    method = _check_method(method)
    table, counts, inside = _padded_table(method)
    empty = (np.zeros((0, 3), dtype=np.float64),
             np.zeros((0, 3), dtype=np.int64))
    if not volume.min() <= level < volume.max():
        return empty

    # 1. The case of every cell; the active cells are neither 0 nor 255.
    #    base: the grid index of each active cell's corner 0.
    positive = volume > level
    case_of, base, strides = _active_cells(positive)

    # 2. Grid edges are numbered axis * n_grid + (grid index of their start);
    #    cube edge e of the cell with corner 0 at g is g + edge_offset[e].
    n_grid = volume.size
    edge_offset = ((np.arange(12) // 4) * n_grid
                   + CORNERS[EDGES[:, 0]] @ strides)

    # 3. Every triangle of every active cell, as three grid edges. With the
    #    decider, the table entry also depends on the choice on each face;
    #    with "trilinear", on the inside too (a tube or not).
    key = case_of.astype(np.int64)
    if method in ("decider", "trilinear"):
        key = _decided_keys(volume.reshape(-1), level, case_of, base, strides)
    if method == "trilinear":
        key, _ = _tunnel_keys(volume.reshape(-1), level, base, key, strides)
    n_tri = counts[key]
    cell = np.repeat(np.arange(len(base)), n_tri)
    slot = np.arange(len(cell)) - np.repeat(np.cumsum(n_tri) - n_tri, n_tri)
    cube_edges = table[key[cell], slot]                      # (m, 3)
    grid_edges = base[cell][:, None] + edge_offset[cube_edges % 12]
    # A vertex inside the cell (slot 0 its centre, 1, 2, ... a tube's ring):
    # (3 + slot) * n_grid + base, after every grid edge.
    row, col = np.nonzero(cube_edges >= CENTRE)
    grid_edges[row, col] = (3 + cube_edges[row, col] - CENTRE) * n_grid + base[cell[row]]

    # 4. One vertex per crossed grid edge, shared by the cells around it.
    #    Every crossed edge is on a polygon of each cell around it, so the
    #    crossed edges, already sorted, are the vertices; each triangle
    #    corner finds its own by binary search (no sort of the corners).
    #    The few vertices inside cells come after them.
    edge_ids = _crossed_edges(positive)
    corners = grid_edges.reshape(-1)
    in_cell = corners >= 3 * n_grid
    inverse = np.empty(len(corners), dtype=np.int64)
    inverse[~in_cell] = np.searchsorted(edge_ids, corners[~in_cell])
    inside_ids, inside_inverse = np.unique(corners[in_cell], return_inverse=True)
    inverse[in_cell] = len(edge_ids) + inside_inverse
    faces = inverse.reshape(-1, 3)
    n_inside = len(inside_ids)

    # 5. Each vertex where the linear interpolant along its edge is `level`.
    axis, start = np.divmod(edge_ids, n_grid)
    flat = volume.reshape(-1)
    v0 = flat[start].astype(np.float64)
    v1 = flat[start + strides[axis]].astype(np.float64)
    t = (float(level) - v0) / (v1 - v0)
    grid = np.stack(np.unravel_index(start, volume.shape), axis=1)
    grid = grid.astype(np.float64)
    grid[np.arange(len(grid)), axis] += t
    if n_inside:               # vertices inside cells: means of edge vertices
        slot, corner0 = np.divmod(inside_ids, n_grid)
        cells = np.searchsorted(base, corner0)
        ring = inside[key[cells], slot - 3]                      # (c, 12)
        ids = base[cells][:, None] + edge_offset[ring % 12]
        rows = np.searchsorted(edge_ids, ids)
        rows[ring < 0] = 0
        weights = (ring >= 0).astype(np.float64)
        mean = np.einsum("cr,crd->cd", weights, grid[rows])
        grid = np.concatenate([grid, mean / weights.sum(1)[:, None]])
    vertices = origin + spacing * grid
    return vertices, faces


# --------------------------------------------------------------------------- volumes to try it on


def resample_trilinear(volume, factor):
    """The trilinear interpolant of a volume, sampled ``factor`` times finer.

    Trilinear interpolation reproduces trilinear functions, so the finer
    volume's interpolant is the same function as the coarse one's: its
    level sets, and a topologically faithful marching cubes of them, are
    unchanged. A check that needs no other implementation.

    Parameters
    ----------
    volume : array_like, shape (nx, ny, nz)
    factor : int
        At least 1.

    Returns
    -------
    ndarray of float64, shape ((nx - 1) * factor + 1, ...)
        The interpolant at the nodes of the finer grid; every ``factor``-th
        sample is one of ``volume``'s.

    Raises
    ------
    TypeError, ValueError
        As :func:`marching_cubes`, or for a factor that is not a positive integer.

    Examples
    --------
    >>> resample_trilinear(np.array([[[0.0, 1.0]] * 2] * 2), 2)[0, 0].tolist()
    [0.0, 0.5, 1.0]
    """
    volume = _check_volume(volume).astype(np.float64)
    if isinstance(factor, (bool, np.bool_)) or not isinstance(factor, (int, np.integer)) or factor < 1:
        raise ValueError(f"factor must be a positive integer, got {factor!r}")
    for axis, size in enumerate(volume.shape):
        x = np.arange((size - 1) * factor + 1) / factor
        i = np.minimum(x.astype(np.int64), size - 2)
        shape = [1, 1, 1]
        shape[axis] = -1
        t = (x - i).reshape(shape)
        volume = np.take(volume, i, axis=axis) * (1 - t) + np.take(volume, i + 1, axis=axis) * t
    return volume


def sample_implicit(function, bounds, resolution, *, margin=0.1, dtype=np.float64):
    """Sample a function of 3D points on a regular grid of cubic cells.

    Parameters
    ----------
    function : callable
        ``function(points)`` for points of shape ``(..., 3)``, returning
        values of shape ``points.shape[:-1]`` (for example the ``implicit``
        method of a :mod:`surfrec_edu.datasets` surface).
    bounds : array_like, shape (2, 3)
        ``[lower, upper]`` corners of a box around the surface.
    resolution : int
        Number of samples along the box's longest side (at least 2); the
        other sides get as many as the same spacing needs.
    margin : float, optional
        Grow the box by this fraction of its longest side on every side, so
        that the level set stays inside the volume.
    dtype : numpy dtype, optional
        Of the returned volume.

    Returns
    -------
    volume : ndarray, shape (nx, ny, nz)
    spacing : ndarray of float64, shape (3,)
        The same step along every axis.
    origin : ndarray of float64, shape (3,)
        The position of ``volume[0, 0, 0]``.

    Raises
    ------
    ValueError
        If the box is empty or inverted, the resolution is below 2, or the
        margin is negative.

    Examples
    --------
    >>> volume, spacing, origin = sample_implicit(lambda p: np.linalg.norm(p, axis=-1) - 1,
    ...                                           [[-1, -1, -1], [1, 1, 1]], 11, margin=0.0)
    >>> volume.shape, float(spacing[0])
    ((11, 11, 11), 0.2)
    """
    bounds = np.asarray(bounds, dtype=np.float64)
    if bounds.shape != (2, 3) or not np.isfinite(bounds).all() or (bounds[1] <= bounds[0]).any():
        raise ValueError(f"bounds must be [lower, upper] with lower < upper, got {bounds.tolist()}")
    if isinstance(resolution, (bool, np.bool_)) or int(resolution) != resolution or resolution < 2:
        raise ValueError(f"resolution must be an integer of at least 2, got {resolution!r}")
    if not margin >= 0:
        raise ValueError(f"margin must be non-negative, got {margin}")
    size = bounds[1] - bounds[0]
    grow = margin * size.max()
    lower, upper = bounds[0] - grow, bounds[1] + grow
    step = (upper - lower).max() / (int(resolution) - 1)
    counts = np.maximum(np.ceil((upper - lower) / step - 1e-9).astype(int) + 1, 2)
    origin = 0.5 * (lower + upper) - 0.5 * step * (counts - 1)        # centre the grid on the box
    axes = [origin[a] + step * np.arange(counts[a]) for a in range(3)]
    points = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    volume = np.asarray(function(points), dtype=dtype)
    if volume.shape != tuple(counts):
        raise ValueError(f"function returned shape {volume.shape} for points of shape {points.shape}")
    return volume, np.full(3, step), origin


def ambiguity_example():
    """A small volume on which Lorensen and Cline's table leaves a hole.

    Two cells share a face whose positive corners are diagonally opposite.
    The left cell has three positive corners (Lorensen and Cline's case 6:
    an edge and one more corner); the right cell has six, the complement of
    their case 3 (two corners diagonally opposite on a face). The naive table
    separates the positive corners of the shared face in the left cell and,
    by complementing, the negative ones in the right cell: the two curves on
    the shared face differ, and the surface has a hole there. All other
    samples are negative, so the level set (at 0) is a closed surface inside
    the volume.

    Returns
    -------
    volume : ndarray of float64, shape (5, 4, 4)
        Values +1 (positive) and -1; the two cells are at grid points
        ``(1, 1, 1)`` and ``(2, 1, 1)``.

    Examples
    --------
    >>> cases = cube_indices(ambiguity_example())
    >>> int(bin(cases[1, 1, 1]).count("1")), int(bin(cases[2, 1, 1]).count("1"))
    (3, 6)
    """
    volume = -np.ones((5, 4, 4))
    block = volume[1:4, 1:3, 1:3]         # the 3 x 2 x 2 samples of the two cells
    block[2] = 1.0                        # right cell: its whole far side is positive ...
    block[1, 0, 0] = block[1, 1, 1] = 1.0  # ... and the shared face: diagonal corners
    block[0, 0, 0] = 1.0                  # left cell: an edge with the shared face's corner
    return volume


def marching_cubes(volume, level=0.0, *, spacing=(1.0, 1.0, 1.0),
                   origin=(0.0, 0.0, 0.0), method="trilinear"):
    """The same as :func:`isosurface` (its name in earlier versions).

    Returns
    -------
    vertices : ndarray, shape (k, 3)
    faces : ndarray of int, shape (m, 3)
    """
    return isosurface(volume, level, spacing=spacing, origin=origin, method=method)
