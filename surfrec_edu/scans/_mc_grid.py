"""The tuned grid path of marching cubes (private; tested equal to the readable one).

:func:`surfrec_edu.scans.marching_cubes.textbook_marching_cubes` walks the
active cells one by one: case index, table lookup, interpolate. This module
does the same for all cells at once, for speed:

- The case index of every grid point is built from the corner signs with
  three shifted ORs, eight grid points per 64-bit word (:func:`_case_words`).
  Byte ``g`` of the result holds, in bit ``c``, the sign of corner ``c`` of
  the cell whose corner 0 is grid point ``g``; where that cell does not
  exist (``g`` on a far face of the volume) the bits of its corners that do
  exist are still right, which is all the edges starting at ``g`` need.
- Only the words that are neither all 0 nor all 255 hold active cells or
  crossed edges (:func:`_candidates`); everything after works on those.
- A vertex is numbered by its grid edge: the edge along axis ``a`` starting
  at grid point ``g``, in the order of ``(g, a)``. Its number is a running
  count over the candidate words' bytes, found for any ``(g, a)`` through a
  map from word to candidate (:class:`_Vertices`): no sort, no search.
- Every active cell's table entry (after the decider's face choices and
  the tunnels, for those methods) gives its triangles as cube edges; each
  becomes a grid edge and then a vertex number.
"""

from functools import lru_cache
from typing import NamedTuple

import numpy as np

from .marching_cubes_tables import (CENTRE, CORNERS, EDGES, ambiguous_faces,
                                    decider_joins, decider_table, face_choices, case_table)
from .marching_cubes_tunnels import interior_joins, surface_patches, tunnel_table

__all__ = []

_AMBIGUITY = np.array([sum(1 << f for f in ambiguous_faces(case)) for case in range(256)],
                      dtype=np.int64)

# --------------------------------------------------------------------------- tables


@lru_cache(maxsize=None)
def _tunnels():
    return tunnel_table()


@lru_cache(maxsize=None)
def _patch_table():
    """Row ``64 * case + mask``: :func:`surface_patches` of that case and choice."""
    table = np.tile(np.arange(8, dtype=np.int64), (256 * 64, 1))
    for case, joined, mask in face_choices():
        table[64 * case + mask] = surface_patches(case, joined)
    return table


@lru_cache(maxsize=None)
def _padded_table(method):
    """Every table entry padded to one length, with what its inner vertices need.

    Returns ``(padded, counts, inside)``: triangles ``(k, t, 3)`` padded with
    -1, their numbers ``(k,)``, and for each entry the cube edges whose
    vertices an inner vertex is the mean of: slot 0 the centre (the other
    corners of the triangles that use it), slots 1, 2, ... a tube's ring
    (the two edges each ring vertex is halfway between).
    """
    rings = {}
    if method in ("decider", "trilinear"):
        table = list(decider_table())
        if method == "trilinear":           # the tubes, after the 256 * 64 entries
            for triangles, ring in _tunnels()[1]:
                rings[len(table)] = ring
                table.append(triangles)
    else:
        table = list(case_table(method=method))
    counts = np.array([len(t) for t in table], dtype=np.int64)
    padded = np.full((len(table), int(counts.max()), 3), -1, dtype=np.int64)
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


# --------------------------------------------------------------------------- cases, all at once


def _shift_or(words, d, bits):
    """``words | (words shifted by d bytes) << bits``: byte ``g`` gains byte ``g + d``."""
    q, r = divmod(int(d), 8)
    n = len(words)
    out = np.empty_like(words)
    out[n - q:] = 0
    if r == 0:
        np.left_shift(words[q:], np.uint64(bits), out=out[:n - q])
    else:
        low, high = np.uint64(8 * r), np.uint64(64 - 8 * r)
        np.right_shift(words[q:], low, out=out[:n - q])
        part = out[:n - q - 1]
        part |= words[q + 1:] << high
        out <<= np.uint64(bits)
    out |= words
    return out


