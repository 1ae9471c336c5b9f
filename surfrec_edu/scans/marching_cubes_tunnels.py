"""Inside the cell: Chernyaev's interior ambiguity, decided and drawn as tubes.

The faces of a cell do not settle its surface. Where two corners of one
sign lie in different patches of the cube's surface (the faces decided by
the asymptotic decider, :func:`surface_patches`), the trilinear
interpolant may still join them by a tunnel through the cell
(Chernyaev's interior ambiguity). :func:`interior_joins` decides it by
slicing the cell into bilinear slices; such a cell gets a *tube* between
the two polygons that bound the patches (:func:`tunnel_triangles`), through
a ring of vertices inside the cell (:func:`tunnel_ring`), so that it shares
no edge with the next cell's triangles. :func:`tunnel_table` lists every
tube a cell can hold, :func:`interior_table` the case and face choices
that may need one.
"""

import itertools
from functools import lru_cache

import numpy as np

from ._mc_checks import _check_case, _unit_scale
from .marching_cubes_tables import (CENTRE, EDGE_MIDPOINTS, EDGES, FACES, LORENSEN_CLINE_CASES,
                                    ambiguous_faces, case_polygons,
                                    face_choices, fill_polygon)

__all__ = ["surface_patches", "tunnel_triangles", "tunnel_ring", "tunnel_table",
           "interior_joins", "interior_table"]


def surface_patches(case, joined=()):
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
        Patches as :func:`surface_patches` labels them. Every crossed edge
        of a polygon has its positive corner in the one patch and its
        negative corner in the other.
    """
    patch = surface_patches(case, joined)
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
    patch = surface_patches(case, joined)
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
        triangles += fill_polygon(polygon)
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
def _tunnels():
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
    for case, joined, mask in face_choices(range(1, 255)):
        roots = sorted(set(surface_patches(case, joined).tolist()))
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


def interior_joins(values):
    """Pairs of corners that the trilinear interpolant joins inside a cell.

    Cut the cell by the planes ``z = t`` (along array axis 2). On each
    plane the interpolant is bilinear, with the values of the four vertical
    edges' interpolants at ``t`` as corners. A slice joins two diagonally
    opposite vertical edges ``i, j`` of one sign (the other two ``e, g`` of
    the other) when its saddle has their sign, when
    ``D(t) = f_i f_j - f_e f_g > 0`` (the asymptotic decider on the slice).
    At ``t = 0`` and ``t = 1`` that is the decider of the bottom and top
    faces; what only the inside adds is a slice strictly between, where
    both edges have the sign and ``D``, a quadratic in ``t``, peaks above 0.
    Rows are scaled by powers of two first: the signs do not change.

    Parameters
    ----------
    values : ndarray of float64, shape (n, 8)
        Each cell's corner values minus the level.

    Returns
    -------
    ndarray of int64, shape (n, 2)
        Two corners of one sign (one on each of the two vertical edges)
        joined inside the cell; ``-1`` where the inside joins nothing.

    Examples
    --------
    >>> cell = np.full(8, -0.2); cell[[0, 7]] = 1.0   # case 4
    >>> interior_joins(cell[None]).tolist()
    [[0, 7]]
    """
    out = np.full((len(values), 2), -1, dtype=np.int64)
    values = _unit_scale(values)
    pairs = (((0, 3), (1, 2)), ((1, 2), (0, 3)))
    for sign in (1.0, -1.0):
        w = sign * values
        if sign < 0:       # a value at the level counts as negative
            w[w == 0] = np.finfo(np.float64).tiny
        a, b = w[:, :4], w[:, 4:]      # bottom and top of vertical edge k
        s = b - a
        with np.errstate(divide="ignore", invalid="ignore"):
            root = -a / s
        # the interval of t where vertical edge k has the sign
        lo = np.where(a > 0, 0.0, np.where(b > 0, root, np.inf))
        hi = np.where(b > 0, 1.0, np.where(a > 0, root, -np.inf))
        for (i, j), (e, g) in pairs:
            # D(t) = A t^2 + B t + C
            A = s[:, i] * s[:, j] - s[:, e] * s[:, g]
            B = (a[:, i] * s[:, j] + a[:, j] * s[:, i]
                 - a[:, e] * s[:, g] - a[:, g] * s[:, e])
            C = a[:, i] * a[:, j] - a[:, e] * a[:, g]
            with np.errstate(divide="ignore", invalid="ignore"):
                t = -B / (2 * A)       # where D peaks, if A < 0
                inside = (t > np.maximum(lo[:, i], lo[:, j])) & \
                    (t < np.minimum(hi[:, i], hi[:, j]))
                hit = (A < 0) & inside & (C + t * (B + A * t) > 0)
            hit &= out[:, 0] < 0
            out[hit, 0] = np.where(a[hit, i] > 0, i, i + 4)
            out[hit, 1] = np.where(a[hit, j] > 0, j, j + 4)
    return out


@lru_cache(maxsize=None)
def _interior_flags():
    """Entry ``64 * case + mask`` (masks as in :func:`decider_table`): two
    corners of one sign, opposite through the body, apart on the surface;
    or Lorensen and Cline's case 13."""
    flags = np.zeros(256 * 64, dtype=bool)
    case_13 = LORENSEN_CLINE_CASES[13]
    for case, joined, mask in face_choices(range(1, 255)):
        sign = [(case >> c) & 1 for c in range(8)]
        patch = surface_patches(case, joined)
        flags[64 * case + mask] = case in (case_13, 255 - case_13) or any(
            sign[c] == sign[7 - c] and patch[c] != patch[7 - c] for c in range(4))
    return flags


