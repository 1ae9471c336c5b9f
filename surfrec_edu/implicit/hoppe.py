"""Hoppe et al.'s signed distance to tangent planes (SIGGRAPH 1992).

The first general method for unorganised points [1]_ builds a *signed
distance function* from the samples alone and hands its zero set to marching
cubes. Each sample ``p_i`` gets a **tangent plane**: a centre ``o_i`` (the
centroid of its ``k`` nearest neighbours) and a unit normal ``n_i`` (the
direction in which that neighbourhood is thinnest, by principal component
analysis), with the signs of the normals made consistent by propagation
along a minimum spanning tree (:mod:`surfrec_edu.normals`). For a query
point ``x`` with nearest centre ``o_i``,

    f(x) = (x - o_i) . n_i,

the signed distance from ``x`` to the tangent plane of ``o_i``: negative
inside, positive outside. Far from the data the value means nothing, so it
is *undefined* (NaN here) where the foot of the perpendicular,
``z = x - f(x) n_i``, is farther than ``radius`` from every sample (Hoppe's
``rho + delta``: sampling density plus noise).

The function is piecewise linear: linear inside each Voronoi cell of the
centres, with a kink (and in general a small jump) on every cell wall. On a
grid, only the voxels of a narrow band around the samples are evaluated;
:func:`extract_surface` runs marching cubes and drops every triangle of a
cell with an undefined corner, so no spurious sheet appears far from the
data, and a closed sample gives a closed mesh.

References
----------
.. [1] H. Hoppe, T. DeRose, T. Duchamp, J. McDonald and W. Stuetzle,
   "Surface reconstruction from unorganized points", SIGGRAPH 1992, 71-78.
"""

from typing import NamedTuple

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from ..scans import marching_cubes as _mc
from ..foundations import normals as _normals
from ._grid import band_voxels
from .._validation import as_integer, as_points, as_positive

__all__ = [
    "TangentPlanes",
    "Grid",
    "sample_spacing",
    "tangent_planes",
    "plane_distance",
    "signed_distance",
    "grid_box",
    "signed_distance_grid",
    "extract_surface",
    "reconstruct",
]


class TangentPlanes(NamedTuple):
    """Hoppe's tangent planes: ``centers`` (n, d), unit ``normals`` (n, d)."""

    centers: np.ndarray
    normals: np.ndarray


class Grid(NamedTuple):
    """A function sampled on a grid; unpacks as ``values, spacing, origin``.

    ``values`` (nx, ny, nz) is NaN where the function is undefined,
    ``spacing`` (3,) the step along each axis, ``origin`` (3,) the position of
    ``values[0, 0, 0]``.
    """

    values: np.ndarray
    spacing: np.ndarray
    origin: np.ndarray


# ------------------------------------------------------------ input checks


def _check_points(points, *, dim=(2, 3), name="points"):
    points = as_points(points, dim=dim, name=name, min_points=1)
    return points


def _estimate_oriented_normals(points, k):
    """PCA normals oriented by minimum spanning tree propagation (3D only)."""
    if points.shape[1] != 3:
        raise ValueError("normals can be estimated for 3D points only; "
                         "pass normals for 2D data")
    return _normals.estimate_oriented_normals(points, k)


# --------------------------------------------------------- building blocks


def sample_spacing(points):
    """The median distance from a sample to its nearest other sample.

    Parameters
    ----------
    points : array_like, shape (n, d)
        At least 2 distinct points.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        If there are fewer than 2 points, or all of them coincide.

    Examples
    --------
    >>> sample_spacing([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]])
    1.0
    """
    points = as_points(points, min_points=2)
    distance, _ = cKDTree(points).query(points, k=2)
    spacing = float(np.median(distance[:, 1]))
    if spacing <= 0:
        spacing = float(distance[:, 1].max())
    if spacing <= 0:
        raise ValueError("all points coincide: the sample spacing is zero")
    return spacing


