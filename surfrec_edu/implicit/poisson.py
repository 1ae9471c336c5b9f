"""Poisson surface reconstruction on a regular grid, solved with the FFT.

Kazhdan, Bolitho and Hoppe [1]_ look for the *indicator function* ``chi``
of the solid bounded by the surface (1 inside, 0 outside). Its gradient is
zero everywhere except on the surface, where it is the inward normal times a
delta function; so the oriented samples, spread out into a vector field
``V``, are a sampled version of ``-grad chi`` (up to smoothing). The
``chi`` whose gradient best matches ``V`` in the least-squares sense solves
the Poisson equation ``Lap chi = div V``.

This module follows Kazhdan's earlier FFT formulation [2]_ on a regular
grid rather than the adaptive octree of [1]_:

1. :func:`splat_normals`: every sample adds its normal, weighted by the area
   it stands for (:func:`sample_weights`, Kazhdan's density estimate), to
   the grid by trilinear weights. Component ``a`` of ``V`` lives on the
   faces of the grid cells (half a cell off the nodes along axis ``a``), so
   the forward difference of ``chi`` along ``a`` is compared with it
   directly.
2. :func:`solve_poisson`: the least-squares problem ``min |D chi - V|^2``
   with periodic forward differences ``D`` is diagonal in Fourier space:
   ``chi_hat = sum_a conj(d_a) V_hat_a / sum_a |d_a|^2``. An optional
   Gaussian filter of ``smoothing`` cells damps the high frequencies (the
   role of Kazhdan's B-spline splatting kernel).
3. The iso-value is the average of ``chi`` at the samples
   (:func:`iso_value`), and :func:`surfrec_edu.scans.marching_cubes.isosurface`
   extracts the surface (:func:`reconstruct`).

The grid is padded (``padding``) so that the periodic copies of the solid,
which the FFT implies, stay apart. Screening [3]_ (a point-interpolation
term) does not diagonalise in Fourier space and is not implemented.

References
----------
.. [1] M. Kazhdan, M. Bolitho and H. Hoppe, "Poisson surface
   reconstruction", Symposium on Geometry Processing 2006.
.. [2] M. Kazhdan, "Reconstruction of solid models from oriented point
   sets", Symposium on Geometry Processing 2005.
.. [3] M. Kazhdan and H. Hoppe, "Screened Poisson surface reconstruction",
   ACM Transactions on Graphics 32(3), 2013.
"""

from typing import NamedTuple

import numpy as np
import scipy.fft

from ._grid import points_and_normals
from .._validation import as_integer, as_number, as_points
from ..scans.marching_cubes import isosurface

__all__ = [
    "IndicatorGrid",
    "poisson_grid",
    "trilinear_weights",
    "interpolate",
    "sample_weights",
    "splat_normals",
    "solve_poisson",
    "iso_value",
    "indicator_function",
    "reconstruct",
]

MIN_RESOLUTION = 4


class IndicatorGrid(NamedTuple):
    """The indicator function on a grid (unpacks as a 4-tuple).

    Attributes
    ----------
    chi : ndarray of float64, shape (nx, ny, nz)
        Values at the grid nodes, scaled so that the median on the grid's
        outer faces is 0 and the average at the samples is 1/2: about 1
        inside the solid and 0 outside.
    origin : ndarray of float64, shape (3,)
        The position of node ``chi[0, 0, 0]``.
    spacing : float
        The grid step, the same along every axis.
    iso : float
        The iso-value, the average of ``chi`` at the samples (1/2 after
        scaling).
    """

    chi: np.ndarray
    origin: np.ndarray
    spacing: float
    iso: float


# --------------------------------------------------------------------------- the grid


