"""Marching-cubes tables, derived from the symmetries of the cube.

The 256-entry triangle table of marching cubes is not typed in here. The
48 symmetries of the cube (24 rotations, each with or without a reflection)
and, for Lorensen and Cline's original table, the exchange of positive and
negative corners ("complement") group the cases into classes
(:func:`case_classes`, counted independently by :func:`burnside_count`);
one case per class is triangulated from a single rule
(:func:`face_segments`, :func:`case_polygons`, :func:`triangulate_polygon`)
and the symmetries carry its triangles to the other members of the class
(:func:`derive_table`).

The rule decides the one real choice: on an *ambiguous* face (positive
corners diagonally opposite) the level curve either separates the two
positive corners or joins them. ``"resolved"`` separates them on every
ambiguous face; ``"naive"`` is Lorensen and Cline's table, which complements
the cases with more than four positive corners and so separates the
*negative* ones there (Durst's hole). :func:`decider_table` holds every
case with every choice on its ambiguous faces, for the asymptotic decider
(:func:`decider_joins`), which chooses per face from the values.

Conventions (corners, edges, faces, orientation) are those of
:mod:`surfrec_edu.scans.marching_cubes`.
"""

import itertools
from functools import lru_cache
from typing import NamedTuple

import numpy as np

from ._mc_checks import _check_case, _check_method, _unit_scale

