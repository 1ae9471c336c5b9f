"""Local feature size and r-sampling of plane curves.

The sampling condition of Amenta, Bern and Eppstein [1]_ measures density
against the *local feature size*: ``lfs(x)`` is the distance from a curve
point ``x`` to the medial axis (inner and outer). A finite set of samples is
an *r-sample* when every point of the curve lies within ``r lfs(x)`` of a
sample. The condition is scale-free and adapts itself: it asks for many
samples where the curve bends sharply (the medial axis comes close from the
inside) or where two parts of the curve come close (it comes close from
between them), and few where the curve is flat and alone.

Three functions, for the analytic curves of :mod:`surfrec_edu.datasets`
(objects with ``point(t)``, ``length``, ``parameter_at(s)``, parameter ``t``
in ``[0, 2 pi)``):

* :func:`local_feature_size` -- exact where the medial axis is known (circle,
  ellipse), otherwise from the Voronoi vertices of a very dense sample;
* :func:`r_sample` -- samples spaced evenly in the lfs-weighted arc length
  ``int ds / lfs``, refined until the sample is an r-sample;
* :func:`sampling_ratio` -- the smallest ``r`` for which given samples are an
  r-sample.

And one for a bare point set, :func:`estimate_local_feature_size`.

References
----------
.. [1] N. Amenta, M. Bern and D. Eppstein, "The crust and the beta-skeleton:
   combinatorial curve reconstruction", Graphical Models and Image
   Processing 60(2), 1998.
.. [2] J. W. Brandt and V. R. Algazi, "Continuous skeleton computation by
   Voronoi diagram", CVGIP: Image Understanding 55(3), 1992 (the Voronoi
   vertices of a dense sample converge to the medial axis).
"""

import weakref

import numpy as np
from scipy.spatial import cKDTree

from .._validation import (as_delaunay_input, as_integer, as_number,
                           as_positive, to_unit_box)
from ..foundations import voronoi

__all__ = [
    "local_feature_size",
    "r_sample",
    "sampling_ratio",
    "lfs_arclength",
    "numerical_lfs_model",
    "estimate_local_feature_size",
]

TWO_PI = 2 * np.pi

#: Default sampling ratio of the dense sample behind the numerical lfs.
DENSE_RATIO = 0.002

#: Points of the fine parameter grid behind the lfs-weighted arc length.
_GRID = 16384


# ------------------------------------------------------------------ checks


def _check_curve(curve):
    for name in ("point", "length", "parameter_at"):
        if not hasattr(curve, name):
            raise TypeError(
                "curve must be a closed plane curve from surfrec_edu.datasets (circle, "
                f"ellipse, fourier_curve, ...) with point(t), length and parameter_at(s); "
                f"{type(curve).__name__} has no {name!r}"
            )
    return curve


def _as_parameters(t, name="t"):
    if isinstance(t, (str, bytes)):
        raise TypeError(f"{name} must be an array of curve parameters, not {type(t).__name__}")
    array = np.asarray(t)
    if array.dtype == object or not (
        np.issubdtype(array.dtype, np.floating) or np.issubdtype(array.dtype, np.integer)
    ):
        raise TypeError(f"{name} must hold real numbers, got dtype {array.dtype}")
    array = array.astype(np.float64)
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} contains NaN or infinite values")
    return array


# ------------------------------------------------- numerical local feature size


class _VoronoiLFS:
    """Distance to the Voronoi vertices of a dense sample of a curve (a k-d tree)."""

    def __init__(self, vertices, n_samples):
        self.vertices = vertices
        self.n_samples = n_samples
        self.tree = cKDTree(vertices)

    def __call__(self, points):
        distance, _ = self.tree.query(points)
        return distance


def _voronoi_vertices(points):
    tri = voronoi.delaunay(points)
    centers = voronoi.circumcenters(tri.points, tri.simplices)
    return centers[np.all(np.isfinite(centers), axis=1)]


_CACHES = weakref.WeakKeyDictionary()


def _cache(curve):
    """A per-curve dictionary for grids and models (a throwaway one if the curve cannot be cached)."""
    try:
        return _CACHES.setdefault(curve, {})
    except TypeError:  # not weak-referenceable or unhashable
        return {}


def _grid(curve, n):
    """``n`` parameters evenly spaced in ``[0, 2 pi)``, and their arc lengths (cached per curve)."""
    cache = _cache(curve)
    key = ("grid", n)
    if key not in cache:
        u = np.arange(n) * (TWO_PI / n)
        cache[key] = (u, curve.arclength(u))
    return cache[key]