def tangent_planes(points, normals=None, *, k=12, center="centroid"):
    """Hoppe's tangent plane of every sample: a centre and an oriented normal.

    Parameters
    ----------
    points : array_like, shape (n, d)
        Samples, ``d = 2`` or ``3``.
    normals : array_like, shape (n, d), optional
        Oriented normals (normalised here). When omitted (3D only), PCA
        normals of the ``k`` nearest neighbours, oriented by minimum spanning
        tree propagation (:func:`surfrec_edu.normals.orient_normals`).
    k : int, optional
        Neighbourhood size for the centroids and the normal estimation.
    center : {"centroid", "sample"}, optional
        ``"centroid"`` (Hoppe's choice): the centre ``o_i`` is the centroid
        of the ``k`` nearest neighbours of ``p_i``, which averages noise
        away. ``"sample"``: ``o_i = p_i``.

    Returns
    -------
    TangentPlanes
        ``(centers (n, d), normals (n, d))``.

    Raises
    ------
    TypeError
        If ``k`` is not an integer.
    ValueError
        For bad points or normals (shape, NaN, zero length), ``k < 3``, an
        unknown ``center``, or too few points to estimate normals.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> plane = np.c_[rng.random((100, 2)), np.zeros(100)]
    >>> up = np.tile([0.0, 0.0, 1.0], (100, 1))
    >>> centers, n = tangent_planes(plane, up, k=8)
    >>> bool(np.allclose(centers[:, 2], 0.0))
    True
    """
    points = _check_points(points)
    k = as_integer(k, "k", minimum=3)
    if center not in ("centroid", "sample"):
        raise ValueError(
            f"center must be 'centroid' or 'sample', got {center!r}")
    if normals is None:
        normals = _estimate_oriented_normals(points, k)
    else:
        normals = _normals.unit_normals(normals, len(points),
                                        dim=points.shape[1])
    if center == "sample" or len(points) == 1:
        return TangentPlanes(points.copy(), normals)
    k = min(k, len(points))
    _, neighbours = cKDTree(points).query(points, k=k)
    return TangentPlanes(points[neighbours].mean(axis=1), normals)


def plane_distance(query, points, planes, radius, max_distance=np.inf):
    """Nearest centre, distance to its plane; NaN where undefined."""
    centers, normals = planes
    point_tree = cKDTree(points)
    _, nearest = cKDTree(centers).query(query)
    n = normals[nearest]
    f = np.einsum("ij,ij->i", query - centers[nearest], n)
    foot = query - f[:, None] * n                 # on the tangent plane
    gap, _ = point_tree.query(foot, distance_upper_bound=radius)
    defined = np.isfinite(gap)          # the foot is near the data (Hoppe)
    if np.isfinite(max_distance):       # and so is the query point itself
        near, _ = point_tree.query(query,
                                   distance_upper_bound=max_distance)
        defined &= np.isfinite(near)
    return np.where(defined, f, np.nan), nearest


def signed_distance(query, points, normals=None, *, k=12, center="centroid", radius=None,
                    max_distance=None, return_index=False):
    """Hoppe's signed distance: to the tangent plane of the nearest centre.

    ``f(x) = (x - o_i) . n_i`` for the centre ``o_i`` nearest to ``x``,
    undefined (NaN) where the foot ``x - f(x) n_i`` is farther than
    ``radius`` from every sample (Hoppe's test, which catches points beyond
    the boundary of open data) or ``x`` itself is farther than
    ``max_distance`` from every sample (far from the data, where a
    tangent plane says nothing).

    Parameters
    ----------
    query : array_like, shape (m, d)
        Where to evaluate.
    points : array_like, shape (n, d)
        The samples (``d = 2`` or ``3``).
    normals : array_like, shape (n, d), optional
        Oriented normals; estimated and oriented when omitted (3D only).
    k : int, optional
        Neighbourhood size of the centroids (and of the normal estimation).
    center : {"centroid", "sample"}, optional
        See :func:`tangent_planes`.
    radius : float, optional
        Hoppe's ``rho + delta``; by default twice :func:`sample_spacing`.
    max_distance : float, optional
        By default ``3 * radius``; ``numpy.inf`` for no limit.
    return_index : bool, optional
        Also return the index of the nearest centre of each query point (its
        Voronoi cell).

    Returns
    -------
    f : ndarray of float64, shape (m,)
        Negative inside, positive outside (for outward normals); NaN where
        undefined.
    index : ndarray of int64, shape (m,)
        Only with ``return_index``.

    Raises
    ------
    TypeError, ValueError
        For bad input, as :func:`tangent_planes`; if the query does not have
        the points' dimension; if ``radius`` is not positive.

    Examples
    --------
    >>> t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    >>> circle = np.c_[np.cos(t), np.sin(t)]
    >>> f = signed_distance([[0.0, 0.9], [0.0, 1.05], [0.0, 9.0]], circle, circle,
    ...                     center="sample")
    >>> np.round(f, 3).tolist()
    [-0.1, 0.05, nan]
    """
    points = _check_points(points)
    query = _check_points(query, dim=points.shape[1], name="query")
    radius = as_positive(radius, "radius", allow_none=True)
    if max_distance is not None and not max_distance == np.inf:
        max_distance = as_positive(max_distance, "max_distance", allow_none=True)
    planes = tangent_planes(points, normals, k=k, center=center)
    if radius is None:
        radius = 2.0 * sample_spacing(points) if len(points) > 1 else np.inf
    if max_distance is None:
        max_distance = 3.0 * radius
    f, nearest = plane_distance(query, points, planes, radius, max_distance)
    return (f, nearest.astype(np.int64)) if return_index else f


