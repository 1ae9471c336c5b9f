"""Example meshes with known topology, for the tests and the chapters.

Small builders: tetrahedron, cube, octahedron, icosphere, torus, Möbius strip,
and boundaries of voxel sets such as a genus-g "pretzel". Every closed one is
oriented outward (positive signed volume).
"""

import numpy as np

from ..._validation import as_integer
from ._core import Mesh, edge_table
from .editing import remove_unreferenced

__all__ = [
    "tetrahedron_mesh",
    "cube_mesh",
    "octahedron_mesh",
    "sphere_mesh",
    "torus_mesh",
    "mobius_mesh",
    "voxel_surface",
    "pretzel_mesh",
]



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
    subdivisions = as_integer(subdivisions, "subdivisions", minimum=0)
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
        half, unique, inverse, _ = edge_table(faces)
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
    n = as_integer(n, "n", minimum=3)
    m = as_integer(m, "m", minimum=3)
    if not 0 < r < R:
        raise ValueError(f"the radii must satisfy 0 < r < R, got R={R}, r={r}")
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
    n = as_integer(n, "n", minimum=3)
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
    genus = as_integer(genus, "genus", minimum=0)
    occupied = np.ones((3, 2 * genus + 1, 1), dtype=bool)
    occupied[1, 1::2, 0] = False
    return voxel_surface(occupied, spacing=spacing)
