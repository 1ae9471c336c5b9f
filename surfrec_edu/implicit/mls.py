"""Moving least squares surfaces: the implicit MLS function and the projection.

Levin's moving least squares [1]_ fits, around every point of space, a local
approximation to the samples with weights that decay with the distance from
that point, and defines the surface as the points that the local fit
leaves in place. Alexa et al. [2]_ brought it to point-set surfaces as a
*projection*; Amenta and Kil [3]_ showed that the surface is the zero set of
an implicit function; Kolluri [4]_ and Shen et al. [5]_ gave the simplest
such function for samples with normals, the **implicit moving least
squares** (IMLS) function used here:

    f(x) = sum_i w_i(x) (x - p_i) . n_i / sum_i w_i(x),
    w_i(x) = exp(-|x - p_i|^2 / h^2),

a weighted average of the signed distances from ``x`` to the tangent planes
of the samples. Hoppe's function (:mod:`surfrec_edu.hoppe`) is the same
average with all the weight on the nearest plane; spreading the weight over
a neighbourhood of radius about ``h`` makes ``f`` smooth (infinitely
differentiable where defined) and averages noise away. The bandwidth ``h``
is the method's one real parameter: too small and the Voronoi creases and
the noise come back, too large and detail is smoothed away and thin parts
merge.

:func:`project` moves points onto the zero set, iterating
``x <- x - f(x) n(x)`` along the weighted average normal
``n(x) ~ sum_i w_i(x) n_i``; projecting noisy samples denoises them.
:func:`implicit_grid` evaluates ``f`` in a narrow band of a grid, NaN
elsewhere, and :func:`reconstruct` extracts its zero set with
:func:`surfrec_edu.hoppe.extract_surface` (marching cubes, dropping cells
with undefined corners). Weights are cut off at ``cutoff * h`` (3 by
default, where ``w < 1.3e-4``), and ``f`` is undefined where no sample is
that close. The cutoff makes ``f`` jump (by less than ``1.3e-4`` times the
plane distances) where a sample enters or leaves the ball; a larger
``cutoff`` makes the jumps as small as wanted, at the cost of more
neighbours per evaluation.

References
----------
.. [1] D. Levin, "The approximation power of moving least-squares",
   Mathematics of Computation 67(224), 1998, 1517-1531; "Mesh-independent
   surface interpolation", in Geometric Modeling for Scientific
   Visualization, Springer 2003, 37-49.
.. [2] M. Alexa, J. Behr, D. Cohen-Or, S. Fleishman, D. Levin and C. T.
   Silva, "Point set surfaces", IEEE Visualization 2001, 21-28; "Computing
   and rendering point set surfaces", IEEE TVCG 9(1), 2003, 3-15.
.. [3] N. Amenta and Y. J. Kil, "Defining point-set surfaces", ACM
   Transactions on Graphics 23(3) (SIGGRAPH 2004), 264-270.
.. [4] R. Kolluri, "Provably good moving least squares", SODA 2005,
   1008-1017.
.. [5] C. Shen, J. F. O'Brien and J. R. Shewchuk, "Interpolating and
   approximating implicit surfaces from polygon soup", ACM Transactions on
   Graphics 23(3) (SIGGRAPH 2004), 896-904.
"""

import numpy as np
from scipy.spatial import cKDTree

from . import hoppe as _hoppe
from ._grid import band_voxels
from .._validation import as_integer, as_points, as_positive

__all__ = [
    "default_bandwidth",
    "neighbour_count",
    "weights",
    "evaluate",
    "implicit",
    "average_normal",
    "project",
    "implicit_grid",
    "reconstruct",
]

#: The most neighbours used per evaluation point (the nearest ones within
#: the cutoff); the number used is estimated from the data, see
#: :func:`neighbour_count`.
MAX_NEIGHBOURS = 256

#: Query points per batch (bounds the (batch, K, d) temporaries).
_BATCH = 16384


def _prepare(points, normals, k):
    """Checked points and oriented unit normals (estimated when None)."""
    points = as_points(points, dim=(2, 3), min_points=1)
    planes = _hoppe.tangent_planes(points, normals, k=k, center="sample")
    return points, planes.normals


