"""Seeded perturbations of samples: noise, outliers, uneven density, duplicates.

Real scans are noisy (:func:`add_noise`, isotropic or along the normals),
hold stray points (:func:`add_outliers`) and are denser in some places than
others (:func:`nonuniform_subsample`); every perturbation is seeded, so a
test or a figure is the same at each run. :func:`remove_duplicates` merges
repeated points, which the algorithms of the package refuse.
"""

import warnings

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from .._validation import as_integer, as_number, as_points, as_positive
from ._common import as_rng, unit

__all__ = ["add_noise", "add_outliers", "nonuniform_subsample", "remove_duplicates"]


def add_noise(points, sigma, *, seed=0, normals=None):
    """Add Gaussian noise to points.

    Parameters
    ----------
    points : array_like, shape (n, d)
    sigma : float
        Standard deviation of the noise (per coordinate, or along the normal).
    seed : int or numpy.random.Generator, optional
    normals : array_like, shape (n, d), optional
        When given, move each point along its (normalised) normal only: the
        noise models a scanner's depth error.

    Returns
    -------
    noisy : ndarray, shape (n, d)
        A new array.

    Raises
    ------
    TypeError
        If ``sigma`` is not a number.
    ValueError
        If ``sigma`` is negative or the shapes do not match.

    Examples
    --------
    >>> noisy = add_noise(np.zeros((1000, 3)), 0.01, seed=1)
    >>> bool(abs(noisy.std() - 0.01) < 0.001)
    True
    """
    points = as_points(points)
    sigma = as_number(sigma, "sigma", low=0)
    rng = as_rng(seed)
    if normals is None:
        return points + sigma * rng.normal(size=points.shape)
    normals = as_points(normals, dim=points.shape[1], name="normals")
    if len(normals) != len(points):
        raise ValueError(f"normals must have one row per point: {len(normals)} != {len(points)}")
    return points + sigma * rng.normal(size=(len(points), 1)) * unit(normals)


def add_outliers(points, fraction, *, seed=0, box_scale=1.2):
    """Append outliers drawn uniformly from an enlarged bounding box.

    Parameters
    ----------
    points : array_like, shape (n, d)
    fraction : float
        Number of outliers as a fraction of ``n`` (rounded): 0.1 adds 10 %.
    seed : int or numpy.random.Generator, optional
    box_scale : float, optional
        The box is the points' bounding box scaled by this factor about its
        centre.

    Returns
    -------
    points : ndarray, shape (n + k, d)
        The input points, then the ``k = round(fraction * n)`` outliers.

    Raises
    ------
    TypeError
        If ``fraction`` or ``box_scale`` is not a number.
    ValueError
        If ``fraction`` is negative or ``box_scale`` not positive.

    Examples
    --------
    >>> add_outliers(np.random.default_rng(0).random((100, 3)), 0.05).shape
    (105, 3)
    """
    points = as_points(points)
    fraction = as_number(fraction, "fraction", low=0)
    box_scale = as_positive(box_scale, "box_scale")
    k = int(round(fraction * len(points)))
    low, high = points.min(axis=0), points.max(axis=0)
    middle, half = (low + high) / 2, box_scale * (high - low) / 2
    outliers = as_rng(seed).uniform(middle - half, middle + half, size=(k, points.shape[1]))
    return np.concatenate([points, outliers])


