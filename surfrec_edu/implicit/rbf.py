"""Implicit surfaces from radial basis functions (Carr et al.; Turk and O'Brien).

A function ``f`` that is zero on the samples, ``+eps`` a little outside and
``-eps`` a little inside (at ``p_i +- eps n_i``) has the surface as its zero
set. Radial basis functions build such an ``f`` by scattered-data
interpolation [1]_ [2]_:

``f(x) = sum_j lambda_j phi(|x - c_j|) + p(x)``

with one centre ``c_j`` per constraint and a low-degree polynomial ``p``.
Two kernels are offered, and they behave very differently:

- ``"wendland"``: Wendland's compactly supported C^2 function [3]_
  ``phi(r) = (1 - r/s)^4_+ (4 r/s + 1)``, positive definite in 3D. Only
  centres within the support ``s`` interact, so the system is sparse,
  symmetric and positive definite, solved by conjugate gradients; the cost
  grows about linearly with the number of centres at a fixed ratio of
  support to sample spacing. Far from the samples ``f`` is zero.
- ``"triharmonic"``: ``phi(r) = r^3`` with a linear polynomial, the
  smoothest interpolant (it minimises a bending energy), conditionally
  positive definite of order 2. The system is dense, for up to a few
  thousand centres; :func:`fit` with ``max_centres`` chooses a subset
  greedily, as Carr et al. do [1]_.

Either way the constraints pin ``f`` only within ``epsilon`` of the
surface; beyond the off-surface points it is extrapolated and may vanish
where there is no surface. :func:`function_on_grid` therefore uses ``f``
only between the constraints and the signed distance to the nearest
tangent plane elsewhere.

References
----------
.. [1] J. C. Carr, R. K. Beatson, J. B. Cherrie, T. J. Mitchell, W. R.
   Fright, B. C. McCallum and T. R. Evans, "Reconstruction and
   representation of 3D objects with radial basis functions", SIGGRAPH 2001.
.. [2] G. Turk and J. F. O'Brien, "Modelling with implicit surfaces that
   interpolate", ACM Transactions on Graphics 21(4), 2002.
.. [3] H. Wendland, "Piecewise polynomial, positive definite and compactly
   supported radial functions of minimal degree", Advances in
   Computational Mathematics 4, 1995.
"""

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse
import scipy.sparse.linalg
from scipy.spatial import cKDTree

from ._grid import points_and_normals
from .poisson import poisson_grid
from .._validation import as_integer, as_points, as_positive
from ..scans.marching_cubes import isosurface

__all__ = [
    "KERNELS",
    "wendland_c2",
    "triharmonic",
    "mean_spacing",
    "offset_constraints",
    "RBFModel",
    "wendland_system",
    "fit_wendland",
    "fit_triharmonic",
    "fit",
    "function_on_grid",
    "reconstruct",
]

KERNELS = ("wendland", "triharmonic")
MIN_RESOLUTION = 4
_CHUNK = 4096


# --------------------------------------------------------------------------- kernels


def wendland_c2(r, support):
    """Wendland's C^2 kernel ``(1 - r/s)^4_+ (4 r/s + 1)``.

    Parameters
    ----------
    r : array_like
        Distances, non-negative.
    support : float
        The radius ``s`` beyond which the kernel is zero.

    Returns
    -------
    ndarray
        Values in ``[0, 1]``, 1 at ``r = 0``.

    Examples
    --------
    >>> wendland_c2(np.array([0.0, 0.5, 1.0, 2.0]), 1.0).round(4).tolist()
    [1.0, 0.1875, 0.0, 0.0]
    """
    t = np.clip(np.asarray(r, dtype=float) / support, 0.0, 1.0)
    return (1.0 - t) ** 4 * (4.0 * t + 1.0)


def triharmonic(r):
    """The triharmonic kernel ``r^3`` (conditionally positive definite).

    Examples
    --------
    >>> triharmonic(np.array([0.0, 2.0])).tolist()
    [0.0, 8.0]
    """
    return np.asarray(r, dtype=float) ** 3


def _pairwise(a, b):
    """Euclidean distances between the rows of a and b, through one matmul."""
    sq = (np.einsum("ij,ij->i", a, a)[:, None] + np.einsum("ij,ij->i", b, b)[None]
          - 2.0 * a @ b.T)
    return np.sqrt(np.maximum(sq, 0.0))


# --------------------------------------------------------------------------- constraints


def mean_spacing(points):
    """The mean distance from each point to its nearest neighbour.

    Raises
    ------
    ValueError
        If two points coincide (the spacing would be zero).
    """
    d, _ = cKDTree(points).query(points, k=2)
    if np.any(d[:, 1] == 0):
        raise ValueError("points contains duplicates; merge them first "
                         "(datasets.remove_duplicates)")
    return float(d[:, 1].mean())


