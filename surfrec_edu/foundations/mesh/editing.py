"""Editing triangle meshes: cleaning, unreferenced vertices, splitting, joining.

:func:`clean` is what to run on a mesh from another tool before measuring
it: it removes triangles that repeat a vertex (scikit-image's marching cubes
writes them by default, Open3D keeps them), duplicate triangles, and
vertices no face uses, and says what it removed.
"""

import warnings
from typing import NamedTuple

import numpy as np

from ._core import DegenerateFacesWarning, Mesh, collapsed, mesh_args
from .topology import corner_fans, unique_pairs

__all__ = [
    "CleanReport",
    "clean",
    "remove_unreferenced",
    "split_nonmanifold_vertices",
    "concatenate",
]


class CleanReport(NamedTuple):
    """What :func:`clean` removed.

    Attributes
    ----------
    collapsed_faces : int
        Triangles that repeated a vertex (``[a, a, b]``).
    duplicate_faces : int
        Triangles on the same three vertices as an earlier one (in either
        orientation); the first is kept.
    unreferenced_vertices : int
        Vertices that no remaining face uses.
    face_index : ndarray of int64, shape (m',)
        For each kept face, its row in the input.
    vertex_index : ndarray of int64, shape (n',)
        For each kept vertex, its row in the input.
    """

    collapsed_faces: int
    duplicate_faces: int
    unreferenced_vertices: int
    face_index: np.ndarray
    vertex_index: np.ndarray


def clean(vertices, faces=None, *, warn=False):
    """Remove collapsed and duplicate faces and unreferenced vertices.

    The cleaning trimesh does by default on loading (``process=True`` with
    ``validate=True``), minus vertex merging: vertices at the same position
    stay separate, since they may be meant to (a seam, a crack).

    Parameters
    ----------
    vertices : array_like, shape (n, 3), or Mesh
    faces : array_like, shape (m, 3), optional
        Omitted when ``vertices`` is a :class:`Mesh` or a pair. Faces may
        repeat vertices.
    warn : bool, optional
        Also emit a :class:`DegenerateFacesWarning` when something was
        removed.

    Returns
    -------
    vertices : ndarray of float64, shape (n', 3)
        The vertices that kept faces use, in their original order.
    faces : ndarray of int64, shape (m', 3)
        The kept faces, in their original order, renumbered.
    report : CleanReport
        How many of each were removed, and the kept rows.

    Examples
    --------
    >>> v = np.eye(3).tolist() + [[9, 9, 9]]
    >>> v, f, report = clean(v, [[0, 1, 2], [0, 0, 1], [2, 1, 0]])
    >>> f.tolist(), report[:3]
    ([[0, 1, 2]], (1, 1, 1))
    """
    vertices, faces = mesh_args(vertices, faces)
    bad = collapsed(faces)
    keep = np.flatnonzero(~bad)
    _, first = np.unique(np.sort(faces[keep], axis=1), axis=0,
                         return_index=True)
    kept = keep[np.sort(first)]
    used, inverse = np.unique(faces[kept], return_inverse=True)
    report = CleanReport(int(bad.sum()), len(keep) - len(kept),
                         len(vertices) - len(used), kept.astype(np.int64),
                         used.astype(np.int64))
    if warn and (report.collapsed_faces or report.duplicate_faces):
        warnings.warn(
            f"clean removed {report.collapsed_faces} triangle(s) repeating a "
            f"vertex and {report.duplicate_faces} duplicate triangle(s)",
            DegenerateFacesWarning, stacklevel=2)
    faces = inverse.reshape(-1, 3).astype(np.int64)
    return vertices[used], faces, report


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
    vertices, faces = mesh_args(vertices, faces)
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
    vertices, faces = mesh_args(vertices, faces)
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
        v, f = mesh_args(item)
        vertices.append(v)
        faces.append(f + offset)
        offset += len(v)
    if not vertices:
        return Mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64))
    return Mesh(np.concatenate(vertices), np.concatenate(faces))