def nonuniform_subsample(points, *, axis=0, density_ratio=10.0, seed=0, return_index=False):
    """Thin points so that their density falls off along one axis.

    Each point is kept with probability ``density_ratio ** -u``, where ``u``
    in ``[0, 1]`` is its position along ``axis`` within the bounding box:
    every point at the low end, one in ``density_ratio`` at the high end.

    Parameters
    ----------
    points : array_like, shape (n, d)
    axis : int, optional
        The coordinate along which the density varies.
    density_ratio : float, optional
        Density at the low end over density at the high end (>= 1).
    seed : int or numpy.random.Generator, optional
    return_index : bool, optional
        Also return the indices of the kept points (to subsample normals).

    Returns
    -------
    kept : ndarray, shape (k, d)
        In input order.
    index : ndarray of int64, shape (k,)
        Only with ``return_index=True``.

    Raises
    ------
    TypeError
        If ``axis`` is not an integer or ``density_ratio`` not a number.
    ValueError
        If ``axis`` is out of range or ``density_ratio < 1``.

    Examples
    --------
    >>> from surfrec_edu.datasets import sphere
    >>> points, normals = sphere().sample(2000, seed=0)
    >>> sparse, index = nonuniform_subsample(points, axis=2, return_index=True)
    >>> bool(len(sparse) < len(points)), normals[index].shape == sparse.shape
    (True, True)
    """
    points = as_points(points)
    axis = as_integer(axis, "axis", minimum=0, maximum=points.shape[1] - 1)
    density_ratio = as_number(density_ratio, "density_ratio", low=1)
    coordinate = points[:, axis]
    span = coordinate.max() - coordinate.min()
    u = (coordinate - coordinate.min()) / span if span > 0 else np.zeros(len(points))
    index = np.flatnonzero(as_rng(seed).random(len(points)) < density_ratio ** (-u))
    return (points[index], index) if return_index else points[index]


def remove_duplicates(points, *, tol=0.0, return_index=False, return_inverse=False):
    """Merge repeated points, with a warning saying how many were merged.

    The algorithms of the package refuse duplicate points (a Delaunay
    triangulation has no use for them); this is the way to merge them.

    Parameters
    ----------
    points : array_like, shape (n, d)
    tol : float, optional
        0 (default): merge only identical points. Positive: merge points
        closer than ``tol`` (transitively: chains of close points become one).
    return_index : bool, optional
        Also return the indices of the kept points in the input.
    return_inverse : bool, optional
        Also return, for each input point, the index of its representative in
        the output (to re-index faces or edges).

    Returns
    -------
    unique : ndarray, shape (k, d)
        The first point of each group, in input order.
    index : ndarray of int64, shape (k,)
        Only with ``return_index=True``: ``unique = points[index]``.
    inverse : ndarray of int64, shape (n,)
        Only with ``return_inverse=True``: ``points[i]`` was merged into
        ``unique[inverse[i]]``.

    Warns
    -----
    UserWarning
        "merged m duplicate point(s)" when ``m = n - k > 0``.

    Raises
    ------
    TypeError
        If ``tol`` is not a number.
    ValueError
        If ``tol`` is negative or the points are invalid.

    Examples
    --------
    >>> import warnings
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("ignore")
    ...     remove_duplicates([[0, 0], [1, 1], [0, 0]]).tolist()
    [[0.0, 0.0], [1.0, 1.0]]
    """
    points = as_points(points, min_points=0)
    tol = as_number(tol, "tol", low=0)
    n = len(points)
    if n == 0:
        labels = np.zeros(0, dtype=np.int64)
    elif tol == 0:
        _, labels = np.unique(points, axis=0, return_inverse=True)
        labels = labels.reshape(-1)
    else:
        pairs = cKDTree(points).query_pairs(tol, output_type="ndarray")
        graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
        _, labels = connected_components(graph, directed=False)
    # representative = first member of each group, groups numbered in input order
    first = np.full(labels.max() + 1 if n else 0, n, dtype=np.int64)
    np.minimum.at(first, labels, np.arange(n))
    index = np.sort(first)
    order = np.empty(len(first), dtype=np.int64)
    order[np.argsort(first)] = np.arange(len(first))
    inverse = order[labels]
    merged = n - len(index)
    if merged:
        warnings.warn(
            f"remove_duplicates merged {merged} duplicate point(s)"
            + (f" closer than {tol}" if tol > 0 else "")
            + f": {n} -> {len(index)} points",
            UserWarning,
            stacklevel=2,
        )
    result = [points[index]]
    if return_index:
        result.append(index)
    if return_inverse:
        result.append(inverse)
    return result[0] if len(result) == 1 else tuple(result)