def numerical_lfs_model(curve, dense_ratio=DENSE_RATIO):
    """The Voronoi-vertex model of the medial axis of a curve, in two passes.

    Parameters
    ----------
    curve : datasets.Curve
        A closed curve from :mod:`surfrec_edu.datasets`.
    dense_ratio : float, optional
        The sampling ratio of the dense sample (see
        :func:`local_feature_size`), positive.

    Returns
    -------
    model : callable
        ``model(points)``, points of shape (k, 2): the distance from each
        to the nearest Voronoi vertex of the dense sample, shape (k,).
        Built once per curve and ``dense_ratio``, then cached.
    """
    curve = _check_curve(curve)
    dense_ratio = as_positive(dense_ratio, "dense_ratio")
    cache = _cache(curve)
    key = ("voronoi", dense_ratio)
    if key in cache:
        return cache[key]
    # Pass 1: a uniform sample shows where the medial axis comes close.
    t0, _ = _grid(curve, 4096)
    first = _VoronoiLFS(_voronoi_vertices(curve.point(t0)), len(t0))
    # Pass 2: a sample evenly spaced in int ds / lfs, a dense_ratio-sample
    # by the first estimate: dense where the medial axis is close.
    u, s = _grid(curve, _GRID)
    phi = _cumulative_phi(s, first(curve.point(u)), curve.length)
    m = int(np.clip(np.ceil(phi[-1] / (2 * dense_ratio)), 256, 400_000))
    s_table = np.append(s, curve.length)
    s_dense = np.interp(np.arange(m) * (phi[-1] / m), phi, s_table)
    dense = curve.point(curve.parameter_at(s_dense))
    model = _VoronoiLFS(_voronoi_vertices(dense), m)
    cache[key] = model
    return model


def _phi_table(curve, lfs_options):
    """Arc lengths of the fine grid and the lfs-weighted arc length there (cached)."""
    cache = _cache(curve)
    key = ("phi", tuple(sorted(lfs_options.items())))
    if key not in cache:
        u, s = _grid(curve, _GRID)
        phi = _cumulative_phi(s, local_feature_size(curve, u, **lfs_options), curve.length)
        cache[key] = (np.append(s, curve.length), phi)
    return cache[key]


def _cumulative_phi(s, lfs, length):
    """``int_0^s du / lfs(u)`` at ``s`` and at the full length (trapezoids, periodic)."""
    inverse = 1.0 / lfs
    ds = np.diff(np.append(s, length))
    steps = 0.5 * (inverse + np.roll(inverse, -1)) * ds
    return np.concatenate([[0.0], np.cumsum(steps)])


def local_feature_size(curve, t, *, method="auto", dense_ratio=DENSE_RATIO):
    r"""The local feature size of a plane curve at parameters ``t``.

    :math:`\mathrm{lfs}(x)` is the distance from the curve point :math:`x`
    to the medial axis of the curve, inner and outer parts together.

    Parameters
    ----------
    curve : datasets.Curve
        A closed curve from :mod:`surfrec_edu.datasets`.
    t : array_like, shape (k,)
        Curve parameters (any real values; the curve has period ``2 pi``).
    method : {"auto", "exact", "voronoi"}, optional
        ``"exact"`` uses the curve's known medial axis (circle, ellipse: the
        curve's own ``local_feature_size``); ``"voronoi"`` measures the
        distance to the nearest Voronoi vertex of a dense sample of the
        curve; ``"auto"`` (default) is exact when the curve knows its medial
        axis and Voronoi otherwise.
    dense_ratio : float, optional
        For ``"voronoi"``: the dense sample is spaced evenly in
        :math:`\int ds/\mathrm{lfs}` so that it is (by a first estimate) a
        ``dense_ratio``-sample, with at least 256 and at most 400,000
        points. The dense sample is built once per curve and cached.

    Returns
    -------
    lfs : ndarray, shape ``t.shape``

    Raises
    ------
    TypeError
        If ``curve`` is not a curve or ``t`` not real numbers.
    ValueError
        If ``t`` has NaN or infinite values, ``method`` is unknown, or
        ``method="exact"`` for a curve whose medial axis is not known.

    Notes
    -----
    Accuracy of the Voronoi estimate. The Voronoi vertices of a dense sample
    lie within :math:`O(h^2)` of the medial axis for sample spacing
    :math:`h` ([2]_; see chapter 3 for the measured rate), and they are
    spaced :math:`O(h)` apart along it, so the distance to the nearest one
    overestimates lfs by a relative error of order ``dense_ratio**2``: on
    the ellipse with semi-axes 2 and 1 the default gives a relative error
    below ``1e-4`` everywhere (``tests/test_sampling.py`` checks it, and
    that the error falls with ``dense_ratio``).

    Examples
    --------
    >>> from surfrec_edu import datasets
    >>> local_feature_size(datasets.circle(2.0), [0.0, 1.0])
    array([2., 2.])
    >>> e = datasets.ellipse(2.0, 1.0)
    >>> float(local_feature_size(e, 0.0))  # b^2 / a at the major axis' end
    0.5
    """
    curve = _check_curve(curve)
    t = _as_parameters(t)
    if method not in ("auto", "exact", "voronoi"):
        raise ValueError("method must be 'auto', 'exact' or 'voronoi', "
                         f"got {method!r}")
    exact = getattr(curve, "local_feature_size", None)
    if method == "exact" and exact is None:
        raise ValueError(
            f"the medial axis of {type(curve).__name__} is not known "
            "exactly; use method='voronoi' (or 'auto')")
    if method in ("auto", "exact") and exact is not None:
        return np.asarray(exact(t), dtype=np.float64)
    model = numerical_lfs_model(curve, dense_ratio)
    return model(curve.point(t).reshape(-1, 2)).reshape(t.shape)