def grid_box(points, resolution, *, margin=0.1):
    """A grid of cubic cells around points: ``(shape, spacing, origin)``.

    The points' bounding box grown by ``margin`` times its longest side on
    every side, with ``resolution`` samples along the longest side.

    Parameters
    ----------
    points : array_like, shape (n, 3)
    resolution : int
        At least 4.
    margin : float, optional
        Non-negative.

    Returns
    -------
    shape : tuple of 3 int
    spacing : ndarray, shape (3,)
    origin : ndarray, shape (3,)

    Raises
    ------
    ValueError
        If ``resolution < 4``, the margin is negative, or the points span no
        length.

    Examples
    --------
    >>> shape, spacing, origin = grid_box([[0, 0, 0], [1, 1, 0.5]], 11, margin=0.0)
    >>> shape, float(spacing[0])
    ((11, 11, 6), 0.1)
    """
    points = as_points(points, dim=3)
    resolution = as_integer(resolution, "resolution", minimum=4)
    if not (np.isscalar(margin) and margin >= 0):
        raise ValueError(f"margin must be a non-negative number, got {margin!r}")
    low, high = points.min(axis=0), points.max(axis=0)
    size = (high - low).max()
    if not size > 0:
        raise ValueError("the points span no length: cannot place a grid around them")
    low, high = low - margin * size, high + margin * size
    step = (high - low).max() / (resolution - 1)
    shape = np.maximum(np.ceil((high - low) / step - 1e-9).astype(int) + 1, 2)
    origin = 0.5 * (low + high) - 0.5 * step * (shape - 1)
    return tuple(int(s) for s in shape), np.full(3, step), origin


def signed_distance_grid(points, normals=None, *, resolution=64, k=12,
                         center="centroid", radius=None, band=None,
                         margin=0.1):
    """Hoppe's signed distance on a grid, evaluated in a narrow band only.

    Parameters
    ----------
    points : array_like, shape (n, 3)
    normals : array_like, shape (n, 3), optional
        Oriented normals; estimated and oriented when omitted.
    resolution : int, optional
        Samples along the longest side of the grid (at least 4).
    k, center, radius
        As :func:`signed_distance`.
    band : float, optional
        Evaluate only within this distance of a sample (the
        ``max_distance`` of :func:`signed_distance`). By default
        ``sqrt(3) h + radius`` for the grid step ``h``: every corner of a
        cell that the zero set crosses is within ``sqrt(3) h`` of the zero
        set, and the zero set within ``radius`` of a sample, so every such
        cell has all eight corners evaluated.
    margin : float, optional
        As :func:`grid_box`.

    Returns
    -------
    Grid
        ``(values, spacing, origin)``; ``values`` NaN outside the band and
        where Hoppe's function is undefined.

    Raises
    ------
    TypeError, ValueError
        For bad input (see :func:`signed_distance`), ``resolution < 4``.

    Examples
    --------
    >>> from surfrec_edu import datasets
    >>> p, n = datasets.ellipsoid().sample(600, seed=0)
    >>> values, spacing, origin = signed_distance_grid(p, n, resolution=24)
    >>> bool(np.nanmin(values) < 0 < np.nanmax(values))
    True
    """
    points = _check_points(points, dim=3)
    resolution = as_integer(resolution, "resolution", minimum=4)
    radius = as_positive(radius, "radius", allow_none=True)
    band = as_positive(band, "band", allow_none=True)
    planes = tangent_planes(points, normals, k=k, center=center)
    shape, spacing, origin = grid_box(points, resolution, margin=margin)
    if radius is None:
        radius = 2.0 * sample_spacing(points)
    if band is None:
        band = np.sqrt(3.0) * spacing[0] + radius
    voxels = band_voxels(points, shape, spacing, origin, band)
    index = np.stack(np.unravel_index(voxels, shape), axis=1)
    values = np.full(int(np.prod(shape)), np.nan)
    # the band is the cut-off far from the data: no second one
    values[voxels], _ = plane_distance(origin + spacing * index, points, planes,
                                  radius)
    return Grid(values.reshape(shape), spacing, origin)