def _slab_words(volume, level, i0, i1):
    """The case words of the grid points in planes ``i0 <= i < i1`` (``i0 % 8 == 0``).

    Byte ``g`` holds the case of the cell with corner 0 at flat grid point
    ``i0 * ny * nz + g``: the signs of planes ``i0`` to ``i1`` (one more for
    the corners along axis 0), ORed in with three shifts.
    """
    _, ny, nz = volume.shape
    plane = ny * nz
    top = min(i1 + 1, volume.shape[0])
    n = (top - i0) * plane
    s = np.empty(-(-n // 8) + 1, dtype=np.uint64)
    signs = s.view(np.bool_)
    signs[n:] = False
    np.greater(volume[i0:top].reshape(-1), level, out=signs[:n])   # 0 or 1
    a = _shift_or(s, plane, 1)        # bits 0-1: axis 0
    b = _shift_or(a, nz, 2)           # bits 0-3: axes 0, 1
    words = _shift_or(b, 1, 4)        # bits 0-7
    return words[:-(-(i1 - i0) * plane // 8)]


_SLAB_BYTES = 2 ** 20


def _slabs(shape):
    """Plane ranges of about a megabyte each, starting at multiples of 8."""
    step = 8 * max(1, _SLAB_BYTES // (8 * shape[1] * shape[2]))
    return [(i, min(i + step, shape[0])) for i in range(0, shape[0], step)]


def _case_words(volume, level):
    """Byte ``g``: the case of the cell with corner 0 at flat grid point ``g``."""
    return _slab_words(volume, level, 0, volume.shape[0])


def _candidates(volume, level):
    """The grid points of the words that may hold an active cell or a crossed edge.

    Returns ``(candidate, points, cases, coords)``: the candidate words,
    their grid points (flat indices, sorted), case bytes and grid
    coordinates ``(3, p)``; point ``8 w + b`` of candidate word ``w`` is
    row ``8 w + b``. Slab by slab, so that the shifted words stay in cache.
    """
    plane = volume.shape[1] * volume.shape[2]
    found, words = [], []
    for i0, i1 in _slabs(volume.shape):
        slab = _slab_words(volume, level, i0, i1)
        slab += np.uint64(1)              # 0 -> 1 and all ones -> 0: both <= 1
        local = np.flatnonzero(slab > 1)
        found.append(local + i0 * plane // 8)
        words.append(slab[local] - np.uint64(1))
    candidate = np.concatenate(found)
    cases = np.concatenate(words).view(np.uint8)
    points = (candidate[:, None] * 8 + np.arange(8)).reshape(-1)
    coords = np.array(np.unravel_index(np.minimum(points, volume.size - 1), volume.shape))
    coords[:, points >= volume.size] = -1
    return candidate, points, cases, coords


class _Vertices:
    """The vertex number of every crossed grid edge, and where it lies.

    Also numbers the active cells (``cell_number``, by candidate row), so
    that a cell's attributes can be found from its grid point as well.
    """

    def __init__(self, shape, candidate, points, cases, coords, inner):
        limit = np.array(shape)[:, None] - 1
        c = cases.astype(np.int64)
        crossed = np.stack([((c ^ (c >> (1 << a))) & 1 == 1) & (coords[a] >= 0)
                            & (coords[a] < limit[a]) for a in range(3)], axis=1)
        self.number = np.cumsum(crossed.reshape(-1)) - 1     # (8 w + b) * 3 + a
        which = np.flatnonzero(crossed.reshape(-1))
        self.point, self.axis = points[which // 3], which % 3
        self.coords = coords[:, which // 3]
        self.row = np.empty(-(-int(np.prod(shape)) // 8) + 1, dtype=np.int64)
        self.row[candidate] = np.arange(len(candidate))
        self.cell_number = np.cumsum(inner) - 1
        self.count = len(which)

    def of(self, point, axis):
        """Vertex numbers of the edges along ``axis`` starting at ``point``."""
        row = self.row[point >> 3] * 8 + (point & 7)
        return self.number[row * 3 + axis]

    def cell(self, point):
        """Active-cell numbers of the cells with corner 0 at ``point`` (active ones)."""
        return self.cell_number[self.row[point >> 3] * 8 + (point & 7)]


# --------------------------------------------------------------------------- choices per cell


def _strides(shape):
    """Of the flat C-ordered grid, along each axis."""
    return np.array([shape[1] * shape[2], shape[2], 1], dtype=np.int64)


def _cell_values(flat, level, base, strides):
    return flat[base[:, None] + CORNERS @ strides].astype(np.float64) - float(level)


def _decided_keys(flat, level, case_of, base, strides):
    """``64 * case + mask`` of each cell: its case and the decider's face choices."""
    key = 64 * case_of.astype(np.int64)
    todo = np.flatnonzero(_AMBIGUITY[case_of])
    if len(todo):
        joined = decider_joins(_cell_values(flat, level, base[todo], strides))
        key[todo] += joined.astype(np.int64) @ (1 << np.arange(6))
    return key


def _tunnel_keys(flat, level, base, key, strides):
    """Table keys with the tubes of the cells whose inside joins two patches.

    ``key`` holds ``64 * case + mask`` of every active cell; a cell where
    :func:`interior_joins` finds two corners in different patches gets
    ``256 * 64 + t`` instead, ``t`` its tube in :func:`tunnel_table`.
    Returns the new keys and the indices of those cells.
    """
    codes, _ = _tunnels()
    possible = np.zeros(256 * 64, dtype=bool)
    possible[codes // 64] = True
    todo = np.flatnonzero(possible[key])
    if len(todo) == 0:
        return key, todo
    joins = interior_joins(_cell_values(flat, level, base[todo], strides))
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


def _active(volume, level):
    """``(found, case_of, base)``: the candidates, and the active cells' cases and corners 0."""
    candidate, points, cases, coords = _candidates(volume, level)
    shape = np.array(volume.shape)[:, None]
    inner = ((cases - np.uint8(1)) < 254) & (coords >= 0).all(axis=0) & \
        (coords < shape - 1).all(axis=0)
    return (candidate, points, cases, coords, inner), cases[inner], points[inner]


def _keys(volume, level, method, case_of, base):
    strides = _strides(volume.shape)
    flat = volume.reshape(-1)
    if method in ("decider", "trilinear"):
        key = _decided_keys(flat, level, case_of, base, strides)
        if method == "trilinear":
            key = _tunnel_keys(flat, level, base, key, strides)[0]
        return key
    return case_of.astype(np.int64)


# --------------------------------------------------------------------------- the mesh


def _triangles(key, counts, table):
    """Each active cell's triangles: ``(cell, cube edges (m, 3))``."""
    n_tri = counts[key]
    cell = np.repeat(np.arange(len(key)), n_tri)
    slot = np.arange(len(cell)) - np.repeat(np.cumsum(n_tri) - n_tri, n_tri)
    return cell, table[key[cell], slot]


_CROSSED = np.array([[(case >> int(a) & 1) != (case >> int(b) & 1) for a, b in EDGES]
                     for case in range(256)])


def _cell_vertices(vertices, case_of, base, strides):
    """``(c, 12)``: the vertex on each cube edge of each active cell, -1 if none.

    Column ``e`` holds every vertex at most once: the four cells around a
    grid edge see it as four different cube edges.
    """
    numbers = np.full((len(base), 12), -1, dtype=np.int64)
    crossed = _CROSSED[case_of]
    start = CORNERS[EDGES[:, 0]] @ strides
    for e in range(12):
        cells = np.flatnonzero(crossed[:, e])
        numbers[cells, e] = vertices.of(base[cells] + start[e], e // 4)
    return numbers


def _edge_vertices(vertices, base, cube_edges, strides):
    """Vertex numbers of cube edges ``cube_edges`` of cells ``base`` (any shape)."""
    start = (CORNERS[EDGES[:, 0]] @ strides)[cube_edges % 12]
    return vertices.of(base + start, cube_edges % 12 // 4)


def _positions(volume, level, vertices):
    """Grid coordinates of each edge vertex: the linear interpolant's zero."""
    flat = volume.reshape(-1)
    strides = _strides(volume.shape)
    v0 = flat[vertices.point].astype(np.float64)
    v1 = flat[vertices.point + strides[vertices.axis]].astype(np.float64)
    grid = vertices.coords.T.astype(np.float64)
    t = (float(level) - v0) / (v1 - v0)
    grid[np.arange(len(grid)), vertices.axis] += t
    return grid, t


def _inner_positions(grid, vertices, base, key, inside, ids, strides):
    """Positions of the vertices inside cells: means of edge vertices."""
    slot, cell = np.divmod(ids, len(base))
    ring = inside[key[cell], slot]                      # (c, 12)
    rows = _edge_vertices(vertices, base[cell][:, None], np.maximum(ring, 0), strides)
    weights = (ring >= 0).astype(np.float64)
    mean = np.einsum("cr,crd->cd", weights, grid[rows])
    return mean / weights.sum(1)[:, None]


def _extract(volume, level, method):
    """The mesh of ``{volume = level}`` in grid coordinates.

    Returns ``(grid, faces, cell, base, n_edge)``: vertex positions in grid
    units ``(n, 3)``, faces ``(m, 3)`` (normals toward increasing values),
    each face's cell (an index into ``base``), the flat grid index of
    corner 0 of every active cell, and how many of the vertices lie on grid
    edges (the first ones; the others are inside cells).
    """
    found, case_of, base = _active(volume, level)
    vertices = _Vertices(volume.shape, *found)
    strides = _strides(volume.shape)
    table, counts, inside = _padded_table(method)
    key = _keys(volume, level, method, case_of, base)
    cell, cube_edges = _triangles(key, counts, table)
    numbers = _cell_vertices(vertices, case_of, base, strides)
    faces = numbers.reshape(-1)[cell[:, None] * 12 + np.minimum(cube_edges, 11)]
    grid, t = _positions(volume, level, vertices)
    row, col = np.nonzero(cube_edges >= CENTRE)
    inner_cells = np.zeros(0, dtype=np.int64)
    if len(row):            # vertices inside cells, numbered after the edges'
        ids = (cube_edges[row, col] - CENTRE) * len(base) + cell[row]
        ids, number = np.unique(ids, return_inverse=True)
        faces[row, col] = vertices.count + number
        inner = _inner_positions(grid, vertices, base, key, inside, ids, strides)
        grid = np.concatenate([grid, inner])
        inner_cells = ids % len(base)
    return _Mesh(grid, faces, cell, base, vertices, t, inner_cells, numbers)


class _Mesh(NamedTuple):
    """What :func:`_extract` finds (grid units; faces toward increasing values)."""

    grid: np.ndarray          # (n, 3) vertex positions, edge vertices first
    faces: np.ndarray         # (m, 3)
    cell: np.ndarray          # (m,) each face's active cell
    base: np.ndarray          # (c,) flat grid index of each active cell's corner 0
    vertices: _Vertices       # the edge vertices' numbering
    t: np.ndarray             # (e,) each edge vertex's parameter along its edge
    inner_cells: np.ndarray   # (n - e,) the active cell of each vertex inside a cell
    numbers: np.ndarray       # (c, 12) the vertex on each cube edge of each cell, or -1


def _gradients(volume, vertices, t):
    """The gradient (central differences, one-sided at the volume's faces)
    at each edge vertex, linear along its edge; grid units, shape (e, 3)."""
    flat, shape = volume.reshape(-1), np.array(volume.shape)
    strides = _strides(volume.shape)
    far = vertices.coords.copy()
    far[vertices.axis, np.arange(vertices.count)] += 1
    inside = (vertices.coords.min(axis=0) >= 1) & \
        ((far - (shape[:, None] - 2)).max(axis=0) <= 0)
    gradient = np.empty((vertices.count, 3), dtype=volume.dtype)
    rows = np.flatnonzero(inside)       # most: central differences, no checks
    p = vertices.point[rows]
    q = p + strides[vertices.axis[rows]]
    w = t[rows].astype(volume.dtype)
    gradient[rows] = np.stack([(1 - w) * (flat[p + s] - flat[p - s])
                               + w * (flat[q + s] - flat[q - s]) for s in strides], axis=1)
    gradient[rows] *= 0.5
    rows = np.flatnonzero(~inside)      # at the volume's faces: one-sided too
    ends = ((vertices.point[rows], vertices.coords[:, rows], 1.0 - t[rows]),
            (vertices.point[rows] + strides[vertices.axis[rows]], far[:, rows], t[rows]))
    for a in range(3):
        total = np.zeros(len(rows))
        for point, coords, weight in ends:
            up, down = coords[a] < shape[a] - 1, coords[a] > 0
            step = flat[point + up * strides[a]].astype(np.float64) \
                - flat[point - down * strides[a]]
            total += weight * step / (up.astype(np.float64) + down)
        gradient[rows, a] = total
    return gradient


def _spreads(volume, base):
    """Max minus min of each cell's eight corner values."""
    flat, offsets = volume.reshape(-1), CORNERS @ _strides(volume.shape)
    low = high = flat[base]
    for offset in offsets[1:]:
        sample = flat[base + offset]
        low, high = np.minimum(low, sample), np.maximum(high, sample)
    return (high - low).astype(np.float32)


def _edge_values(volume, mesh, used):
    """Per edge vertex, the largest spread of the used cells around its edge."""
    spread = np.where(used, _spreads(volume, mesh.base), np.float32(0))
    values = np.zeros(mesh.vertices.count, dtype=np.float32)
    spread3 = np.repeat(spread, 3)
    for r in range(4):              # cube edges r, 4 + r, 8 + r: no vertex twice
        ids = mesh.numbers[:, r::4].reshape(-1)
        rows = np.flatnonzero(ids >= 0)
        ids = ids[rows]
        values[ids] = np.maximum(values[ids], spread3[rows])
    return values






def _cube_indices(volume, level):
    """The case index of every cell, shape ``(nx - 1, ny - 1, nz - 1)``."""
    nx, ny, nz = volume.shape
    cases = _case_words(volume, level).view(np.uint8)[:volume.size].reshape(nx, ny, nz)
    return cases[:-1, :-1, :-1]


def _corner_indices(base, shape):
    """Grid indices ``(i, j, k)`` from flat indices, shape (m, 3)."""
    return np.stack(np.unravel_index(base, shape), axis=1).astype(np.int64)


def _decided_cells(volume, level):
    """``(key, base)``: decided table keys and corner 0 of every active cell."""
    _, case_of, base = _active(volume, level)
    strides = _strides(volume.shape)
    return _decided_keys(volume.reshape(-1), level, case_of, base, strides), base, strides


def _tunnel_cells(volume, level):
    """Flat corner 0 of the cells where a tube joins two patches."""
    key, base, strides = _decided_cells(volume, level)
    _, cells = _tunnel_keys(volume.reshape(-1), level, base, key, strides)
    return base[cells]