def lfs_arclength(curve, t, **lfs_options):
    r"""The lfs-weighted arc length :math:`\Phi(t) = \int_0^{s(t)} du / \mathrm{lfs}`.

    An r-sample needs about :math:`\Phi(2\pi) / (2r)` samples, so
    :math:`\Phi(2\pi)` (the curve's "feature count") says how hard the curve
    is to sample. Computed with the trapezoid rule on 16,384 points evenly
    spaced in the parameter.

    Parameters
    ----------
    curve : datasets.Curve
    t : array_like, shape (k,)
        Parameters in ``[0, 2 pi]``.
    **lfs_options
        Passed to :func:`local_feature_size`.

    Returns
    -------
    phi : ndarray, shape ``t.shape``
        Increasing; ``lfs_arclength(curve, 2 * np.pi)`` is the total.

    Examples
    --------
    >>> from surfrec_edu import datasets
    >>> round(float(lfs_arclength(datasets.circle(3.0), 2 * np.pi)), 6)  # 2 pi r / r
    6.283185
    """
    curve = _check_curve(curve)
    t = _as_parameters(t)
    s_table, phi = _phi_table(curve, lfs_options)
    s_t = np.where(t >= TWO_PI, curve.length, curve.arclength(np.clip(t, 0, TWO_PI)))
    return np.interp(s_t, s_table, phi)


# -------------------------------------------------------------- sampling ratio


def _crossings(curve, t0, t1, p0, p1, iterations=48):
    """Per gap, the parameter where the curve crosses the bisector of its two end samples.

    Bisection on ``|x(u) - p0|^2 - |x(u) - p1|^2``, negative at ``t0`` and
    positive at ``t1``, for all gaps at once.
    """
    low, high = t0.copy(), t1.copy()
    for _ in range(iterations):
        mid = 0.5 * (low + high)
        x = curve.point(mid)
        f = np.sum((x - p0) ** 2, axis=1) - np.sum((x - p1) ** 2, axis=1)
        negative = f < 0
        low = np.where(negative, mid, low)
        high = np.where(negative, high, mid)
    return 0.5 * (low + high)