def tunnel_triangles(case, tunnel, *, joined=(), separate="positive"):
    """The triangles of a case whose inside joins two patches by a tube.

    Parameters
    ----------
    case : int
    tunnel : (int, int)
        Two corners of one sign that the cube's surface keeps apart (in
        different patches) but the cell's inside joins: the two polygons
        bounding their patches towards a patch of the other sign become the
        ends of a tube instead of two disks.
    joined : iterable of int, optional
        Faces on which the positive corners are joined.
    separate : {"positive", "negative"}, optional
        As :func:`~surfrec_edu.scans.marching_cubes_tables.case_polygons`.

    Returns
    -------
    ndarray of int64, shape (k, 3)
        Cube edges, :data:`CENTRE` and the ring ``CENTRE + 1, ...``.

    Raises
    ------
    ValueError
        If no tube can join the two corners' patches.

    Examples
    --------
    >>> len(tunnel_triangles(0b10000001, (0, 7)))
    12
    """
    return _tunnel(*_tunnel_arguments(case, tunnel, joined, separate))[0].copy()


def tunnel_table():
    """Every tube a cell can hold, after the decider's face choices.

    Returns
    -------
    codes : ndarray of int64, sorted
        ``(64 * case + mask) * 64 + 8 * a + b`` for the patches of corners
        ``a < b`` (each the smallest corner of its patch) that a tube can
        join.
    entries : list of (triangles, ring)
        In the order of ``codes``: :func:`tunnel_triangles` and
        :func:`tunnel_ring` of that tunnel.

    Examples
    --------
    >>> codes, entries = tunnel_table()
    >>> len(codes) == len(entries) > 100
    True
    """
    codes, entries = _tunnels()
    return codes.copy(), [(t.copy(), r.copy()) for t, r in entries]


def interior_table():
    """Which case and face choices may tunnel through the cell.

    Returns
    -------
    ndarray of bool, shape (16384,)
        Entry ``64 * case + mask`` (masks as in
        :func:`~surfrec_edu.scans.marching_cubes_tables.decider_table`):
        two corners of one sign, opposite through the body, lie in
        different patches of the cube's surface; or the case is Lorensen
        and Cline's case 13.

    Examples
    --------
    >>> bool(interior_table()[64 * 0b10000001])     # case 4
    True
    """
    return _interior_flags().copy()
