"""Helpers shared by the implicit methods (not shown in the book).

The checked points and normals that RBF and Poisson reconstruction start
from, and the narrow band of grid voxels near the samples that Hoppe's and
the MLS function are evaluated in.
"""

import numpy as np
from scipy import ndimage

from ..foundations.normals import estimate_oriented_normals, unit_normals
from .._validation import as_points

__all__ = ["points_and_normals", "band_voxels"]


def points_and_normals(points, normals, k):
    """Checked (n, 3) points and unit normals, estimated and oriented when None."""
    points = as_points(points, dim=3, min_points=4)
    if normals is None:
        return points, estimate_oriented_normals(points, k)
    return points, unit_normals(normals, len(points))


def band_voxels(points, shape, spacing, origin, band):
    """Flat indices of the voxels within ``band`` (about) of some sample.

    Parameters
    ----------
    points : ndarray, shape (n, 3)
    shape : tuple of 3 int
    spacing, origin : ndarray, shape (3,)
        The grid: voxel ``(i, j, l)`` sits at ``origin + spacing * (i, j, l)``.
    band : float
        The distance, in the points' units.

    Returns
    -------
    ndarray of int64
        Indices into the flattened grid, a superset of the voxels within
        ``band`` of a sample (by at most half a voxel diagonal).
    """
    occupied = np.zeros(shape, dtype=bool)
    cells = np.rint((points - origin) / spacing).astype(np.int64)
    cells = np.clip(cells, 0, np.array(shape) - 1)
    occupied[tuple(cells.T)] = True
    # Distance (in voxels) to the nearest occupied voxel; a sample is within
    # half a voxel diagonal of its voxel, so widen the band by that much.
    distance = ndimage.distance_transform_edt(~occupied)
    limit = band / spacing[0] + 0.5 * np.sqrt(3.0)
    return np.flatnonzero(distance.ravel() <= limit)