def sampling_ratio(curve, t_samples, *, grid=4096, per_gap=16,
                   return_worst=False, **lfs_options):
    r"""The smallest ``r`` for which samples of a curve form an r-sample.

    .. math::

        r^* = \max_{x \in \gamma} \frac{d(x, P)}{\mathrm{lfs}(x)},

    with :math:`d(x, P)` the distance to the nearest sample (a k-d tree over
    all samples, so samples on a nearby part of the curve count too).

    The maximum is searched on ``grid`` curve points evenly spaced in the
    parameter, on ``per_gap`` points inside every gap between consecutive
    samples, and, where the worst point usually lies, at the point of every
    gap equidistant from its two end samples (found by bisection); the
    ten worst gaps are then searched again on 256 points each.

    Parameters
    ----------
    curve : datasets.Curve
    t_samples : array_like, shape (m,)
        Curve parameters of the samples, in any order (taken modulo
        ``2 pi``; repeats are ignored). At least one.
    grid, per_gap : int, optional
        Search resolution (see above).
    return_worst : bool, optional
        Also return the parameter of the worst curve point.
    **lfs_options
        Passed to :func:`local_feature_size` (``method``, ``dense_ratio``).

    Returns
    -------
    ratio : float
    t_worst : float
        Only with ``return_worst=True``: where the maximum is attained.

    Raises
    ------
    TypeError, ValueError
        For a non-curve, non-numeric or non-finite parameters, or no samples.

    Examples
    --------
    >>> from surfrec_edu import datasets
    >>> t = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    end = np.append(t[1:], t[0] + TWO_PI)          # the gap after sample i
    >>> bool(abs(r - np.pi / 60) < 1e-3)
    True
    """
    curve = _check_curve(curve)
    t = _as_parameters(t_samples, "t_samples").ravel()
    t = np.unique(np.mod(t, TWO_PI))
    if len(t) == 0:
        raise ValueError("t_samples needs at least one sample")
    grid = as_integer(grid, "grid", minimum=1)
    per_gap = as_integer(per_gap, "per_gap", minimum=0)
    samples = curve.point(t)
    tree = cKDTree(samples)

    def ratio_at(u, lfs=None):
        """d(x(u), P) / lfs(x(u)) at the curve parameters u."""
        if lfs is None:
            lfs = local_feature_size(curve, u, **lfs_options)
        return tree.query(curve.point(u))[0] / lfs

    # Candidates: a grid, points inside every gap between consecutive
    # samples, and each gap's point equidistant from its two samples.
    end = np.append(t[1:], t[0] + TWO_PI)          # the gap after each sample
    u_grid, lfs_grid = _grid_lfs(curve, grid, lfs_options)
    inner = _gap_points(t, end, np.arange(1, per_gap + 1) / (per_gap + 1))
    cross = _crossings(curve, t, end, samples, np.roll(samples, -1, axis=0))
    candidates = np.concatenate([u_grid, inner, cross])
    values = np.concatenate([ratio_at(u_grid, lfs_grid),
                             ratio_at(np.concatenate([inner, cross]))])
    # The ten worst gaps, searched again on 256 points each.
    top = _worst_gaps(t, end, candidates, values, 10)
    refine = _gap_points(t[top], end[top], np.linspace(0, 1, 258)[1:-1])
    candidates = np.concatenate([candidates, refine])
    values = np.concatenate([values, ratio_at(refine)])
    best = int(np.argmax(values))
    if return_worst:
        return float(values[best]), float(np.mod(candidates[best], TWO_PI))
    return float(values[best])


def _grid_lfs(curve, grid, lfs_options):
    """``grid`` parameters evenly spaced, and the lfs there (cached per curve)."""
    u_grid, _ = _grid(curve, grid)
    cache = _cache(curve)
    key = ("lfs", grid, tuple(sorted(lfs_options.items())))
    if key not in cache:
        cache[key] = local_feature_size(curve, u_grid, **lfs_options)
    return u_grid, cache[key]


def _gap_points(start, end, fractions):
    """The parameters at ``fractions`` of every gap ``[start, end]``, gap by gap."""
    return (start[:, None] + fractions * (end - start)[:, None]).ravel()


def _worst_gaps(t, end, candidates, values, count):
    """The ``count`` gaps (indices of their first sample) with the largest value."""
    wrapped = np.where(candidates < t[0], candidates + TWO_PI, candidates)
    gap_of = np.clip(np.searchsorted(end, wrapped), 0, len(t) - 1)
    worst_per_gap = np.full(len(t), -np.inf)
    np.maximum.at(worst_per_gap, gap_of, values)
    return np.argsort(worst_per_gap)[-count:]


# -------------------------------------------------------------------- r-sample


