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

import numpy as np

from .marching_cubes_tables import (CENTRE, CORNERS, EDGES, ambiguous_faces,
                                    decider_joins, decider_table, face_choices, case_table)
from .marching_cubes_tunnels import interior_joins, surface_patches, tunnel_table

__all__ = []

_AMBIGUITY = np.array([sum(1 << f for f in ambiguous_faces(case)) for case in range(256)],
                      dtype=np.int64)
_ALL = np.uint64(0xFFFFFFFFFFFFFFFF)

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


def _shift(words, d):
    """Words whose byte ``g`` is byte ``g + d`` of ``words`` (zeros past the end)."""
    q, r = divmod(int(d), 8)
    out = np.zeros_like(words)
    n = len(words)
    if r == 0:
        out[:n - q] = words[q:]
    else:
        low, high = np.uint64(8 * r), np.uint64(64 - 8 * r)
        out[:n - q - 1] = (words[q:n - 1] >> low) | (words[q + 1:] << high)
        out[n - q - 1] = words[n - 1] >> low
    return out


def _case_words(positive):
    """Byte ``g``: the case of the cell with corner 0 at flat grid point ``g``."""
    n = positive.size
    s = np.zeros(-(-n // 8) + 1, dtype=np.uint64)
    s.view(np.uint8)[:n] = positive.reshape(-1).view(np.uint8)
    _, ny, nz = positive.shape
    a = s | (_shift(s, ny * nz) << np.uint64(1))     # bits 0-1: axis 0
    b = a | (_shift(a, nz) << np.uint64(2))          # bits 0-3: axes 0, 1
    return b | (_shift(b, 1) << np.uint64(4))        # bits 0-7


def _candidates(positive):
    """The grid points of the words that may hold an active cell or a crossed edge.

    Returns ``(points, cases, coords)``: flat indices (sorted), their case
    bytes, and their grid coordinates ``(3, p)``; all the points of each
    candidate word, in word order, so point ``8 w + b`` of candidate word
    ``w`` is row ``8 w + b``.
    """
    words = _case_words(positive)
    candidate = np.flatnonzero((words != 0) & (words != _ALL))
    cases = words[candidate].view(np.uint8)
    points = (candidate[:, None] * 8 + np.arange(8)).reshape(-1)
    coords = np.array(np.unravel_index(np.minimum(points, positive.size - 1), positive.shape))
    coords[:, points >= positive.size] = -1
    return candidate, points, cases, coords


class _Vertices:
    """The vertex number of every crossed grid edge, and where it lies."""

    def __init__(self, positive, candidate, points, cases, coords):
        shape = np.array(positive.shape)[:, None]
        c = cases.astype(np.int64)
        crossed = np.stack([((c ^ (c >> (1 << a))) & 1 == 1) & (coords[a] >= 0)
                            & (coords[a] < shape[a] - 1) for a in range(3)], axis=1)
        self.number = np.cumsum(crossed.reshape(-1)) - 1     # (8 w + b) * 3 + a
        which = np.flatnonzero(crossed.reshape(-1))
        self.point, self.axis = points[which // 3], which % 3
        self.row = np.empty(-(-positive.size // 8) + 1, dtype=np.int64)
        self.row[candidate] = np.arange(len(candidate))
        self.count = len(which)

    def of(self, point, axis):
        """Vertex numbers of the edges along ``axis`` starting at ``point``."""
        row = self.row[point >> 3] * 8 + (point & 7)
        return self.number[row * 3 + axis]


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


def _active(volume, level, positive):
    """``(case_of, base, key_inputs)`` of the active cells, from the candidates."""
    candidate, points, cases, coords = _candidates(positive)
    shape = np.array(volume.shape)[:, None]
    inner = ((cases - np.uint8(1)) < 254) & (coords >= 0).all(axis=0) & \
        (coords < shape - 1).all(axis=0)
    return (candidate, points, cases, coords), cases[inner], points[inner]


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
    grid = np.array(np.unravel_index(vertices.point, volume.shape), dtype=np.float64).T
    grid[np.arange(len(grid)), vertices.axis] += (float(level) - v0) / (v1 - v0)
    return grid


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
    positive = volume > level
    found, case_of, base = _active(volume, level, positive)
    vertices = _Vertices(positive, *found)
    strides = _strides(volume.shape)
    table, counts, inside = _padded_table(method)
    key = _keys(volume, level, method, case_of, base)
    cell, cube_edges = _triangles(key, counts, table)
    faces = _edge_vertices(vertices, base[cell][:, None], cube_edges, strides)
    grid = _positions(volume, level, vertices)
    row, col = np.nonzero(cube_edges >= CENTRE)
    if len(row):            # vertices inside cells, numbered after the edges'
        ids = (cube_edges[row, col] - CENTRE) * len(base) + cell[row]
        ids, number = np.unique(ids, return_inverse=True)
        faces[row, col] = vertices.count + number
        inner = _inner_positions(grid, vertices, base, key, inside, ids, strides)
        grid = np.concatenate([grid, inner])
    return grid, faces, cell, base, vertices.count


def _cube_indices(positive):
    """The case index of every cell, shape ``(nx - 1, ny - 1, nz - 1)``."""
    nx, ny, nz = positive.shape
    cases = _case_words(positive).view(np.uint8)[:positive.size].reshape(nx, ny, nz)
    return cases[:-1, :-1, :-1]


def _corner_indices(base, shape):
    """Grid indices ``(i, j, k)`` from flat indices, shape (m, 3)."""
    return np.stack(np.unravel_index(base, shape), axis=1).astype(np.int64)


def _decided_cells(volume, level):
    """``(key, base)``: decided table keys and corner 0 of every active cell."""
    positive = volume > level
    _, case_of, base = _active(volume, level, positive)
    strides = _strides(volume.shape)
    return _decided_keys(volume.reshape(-1), level, case_of, base, strides), base, strides


def _tunnel_cells(volume, level):
    """Flat corner 0 of the cells where a tube joins two patches."""
    key, base, strides = _decided_cells(volume, level)
    _, cells = _tunnel_keys(volume.reshape(-1), level, base, key, strides)
    return base[cells]