def poisson_grid(points, resolution, *, padding=0.1):
    """The regular grid of cubic cells around a point set.

    Parameters
    ----------
    points : array_like, shape (n, 3)
    resolution : int
        Cells along the longest side of the points' bounding box (at least
        4), like ``2 ** depth`` in PoissonRecon.
    padding : float, optional
        Empty space added on every side, as a fraction of the longest side
        (PoissonRecon's ``--scale 1.1`` is about ``padding = 0.05``). The
        FFT makes the domain periodic, so some padding keeps the solid's
        copies apart.

    Returns
    -------
    origin : ndarray of float64, shape (3,)
        The position of node ``[0, 0, 0]``.
    spacing : float
        The grid step.
    shape : tuple of int
        Nodes along each axis (sizes the FFT handles quickly).

    Raises
    ------
    ValueError
        If the points are not ``(n, 3)`` finite numbers, the resolution is
        below 4 or the padding is negative.

    Examples
    --------
    >>> origin, spacing, shape = poisson_grid([[0, 0, 0], [1, 1, 0.5]], 8, padding=0.25)
    >>> float(spacing), shape
    (0.125, (15, 15, 9))
    """
    points = as_points(points, dim=3, min_points=1)
    resolution = as_integer(resolution, "resolution", minimum=MIN_RESOLUTION)
    padding = as_number(padding, "padding", low=0)
    lower, upper = points.min(axis=0), points.max(axis=0)
    size = float((upper - lower).max())
    if size <= 0:
        raise ValueError("points must not all coincide")
    spacing = size / resolution
    cells = np.ceil((upper - lower) / spacing + 2 * padding * resolution - 1e-9).astype(int)
    shape = tuple(scipy.fft.next_fast_len(int(c) + 1, real=True) for c in cells)
    centre = 0.5 * (lower + upper)
    origin = centre - 0.5 * spacing * (np.array(shape) - 1)
    return origin, spacing, shape


def trilinear_weights(coords, shape):
    """The 8 grid nodes around each point and their trilinear weights.

    Parameters
    ----------
    coords : ndarray, shape (n, 3)
        Positions in grid units (node ``[i, j, k]`` at ``(i, j, k)``).
    shape : tuple of int
        The grid's shape; indices wrap around (a periodic grid).

    Returns
    -------
    index : ndarray of int64, shape (n, 8)
        Flat indices of the corner nodes, corner ``4 dx + 2 dy + dz`` in
        column ``dx, dy, dz in {0, 1}``.
    weight : ndarray of float64, shape (n, 8)
        Non-negative, each row summing to 1: the product over the axes of
        ``1 - t`` (lower node) or ``t`` (upper node), ``t`` the fractional
        part of the coordinate.

    Examples
    --------
    >>> index, weight = trilinear_weights(np.array([[0.5, 0.0, 0.0]]), (4, 4, 4))
    >>> sorted(set(index[0, weight[0] > 0].tolist())), float(weight.max())
    ([0, 16], 0.5)
    """
    n = len(coords)
    base = np.floor(coords)
    t = coords - base
    base = base.astype(np.int64)
    nx, ny, nz = shape
    axes = []
    for a, size in enumerate(shape):                 # lower and upper node, wrapped
        lower = base[:, a] % size
        axes.append(np.stack([lower, (lower + 1) % size], axis=1))      # (n, 2)
    index = ((axes[0][:, :, None, None] * ny + axes[1][:, None, :, None]) * nz
             + axes[2][:, None, None, :]).reshape(n, 8)
    w = [np.stack([1.0 - t[:, a], t[:, a]], axis=1) for a in range(3)]
    weight = (w[0][:, :, None, None] * w[1][:, None, :, None]
              * w[2][:, None, None, :]).reshape(n, 8)
    return index, weight


def interpolate(volume, origin, spacing, points):
    """Trilinear interpolation of a grid function at points.

    Parameters
    ----------
    volume : ndarray, shape (nx, ny, nz)
    origin : array_like, shape (3,)
    spacing : float
    points : array_like, shape (n, 3)

    Returns
    -------
    values : ndarray of float64, shape (n,)
    """
    points = as_points(points, dim=3)
    coords = (points - np.asarray(origin, dtype=float)) / spacing
    index, weight = trilinear_weights(coords, volume.shape)
    return np.sum(volume.reshape(-1)[index] * weight, axis=1)


def _splat(coords, values, shape, stencil=None):
    index, weight = trilinear_weights(coords, shape) if stencil is None else stencil
    size = int(np.prod(shape))
    return np.bincount(index.ravel(), (weight * values[:, None]).ravel(),
                       minlength=size).reshape(shape)


def sample_weights(points, origin, spacing, shape, *, smoothing=1.0):
    """Kazhdan's density weighting: each sample's share of the surface area.

    The samples are splatted (as ones) onto the grid, the result is blurred
    by a Gaussian of ``smoothing + 1`` cells, and read back at each sample:
    a local count of samples per area. Its reciprocal is the area a sample
    stands for; where scans overlap and samples crowd, each counts less.

    Parameters
    ----------
    points : ndarray, shape (n, 3)
    origin, spacing, shape
        The grid, from :func:`poisson_grid`.
    smoothing : float, optional
        The blur, in cells, added to one cell.

    Returns
    -------
    weights : ndarray of float64, shape (n,)
        Positive, mean 1.
    """
    stencil = trilinear_weights((points - origin) / spacing, shape)
    density = _splat(None, np.ones(len(points)), shape, stencil)
    blur = _gaussian(shape, 1.0 + smoothing)
    density = scipy.fft.irfftn(scipy.fft.rfftn(density) * blur, s=shape)
    index, weight = stencil
    local = np.sum(density.reshape(-1)[index] * weight, axis=1)
    weights = 1.0 / np.maximum(local, 1e-12)
    return weights / weights.mean()