def r_sample(curve, r, *, seed=None, jitter=0.5, max_points=1_000_000,
             **lfs_options):
    r"""An r-sample of a curve: every curve point within ``r lfs`` of a sample.

    The samples are placed evenly in the lfs-weighted arc length
    :math:`\Phi(s) = \int_0^s du/\mathrm{lfs}(u)` (:func:`lfs_arclength`),
    so their spacing is proportional to lfs: dense where the curve bends
    sharply or comes close to itself, sparse where it is flat and alone.
    With spacing :math:`\Delta\Phi = 2r` a curve point between two samples
    is about :math:`r\,\mathrm{lfs}` from the nearer one; the number of
    samples is then raised until :func:`sampling_ratio` confirms the bound
    (usually one or two steps), so the result is an r-sample up to the
    accuracy of :func:`sampling_ratio`'s search and of the lfs.

    Parameters
    ----------
    curve : datasets.Curve
    r : float
        The sampling ratio wanted, positive. (The reconstruction theorems
        need ``r < 1``; the crust wants ``r <= 0.25``.)
    seed : int or numpy.random.Generator, optional
        ``None`` (default): deterministic samples, the first at ``t = 0``.
        Otherwise a random sample: a random starting point and each sample
        moved at random by up to ``jitter / 2`` of its spacing. An int gives
        the same sample every time; a Generator is advanced (one draw of
        ``m + 1`` numbers per refinement round).
    jitter : float, optional
        In ``[0, 1)``; only used with a seed.
    max_points : int, optional
        Refuse (ValueError) to return more samples than this.
    **lfs_options
        Passed to :func:`local_feature_size`.

    Returns
    -------
    points : ndarray, shape (m, 2)
        The samples, in curve order (increasing ``t``), at least 3 of them.
    t : ndarray, shape (m,)
        Their parameters, increasing, in ``[0, 2 pi)``.

    Raises
    ------
    TypeError, ValueError
        For a non-curve, ``r <= 0``, ``jitter`` outside ``[0, 1)``, or when
        more than ``max_points`` samples would be needed.

    Examples
    --------
    >>> from surfrec_edu import datasets
    >>> e = datasets.ellipse(2.0, 1.0)
    >>> points, t = r_sample(e, 0.25)
    >>> bool(sampling_ratio(e, t) <= 0.25)
    True
    """
    curve = _check_curve(curve)
    r = as_positive(r, "r")
    jitter = as_number(jitter, "jitter", low=0, high=1, high_open=True)
    max_points = as_integer(max_points, "max_points", minimum=3)
    s_table, phi = _phi_table(curve, lfs_options)
    m = max(3, int(np.ceil(phi[-1] / (2 * r))))    # spacing 2r in Phi
    for _ in range(40):
        if m > max_points:
            raise ValueError(
                f"an r-sample with r = {r:g} of this curve needs more than "
                f"max_points = {max_points} samples")
        t = _place_samples(curve, m, s_table, phi, seed, jitter)
        ratio = sampling_ratio(curve, t, **lfs_options)
        if ratio <= r:
            return curve.point(t), t
        m = max(m + 1, int(np.ceil(m * min(ratio / r, 2.0) * 1.01)))
    raise RuntimeError("r_sample did not converge")  # pragma: no cover


def _place_samples(curve, m, s_table, phi, seed, jitter):
    """``m`` parameters evenly spaced in the lfs-weighted arc length."""
    total = phi[-1]
    if seed is None:
        positions = np.arange(m, dtype=np.float64)
    else:
        rng = np.random.default_rng(seed)
        positions = (np.arange(m) + rng.random()
                     + jitter * (rng.random(m) - 0.5))
    positions = np.mod(positions * (total / m), total)
    t = curve.parameter_at(np.interp(positions, phi, s_table))
    return np.sort(np.mod(t, TWO_PI))


# ------------------------------------------------------------ sampled curves


def estimate_local_feature_size(points):
    """Estimate lfs at the samples of a curve from the samples alone.

    The distance from each sample to the nearest Voronoi vertex of the
    sample set. For a dense sample the Voronoi vertices approximate the
    medial axis (inner and outer), so this approximates lfs at the samples
    without knowing the curve (the idea behind the pole-based estimates of
    Amenta, Bern and Eppstein [1]_). It is only as good as the sample: for
    an r-sample the error is of order ``r`` times lfs.

    Parameters
    ----------
    points : array_like, shape (n, 2)
        Samples of one or more closed curves, any order; at least 3, no
        duplicates, not all collinear.

    Returns
    -------
    lfs : ndarray, shape (n,)

    Raises
    ------
    TypeError, ValueError
        As :func:`surfrec_edu.voronoi.delaunay`.

    Examples
    --------
    >>> from surfrec_edu import datasets
    >>> points = datasets.circle(2.0).sample(200).points
    >>> bool(np.allclose(estimate_local_feature_size(points), 2.0))
    True
    """
    unit, _, scale = to_unit_box(as_delaunay_input(points, dim=2))  # exact
    distance, _ = cKDTree(_voronoi_vertices(unit)).query(unit)
    return distance * scale
