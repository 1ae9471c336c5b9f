"""Volumes to try marching cubes on: sampled implicit functions, Durst's hole,
and the trilinear interpolant sampled more finely (the same function).
"""

import numpy as np

from ._mc_checks import _check_volume

__all__ = ["resample_trilinear", "sample_implicit", "ambiguity_example"]


def resample_trilinear(volume, factor):
    """The trilinear interpolant of a volume, sampled ``factor`` times finer.

    Trilinear interpolation reproduces trilinear functions, so the finer
    volume's interpolant is the same function as the coarse one's: its
    level sets, and a topologically faithful marching cubes of them, are
    unchanged. A check that needs no other implementation.

    Parameters
    ----------
    volume : array_like, shape (nx, ny, nz)
    factor : int
        At least 1.

    Returns
    -------
    ndarray of float64, shape ((nx - 1) * factor + 1, ...)
        The interpolant at the nodes of the finer grid; every ``factor``-th
        sample is one of ``volume``'s.

    Raises
    ------
    TypeError, ValueError
        As :func:`~surfrec_edu.scans.marching_cubes.isosurface`, or for a factor that is not a positive integer.

    Examples
    --------
    >>> resample_trilinear(np.array([[[0.0, 1.0]] * 2] * 2), 2)[0, 0].tolist()
    [0.0, 0.5, 1.0]
    """
    volume = _check_volume(volume).astype(np.float64)
    if isinstance(factor, (bool, np.bool_)) or not isinstance(factor, (int, np.integer)) or factor < 1:
        raise ValueError(f"factor must be a positive integer, got {factor!r}")
    for axis, size in enumerate(volume.shape):
        x = np.arange((size - 1) * factor + 1) / factor
        i = np.minimum(x.astype(np.int64), size - 2)
        shape = [1, 1, 1]
        shape[axis] = -1
        t = (x - i).reshape(shape)
        volume = np.take(volume, i, axis=axis) * (1 - t) + np.take(volume, i + 1, axis=axis) * t
    return volume


def sample_implicit(function, bounds, resolution, *, margin=0.1, dtype=np.float64):
    """Sample a function of 3D points on a regular grid of cubic cells.

    Parameters
    ----------
    function : callable
        ``function(points)`` for points of shape ``(..., 3)``, returning
        values of shape ``points.shape[:-1]`` (for example the ``implicit``
        method of a :mod:`surfrec_edu.datasets` surface).
    bounds : array_like, shape (2, 3)
        ``[lower, upper]`` corners of a box around the surface.
    resolution : int
        Number of samples along the box's longest side (at least 2); the
        other sides get as many as the same spacing needs.
    margin : float, optional
        Grow the box by this fraction of its longest side on every side, so
        that the level set stays inside the volume.
    dtype : numpy dtype, optional
        Of the returned volume.

    Returns
    -------
    volume : ndarray, shape (nx, ny, nz)
    spacing : ndarray of float64, shape (3,)
        The same step along every axis.
    origin : ndarray of float64, shape (3,)
        The position of ``volume[0, 0, 0]``.

    Raises
    ------
    ValueError
        If the box is empty or inverted, the resolution is below 2, or the
        margin is negative.

    Examples
    --------
    >>> volume, spacing, origin = sample_implicit(lambda p: np.linalg.norm(p, axis=-1) - 1,
    ...                                           [[-1, -1, -1], [1, 1, 1]], 11, margin=0.0)
    >>> volume.shape, float(spacing[0])
    ((11, 11, 11), 0.2)
    """
    bounds = np.asarray(bounds, dtype=np.float64)
    if bounds.shape != (2, 3) or not np.isfinite(bounds).all() or (bounds[1] <= bounds[0]).any():
        raise ValueError(f"bounds must be [lower, upper] with lower < upper, got {bounds.tolist()}")
    if isinstance(resolution, (bool, np.bool_)) or int(resolution) != resolution or resolution < 2:
        raise ValueError(f"resolution must be an integer of at least 2, got {resolution!r}")
    if not margin >= 0:
        raise ValueError(f"margin must be non-negative, got {margin}")
    size = bounds[1] - bounds[0]
    grow = margin * size.max()
    lower, upper = bounds[0] - grow, bounds[1] + grow
    step = (upper - lower).max() / (int(resolution) - 1)
    counts = np.maximum(np.ceil((upper - lower) / step - 1e-9).astype(int) + 1, 2)
    origin = 0.5 * (lower + upper) - 0.5 * step * (counts - 1)        # centre the grid on the box
    axes = [origin[a] + step * np.arange(counts[a]) for a in range(3)]
    points = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    volume = np.asarray(function(points), dtype=dtype)
    if volume.shape != tuple(counts):
        raise ValueError(f"function returned shape {volume.shape} for points of shape {points.shape}")
    return volume, np.full(3, step), origin


def ambiguity_example():
    """A small volume on which Lorensen and Cline's table leaves a hole.

    Two cells share a face whose positive corners are diagonally opposite.
    The left cell has three positive corners (Lorensen and Cline's case 6:
    an edge and one more corner); the right cell has six, the complement of
    their case 3 (two corners diagonally opposite on a face). The naive table
    separates the positive corners of the shared face in the left cell and,
    by complementing, the negative ones in the right cell: the two curves on
    the shared face differ, and the surface has a hole there. All other
    samples are negative, so the level set (at 0) is a closed surface inside
    the volume.

    Returns
    -------
    volume : ndarray of float64, shape (5, 4, 4)
        Values +1 (positive) and -1; the two cells are at grid points
        ``(1, 1, 1)`` and ``(2, 1, 1)``.

    Examples
    --------
    >>> volume = ambiguity_example()
    >>> int((volume[1:3, 1:3, 1:3] > 0).sum()), int((volume[2:4, 1:3, 1:3] > 0).sum())
    (3, 6)
    """
    volume = -np.ones((5, 4, 4))
    block = volume[1:4, 1:3, 1:3]         # the 3 x 2 x 2 samples of the two cells
    block[2] = 1.0                        # right cell: its whole far side is positive ...
    block[1, 0, 0] = block[1, 1, 1] = 1.0  # ... and the shared face: diagonal corners
    block[0, 0, 0] = 1.0                  # left cell: an edge with the shared face's corner
    return volume