__all__ = [
    "CORNERS", "EDGES", "FACES", "EDGE_MIDPOINTS", "CENTRE", "LORENSEN_CLINE_CASES",
    "Symmetries", "CaseClasses", "cube_symmetries", "transform_cases", "case_classes",
    "burnside_count", "ambiguous_faces", "face_choices", "face_segments", "case_polygons",
    "triangulate_polygon", "fill_polygon", "triangulate_case", "derive_table", "case_table",
    "decider_table", "decider_joins", "COFACIAL", "case_triangles", "decider_triangles",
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
# COFACIAL[e1, e2]: the two cube edges lie on a common face of the cube.
COFACIAL = np.zeros((12, 12), dtype=bool)
for _edges in _FACE_EDGES:
    COFACIAL[np.ix_(_edges, _edges)] = True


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


def face_choices(cases=range(256)):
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


def face_segments(case, face, separate_positive):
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
        for e1, e2 in face_segments(case, face, cut_positive):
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


def triangulate_polygon(polygon):
    """Triangles filling a polygon of cube edges, no diagonal on a cube face.

    A diagonal joining two edges of one face could be used by the cell on
    the other side of that face too, and the edge would then have four
    triangles. Fans are tried first (from each vertex in turn), then every
    triangulation.
    """
    n = len(polygon)
    for s in range(n):
        p = polygon[s:] + polygon[:s]
        if not any(COFACIAL[p[0], p[j]] for j in range(2, n - 1)):
            return [(p[0], p[j], p[j + 1]) for j in range(1, n - 1)]

    def fill(i, j):
        # Triangulate the chain polygon[i..j]; its closing side (i, j) is
        # already an edge. Try each apex k, recursing on both sides.
        if j - i < 2:
            return []
        for k in range(i + 1, j):
            if (k - i > 1 and COFACIAL[polygon[i], polygon[k]]) or \
               (j - k > 1 and COFACIAL[polygon[k], polygon[j]]):
                continue
            left, right = fill(i, k), fill(k, j)
            if left is not None and right is not None:
                return left + [(polygon[i], polygon[k], polygon[j])] + right
        return None

    triangles = fill(0, n - 1)
    if triangles is None:
        raise RuntimeError(f"no triangulation of {polygon} avoids the faces")
    return triangles


def fill_polygon(polygon):
    """Triangles filling one polygon: no diagonal on a face, else a fan from the centre."""
    try:
        return triangulate_polygon(polygon)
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
        # cycle: the tubes are built from this module's polygons
        from .marching_cubes_tunnels import tunnel_triangles
        return tunnel_triangles(case, tunnel, joined=joined, separate=separate)
    triangles = []
    for polygon in case_polygons(case, separate=separate, joined=joined):
        triangles += fill_polygon(polygon)
    return np.array(triangles, dtype=np.int64).reshape(-1, 3)


# --------------------------------------------------------------------------- the table


def _groups(method):
    """The symmetries, classes and complement flips a table is derived with."""
    if method == "resolved":
        # One rule on every face: all 48 symmetries keep it, the complement
        # does not.
        return (cube_symmetries(reflections=True),
                case_classes(reflections=True, complement=False), (False,))
    # Lorensen and Cline: rotations, and the complement for the cases with
    # more positive than negative corners.
    return (cube_symmetries(reflections=False),
            case_classes(reflections=False, complement=True), (False, True))


def derive_table(method="resolved"):
    """Derive the 256-entry table: one triangulation per class, then symmetries.

    Each class representative is triangulated with the rule "separate the
    positive corners" (:func:`triangulate_case`); every other case of the
    class receives those triangles moved by the first symmetry (and, for
    ``"naive"``, complement) that carries the representative onto it. A
    reflection or the complement reverses the triangles' orientation.

    Parameters
    ----------
    method : {"resolved", "naive"}, optional
        As :func:`case_table`.

    Returns
    -------
    tuple of 256 ndarray of int64, each of shape (k, 3)

    Raises
    ------
    ValueError
        For another method.

    Examples
    --------
    >>> [len(t) for t in derive_table()[:4]]
    [0, 1, 1, 2]
    """
    if method not in ("resolved", "naive"):
        raise ValueError(f"method must be 'resolved' or 'naive', "
                         f"got {method!r}")
    sym, classes, flips = _groups(method)
    reps = [int(r) for r in classes.representatives]
    canonical = {r: triangulate_case(r) for r in reps}
    table = [None] * 256
    for flip in flips:                  # first every case a symmetry reaches
        for r in reps:
            for s, g in enumerate(sym.corners):   # the identity first
                image = int(transform_cases(r, g))
                case = 255 - image if flip else image
                if table[case] is None:
                    moved = sym.edges[s][canonical[r]]
                    # a reflection or the complement (not both) reverses
                    reverse = (sym.det[s] < 0) != flip
                    table[case] = moved[:, ::-1] if reverse else moved
    return tuple(table)


@lru_cache(maxsize=None)
def _derived(method):
    return derive_table(method)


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
    return tuple(t.copy() for t in _derived(method))


def case_triangles(case, *, method="resolved"):
    """One entry of :func:`case_table`: the triangles of one case.

    Parameters
    ----------
    case : int
        0 to 255.
    method : {"resolved", "naive"}, optional

    Returns
    -------
    ndarray of int64, shape (k, 3)

    Examples
    --------
    >>> case_triangles(1).tolist()
    [[0, 8, 4]]
    """
    if method not in ("resolved", "naive"):
        raise ValueError(f"method must be 'resolved' or 'naive', got {method!r}")
    return _derived(method)[_check_case(case)].copy()


def decider_triangles(case, joined=()):
    """One entry of :func:`decider_table`: a case with the given faces joined.

    Parameters
    ----------
    case : int
        0 to 255.
    joined : iterable of int, optional
        Ambiguous faces on which the positive corners are joined.

    Returns
    -------
    ndarray of int64, shape (k, 3)

    Examples
    --------
    >>> len(decider_triangles(0b1001)), len(decider_triangles(0b1001, [4]))
    (2, 4)
    """
    case = _check_case(case)
    mask = sum(1 << int(f) for f in set(joined) & set(ambiguous_faces(case)))
    return _decider_table()[64 * case + mask].copy()


def _ambiguity_masks():
    """Bit f of entry ``case``: face f of the case is ambiguous."""
    return np.array([sum(1 << f for f in ambiguous_faces(case))
                     for case in range(256)], dtype=np.int64)


def decider_table():
    """Triangles for every case and every choice on its ambiguous faces.

    Entry ``64 * case + mask`` holds the triangles of ``case`` when the
    positive corners are joined on the faces whose bit is set in ``mask``
    and cut off on its other ambiguous faces (bits of faces that are not
    ambiguous must be 0; those entries are empty). ``mask = 0`` separates the
    positive corners on every ambiguous face, as the resolved table. The asymptotic decider picks the mask of each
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
    for case, joined, mask in face_choices(range(1, 255)):
        assert mask & ~masks[case] == 0
        table[64 * case + mask] = triangulate_case(case, joined=joined)
    return tuple(table)


def decider_joins(values):
    """The asymptotic decider: on which faces the positive corners are joined.

    On a face with values (minus the level) ``v0, v1, v2, v3`` around it,
    the bilinear interpolant's saddle value has the sign of
    ``v0 v2 - v1 v3``; the positive corners of an ambiguous face are joined
    when the saddle is positive: ``v0 v2 > v1 v3`` if ``v0, v2`` are the
    positive pair, ``v1 v3 > v0 v2`` if ``v1, v3`` are. The test reads the
    face's four values only, in one order, so the two cells sharing a face
    always agree. Rows are scaled by powers of two first, which changes no
    sign and keeps the products finite.

    Parameters
    ----------
    values : array_like, shape (n, 8)
        Each cell's corner values minus the level (corner ``c`` at
        ``CORNERS[c]``).

    Returns
    -------
    ndarray of bool, shape (n, 6)
        ``True`` on the ambiguous faces where the positive corners are
        joined; ``False`` elsewhere (and on faces that are not ambiguous).

    Examples
    --------
    >>> values = -np.ones(8); values[[0, 3]] = 1.0     # face 4 ambiguous
    >>> decider_joins(values[None])[0].tolist()       # saddle 1 - 1 = 0
    [False, False, False, False, False, False]
    >>> values[[1, 2]] = -0.5
    >>> decider_joins(values[None])[0].tolist()
    [False, False, False, False, True, False]
    """
    v = _unit_scale(np.asarray(values, dtype=np.float64))
    joined = np.zeros((len(v), 6), dtype=bool)
    for face in range(6):
        a, b, c, d = v[:, FACES[face]].T          # around the face
        ambiguous = ((a > 0) == (c > 0)) & ((b > 0) == (d > 0)) & \
            ((a > 0) != (b > 0))
        saddle = a * c - b * d
        joined[:, face] = ambiguous & np.where(a > 0, saddle > 0, saddle < 0)
    return joined