def offset_constraints(points, normals, epsilon):
    """On- and off-surface constraints: ``f(p) = 0``, ``f(p +- e n) = +- e``.

    Each off-surface point must stay closer to its own sample than to any
    other (else it may land on the far side of a thin part); where it does
    not, its offset is halved until it does (Carr et al.).

    Parameters
    ----------
    points, normals : ndarray, shape (n, 3)
        Samples and unit outward normals.
    epsilon : float
        The largest offset.

    Returns
    -------
    centres : ndarray, shape (3n, 3)
        The samples, then the outer points, then the inner points.
    values : ndarray, shape (3n,)
        0 at the samples, the (possibly reduced) offsets ``+eps_i`` outside
        and ``-eps_i`` inside.
    """
    tree = cKDTree(points)
    n = len(points)
    centres, values = [points], [np.zeros(n)]
    for sign in (1.0, -1.0):
        eps = np.full(n, float(epsilon))
        for _ in range(8):
            moved = points + sign * eps[:, None] * normals
            _, nearest = tree.query(moved)
            wrong = nearest != np.arange(n)
            if not wrong.any():
                break
            eps[wrong] *= 0.5
        centres.append(points + sign * eps[:, None] * normals)
        values.append(sign * eps)
    return np.concatenate(centres), np.concatenate(values)


# --------------------------------------------------------------------------- the model


@dataclass
class RBFModel:
    """A fitted radial basis function ``f(x) = sum_j w_j phi(|x - c_j|) + p(x)``.

    Attributes
    ----------
    kernel : str
        ``"wendland"`` or ``"triharmonic"``.
    centres : ndarray, shape (m, 3)
    weights : ndarray, shape (m,)
        The coefficients ``lambda_j``.
    polynomial : ndarray, shape (4,)
        ``p(x) = polynomial[0] + polynomial[1:] . x`` (zeros for Wendland).
    support : float or None
        The Wendland support radius.
    residual : float
        The largest ``|f - value|`` over all the constraints.
    iterations : int
        Conjugate gradient iterations (Wendland; 0 for a direct solve).
    points, normals : ndarray, shape (n, 3)
        The samples and unit normals the constraints were built from.
    epsilon : float
        The off-surface offset: ``f`` is fitted between ``-epsilon`` and
        ``+epsilon`` of the samples' tangent planes.
    """

    kernel: str
    centres: np.ndarray
    weights: np.ndarray
    polynomial: np.ndarray
    support: float | None
    residual: float = np.nan
    iterations: int = 0
    points: np.ndarray | None = None
    normals: np.ndarray | None = None
    epsilon: float = np.nan

    def __call__(self, x):
        """Evaluate ``f`` at points of shape ``(..., 3)``; returns shape ``(...)``."""
        x = np.asarray(x, dtype=float)
        flat = x.reshape(-1, 3)
        if self.kernel == "wendland":
            values = self._wendland(flat)
        else:
            values = np.empty(len(flat))
            for start in range(0, len(flat), _CHUNK):
                block = flat[start:start + _CHUNK]
                values[start:start + _CHUNK] = (
                    triharmonic(_pairwise(block, self.centres)) @ self.weights)
        values += self.polynomial[0] + flat @ self.polynomial[1:]
        return values.reshape(x.shape[:-1])

    def _wendland(self, flat):
        values = np.zeros(len(flat))
        for start in range(0, len(flat), 16 * _CHUNK):
            block = flat[start:start + 16 * _CHUNK]
            pairs = cKDTree(block).sparse_distance_matrix(
                cKDTree(self.centres), self.support, output_type="ndarray")
            contribution = (wendland_c2(pairs["v"], self.support)
                            * self.weights[pairs["j"]])
            values[start:start + len(block)] = np.bincount(
                pairs["i"], contribution, minlength=len(block))
        return values

    def supported(self, x):
        """True where some centre lies within the support (always for triharmonic)."""
        x = np.asarray(x, dtype=float)
        if self.kernel != "wendland":
            return np.ones(x.shape[:-1], dtype=bool)
        d, _ = cKDTree(self.centres).query(x.reshape(-1, 3),
                                           distance_upper_bound=self.support)
        return np.isfinite(d).reshape(x.shape[:-1])