def extract_surface(values, spacing=(1.0, 1.0, 1.0),
                    origin=(0.0, 0.0, 0.0), *, level=0.0):
    """Marching cubes on a grid with undefined (NaN) values.

    Undefined voxels are filled with a positive value larger than any
    defined one, marching cubes runs on the filled grid, and every triangle
    in a cell with an undefined corner is dropped, as Hoppe et al. do: no
    surface is made where the function is not known.

    Parameters
    ----------
    values : array_like, shape (nx, ny, nz)
        NaN where undefined.
    spacing, origin : array_like, shape (3,)
        As :func:`surfrec_edu.scans.marching_cubes.isosurface`.
    level : float, optional

    Returns
    -------
    vertices : ndarray, shape (p, 3)
    faces : ndarray of int64, shape (q, 3)
        Normals toward increasing values (outward for a signed distance).

    Raises
    ------
    ValueError
        If the grid is not 3D or smaller than 2 x 2 x 2.

    Examples
    --------
    >>> x = np.linspace(-1, 1, 21)
    >>> X, Y, Z = np.meshgrid(x, x, x, indexing="ij")
    >>> r = np.sqrt(X**2 + Y**2 + Z**2)
    >>> f = np.where(r < 0.8, r - 0.5, np.nan)          # undefined far away
    >>> v, t = extract_surface(f, x[1] - x[0], (-1, -1, -1))
    >>> from surfrec_edu import mesh
    >>> on_sphere = np.allclose(np.linalg.norm(v, axis=1), 0.5, atol=0.02)
    >>> bool(mesh.is_closed(t)), bool(on_sphere)
    (True, True)
    """
    values = np.asarray(values, dtype=np.float64)
    if values.ndim != 3 or min(values.shape) < 2:
        raise ValueError("values must be a 3D grid of at least 2 x 2 x 2, "
                         f"got shape {values.shape}")
    spacing = np.broadcast_to(np.asarray(spacing, dtype=float), (3,))
    origin = np.broadcast_to(np.asarray(origin, dtype=float), (3,))
    undefined = ~np.isfinite(values)
    empty = np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    if undefined.all():
        return empty
    top = np.abs(values[~undefined] - level).max()
    filled = np.where(undefined, level + 2.0 * top + 1.0, values)
    vertices, faces = _mc.isosurface(filled, level, spacing=spacing,
                                         origin=origin)
    if len(faces) == 0 or not undefined.any():
        return vertices, faces
    # A cell is unknown if any of its eight corners is undefined.
    nx, ny, nz = values.shape
    unknown = np.zeros((nx - 1, ny - 1, nz - 1), dtype=bool)
    for c in range(8):
        i, j, l = c & 1, (c >> 1) & 1, (c >> 2) & 1
        unknown |= undefined[i:nx - 1 + i, j:ny - 1 + j, l:nz - 1 + l]
    # the cell of a triangle: the one containing its centroid
    centroid = vertices[faces].mean(axis=1)
    cell = np.floor((centroid - origin) / spacing).astype(np.int64)
    cell = np.clip(cell, 0, np.array(unknown.shape) - 1)
    keep = ~unknown[cell[:, 0], cell[:, 1], cell[:, 2]]
    if keep.all():
        return vertices, faces
    faces = faces[keep]
    if len(faces) == 0:
        return empty
    used, inverse = np.unique(faces, return_inverse=True)
    return vertices[used], inverse.reshape(faces.shape).astype(np.int64)


def reconstruct(points, normals=None, resolution=64, *, k=12,
                center="centroid", radius=None, band=None, margin=0.1):
    """Hoppe et al.'s method: tangent planes, signed distance, marching cubes.

    Parameters
    ----------
    points : array_like, shape (n, 3)
    normals : array_like, shape (n, 3), optional
        Oriented normals; when omitted, PCA normals of the ``k`` nearest
        neighbours oriented by minimum spanning tree propagation.
    resolution : int, optional
        Grid samples along the longest side of the bounding box (at least 4).
    k, center, radius, band, margin
        As :func:`signed_distance_grid`.

    Returns
    -------
    vertices : ndarray of float64, shape (p, 3)
    faces : ndarray of int64, shape (q, 3)
        Outward-facing triangles of the zero set; closed on a dense enough
        sample of a closed surface, open where the data has holes.

    Raises
    ------
    TypeError, ValueError
        For bad input: see :func:`signed_distance_grid`; in particular no
        normals and fewer than ``k`` points, NaN or zero-length normals,
        ``resolution < 4``.

    Examples
    --------
    >>> from surfrec_edu import datasets, mesh
    >>> p, n = datasets.ellipsoid().sample(800, seed=0)
    >>> vertices, faces = reconstruct(p, n, resolution=32)
    >>> bool(mesh.is_closed(faces)), int(mesh.euler_characteristic(faces))
    (True, 2)
    """
    values, spacing, origin = signed_distance_grid(
        points, normals, resolution=resolution, k=k, center=center,
        radius=radius, band=band, margin=margin)
    return extract_surface(values, spacing, origin)