def default_bandwidth(points, factor=2.0):
    """The default bandwidth: ``factor`` times the median sample spacing.

    Parameters
    ----------
    points : array_like, shape (n, d)
    factor : float, optional

    Returns
    -------
    float

    Examples
    --------
    >>> default_bandwidth([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]])
    2.0
    """
    return float(factor) * _hoppe.sample_spacing(points)


def _check_h(h, points):
    if h is None:
        return default_bandwidth(points)
    return as_positive(h, "h")


def _neighbours(tree, query, h, cutoff, count):
    """Gaussian weights (m, K) of the nearest samples within ``cutoff * h``."""
    count = min(count, tree.n)
    distance, index = tree.query(query, k=count,
                                 distance_upper_bound=cutoff * h)
    distance = distance.reshape(len(query), count)
    index = index.reshape(len(query), count)
    found = np.isfinite(distance)
    d2 = np.where(found, distance, 0.0) ** 2
    # relative to the nearest sample: the same ratios w_i / sum w_j, and no
    # underflow to 0 / 0 far from the data
    # (the exponent is <= 0 where found, -inf elsewhere: exp cannot overflow)
    w = np.exp(np.where(found, d2[:, :1] - d2, -np.inf) / h**2)
    return w, np.where(found, index, 0)


def weights(query, points, h, *, cutoff=3.0):
    """The Gaussian weights ``exp(-|x - p_i|^2 / h^2)``, cut off at ``cutoff * h``.

    Parameters
    ----------
    query : array_like, shape (m, d)
    points : array_like, shape (n, d)
    h : float
        The bandwidth, positive.
    cutoff : float, optional

    Returns
    -------
    ndarray, shape (m, n)
        Dense; for teaching and small inputs.

    Examples
    --------
    >>> w = weights([[0.0, 0.0]], [[0.0, 0.0], [1.0, 0.0], [9.0, 0.0]], 1.0)
    >>> np.round(w, 4).tolist()
    [[1.0, 0.3679, 0.0]]
    """
    points = as_points(points)
    query = as_points(query, dim=points.shape[1], name="query")
    h = as_positive(h, "h")
    d2 = ((query[:, None, :] - points[None, :, :]) ** 2).sum(-1)
    return np.where(d2 <= (cutoff * h) ** 2, np.exp(-d2 / h**2), 0.0)