def wendland_system(centres, support):
    """The sparse interpolation matrix of the Wendland kernel on ``centres``.

    Parameters
    ----------
    centres : ndarray, shape (n, 3)
    support : float
        The kernel's support radius: pairs farther apart get no entry.

    Returns
    -------
    scipy.sparse.csr_matrix, shape (n, n)
        ``A[i, j] = phi(|c_i - c_j|)``, symmetric, 1 on the diagonal.
    """
    tree = cKDTree(centres)
    pairs = tree.query_pairs(support, output_type="ndarray")
    r = np.linalg.norm(centres[pairs[:, 0]] - centres[pairs[:, 1]], axis=1)
    values = wendland_c2(r, support)
    n = len(centres)
    rows = np.concatenate([pairs[:, 0], pairs[:, 1], np.arange(n)])
    cols = np.concatenate([pairs[:, 1], pairs[:, 0], np.arange(n)])
    data = np.concatenate([values, values, np.ones(n)])
    return scipy.sparse.csr_matrix((data, (rows, cols)), shape=(n, n))


def fit_wendland(centres, values, support, tolerance):
    """Solve the sparse SPD system by Jacobi-preconditioned conjugate
    gradients."""
    A = wendland_system(centres, support)
    jacobi = scipy.sparse.diags(1.0 / A.diagonal())
    count = [0]

    def step(_):
        count[0] += 1

    weights, info = scipy.sparse.linalg.cg(A, values, rtol=tolerance,
                                           maxiter=10 * len(values),
                                           M=jacobi, callback=step)
    if info != 0:
        raise RuntimeError(f"conjugate gradients did not converge ({info})")
    return weights, np.zeros(4), count[0]


def fit_triharmonic(centres, values):
    """Weights of ``f(x) = sum w_i |x - c_i|^3 + a . (1, x)`` at the values.

    Solves the dense symmetric system with the linear polynomial's side
    conditions ``sum w_i = 0``, ``sum w_i c_i = 0``.

    Parameters
    ----------
    centres : ndarray, shape (n, 3)
    values : ndarray, shape (n,)

    Returns
    -------
    weights : ndarray, shape (n,)
    polynomial : ndarray, shape (4,)
        The constant and linear coefficients.
    """
    n = len(centres)
    P = np.c_[np.ones(n), centres]
    system = np.zeros((n + 4, n + 4))
    system[:n, :n] = triharmonic(_pairwise(centres, centres))
    system[:n, n:] = P
    system[n:, :n] = P.T
    rhs = np.r_[values, np.zeros(4)]
    solution = scipy.linalg.solve(system, rhs, assume_a="sym")
    return solution[:n], solution[n:]


def fit(points, normals=None, *, kernel="wendland", epsilon=None, support=None,
        max_centres=None, tolerance=1e-7, greedy_tolerance=None, k=12, seed=0):
    """Fit an implicit RBF to oriented samples.

    Parameters
    ----------
    points : array_like, shape (n, 3)
        Samples of a closed surface, no duplicates.
    normals : array_like, shape (n, 3), optional
        Outward normals; estimated and oriented
        (:mod:`surfrec_edu.normals`) when omitted.
    kernel : {"wendland", "triharmonic"}, optional
    epsilon : float, optional
        The off-surface offset; the mean sample spacing by default.
    support : float, optional
        The Wendland support radius; 3 mean spacings by default (larger
        supports smooth more but make the system denser and worse
        conditioned).
    max_centres : int, optional
        Triharmonic only: fit on at most this many centres, chosen greedily
        (start from a random tenth, add the constraints with the largest
        residuals, refit) until all residuals are below
        ``greedy_tolerance`` (``epsilon / 10`` by default).
    tolerance : float, optional
        Relative tolerance of the conjugate gradients (Wendland).
    k : int, optional
        Neighbours for normal estimation.
    seed : int, optional
        For the greedy start.

    Returns
    -------
    RBFModel
        Callable: ``model(x)`` evaluates ``f``.

    Raises
    ------
    ValueError
        For bad points or normals (shape, NaN, zero length, duplicates), an
        unknown kernel, or non-positive ``epsilon``, ``support`` or
        ``max_centres``.

    Examples
    --------
    >>> from surfrec_edu import datasets
    >>> sample = datasets.ellipsoid().sample(500, seed=0)
    >>> model = fit(sample.points, sample.normals, kernel="triharmonic")
    >>> bool(abs(model(sample.points)).max() < 1e-6)
    True
    """
    if kernel not in KERNELS:
        raise ValueError(f"kernel must be one of {KERNELS}, got {kernel!r}")
    points, normals = points_and_normals(points, normals, k)
    spacing = mean_spacing(points)
    epsilon = spacing if epsilon is None else as_positive(epsilon, "epsilon")
    centres, values = offset_constraints(points, normals, epsilon)
    if kernel == "wendland":
        support = (3.0 * spacing if support is None
                   else as_positive(support, "support"))
        weights, poly, steps = fit_wendland(centres, values, support, tolerance)
        model = RBFModel(kernel, centres, weights, poly, support,
                         iterations=steps)
    else:
        if max_centres is None or max_centres >= len(centres):
            weights, poly = fit_triharmonic(centres, values)
            model = RBFModel(kernel, centres, weights, poly, None)
        else:
            limit = as_integer(max_centres, "max_centres", minimum=1)
            tol = (0.1 * epsilon if greedy_tolerance is None
                   else greedy_tolerance)
            model = _greedy(centres, values, limit, tol, seed)
    model.points, model.normals, model.epsilon = points, normals, epsilon
    model.residual = float(np.abs(model(centres) - values).max())
    return model