def splat_normals(points, normals, origin, spacing, shape, *, weights=None):
    """The vector field ``V``: weighted normals spread onto the cell faces.

    Parameters
    ----------
    points, normals : ndarray, shape (n, 3)
        Samples and their outward unit normals.
    origin, spacing, shape
        The grid, from :func:`poisson_grid`.
    weights : ndarray, shape (n,), optional
        The area each sample stands for (ones by default).

    Returns
    -------
    V : ndarray of float64, shape (3, nx, ny, nz)
        ``V[a]`` lives half a cell along axis ``a`` from the nodes (at
        ``origin + spacing * (idx + e_a / 2)``), divided by the cell volume
        so that it approximates a density of normal per volume.
    """
    if weights is None:
        weights = np.ones(len(points))
    coords = (points - origin) / spacing
    field = np.empty((3,) + tuple(shape))
    for a in range(3):
        shifted = coords.copy()
        shifted[:, a] -= 0.5          # component a lives at i + e_a / 2
        field[a] = _splat(shifted, weights * normals[:, a], shape)
    return field / spacing**3


def _frequencies(shape):
    """Cycles per sample along each axis, in ``rfftn`` layout, broadcastable."""
    f = [scipy.fft.fftfreq(shape[0]), scipy.fft.fftfreq(shape[1]), scipy.fft.rfftfreq(shape[2])]
    return (f[0][:, None, None], f[1][None, :, None], f[2][None, None, :])


def _gaussian(shape, sigma):
    """Fourier transform of a unit-mass Gaussian of ``sigma`` cells."""
    fx, fy, fz = _frequencies(shape)
    return np.exp(-2.0 * np.pi**2 * sigma**2 * (fx**2 + fy**2 + fz**2))


def solve_poisson(field, spacing, *, smoothing=1.0):
    """The grid function whose forward differences best match a field.

    Solves ``min_chi sum_a |D_a chi - G * V_a|^2`` on a periodic grid, where
    ``D_a`` is the forward difference along axis ``a`` and ``G`` a Gaussian
    of ``smoothing`` cells: its normal equations ``D^T D chi = D^T G V`` are
    the discrete Poisson equation ``Lap chi = div V``, and the FFT
    diagonalises both sides.

    Parameters
    ----------
    field : ndarray, shape (3, nx, ny, nz)
        From :func:`splat_normals`.
    spacing : float
    smoothing : float, optional
        Width of the Gaussian filter, in cells (0: none).

    Returns
    -------
    chi : ndarray of float64, shape (nx, ny, nz)
        Defined up to a constant; its mean is 0.
    """
    shape = field.shape[1:]
    freqs = _frequencies(shape)
    numerator = 0.0
    denominator = 0.0
    for a in range(3):
        # chi[i + e_a] - chi[i]  <->  (exp(2 pi i f_a) - 1) chi_hat
        d = (np.exp(2j * np.pi * freqs[a]) - 1.0) / spacing
        V_hat = scipy.fft.rfftn(field[a])
        numerator = numerator + np.conj(d) * V_hat
        denominator = denominator + np.abs(d) ** 2
    if smoothing > 0:
        numerator = numerator * _gaussian(shape, smoothing)
    denominator = np.broadcast_to(denominator, numerator.shape).copy()
    denominator[0, 0, 0] = 1.0
    numerator[0, 0, 0] = 0.0                 # chi has mean 0
    return scipy.fft.irfftn(numerator / denominator, s=shape)


def iso_value(chi, origin, spacing, points, *, weights=None):
    """The average of ``chi`` at the samples: where the surface is extracted.

    Parameters
    ----------
    chi : ndarray, shape (nx, ny, nz)
    origin, spacing
        The grid.
    points : ndarray, shape (n, 3)
    weights : ndarray, shape (n,), optional
        A weighted average (for example by :func:`sample_weights`).

    Returns
    -------
    float
    """
    values = interpolate(chi, origin, spacing, points)
    return float(np.average(values, weights=weights))


