"""Geometry of triangle meshes: normals, areas, quality, volume, surface samples.

Triangles that repeat a vertex are accepted as they are: zero area, zero
normal (they change no sum here).
"""

import numpy as np

from ..._validation import as_integer
from ._core import mesh_args, volume_terms

__all__ = [
    "face_normals",
    "vertex_normals",
    "face_areas",
    "surface_area",
    "triangle_quality",
    "signed_volume",
    "sample_surface",
]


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
    vertices, faces = mesh_args(vertices, faces)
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
    vertices, faces = mesh_args(vertices, faces)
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
    vertices, faces = mesh_args(vertices, faces)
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
    vertices, faces = mesh_args(vertices, faces)
    return float(volume_terms(vertices, faces).sum())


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
    vertices, faces = mesh_args(vertices, faces)
    n = as_integer(n, "n", minimum=0)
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