def _greedy(centres, values, limit, tolerance, seed):
    """Carr et al.'s greedy centre reduction for the dense triharmonic fit."""
    rng = np.random.default_rng(seed)
    n = len(centres)
    chosen = np.zeros(n, dtype=bool)
    chosen[rng.choice(n, size=max(min(limit, n // 10), 8), replace=False)] = True
    while True:
        idx = np.flatnonzero(chosen)
        weights, poly = fit_triharmonic(centres[idx], values[idx])
        model = RBFModel("triharmonic", centres[idx], weights, poly, None)
        residual = np.abs(model(centres) - values)
        residual[chosen] = 0.0
        room = limit - len(idx)
        if residual.max() <= tolerance or room <= 0:
            return model
        worst = np.argsort(residual)[::-1][:min(room, max(len(idx) // 2, 8))]
        worst = worst[residual[worst] > tolerance]
        chosen[worst] = True


# --------------------------------------------------------------------------- on a grid


def function_on_grid(model, points, resolution=64, *, padding=0.1):
    """Sample a fitted ``f`` on a grid of cubic cells around the samples.

    ``f`` is known only between its constraints: at the nodes within
    ``epsilon`` of the tangent plane of their nearest sample (and, for
    Wendland, within the support of that sample). Beyond the off-surface
    points ``f`` is extrapolated: the compactly supported one decays to 0
    with a sign that is noise, the global one may turn, and either makes
    zero sets that are not the surface. Those nodes get the signed
    distance to that tangent plane instead (Hoppe's function), which is
    reliable there and meets ``f`` at about ``+-epsilon``.

    Parameters
    ----------
    model : RBFModel
    points : array_like, shape (n, 3)
        The samples (their bounding box sets the grid).
    resolution : int, optional
        Cells along the longest side of the bounding box (at least 4).
    padding : float, optional
        Empty space on every side, as a fraction of the longest side.

    Returns
    -------
    volume : ndarray, shape (nx, ny, nz)
    origin : ndarray, shape (3,)
    spacing : float

    Raises
    ------
    TypeError, ValueError
        If the resolution is not an integer of at least 4.
    """
    resolution = as_integer(resolution, "resolution", minimum=MIN_RESOLUTION)
    points = as_points(points, dim=3)
    origin, spacing, shape = poisson_grid(points, resolution, padding=padding)
    axes = [origin[a] + spacing * np.arange(shape[a]) for a in range(3)]
    nodes = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    distance, nearest = cKDTree(model.points).query(nodes)
    volume = np.einsum("ij,ij->i", nodes - model.points[nearest],
                       model.normals[nearest])
    known = np.abs(volume) <= model.epsilon       # between the constraints
    if model.kernel == "wendland":
        known &= distance <= model.support
    volume[known] = model(nodes[known])
    return volume.reshape(shape), origin, spacing


def reconstruct(points, normals=None, resolution=64, *, kernel="wendland",
                padding=0.1, **options):
    """RBF surface reconstruction: the zero set of the fitted ``f``.

    Parameters
    ----------
    points, normals
        As :func:`fit`.
    resolution : int, optional
        Grid cells along the longest side (at least 4).
    kernel : {"wendland", "triharmonic"}, optional
    padding : float, optional
    **options
        Passed to :func:`fit` (``epsilon``, ``support``, ``max_centres``, ...).

    Returns
    -------
    vertices : ndarray, shape (m, 3)
    faces : ndarray of int64, shape (f, 3)
        Outward-facing triangles (``f`` grows outward).

    Raises
    ------
    TypeError, ValueError
        As :func:`fit`, and for a resolution that is not an integer >= 4.

    Examples
    --------
    >>> from surfrec_edu import datasets, mesh
    >>> sample = datasets.torus().sample(1500, seed=0)
    >>> v, f = reconstruct(sample.points, sample.normals, 40)
    >>> mesh.is_closed(f), mesh.genus(f)
    (True, 1)
    """
    resolution = as_integer(resolution, "resolution", minimum=MIN_RESOLUTION)
    model = fit(points, normals, kernel=kernel, **options)
    points = as_points(points, dim=3)
    volume, origin, spacing = function_on_grid(model, points, resolution,
                                               padding=padding)
    return isosurface(volume, 0.0, spacing=spacing, origin=origin)