def indicator_function(points, normals=None, resolution=64, *,
                       padding=0.1, smoothing=1.0,
                       density_weighting=True, k=12):
    """The indicator function of the solid the oriented samples bound.

    Parameters
    ----------
    points : array_like, shape (n, 3)
        Samples of a closed surface (``n >= 4``).
    normals : array_like, shape (n, 3), optional
        Their outward normals (any nonzero length: normalised). Estimated
        with :func:`surfrec_edu.normals.estimate_normals` and oriented with
        :func:`surfrec_edu.normals.orient_normals` when omitted.
    resolution : int, optional
        Cells along the longest side of the bounding box (at least 4): the
        finest detail the surface can carry, and the price in time and
        memory (``resolution ** 3``).
    padding : float, optional
        Empty space on every side, as a fraction of the longest side.
    smoothing : float, optional
        Gaussian filter width in cells: larger values average away noise and
        round off detail.
    density_weighting : bool, optional
        Weight each sample by the area it stands for (:func:`sample_weights`),
        so that densely sampled or overlapping regions do not dominate.
    k : int, optional
        Neighbours for normal estimation when ``normals`` is omitted.

    Returns
    -------
    IndicatorGrid
        ``(chi, origin, spacing, iso)``; ``chi`` is about 1 inside and 0
        outside, ``iso`` is 1/2.

    Raises
    ------
    TypeError
        If the resolution is not an integer or the values are not numbers.
    ValueError
        For points or normals of the wrong shape, NaN or infinite values,
        zero-length normals, fewer than 4 points, a resolution below 4, or a
        negative padding or smoothing.

    Examples
    --------
    >>> from surfrec_edu import datasets
    >>> sample = datasets.ellipsoid().sample(2000, seed=0)
    >>> grid = indicator_function(sample.points, sample.normals, 32)
    >>> centre = interpolate(grid.chi, grid.origin, grid.spacing, [[0, 0, 0]])
    >>> bool(0.8 < centre[0] < 1.2)
    True
    """
    points, normals = points_and_normals(points, normals, k)
    resolution = as_integer(resolution, "resolution", minimum=MIN_RESOLUTION)
    smoothing = as_number(smoothing, "smoothing", low=0)
    grid = poisson_grid(points, resolution, padding=padding)
    origin, spacing, shape = grid
    if density_weighting:
        weights = sample_weights(points, *grid, smoothing=smoothing)
    else:
        weights = np.ones(len(points))
    # grad chi is the inward normal on the surface: splat -normals.
    field = splat_normals(points, -normals, *grid, weights=weights)
    chi = solve_poisson(field, spacing, smoothing=smoothing)
    iso = iso_value(chi, origin, spacing, points, weights=weights)
    # Rescale: 0 on the box's outer faces (median), 1/2 at the samples.
    faces = [chi[[0, -1]], chi[:, [0, -1]], chi[:, :, [0, -1]]]
    outside = np.median(np.concatenate([f.ravel() for f in faces]))
    chi = (chi - outside) / (2.0 * (iso - outside))
    return IndicatorGrid(chi, origin, spacing, 0.5)


def reconstruct(points, normals=None, resolution=64, *, padding=0.1,
                smoothing=1.0, density_weighting=True, k=12):
    """Poisson surface reconstruction: a closed mesh from oriented samples.

    Computes :func:`indicator_function` and extracts its level set at the
    iso-value with :func:`surfrec_edu.scans.marching_cubes.isosurface`.

    Parameters
    ----------
    points, normals, resolution, padding, smoothing, density_weighting, k
        As :func:`indicator_function`.

    Returns
    -------
    vertices : ndarray of float64, shape (m, 3)
    faces : ndarray of int64, shape (f, 3)
        A closed, edge-manifold triangle mesh, normals pointing outward.

    Raises
    ------
    TypeError, ValueError
        As :func:`indicator_function`.

    Examples
    --------
    >>> from surfrec_edu import datasets, mesh
    >>> sample = datasets.torus().sample(3000, seed=0)
    >>> vertices, faces = reconstruct(sample.points, sample.normals, resolution=48)
    >>> mesh.is_closed(faces), mesh.genus(faces)
    (True, 1)
    """
    chi, origin, spacing, iso = indicator_function(
        points, normals, resolution, padding=padding, smoothing=smoothing,
        density_weighting=density_weighting, k=k)
    # marching_cubes faces larger values; -chi grows outward.
    return isosurface(-chi, -iso, spacing=spacing, origin=origin)