def neighbour_count(tree, points, radius):
    """Enough neighbours to hold every sample within ``radius``, about.

    The largest count of samples within ``radius`` of some samples (a
    subset of 500), with a margin, capped at :data:`MAX_NEIGHBOURS`.
    """
    step = max(1, len(points) // 500)
    counts = tree.query_ball_point(points[::step], radius, return_length=True)
    return int(min(len(points), MAX_NEIGHBOURS, 1.25 * counts.max() + 8))


def evaluate(query, points, normals, h, cutoff, tree=None):
    """IMLS value and weighted average normal; NaN with no sample near."""
    tree = tree or cKDTree(points)
    count = neighbour_count(tree, points, cutoff * h)
    f = np.empty(len(query))
    mean_normal = np.empty(query.shape)
    for start in range(0, len(query), _BATCH):
        x = query[start:start + _BATCH]
        w, index = _neighbours(tree, x, h, cutoff, count)
        p, n = points[index], normals[index]               # (m, K, d)
        # signed distance from x to the tangent plane of each neighbour
        to_plane = np.einsum("mkd,mkd->mk", x[:, None, :] - p, n)
        total = w.sum(axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            f[start:start + _BATCH] = (w * to_plane).sum(axis=1) / total
            m = np.einsum("mk,mkd->md", w, n)
            m /= np.linalg.norm(m, axis=1, keepdims=True)
        undefined = ~(total > 0)
        m[undefined] = np.nan
        f[start:start + _BATCH][undefined] = np.nan
        mean_normal[start:start + _BATCH] = m
    return f, mean_normal


def implicit(query, points, normals=None, *, h=None, cutoff=3.0, k=12):
    """Kolluri's implicit MLS function: the weighted distance to tangent planes.

    ``f(x) = sum_i w_i(x) (x - p_i) . n_i / sum_i w_i(x)`` with Gaussian
    weights ``w_i(x) = exp(-|x - p_i|^2 / h^2)``, cut off at ``cutoff * h``
    (the samples within it count, up to :data:`MAX_NEIGHBOURS` nearest).

    Parameters
    ----------
    query : array_like, shape (m, d)
    points : array_like, shape (n, d)
        Samples, ``d = 2`` or ``3``.
    normals : array_like, shape (n, d), optional
        Oriented normals (normalised here); estimated by PCA and oriented by
        minimum spanning tree propagation when omitted (3D only).
    h : float, optional
        Bandwidth; by default :func:`default_bandwidth` (twice the median
        sample spacing).
    cutoff : float, optional
        Weights beyond ``cutoff * h`` are zero.
    k : int, optional
        Neighbourhood size of the normal estimation.

    Returns
    -------
    ndarray of float64, shape (m,)
        Negative inside, positive outside; NaN where no sample is within
        ``cutoff * h``.

    Raises
    ------
    TypeError, ValueError
        For bad points or normals (shape, NaN, zero-length normals), too
        few points to estimate normals, a non-positive ``h``.

    Examples
    --------
    >>> t = np.linspace(0, 2 * np.pi, 100, endpoint=False)
    >>> circle = np.c_[np.cos(t), np.sin(t)]
    >>> f = implicit([[0.0, 0.95], [0.0, 1.05], [0.0, 3.0]], circle, circle)
    >>> bool(f[0] < 0 < f[1]), bool(np.isnan(f[2]))
    (True, True)
    """
    points, normals = _prepare(points, normals, k)
    query = as_points(query, dim=points.shape[1], name="query")
    h = _check_h(h, points)
    cutoff = as_positive(cutoff, "cutoff")
    return evaluate(query, points, normals, h, cutoff)[0]


def average_normal(query, points, normals=None, *, h=None, cutoff=3.0, k=12):
    """The weighted average normal ``sum w_i n_i / |sum w_i n_i|`` at each query point.

    Parameters and Raises as :func:`implicit`.

    Returns
    -------
    ndarray, shape (m, d)
        Unit vectors; NaN rows where no sample is within ``cutoff * h``.

    Examples
    --------
    >>> p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
    >>> n = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]
    >>> np.round(average_normal([[0.5, 0.0, 0.0]], p, n, h=1.0), 3).tolist()
    [[0.0, 0.707, 0.707]]
    """
    points, normals = _prepare(points, normals, k)
    query = as_points(query, dim=points.shape[1], name="query")
    h = _check_h(h, points)
    cutoff = as_positive(cutoff, "cutoff")
    return evaluate(query, points, normals, h, cutoff)[1]


def project(query, points, normals=None, *, h=None, cutoff=3.0, k=12,
            iterations=20, tolerance=1e-7, return_steps=False):
    """Project points onto the MLS surface ``{f = 0}``.

    Repeats ``x <- x - f(x) n(x)``, with ``f`` the implicit MLS function and
    ``n(x)`` the weighted average normal, until every step is shorter than
    ``tolerance * h`` (or ``iterations`` steps).

    Parameters
    ----------
    query : array_like, shape (m, d)
        Points near the surface (within about ``cutoff * h`` of a sample).
    points, normals, h, cutoff, k
        As :func:`implicit`.
    iterations : int, optional
    tolerance : float, optional
        Relative to ``h``.
    return_steps : bool, optional
        Also return the number of steps each point took.

    Returns
    -------
    projected : ndarray, shape (m, d)
        NaN rows for points with no sample near.
    steps : ndarray of int64, shape (m,)
        Only with ``return_steps``.

    Raises
    ------
    TypeError, ValueError
        As :func:`implicit`; if ``iterations < 1``.

    Examples
    --------
    >>> t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    >>> circle = np.c_[np.cos(t), np.sin(t)]
    >>> q = project([[0.0, 1.05], [0.9, 0.0]], circle, circle, h=0.1)
    >>> np.round(np.linalg.norm(q, axis=1), 4).tolist()  # bias h^2/4R = 0.0025
    [1.0025, 1.0025]
    """
    points, normals = _prepare(points, normals, k)
    x = as_points(query, dim=points.shape[1], name="query").copy()
    h = _check_h(h, points)
    cutoff = as_positive(cutoff, "cutoff")
    iterations = as_integer(iterations, "iterations", minimum=1)
    tree = cKDTree(points)
    steps = np.zeros(len(x), dtype=np.int64)
    active = np.arange(len(x))
    for _ in range(iterations):
        f, n = evaluate(x[active], points, normals, h, cutoff, tree)
        step = f[:, None] * n
        x[active] -= step                 # NaN rows stay NaN: no data near
        steps[active] += 1
        moving = np.linalg.norm(step, axis=1) > tolerance * h
        active = active[moving]           # NaN compares False: done
        if len(active) == 0:
            break
    return (x, steps) if return_steps else x


def implicit_grid(points, normals=None, *, resolution=64, h=None, cutoff=3.0,
                  k=12, band=None, margin=0.1):
    """The implicit MLS function on a grid, evaluated in a narrow band only.

    Parameters
    ----------
    points : array_like, shape (n, 3)
    normals : array_like, shape (n, 3), optional
        Oriented normals; estimated and oriented when omitted.
    resolution : int, optional
        Samples along the longest side of the grid (at least 4).
    h, cutoff, k
        As :func:`implicit`.
    band : float, optional
        Evaluate only within this distance of a sample; by default
        ``sqrt(3) g + h`` for the grid step ``g``: every corner of a cell
        the zero set crosses. The weights reach as far as the band (beyond
        ``cutoff * h`` if the grid is coarse), so ``f`` is defined on all
        of it and no crossed cell is dropped.
    margin : float, optional
        As :func:`surfrec_edu.hoppe.grid_box`.

    Returns
    -------
    surfrec_edu.hoppe.Grid
        ``(values, spacing, origin)``, NaN outside the band.

    Raises
    ------
    TypeError, ValueError
        As :func:`implicit`; if ``resolution < 4``.

    Examples
    --------
    >>> from surfrec_edu import datasets
    >>> p, n = datasets.ellipsoid().sample(600, seed=0)
    >>> values, spacing, origin = implicit_grid(p, n, resolution=24)
    >>> bool(np.nanmin(values) < 0 < np.nanmax(values))
    True
    """
    points = as_points(points, dim=3)
    resolution = as_integer(resolution, "resolution", minimum=4)
    points, normals = _prepare(points, normals, k)
    h = _check_h(h, points)
    cutoff = as_positive(cutoff, "cutoff")
    band = as_positive(band, "band", allow_none=True)
    shape, spacing, origin = _hoppe.grid_box(points, resolution,
                                             margin=margin)
    if band is None:
        band = np.sqrt(3.0) * spacing[0] + h
    voxels = band_voxels(points, shape, spacing, origin, band)
    index = np.stack(np.unravel_index(voxels, shape), axis=1)
    values = np.full(int(np.prod(shape)), np.nan)
    # f defined on the whole band, however coarse the grid: the weights
    # reach as far as the band does
    reach = max(cutoff, band / h + 0.5 * np.sqrt(3.0) * spacing[0] / h)
    values[voxels] = evaluate(origin + spacing * index, points, normals, h,
                               reach)[0]
    return _hoppe.Grid(values.reshape(shape), spacing, origin)


def reconstruct(points, normals=None, resolution=64, *, h=None, cutoff=3.0,
                k=12, band=None, margin=0.1):
    """MLS reconstruction: the zero set of the implicit MLS function.

    Parameters
    ----------
    points : array_like, shape (n, 3)
    normals : array_like, shape (n, 3), optional
        Oriented normals; when omitted, PCA normals of the ``k`` nearest
        neighbours oriented by minimum spanning tree propagation.
    resolution : int, optional
        Grid samples along the longest side of the bounding box (at least 4).
    h, cutoff, k, band, margin
        As :func:`implicit_grid`.

    Returns
    -------
    vertices : ndarray of float64, shape (p, 3)
    faces : ndarray of int64, shape (q, 3)
        Outward-facing triangles; closed on a dense enough sample of a
        closed surface.

    Raises
    ------
    TypeError, ValueError
        For bad input: no normals and fewer than ``k`` points, NaN or
        zero-length normals, ``resolution < 4``, a non-positive ``h``.

    Examples
    --------
    >>> from surfrec_edu import datasets, mesh
    >>> p, n = datasets.ellipsoid().sample(800, seed=0)
    >>> vertices, faces = reconstruct(p, n, resolution=32)
    >>> bool(mesh.is_closed(faces)), int(mesh.euler_characteristic(faces))
    (True, 2)
    """
    values, spacing, origin = implicit_grid(
        points, normals, resolution=resolution, h=h, cutoff=cutoff, k=k,
        band=band, margin=margin)
    return _hoppe.extract_surface(values, spacing, origin)
