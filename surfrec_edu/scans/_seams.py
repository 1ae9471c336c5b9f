"""Steps of zipping a seam: runs along a boundary loop, the facing chains of
two boundaries, and the directed edges a strip may still use.

A private helper module of :mod:`surfrec_edu.scans.zipper` (its
:func:`~surfrec_edu.scans.zipper.clip` is the algorithm the book shows).
"""

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["runs", "BoundaryIndex", "DirectedEdges"]


def runs(flags):
    """Maximal runs of True in a cyclic boolean array, as index arrays in order."""
    n = len(flags)
    if flags.all():
        return [np.arange(n)]
    shift = int(np.flatnonzero(~flags)[0])  # start just after a False
    rolled = np.roll(flags, -shift)
    runs, current = [], []
    for i, flag in enumerate(rolled):
        if flag:
            current.append((i + shift) % n)
        elif current:
            runs.append(np.array(current))
            current = []
    if current:
        runs.append(np.array(current))
    return runs


class BoundaryIndex:
    """Where each boundary vertex of one mesh sits on its loop, for finding
    the chains that face another mesh's boundary."""

    def __init__(self, loops, vertices, max_step):
        self.loops, self.max_step = loops, max_step
        self.ids = np.concatenate(loops)
        self.loop = np.concatenate([np.full(len(loop), k)
                                    for k, loop in enumerate(loops)])
        self.pos = np.concatenate([np.arange(len(loop)) for loop in loops])
        self.tree = cKDTree(vertices[self.ids])

    def facing(self, points, tolerance):
        """(piece, chain) pairs: indices into ``points`` (a boundary loop of
        the other mesh, in order) and the facing chain of this boundary."""
        distance, nearest = self.tree.query(points)
        for run in runs(distance <= tolerance):
            # Split the run where its nearest vertices leave their loop or
            # stop walking backward along it in small steps.
            near = nearest[run]
            loop_id, pos = self.loop[near], self.pos[near]
            sizes = np.array([len(self.loops[k]) for k in loop_id])
            step = (pos[:-1] - pos[1:]) % sizes[:-1]
            cut = np.flatnonzero((loop_id[:-1] != loop_id[1:])
                                 | (step > self.max_step))
            for piece in np.split(np.arange(len(run)), cut + 1):
                chain = self._chain(loop_id, pos, piece)
                if chain is not None:
                    yield run[piece], chain

    def _chain(self, loop_id, pos, piece):
        """The chain from near the piece's end back to near its start."""
        if len(piece) < 2:
            return None
        chain_loop = self.loops[loop_id[piece[0]]]
        start, stop = pos[piece[-1]], pos[piece[0]]
        length = (stop - start) % len(chain_loop) + 1
        if length > self.max_step * len(piece):
            return None
        return chain_loop[(start + np.arange(length)) % len(chain_loop)]


class DirectedEdges:
    """The directed half-edges in use near the seam: a strip triangle may use
    each at most once, so every edge keeps at most two faces, consistently
    oriented, whatever the boundaries look like."""

    def __init__(self, faces, width, loops_a, loops_b, offset):
        self.width = width
        seam_vertices = np.zeros(width, dtype=bool)
        seam_vertices[np.concatenate(loops_a)] = True
        seam_vertices[np.concatenate(loops_b) + offset] = True
        near = faces[seam_vertices[faces].any(axis=1)]
        keys = near[:, [0, 1, 2]] * width + near[:, [1, 2, 0]]
        self.half = set(keys.ravel().tolist())

    def add(self, tri, vertices, max_cross):
        """Take the triangle if its cross edges are short and its edges fresh."""
        w = self.width
        keys = [tri[0] * w + tri[1], tri[1] * w + tri[2], tri[2] * w + tri[0]]
        p = vertices[list(tri)]
        cross = np.linalg.norm(p[:2] - p[2], axis=1).max()
        if cross <= max_cross and not any(key in self.half for key in keys):
            self.half.update(keys)
            return True
        return False
