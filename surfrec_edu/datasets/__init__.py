"""Data with known answers, perturbations of it, and the real scans of the course.

Three kinds of data:

* **Analytic shapes** whose normals, curvature, area, genus and (for the
  circle and the ellipse) medial axis are known exactly, so that a test or a
  chapter can compare a reconstruction with the truth: the plane curves
  :func:`circle`, :func:`ellipse` and :func:`fourier_curve`, the surfaces
  :func:`sphere`, :func:`ellipsoid`, :func:`torus` (genus 1) and
  :func:`double_torus` (genus 2). Each samples itself evenly or at random.
* **Perturbations**, all seeded: :func:`add_noise`, :func:`add_outliers`,
  :func:`nonuniform_subsample`, and :func:`remove_duplicates`, which merges
  repeated points (the algorithms of the package refuse them).
* **Real data**: the Stanford bunny, its zippered mesh (:func:`load_bunny`)
  and its ten original range scans (:func:`load_bunny_scans`) [1]_, three
  meshes from the common 3D test models (:func:`load_model`) and the sample
  inputs of the power crust program (:func:`load_powercrust_sample`).

Where the real data comes from
------------------------------
Files are looked up by their path in the course's data folder layout (for
example ``stanford_bunny/data/bun000.ply``), first in the folder named by
the environment variable ``SURFREC_DATA`` (read-only: nothing is ever
written there), then in a cache folder (:func:`cache_dir`: ``SURFREC_CACHE``,
else ``$XDG_CACHE_HOME/surfrec_edu``, else ``~/.cache/surfrec_edu``). A file
found in neither is downloaded once from its original source
(:data:`BASE_URLS`) into the cache. Every file, wherever found, is checked
against the SHA-256 sum the package ships (``surfrec_edu/data/SHA256SUMS.txt``);
a mismatch raises :class:`ChecksumError`. When a file is absent and cannot
be downloaded, :class:`DataUnavailableError` says what to download, from
where, and where to put it.

The Stanford Computer Graphics Laboratory asks that the bunny be credited
to it; see the book's data credits page.

References
----------
.. [1] G. Turk and M. Levoy, "Zippered polygon meshes from range images",
   SIGGRAPH 1994. Data: The Stanford 3D Scanning Repository,
   http://graphics.stanford.edu/data/3Dscanrep/
.. [2] C. Moenning and N. A. Dodgson, "Fast marching farthest point
   sampling", Eurographics 2003 (farthest-point sampling).
"""

import functools
import hashlib
import http.client
import importlib.resources
import math
import os
import secrets
import shutil
import sys
import tarfile
import urllib.error
import urllib.request
import warnings
from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from typing import NamedTuple

import numpy as np

from .._validation import as_points

__all__ = [
    # analytic curves
    "Curve",
    "CurveSample",
    "Ellipse",
    "Circle",
    "FourierCurve",
    "circle",
    "ellipse",
    "fourier_curve",
    # analytic surfaces
    "Surface",
    "SurfaceSample",
    "Sphere",
    "Ellipsoid",
    "Torus",
    "DoubleTorus",
    "sphere",
    "ellipsoid",
    "torus",
    "double_torus",
    "Stretched",
    "stretched",
    "farthest_point_subset",
    # random shapes (random_shapes.py)
    "Warped",
    "warped",
    "Blob",
    "blob",
    "random_rigid_motion",
    # perturbations
    "add_noise",
    "add_outliers",
    "nonuniform_subsample",
    "remove_duplicates",
    # real data
    "Bunny",
    "load_bunny",
    "load_bunny_scans",
    "load_model",
    "load_powercrust_sample",
    "MODELS",
    "POWERCRUST_SAMPLES",
    "BUNNY_SCANS",
    "BASE_URLS",
    "fetch",
    "data_dir",
    "cache_dir",
    "DataUnavailableError",
    "ChecksumError",
]


# ---------------------------------------------------------------------------
# input helpers


def _rng(seed):
    """``np.random.default_rng(seed)``; a Generator passes through."""
    if isinstance(seed, np.random.Generator):
        return seed
    return np.random.default_rng(seed)


def _as_parameters(t):
    t = np.asarray(t, dtype=np.float64)
    if not np.all(np.isfinite(t)):
        raise ValueError("curve parameters t must be finite")
    return t


def _as_coordinates(points, dim, name="points"):
    """Real finite coordinates with the last axis of length ``dim`` (any leading shape)."""
    array = np.asarray(points)
    if array.dtype == object or not (
        np.issubdtype(array.dtype, np.floating) or np.issubdtype(array.dtype, np.integer)
    ):
        raise TypeError(f"{name} must hold real numbers, got dtype {array.dtype}")
    array = array.astype(np.float64, copy=False)
    if array.ndim == 0 or array.shape[-1] != dim:
        raise ValueError(f"{name} must have shape (..., {dim}), got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} contains NaN or infinite coordinates")
    return array


def _unit(vectors):
    """Rows scaled to unit length; zero rows stay zero."""
    length = np.linalg.norm(vectors, axis=-1, keepdims=True)
    return np.divide(vectors, length, out=np.zeros_like(vectors), where=length > 0)


def _positive(value, name):
    value = float(value)
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"{name} must be a positive number, got {value}")
    return value


def _center(center, dim):
    center = np.asarray(center, dtype=np.float64)
    if center.shape != (dim,) or not np.all(np.isfinite(center)):
        raise ValueError(f"center must be {dim} finite numbers, got {center!r}")
    return tuple(float(c) for c in center)


# Gauss-Legendre nodes and weights on [-1, 1], for arc lengths.
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(8)


# ---------------------------------------------------------------------------
# curves


class CurveSample(NamedTuple):
    """Samples of a plane curve.

    Attributes
    ----------
    points : ndarray, shape (n, 2)
    normals : ndarray, shape (n, 2)
        Exact outward unit normals.
    t : ndarray, shape (n,)
        The curve parameters of the samples, in ``[0, 2 pi)``, increasing.
    """

    points: np.ndarray
    normals: np.ndarray
    t: np.ndarray


class Curve:
    """A smooth simple closed plane curve ``gamma(t)``, ``t`` in ``[0, 2 pi)``.

    Subclasses give ``point``, ``derivative`` and ``second_derivative``; the
    curve runs counterclockwise, so the outward normal is the tangent turned
    clockwise and the curvature is positive where the curve is convex.
    Every method takes ``t`` of any shape and returns arrays of shape
    ``t.shape`` (scalars) or ``t.shape + (2,)`` (vectors).
    """

    #: Number of Gauss-Legendre panels of the arc-length table.
    _PANELS = 2048

    def point(self, t):
        """The point ``gamma(t)``, shape ``t.shape + (2,)``."""
        raise NotImplementedError

    def derivative(self, t):
        """``gamma'(t)``, shape ``t.shape + (2,)``."""
        raise NotImplementedError

    def second_derivative(self, t):
        """``gamma''(t)``, shape ``t.shape + (2,)``."""
        raise NotImplementedError

    def tangent(self, t):
        """Unit tangent in the direction of increasing ``t``, shape ``t.shape + (2,)``."""
        return _unit(self.derivative(t))

    def normal(self, t):
        """Outward unit normal, shape ``t.shape + (2,)``."""
        tangent = self.tangent(t)
        return np.stack([tangent[..., 1], -tangent[..., 0]], axis=-1)

    def curvature(self, t):
        """Signed curvature ``(x'y'' - y'x'') / |gamma'|^3``, positive where convex; shape ``t.shape``."""
        d1, d2 = self.derivative(t), self.second_derivative(t)
        cross = d1[..., 0] * d2[..., 1] - d1[..., 1] * d2[..., 0]
        return cross / np.linalg.norm(d1, axis=-1) ** 3

    def speed(self, t):
        """``|gamma'(t)|``, shape ``t.shape``."""
        return np.linalg.norm(self.derivative(t), axis=-1)

    @functools.cached_property
    def _arclength_table(self):
        edges = np.linspace(0.0, 2 * np.pi, self._PANELS + 1)
        half = 0.5 * (edges[1] - edges[0])
        nodes = (edges[:-1] + half)[:, None] + half * _GL_NODES
        panel = half * (self.speed(nodes) @ _GL_WEIGHTS)
        cumulative = np.concatenate([[0.0], np.cumsum(panel)])
        cumulative[-1] = math.fsum(panel)  # the total without the rounding of a running sum
        return edges, cumulative

    @property
    def length(self):
        """The length of the curve (Gauss-Legendre quadrature, near machine precision)."""
        return float(self._arclength_table[1][-1])

    def _integral(self, a, b):
        half = 0.5 * (b - a)
        nodes = (0.5 * (a + b))[..., None] + half[..., None] * _GL_NODES
        return half * (self.speed(nodes) @ _GL_WEIGHTS)

    def arclength(self, t):
        """Arc length from ``gamma(0)`` to ``gamma(t)`` along increasing ``t``.

        Parameters
        ----------
        t : array_like
            Any real parameters (a full turn adds :attr:`length`).

        Returns
        -------
        s : ndarray, shape ``t.shape``
        """
        t = _as_parameters(t)
        edges, cumulative = self._arclength_table
        turns, rest = np.divmod(t, 2 * np.pi)
        panel = np.clip(np.searchsorted(edges, rest, side="right") - 1, 0, self._PANELS - 1)
        return turns * self.length + cumulative[panel] + self._integral(edges[panel], rest)

    def parameter_at(self, s):
        """The parameter ``t`` at arc length ``s`` from ``gamma(0)`` (inverse of :meth:`arclength`).

        Parameters
        ----------
        s : array_like
            Arc lengths, any real values (taken modulo :attr:`length`).

        Returns
        -------
        t : ndarray, shape ``s.shape``, in ``[0, 2 pi)``
        """
        s = np.mod(_as_parameters(s), self.length)
        edges, cumulative = self._arclength_table
        t = np.interp(s, cumulative, edges)
        for _ in range(4):  # Newton on arclength(t) = s; quadratic from a 1e-7 start
            t = t - (self.arclength(t) - s) / self.speed(t)
        return np.mod(t, 2 * np.pi)

    def sample(self, n, *, uniform_in="arclength", random=False, seed=0):
        """Sample the curve.

        Parameters
        ----------
        n : int
            Number of samples, at least 3.
        uniform_in : {"arclength", "parameter"}, optional
            Spread the samples evenly (or uniformly at random) in arc length,
            or in the parameter ``t`` (then denser where the curve is slower).
        random : bool, optional
            False (default): evenly spaced, starting at ``t = 0``. True:
            independent uniform samples, sorted along the curve.
        seed : int or numpy.random.Generator, optional
            Seed of ``np.random.default_rng`` (only with ``random=True``).

        Returns
        -------
        CurveSample
            ``(points (n, 2), normals (n, 2), t (n,))``, ordered by ``t``.

        Raises
        ------
        ValueError
            If ``n < 3`` or ``uniform_in`` is not one of the two choices.

        Examples
        --------
        >>> points, normals, t = ellipse(2.0, 1.0).sample(100)
        >>> points.shape, normals.shape
        ((100, 2), (100, 2))
        """
        n = int(n)
        if n < 3:
            raise ValueError(f"n must be at least 3, got {n}")
        if uniform_in not in ("arclength", "parameter"):
            raise ValueError(f"uniform_in must be 'arclength' or 'parameter', got {uniform_in!r}")
        fractions = np.sort(_rng(seed).random(n)) if random else np.arange(n) / n
        if uniform_in == "arclength":
            t = self.parameter_at(fractions * self.length)
        else:
            t = 2 * np.pi * fractions
        return CurveSample(self.point(t), self.normal(t), t)

    def polygon(self, n=512):
        """``n`` points evenly spaced in arc length, for drawing; shape (n, 2)."""
        return self.sample(n).points


@dataclass(frozen=True, eq=False)
class Ellipse(Curve):
    """The ellipse ``center + (a cos t, b sin t)``, ``t`` in ``[0, 2 pi)``.

    Parameters
    ----------
    a, b : float
        Semi-axes along x and y (positive).
    center : tuple of 2 float, optional

    Examples
    --------
    >>> e = Ellipse(2.0, 1.0)
    >>> e.medial_axis()  # the segment between the centres of curvature at (+-2, 0)
    array([[-1.5,  0. ],
           [ 1.5,  0. ]])
    """

    a: float = 1.0
    b: float = 1.0
    center: tuple = (0.0, 0.0)

    def __post_init__(self):
        object.__setattr__(self, "a", _positive(self.a, "a"))
        object.__setattr__(self, "b", _positive(self.b, "b"))
        object.__setattr__(self, "center", _center(self.center, 2))

    def point(self, t):
        t = _as_parameters(t)
        return np.stack([self.a * np.cos(t), self.b * np.sin(t)], -1) + np.asarray(self.center)

    def derivative(self, t):
        t = _as_parameters(t)
        return np.stack([-self.a * np.sin(t), self.b * np.cos(t)], -1)

    def second_derivative(self, t):
        t = _as_parameters(t)
        return np.stack([-self.a * np.cos(t), -self.b * np.sin(t)], -1)

    def inside(self, points):
        """True for points strictly inside; ``points`` shape (..., 2)."""
        p = _as_coordinates(points, 2) - np.asarray(self.center)
        return (p[..., 0] / self.a) ** 2 + (p[..., 1] / self.b) ** 2 < 1

    def medial_axis(self):
        """The exact medial axis: a segment along the major axis.

        Its ends are the centres of curvature at the ends of the major axis,
        ``x = +-(a^2 - b^2) / a`` when ``a >= b`` (for a circle, both ends
        are the centre). The outer medial axis of a convex curve is empty.

        Returns
        -------
        segment : ndarray, shape (2, 2)
            The two end points.
        """
        c = np.asarray(self.center)
        if self.a >= self.b:
            half = np.array([(self.a**2 - self.b**2) / self.a, 0.0])
        else:
            half = np.array([0.0, (self.b**2 - self.a**2) / self.b])
        return np.stack([c - half, c + half])

    def local_feature_size(self, t):
        """Exact local feature size at ``gamma(t)``: the distance to the medial axis; shape ``t.shape``."""
        p = self.point(t)
        a, b = self.medial_axis()
        direction = b - a
        length2 = direction @ direction
        u = np.zeros(p.shape[:-1]) if length2 == 0 else np.clip((p - a) @ direction / length2, 0, 1)
        return np.linalg.norm(p - (a + u[..., None] * direction), axis=-1)


@dataclass(frozen=True, eq=False)
class Circle(Ellipse):
    """The circle of radius ``radius`` about ``center``; medial axis: the centre.

    Parameters
    ----------
    radius : float
    center : tuple of 2 float, optional
    """

    radius: float = 1.0

    def __init__(self, radius=1.0, center=(0.0, 0.0)):
        radius = _positive(radius, "radius")
        object.__setattr__(self, "radius", radius)
        super().__init__(radius, radius, center)


def circle(radius=1.0, *, center=(0.0, 0.0)):
    """A circle, a :class:`Circle` (an :class:`Ellipse` with ``a = b``).

    Examples
    --------
    >>> c = circle(2.0)
    >>> float(c.curvature(0.3)), round(c.length, 12) == round(4 * np.pi, 12)
    (0.5, True)
    """
    return Circle(radius, center)


def ellipse(a=2.0, b=1.0, *, center=(0.0, 0.0)):
    """An axis-aligned ellipse with semi-axes ``a`` (x) and ``b`` (y): an :class:`Ellipse`.

    Examples
    --------
    >>> e = ellipse(2.0, 1.0)
    >>> float(e.curvature(0.0))  # a / b^2 at the end of the major axis
    2.0
    """
    return Ellipse(a, b, center)


@dataclass(frozen=True, eq=False)
class FourierCurve(Curve):
    """The star-shaped curve ``center + r(t) (cos t, sin t)`` with a Fourier radius.

    ``r(t) = scale * (1 + sum_k cos_k cos(k t) + sin_k sin(k t))``. While
    ``sum |cos_k| + |sin_k| < 1`` the radius is positive, so the curve is a
    polar graph: simple, closed, smooth and star-shaped about ``center``.

    Parameters
    ----------
    frequencies : tuple of int
    cos_coefficients, sin_coefficients : tuple of float
    scale : float, optional
    center : tuple of 2 float, optional
    """

    frequencies: tuple = (3,)
    cos_coefficients: tuple = (0.2,)
    sin_coefficients: tuple = (0.0,)
    scale: float = 1.0
    center: tuple = (0.0, 0.0)

    def __post_init__(self):
        k = tuple(int(f) for f in self.frequencies)
        a = tuple(float(c) for c in self.cos_coefficients)
        b = tuple(float(c) for c in self.sin_coefficients)
        if not (len(k) == len(a) == len(b)):
            raise ValueError("frequencies, cos_coefficients and sin_coefficients must have equal lengths")
        if any(f < 1 for f in k):
            raise ValueError("frequencies must be positive integers")
        if np.sum(np.abs(a)) + np.sum(np.abs(b)) >= 1:
            raise ValueError("the coefficients' absolute values must sum to less than 1 (positive radius)")
        object.__setattr__(self, "frequencies", k)
        object.__setattr__(self, "cos_coefficients", a)
        object.__setattr__(self, "sin_coefficients", b)
        object.__setattr__(self, "scale", _positive(self.scale, "scale"))
        object.__setattr__(self, "center", _center(self.center, 2))

    def radius(self, t, derivative=0):
        """``r(t)`` or its first or second derivative; shape ``t.shape``."""
        t = _as_parameters(t)
        k = np.asarray(self.frequencies, dtype=np.float64)
        a, b = np.asarray(self.cos_coefficients), np.asarray(self.sin_coefficients)
        kt = t[..., None] * k
        if derivative == 0:
            r = 1 + np.cos(kt) @ a + np.sin(kt) @ b
        elif derivative == 1:
            r = -np.sin(kt) @ (k * a) + np.cos(kt) @ (k * b)
        elif derivative == 2:
            r = -np.cos(kt) @ (k**2 * a) - np.sin(kt) @ (k**2 * b)
        else:
            raise ValueError("derivative must be 0, 1 or 2")
        return self.scale * r

    def point(self, t):
        t = _as_parameters(t)
        r = self.radius(t)
        return np.stack([r * np.cos(t), r * np.sin(t)], -1) + np.asarray(self.center)

    def derivative(self, t):
        t = _as_parameters(t)
        r, dr = self.radius(t), self.radius(t, 1)
        c, s = np.cos(t), np.sin(t)
        return np.stack([dr * c - r * s, dr * s + r * c], -1)

    def second_derivative(self, t):
        t = _as_parameters(t)
        r, dr, ddr = self.radius(t), self.radius(t, 1), self.radius(t, 2)
        c, s = np.cos(t), np.sin(t)
        return np.stack([(ddr - r) * c - 2 * dr * s, (ddr - r) * s + 2 * dr * c], -1)

    def inside(self, points):
        """True for points strictly inside; ``points`` shape (..., 2)."""
        p = _as_coordinates(points, 2) - np.asarray(self.center)
        angle = np.arctan2(p[..., 1], p[..., 0])
        return np.hypot(p[..., 0], p[..., 1]) < self.radius(angle)


def fourier_curve(seed=0, *, n_terms=4, amplitude=0.3, decay=1.5, scale=1.0, center=(0.0, 0.0)):
    """A random smooth simple closed curve: a :class:`FourierCurve`.

    ``r(t) = scale (1 + sum_{k=2}^{n_terms+1} a_k cos kt + b_k sin kt)`` with
    normal random ``a_k, b_k`` damped like ``k^-decay`` and rescaled so that
    ``sum |a_k| + |b_k| = amplitude``. Hence ``r`` stays within
    ``scale (1 +- amplitude)``: positive, so the curve is simple and
    star-shaped about ``center``. (Frequency 1, which mostly moves the
    curve, is left out.)

    Parameters
    ----------
    seed : int or numpy.random.Generator, optional
    n_terms : int, optional
        Number of frequencies (2 to ``n_terms + 1``).
    amplitude : float, optional
        In ``(0, 1)``: how far the radius may stray from ``scale``.
    decay : float, optional
        Higher values give smoother, rounder curves.
    scale, center : optional
        Mean radius and centre.

    Returns
    -------
    FourierCurve

    Raises
    ------
    ValueError
        If ``amplitude`` is not in ``(0, 1)`` or ``n_terms < 1``.

    Examples
    --------
    >>> curve = fourier_curve(seed=3)
    >>> bool(np.all(curve.radius(np.linspace(0, 2 * np.pi, 1000)) > 0))
    True
    """
    amplitude = float(amplitude)
    if not 0 < amplitude < 1:
        raise ValueError(f"amplitude must lie in (0, 1), got {amplitude}")
    n_terms = int(n_terms)
    if n_terms < 1:
        raise ValueError(f"n_terms must be at least 1, got {n_terms}")
    rng = _rng(seed)
    k = np.arange(2, n_terms + 2)
    coefficients = rng.normal(size=(2, n_terms)) * k ** (-float(decay))
    coefficients *= amplitude / np.abs(coefficients).sum()
    return FourierCurve(tuple(k), tuple(coefficients[0]), tuple(coefficients[1]), scale, center)


# ---------------------------------------------------------------------------
# surfaces


class SurfaceSample(NamedTuple):
    """Samples of a surface: ``points`` (n, 3) and their exact outward unit ``normals`` (n, 3)."""

    points: np.ndarray
    normals: np.ndarray


def farthest_point_subset(points, n, *, seed=0):
    """Indices of ``n`` of ``points`` chosen by farthest-point sampling.

    Starting from a random point, repeatedly add the point farthest from
    those chosen. The chosen points are evenly spread: none is closer to
    another than the final covering radius ``r`` and every input point is
    within ``r`` of a chosen one, so nearest-neighbour distances among the
    chosen points lie roughly in ``[r, 2r]``. Any prefix of the result is
    itself such a subset.

    Parameters
    ----------
    points : array_like, shape (m, d)
    n : int
        ``1 <= n <= m``.
    seed : int or numpy.random.Generator, optional
        Chooses the first point.

    Returns
    -------
    index : ndarray of int64, shape (n,)
        In the order chosen.

    Raises
    ------
    ValueError
        If ``n`` is out of range or the points are invalid.

    Notes
    -----
    After the first few picks the update only touches the points within
    the current covering radius of the new pick (found with a k-d tree), so
    the cost is about ``n`` k-d tree queries plus ``n`` passes of ``argmax``
    over ``m`` distances.

    Examples
    --------
    >>> grid = np.stack(np.meshgrid(np.arange(10.0), np.arange(10.0)), -1).reshape(-1, 2)
    >>> farthest_point_subset(grid, 4, seed=0).shape
    (4,)
    """
    from scipy.spatial import cKDTree

    points = as_points(points)
    n = int(n)
    if not 1 <= n <= len(points):
        raise ValueError(f"n must be between 1 and the number of points {len(points)}, got {n}")
    tree = cKDTree(points)
    chosen = np.empty(n, dtype=np.int64)
    chosen[0] = _rng(seed).integers(len(points))
    distance = np.linalg.norm(points - points[chosen[0]], axis=1)
    for i in range(1, n):
        j = int(np.argmax(distance))
        chosen[i] = j
        near = np.asarray(tree.query_ball_point(points[j], distance[j], return_sorted=False), dtype=np.int64)
        if len(near):
            distance[near] = np.minimum(distance[near], np.linalg.norm(points[near] - points[j], axis=1))
        distance[j] = 0.0
    return chosen


class Surface:
    """A closed smooth surface given by an implicit function, negative inside.

    Subclasses define :meth:`implicit` and :meth:`gradient`, the attributes
    :attr:`genus`, :attr:`exact_area` (None where not known in closed form)
    and :attr:`bounds`, and may replace :meth:`_candidates` (random points on
    the surface, about uniform per area) with an exact parametrisation.
    Point arguments may have any leading shape ``(..., 3)``.
    """

    genus = None
    #: Half-width of the band around the surface, as a fraction of
    #: :attr:`scale`, from which the generic candidates are projected.
    _band = 0.004

    def implicit(self, points):
        """The implicit function, negative inside, zero on the surface; shape ``points.shape[:-1]``."""
        raise NotImplementedError

    def gradient(self, points):
        """The gradient of :meth:`implicit`, shape ``points.shape``."""
        raise NotImplementedError

    @property
    def bounds(self):
        """ndarray, shape (2, 3): a box ``[lower, upper]`` containing the surface."""
        raise NotImplementedError

    @property
    def exact_area(self):
        """The surface area, or None where no closed form is used."""
        return None

    @property
    def scale(self):
        """The diagonal of :attr:`bounds`: the length scale of tolerances."""
        low, high = self.bounds
        return float(np.linalg.norm(high - low))

    def normal(self, points):
        """Outward unit normals (the normalised gradient), shape ``points.shape``."""
        return _unit(self.gradient(_as_coordinates(points, 3)))

    def distance_estimate(self, points):
        """``|f| / |grad f|``: the first-order distance to the surface; shape ``points.shape[:-1]``."""
        points = _as_coordinates(points, 3)
        gradient = np.linalg.norm(self.gradient(points), axis=-1)
        value = np.abs(self.implicit(points))
        return np.divide(value, gradient, out=np.full_like(value, np.inf), where=gradient > 0)

    def project(self, points, *, max_iterations=30):
        """Move points onto the surface by Newton steps along the gradient.

        Each step is ``p <- p - f(p) grad f(p) / |grad f(p)|^2``, which
        converges quadratically for points near the surface.

        Parameters
        ----------
        points : array_like, shape (n, 3)
        max_iterations : int, optional

        Returns
        -------
        projected : ndarray, shape (n, 3)
        converged : ndarray of bool, shape (n,)
            Where ``|f| / |grad f|`` fell below ``1e-13`` times :attr:`scale`.
        """
        p = _as_coordinates(points, 3).reshape(-1, 3).copy()
        tolerance = 1e-13 * self.scale
        active = np.ones(len(p), dtype=bool)
        for _ in range(max_iterations):
            q = p[active]
            value, gradient = self.implicit(q), self.gradient(q)
            norm2 = np.einsum("ij,ij->i", gradient, gradient)
            ok = norm2 > 0
            step = np.zeros_like(q)
            step[ok] = (value[ok] / norm2[ok])[:, None] * gradient[ok]
            p[active] = q - step
            done = np.zeros(len(p), dtype=bool)
            done[active] = np.linalg.norm(step, axis=1) < tolerance
            active &= ~done
            if not active.any():
                break
        converged = self.distance_estimate(p) < 1e-12 * self.scale
        return p, converged

    def _candidates(self, m, rng):
        """About ``m`` random points on the surface, roughly uniform per area.

        Uniform points of the bounding box whose first-order distance to the
        surface is below the band width are projected onto it: to first
        order, uniform per area.
        """
        low, high = self.bounds
        pad = 0.02 * (high - low)
        low, high = low - pad, high + pad
        band = self._band * self.scale
        found, total = [], 0
        for _ in range(200):
            box = rng.uniform(low, high, size=(max(4 * m, 10000), 3))
            near = box[self.distance_estimate(box) < band]
            projected, converged = self.project(near)
            moved = np.linalg.norm(projected - near, axis=1) < 3 * band
            keep = projected[converged & moved]
            found.append(keep)
            total += len(keep)
            if total >= m:
                break
        else:  # pragma: no cover - only for a surface that does not fit its bounds
            raise RuntimeError(f"could not find points on {self!r}")
        return np.concatenate(found)[:m]

    def sample(self, n, *, seed=0, even=True, oversample=8):
        """Sample the surface with its exact normals.

        Parameters
        ----------
        n : int
            Number of samples (at least 4).
        seed : int or numpy.random.Generator, optional
        even : bool, optional
            True (default): evenly spread samples, chosen by farthest-point
            sampling (:func:`farthest_point_subset`) among ``oversample * n``
            random points on the surface; nearest-neighbour distances then
            vary by a factor of about 2 at most. False: independent random
            points, uniform per area (or nearly so for implicit surfaces).
        oversample : int, optional
            Candidates per sample for ``even=True``.

        Returns
        -------
        SurfaceSample
            ``(points (n, 3), normals (n, 3))``; the points lie on the
            surface to within about ``1e-12`` times :attr:`scale`.

        Raises
        ------
        ValueError
            If ``n < 4`` or ``oversample < 1``.

        Examples
        --------
        >>> points, normals = sphere().sample(500, seed=1)
        >>> bool(np.allclose(np.linalg.norm(points, axis=1), 1.0))
        True
        """
        n = int(n)
        if n < 4:
            raise ValueError(f"n must be at least 4, got {n}")
        oversample = int(oversample)
        if oversample < 1:
            raise ValueError(f"oversample must be at least 1, got {oversample}")
        rng = _rng(seed)
        if not even:
            points = self._candidates(n, rng)
        else:
            candidates = self._candidates(oversample * n, rng)
            points = candidates[farthest_point_subset(candidates, n, seed=rng)]
        return SurfaceSample(points, self.normal(points))


@dataclass(frozen=True, eq=False)
class Sphere(Surface):
    """The sphere ``|p - center| = radius``; implicit: the signed distance.

    Parameters
    ----------
    radius : float, optional
    center : tuple of 3 float, optional
    """

    radius: float = 1.0
    center: tuple = (0.0, 0.0, 0.0)
    genus = 0

    def __post_init__(self):
        object.__setattr__(self, "radius", _positive(self.radius, "radius"))
        object.__setattr__(self, "center", _center(self.center, 3))

    def implicit(self, points):
        return np.linalg.norm(_as_coordinates(points, 3) - self.center, axis=-1) - self.radius

    def gradient(self, points):
        return _unit(_as_coordinates(points, 3) - self.center)

    @property
    def bounds(self):
        c = np.asarray(self.center)
        return np.stack([c - self.radius, c + self.radius])

    @property
    def exact_area(self):
        return 4 * np.pi * self.radius**2

    def _candidates(self, m, rng):
        return self.radius * _unit(rng.normal(size=(m, 3))) + self.center


@dataclass(frozen=True, eq=False)
class Ellipsoid(Surface):
    """The ellipsoid ``(x/a)^2 + (y/b)^2 + (z/c)^2 = 1`` (about ``center``).

    Implicit function: ``(x/a)^2 + (y/b)^2 + (z/c)^2 - 1``. The area is
    Legendre's closed form in incomplete elliptic integrals.

    Parameters
    ----------
    a, b, c : float
        Semi-axes along x, y, z.
    center : tuple of 3 float, optional
    """

    a: float = 1.5
    b: float = 1.0
    c: float = 0.6
    center: tuple = (0.0, 0.0, 0.0)
    genus = 0

    def __post_init__(self):
        for name in "abc":
            object.__setattr__(self, name, _positive(getattr(self, name), name))
        object.__setattr__(self, "center", _center(self.center, 3))

    @property
    def axes(self):
        """ndarray, shape (3,): the semi-axes ``(a, b, c)``."""
        return np.array([self.a, self.b, self.c])

    def implicit(self, points):
        q = (_as_coordinates(points, 3) - self.center) / self.axes
        return np.einsum("...i,...i->...", q, q) - 1

    def gradient(self, points):
        return 2 * (_as_coordinates(points, 3) - self.center) / self.axes**2

    @property
    def bounds(self):
        c = np.asarray(self.center)
        return np.stack([c - self.axes, c + self.axes])

    @property
    def exact_area(self):
        from scipy.special import ellipeinc, ellipkinc

        a, b, c = sorted(self.axes, reverse=True)
        if a == c:
            return float(4 * np.pi * a**2)
        phi = np.arccos(c / a)
        m = a**2 * (b**2 - c**2) / (b**2 * (a**2 - c**2))
        s = np.sin(phi)
        return float(2 * np.pi * c**2 + 2 * np.pi * a * b / s
                     * (ellipeinc(phi, m) * s**2 + ellipkinc(phi, m) * np.cos(phi) ** 2))

    def _candidates(self, m, rng):
        # Uniform on the unit sphere, stretched, kept with probability
        # proportional to the stretched area element: uniform per area.
        a, b, c = self.axes
        found, total = [], 0
        while total < m:
            u = _unit(rng.normal(size=(2 * m, 3)))
            element = np.sqrt((b * c * u[:, 0]) ** 2 + (a * c * u[:, 1]) ** 2 + (a * b * u[:, 2]) ** 2)
            keep = u[rng.random(len(u)) * max(a * b, b * c, a * c) < element]
            found.append(keep * self.axes + self.center)
            total += len(keep)
        return np.concatenate(found)[:m]


@dataclass(frozen=True, eq=False)
class Torus(Surface):
    """The torus of tube radius ``r`` about a circle of radius ``R`` in the xy-plane.

    Implicit function: the signed distance ``sqrt((rho - R)^2 + z^2) - r``
    with ``rho = sqrt(x^2 + y^2)``. Genus 1, area ``4 pi^2 R r``.

    Parameters
    ----------
    R : float, optional
        Radius of the core circle.
    r : float, optional
        Radius of the tube, ``0 < r < R``.
    center : tuple of 3 float, optional
    """

    R: float = 1.0
    r: float = 0.4
    center: tuple = (0.0, 0.0, 0.0)
    genus = 1

    def __post_init__(self):
        object.__setattr__(self, "R", _positive(self.R, "R"))
        object.__setattr__(self, "r", _positive(self.r, "r"))
        if self.r >= self.R:
            raise ValueError(f"the tube radius r={self.r} must be smaller than R={self.R}")
        object.__setattr__(self, "center", _center(self.center, 3))

    def _local(self, points):
        p = _as_coordinates(points, 3) - self.center
        rho = np.hypot(p[..., 0], p[..., 1])
        return p, rho, np.hypot(rho - self.R, p[..., 2])

    def implicit(self, points):
        _, _, d = self._local(points)
        return d - self.r

    def gradient(self, points):
        p, rho, d = self._local(points)
        radial = np.divide(p[..., :2], rho[..., None], out=np.zeros_like(p[..., :2]),
                           where=rho[..., None] > 0)
        g = np.concatenate([(rho - self.R)[..., None] * radial, p[..., 2:]], axis=-1)
        return _unit(g)  # the gradient of a distance function is a unit vector

    @property
    def bounds(self):
        c = np.asarray(self.center)
        e = np.array([self.R + self.r, self.R + self.r, self.r])
        return np.stack([c - e, c + e])

    @property
    def exact_area(self):
        return 4 * np.pi**2 * self.R * self.r

    def point(self, u, v):
        """The point at angle ``u`` around the z axis and ``v`` around the tube."""
        u, v = np.asarray(u, dtype=float), np.asarray(v, dtype=float)
        rho = self.R + self.r * np.cos(v)
        return np.stack([rho * np.cos(u), rho * np.sin(u), self.r * np.sin(v)], -1) + self.center

    def _candidates(self, m, rng):
        # u uniform; v with density proportional to the area element R + r cos v.
        found, total = [], 0
        while total < m:
            v = rng.uniform(0, 2 * np.pi, 2 * m)
            v = v[rng.random(2 * m) * (self.R + self.r) < self.R + self.r * np.cos(v)]
            found.append(v)
            total += len(v)
        v = np.concatenate(found)[:m]
        return self.point(rng.uniform(0, 2 * np.pi, m), v)


@dataclass(frozen=True, eq=False)
class DoubleTorus(Surface):
    """A genus-2 surface: the classic polynomial double torus.

    ``f(x, y, z) = (x^4 - x^2 + y^2)^2 + z^2 - thickness^2`` (negative
    inside); the classic ``(x (x-1)^2 (x-2) + y^2)^2 + z^2 - 0.01`` shifted
    by 1 along x so that it is centred at the origin. The solid is a
    thickened neighbourhood of the figure-eight curve ``x^4 - x^2 + y^2 = 0``:
    its cross-section ``z = 0`` is the region ``|x^4 - x^2 + y^2| <=
    thickness``, a disc with two holes around ``(+-1/sqrt 2, 0)`` whenever
    ``0 < thickness < 1/4``. The gradient vanishes nowhere on the surface,
    so it is smooth.

    Parameters
    ----------
    thickness : float, optional
        Half the height of the solid, in ``(0, 1/4)``.
    """

    thickness: float = 0.1
    genus = 2

    def __post_init__(self):
        t = float(self.thickness)
        if not 0 < t < 0.25:
            raise ValueError(f"thickness must lie in (0, 1/4) for a genus-2 surface, got {t}")
        object.__setattr__(self, "thickness", t)

    def _g(self, p):
        x, y = p[..., 0], p[..., 1]
        return x**4 - x**2 + y**2

    def implicit(self, points):
        p = _as_coordinates(points, 3)
        return self._g(p) ** 2 + p[..., 2] ** 2 - self.thickness**2

    def gradient(self, points):
        p = _as_coordinates(points, 3)
        x, y, z = p[..., 0], p[..., 1], p[..., 2]
        g = self._g(p)
        return np.stack([2 * g * (4 * x**3 - 2 * x), 2 * g * 2 * y, 2 * z], -1)

    @property
    def bounds(self):
        e = self.thickness
        x = np.sqrt((1 + np.sqrt(1 + 4 * e)) / 2)  # x^4 - x^2 = e
        y = np.sqrt(e + 0.25)  # the largest y^2 = e + x^2 - x^4
        return np.array([[-x, -y, -e], [x, y, e]])


def sphere(radius=1.0, *, center=(0.0, 0.0, 0.0)):
    """A sphere (genus 0): a :class:`Sphere`.

    Examples
    --------
    >>> s = sphere(2.0)
    >>> float(s.implicit([0.0, 0.0, 3.0])), float(s.exact_area / np.pi)
    (1.0, 16.0)
    """
    return Sphere(radius, center)


def ellipsoid(a=1.5, b=1.0, c=0.6, *, center=(0.0, 0.0, 0.0)):
    """An axis-aligned ellipsoid (genus 0): an :class:`Ellipsoid`.

    Examples
    --------
    >>> round(ellipsoid(1.0, 1.0, 1.0).exact_area / np.pi, 12)
    4.0
    """
    return Ellipsoid(a, b, c, center)


def torus(R=1.0, r=0.4, *, center=(0.0, 0.0, 0.0)):
    """A torus about the z axis (genus 1): a :class:`Torus`.

    Examples
    --------
    >>> t = torus(1.0, 0.25)
    >>> t.genus, round(t.exact_area / np.pi**2, 12)
    (1, 1.0)
    """
    return Torus(R, r, center)


class Stretched(Surface):
    """The image of a surface under an invertible linear map ``x -> A x``.

    A stretched torus keeps genus 1 but loses the rotational symmetry that
    makes the round torus a worst case for some algorithms (the power crust's
    diagram grows quadratically on it, Chapter 9).

    Parameters
    ----------
    base : Surface
    matrix : array_like, shape (3, 3)
        Invertible.
    """

    def __init__(self, base, matrix):
        matrix = np.asarray(matrix, dtype=float)
        if matrix.shape != (3, 3) or not np.isfinite(matrix).all() or abs(np.linalg.det(matrix)) < 1e-12:
            raise ValueError("matrix must be an invertible, finite 3 x 3 array")
        self.base, self.A = base, matrix
        self.A_inv = np.linalg.inv(matrix)
        self.genus = base.genus

    def implicit(self, points):
        return self.base.implicit(_as_coordinates(points, 3) @ self.A_inv.T)

    def gradient(self, points):
        return self.base.gradient(_as_coordinates(points, 3) @ self.A_inv.T) @ self.A_inv

    @property
    def bounds(self):
        low, high = self.base.bounds
        grid = np.array(np.meshgrid(*zip(low, high), indexing="ij")).reshape(3, -1).T
        corners = grid @ self.A.T
        return np.stack([corners.min(axis=0), corners.max(axis=0)])

    def _candidates(self, m, rng):
        # The base's candidates, mapped: on the surface, though only roughly
        # uniform per area (even sampling evens them out).
        return self.base._candidates(m, rng) @ self.A.T


def stretched(surface, factors):
    """``surface`` stretched along the axes by ``factors`` (a :class:`Stretched`).

    Parameters
    ----------
    surface : Surface
    factors : array_like, shape (3,)
        Positive scale factors along x, y and z.

    Examples
    --------
    >>> s = stretched(torus(1.0, 0.4), (1.0, 0.8, 1.1))
    >>> s.genus, bool(abs(s.implicit(np.array([1.4, 0.0, 0.0]))) < 1e-12)
    (1, True)
    """
    factors = np.asarray(factors, dtype=float)
    if factors.shape != (3,) or not (factors > 0).all():
        raise ValueError(f"factors must be three positive numbers, got {factors!r}")
    return Stretched(surface, np.diag(factors))


def double_torus(*, thickness=0.1):
    """The polynomial double torus (genus 2): a :class:`DoubleTorus`.

    Examples
    --------
    >>> d = double_torus()
    >>> d.genus, bool(d.implicit([0.0, 0.0, 0.0]) < 0)
    (2, True)
    """
    return DoubleTorus(thickness)


# ---------------------------------------------------------------------------
# perturbations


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
    ValueError
        If ``sigma`` is negative or the shapes do not match.

    Examples
    --------
    >>> noisy = add_noise(np.zeros((1000, 3)), 0.01, seed=1)
    >>> bool(abs(noisy.std() - 0.01) < 0.001)
    True
    """
    points = as_points(points)
    sigma = float(sigma)
    if not np.isfinite(sigma) or sigma < 0:
        raise ValueError(f"sigma must be a non-negative number, got {sigma}")
    rng = _rng(seed)
    if normals is None:
        return points + sigma * rng.normal(size=points.shape)
    normals = as_points(normals, dim=points.shape[1], name="normals")
    if len(normals) != len(points):
        raise ValueError(f"normals must have one row per point: {len(normals)} != {len(points)}")
    return points + sigma * rng.normal(size=(len(points), 1)) * _unit(normals)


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
    ValueError
        If ``fraction`` is negative or ``box_scale`` not positive.

    Examples
    --------
    >>> add_outliers(np.random.default_rng(0).random((100, 3)), 0.05).shape
    (105, 3)
    """
    points = as_points(points)
    fraction = float(fraction)
    if not np.isfinite(fraction) or fraction < 0:
        raise ValueError(f"fraction must be a non-negative number, got {fraction}")
    box_scale = _positive(box_scale, "box_scale")
    k = int(round(fraction * len(points)))
    low, high = points.min(axis=0), points.max(axis=0)
    middle, half = (low + high) / 2, box_scale * (high - low) / 2
    outliers = _rng(seed).uniform(middle - half, middle + half, size=(k, points.shape[1]))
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
    ValueError
        If ``axis`` is out of range or ``density_ratio < 1``.

    Examples
    --------
    >>> points, normals = sphere().sample(2000, seed=0)
    >>> sparse, index = nonuniform_subsample(points, axis=2, return_index=True)
    >>> bool(len(sparse) < len(points)), normals[index].shape == sparse.shape
    (True, True)
    """
    points = as_points(points)
    axis = int(axis)
    if not 0 <= axis < points.shape[1]:
        raise ValueError(f"axis must be between 0 and {points.shape[1] - 1}, got {axis}")
    density_ratio = float(density_ratio)
    if not np.isfinite(density_ratio) or density_ratio < 1:
        raise ValueError(f"density_ratio must be at least 1, got {density_ratio}")
    coordinate = points[:, axis]
    span = coordinate.max() - coordinate.min()
    u = (coordinate - coordinate.min()) / span if span > 0 else np.zeros(len(points))
    index = np.flatnonzero(_rng(seed).random(len(points)) < density_ratio ** (-u))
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
    tol = float(tol)
    if not np.isfinite(tol) or tol < 0:
        raise ValueError(f"tol must be a non-negative number, got {tol}")
    n = len(points)
    if n == 0:
        labels = np.zeros(0, dtype=np.int64)
    elif tol == 0:
        _, labels = np.unique(points, axis=0, return_inverse=True)
        labels = labels.reshape(-1)
    else:
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import connected_components
        from scipy.spatial import cKDTree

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


# ---------------------------------------------------------------------------
# real data: where the files are


class DataUnavailableError(FileNotFoundError):
    """A data file is neither in ``SURFREC_DATA`` nor in the cache, and could not be downloaded."""


class ChecksumError(ValueError):
    """A data file's SHA-256 sum differs from the one the package ships."""


#: Where each source's files are downloaded from. Change an entry (for
#: example to a mirror, or to a local test server) to download from there;
#: the files' paths below each base URL stay the same.
BASE_URLS = {
    "stanford": "http://graphics.stanford.edu/pub/3Dscanrep/",
    "common-3d-test-models": (
        "https://raw.githubusercontent.com/alecjacobson/common-3d-test-models/"
        "8a4f8642acaf43f9cd7b67858a1502e1055ef202/"
    ),
    "armadillo": (
        "https://raw.githubusercontent.com/rohan-sawhney/mesh-saliency/"
        "45bbaaa6742bb562301ed5338a22db9144f8ef8e/"
    ),
    "powercrust": (
        "https://raw.githubusercontent.com/kubkon/powercrust/"
        "4b416efca9b50f57378508b671764f4ea51e6adf/"
    ),
}

#: Seconds to wait for a server before giving up.
DOWNLOAD_TIMEOUT = 60

#: The ten Stanford range scans, in the order of ``bun.conf``.
BUNNY_SCANS = ("bun000", "bun045", "bun090", "bun180", "bun270",
               "top2", "top3", "bun315", "chin", "ear_back")

#: ``load_model`` names and the files they read.
MODELS = {
    "fandisk": "common-3d-test-models/fandisk.obj",
    "rocker-arm": "common-3d-test-models/rocker-arm.obj",
    "stanford-bunny": "common-3d-test-models/stanford-bunny.obj",
    "armadillo": "armadillo_decimated/armadillo.obj",
}

#: ``load_powercrust_sample`` names and the files they read.
POWERCRUST_SAMPLES = {
    "hotdogs": "powercrust_samples/hotdogs.pts",
    "knot": "powercrust_samples/knot.pts",
}


def _remote_table():
    """Data-folder path -> (source, path below the base URL, member of the archive or None)."""
    table = {}
    data = [f"{s}.ply" for s in BUNNY_SCANS] + ["bun.conf", "README"]
    reconstruction = ["bun_zipper.ply", "bun_zipper_res2.ply", "bun_zipper_res3.ply",
                      "bun_zipper_res4.ply", "README"]
    for folder, names in (("data", data), ("reconstruction", reconstruction)):
        for name in names:
            table[f"stanford_bunny/{folder}/{name}"] = ("stanford", "bunny.tar.gz", f"bunny/{folder}/{name}")
    table["common-3d-test-models/fandisk.obj"] = ("common-3d-test-models", "data/fandisk.obj", None)
    table["common-3d-test-models/stanford-bunny.obj"] = ("common-3d-test-models", "data/stanford-bunny.obj", None)
    table["common-3d-test-models/rocker-arm.obj"] = ("common-3d-test-models", "rocker-arm.obj", None)
    table["armadillo_decimated/armadillo.obj"] = ("armadillo", "armadillo.obj", None)
    for name in ("hotdogs", "knot"):
        table[f"powercrust_samples/{name}.pts"] = ("powercrust", f"samples/{name}.pts", None)
    return table


_REMOTE = _remote_table()


@functools.lru_cache(maxsize=1)
def _checksums():
    text = importlib.resources.files("surfrec_edu").joinpath("data/SHA256SUMS.txt").read_text()
    sums = {}
    for line in text.splitlines():
        parts = line.split(None, 1)
        if len(parts) == 2:
            sums[str(PurePosixPath(parts[1].strip().lstrip("*")))] = parts[0].lower()
    return sums


def data_dir():
    """The read-only data folder named by ``SURFREC_DATA``, or None when unset.

    Returns
    -------
    pathlib.Path or None
    """
    value = os.environ.get("SURFREC_DATA")
    return Path(value).expanduser() if value else None


def cache_dir():
    """The folder downloads go to.

    ``SURFREC_CACHE`` when set, else ``$XDG_CACHE_HOME/surfrec_edu``, else
    ``~/.cache/surfrec_edu``. It is created when something is downloaded.

    Returns
    -------
    pathlib.Path
    """
    value = os.environ.get("SURFREC_CACHE")
    if value:
        return Path(value).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "surfrec_edu"


def _url(name):
    source, remote, _ = _REMOTE[name]
    return BASE_URLS[source].rstrip("/") + "/" + remote


_VERIFIED = set()


def _sha256(path):
    digest = hashlib.sha256()
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _verify(path, name):
    """Raise ChecksumError unless ``path`` has the SHA-256 sum listed for ``name``."""
    stat = path.stat()
    key = (str(path.resolve()), stat.st_size, stat.st_mtime_ns)
    if key in _VERIFIED:
        return
    expected, actual = _checksums()[name], _sha256(path)
    if actual != expected:
        raise ChecksumError(
            f"{path}: SHA-256 {actual} does not match the expected {expected} for {name}; "
            f"the file is damaged or a different version. Replace it with the file from "
            f"{_url(name)}" + (" (or delete it: it will be downloaded again)"
                               if not _inside(path, data_dir()) else "")
        )
    _VERIFIED.add(key)


def _inside(path, folder):
    if folder is None:
        return False
    try:
        Path(path).resolve().relative_to(Path(folder).resolve())
        return True
    except ValueError:
        return False


def _instructions(name, reason):
    _, _, member = _REMOTE[name]
    url, target = _url(name), cache_dir() / name
    env = data_dir()
    if member is None:
        how = f"download {url}\n    and save it as {target}"
    else:
        how = (f"download {url},\n    extract its member {member}\n    and save it as {target}"
               f"\n    (the archive's {PurePosixPath(member).parts[0]}/ folder is "
               f"{PurePosixPath(name).parts[0]}/ here)")
    return (
        f"The data file {name} is not available: {reason}.\n"
        f"Looked in SURFREC_DATA ({env if env else 'not set'}) and in the cache folder {cache_dir()}.\n"
        f"To fix this, either\n  - {how}, or\n"
        f"  - set the environment variable SURFREC_DATA to a folder holding {name}\n"
        f"    (the course's data folder, laid out like the list in surfrec_edu/data/SHA256SUMS.txt)."
    )


def fetch(name, *, download=True):
    """The local path of a data file, downloading it into the cache if needed.

    Parameters
    ----------
    name : str
        The file's path in the data folder layout, for example
        ``"stanford_bunny/data/bun000.ply"`` (see
        ``surfrec_edu/data/SHA256SUMS.txt`` for the list).
    download : bool, optional
        Allow downloading a missing file.

    Returns
    -------
    pathlib.Path
        ``$SURFREC_DATA/name`` if that file exists, else the cached copy; its
        SHA-256 sum checked (once per process and file version).

    Raises
    ------
    ValueError
        If ``name`` is not a known data file.
    ChecksumError
        If the file found or downloaded has the wrong SHA-256 sum.
    DataUnavailableError
        If the file is absent and downloading is off or fails; the message
        says what to download, from where and where to put it.

    Examples
    --------
    >>> fetch("stanford_bunny/data/bun.conf").name  # doctest: +SKIP
    'bun.conf'
    """
    name = str(PurePosixPath(str(name).replace("\\", "/").lstrip("./")))
    if name not in _REMOTE or name not in _checksums():
        known = ", ".join(sorted(set(_REMOTE) & set(_checksums())))
        raise ValueError(f"unknown data file {name!r}; known files: {known}")
    folder = data_dir()
    if folder is not None and (folder / name).is_file():
        _verify(folder / name, name)
        return folder / name
    cached = cache_dir() / name
    if cached.is_file():
        _verify(cached, name)
        return cached
    if not download:
        raise DataUnavailableError(_instructions(name, "downloading is switched off"))
    if _inside(cache_dir(), folder):
        raise DataUnavailableError(_instructions(
            name, f"the cache folder {cache_dir()} lies inside SURFREC_DATA, which is never written to"))
    _download(name)
    return cached


def _download(name):
    """Download the file (or the archive holding it) into the cache and verify it."""
    source, remote, member = _REMOTE[name]
    url, cache = _url(name), cache_dir()
    try:
        cache.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise DataUnavailableError(_instructions(name, f"cannot create the cache folder ({error})")) from None
    temporary = cache / f".download-{secrets.token_hex(4)}.part"
    # stdout, not stderr: the book build treats any stderr output of a cell as an error.
    print(f"surfrec_edu: downloading {url} (once) into {cache} ...", file=sys.stdout, flush=True)
    try:
        try:
            with urllib.request.urlopen(url, timeout=DOWNLOAD_TIMEOUT) as response, \
                    open(temporary, "wb") as out:
                shutil.copyfileobj(response, out, 1 << 20)
        except (urllib.error.URLError, http.client.HTTPException, OSError, ValueError) as error:
            reason = getattr(error, "reason", None) or error
            raise DataUnavailableError(_instructions(name, f"downloading {url} failed ({reason})")) from None
        if member is None:
            _install(temporary, cache / name, name)
        else:
            _extract(temporary, source, remote, name)
    finally:
        temporary.unlink(missing_ok=True)


def _install(temporary, target, name):
    """Check the checksum of a downloaded file, then move it into place atomically."""
    expected, actual = _checksums()[name], _sha256(temporary)
    if actual != expected:
        raise ChecksumError(
            f"the download of {name} from {_url(name)} has SHA-256 {actual}, expected {expected}: "
            "the server sent a damaged file or a different version; nothing was saved"
        )
    target.parent.mkdir(parents=True, exist_ok=True)
    os.replace(temporary, target)


def _extract(archive, source, remote, name):
    """Extract the archive's known files (only those) into the cache, checking each."""
    wanted = {member: path for path, (s, r, member) in _REMOTE.items()
              if s == source and r == remote and path in _checksums()}
    cache = cache_dir()
    found = set()
    try:
        with tarfile.open(archive, "r:*") as tar:
            for info in tar:
                # Member names are only looked up, never used as paths: a
                # member called "../x" or "/etc/x" cannot write anywhere.
                member = info.name[2:] if info.name.startswith("./") else info.name
                path = wanted.get(member)
                if path is None or not info.isfile():
                    continue
                target = cache / path
                target.parent.mkdir(parents=True, exist_ok=True)
                temporary = target.parent / f".{target.name}.{secrets.token_hex(4)}.part"
                try:
                    with tar.extractfile(info) as data, open(temporary, "wb") as out:
                        shutil.copyfileobj(data, out, 1 << 20)
                    _install(temporary, target, path)
                finally:
                    temporary.unlink(missing_ok=True)
                found.add(path)
    except (tarfile.TarError, EOFError, OSError) as error:
        if isinstance(error, (ChecksumError, DataUnavailableError)):
            raise
        raise DataUnavailableError(_instructions(
            name, f"the archive {_url(name)} could not be read or extracted ({error})")) from None
    if name not in found:
        raise DataUnavailableError(_instructions(
            name, f"the archive {_url(name)} has no member {_REMOTE[name][2]}"))


# ---------------------------------------------------------------------------
# real data: loaders


def _file_key(path):
    stat = path.stat()
    return str(path.resolve()), stat.st_size, stat.st_mtime_ns


def _readonly(*arrays):
    for array in arrays:
        array.flags.writeable = False
    return arrays


@functools.lru_cache(maxsize=32)
def _cached_mesh(key):
    from ..foundations.io import read_mesh

    return _readonly(*read_mesh(key[0]))


@functools.lru_cache(maxsize=32)
def _cached_points(key):
    from ..foundations.io import read_points

    return _readonly(read_points(key[0]))[0]


@functools.lru_cache(maxsize=32)
def _cached_scan(key):
    from ..scans.range_images import read_stanford_range_grid

    return _readonly(read_stanford_range_grid(key[0]).points)[0]


@functools.lru_cache(maxsize=4)
def _cached_conf(key):
    from ..scans.range_images import read_stanford_conf

    poses = read_stanford_conf(key[0])
    for pose in poses.values():
        pose.flags.writeable = False
    return poses


class Bunny(NamedTuple):
    """The Stanford bunny: its points and its zippered mesh.

    Unpacks as ``points, (vertices, faces) = load_bunny()``.

    Attributes
    ----------
    points : ndarray of float64, shape (35947, 3)
        All vertices of ``bun_zipper.ply``, the point cloud of the course.
    mesh : tuple of ndarray
        ``(vertices (35947, 3), faces (69451, 3))`` as stored; faces use
        34,834 of the vertices, and the mesh has holes (it is not closed).
    """

    points: np.ndarray
    mesh: tuple

    @property
    def vertices(self):
        """``mesh[0]``."""
        return self.mesh[0]

    @property
    def faces(self):
        """``mesh[1]``."""
        return self.mesh[1]


def load_bunny():
    """The Stanford bunny's 35,947 points and its zippered mesh ``bun_zipper.ply``.

    Returns
    -------
    Bunny
        ``(points, (vertices, faces))``: ``points`` (35947, 3) float64, the
        mesh's vertices (35947, 3) float64 (the same values, another copy)
        and faces (69451, 3) int64. Units: metres (the bunny is about 15 cm
        wide). Every call returns fresh copies; the file is parsed once per
        process.

    Raises
    ------
    DataUnavailableError, ChecksumError
        See :func:`fetch`.

    Examples
    --------
    >>> points, (vertices, faces) = load_bunny()  # doctest: +SKIP
    >>> points.shape, faces.shape  # doctest: +SKIP
    ((35947, 3), (69451, 3))
    """
    vertices, faces = _cached_mesh(_file_key(fetch("stanford_bunny/reconstruction/bun_zipper.ply")))
    return Bunny(vertices.copy(), (vertices.copy(), faces.copy()))


def load_bunny_scans(aligned=True):
    """The ten original range scans of the bunny, in ``bun.conf`` order.

    Parameters
    ----------
    aligned : bool, optional
        True (default): each scan moved into the world frame of
        ``bun_zipper.ply`` by its ``bun.conf`` pose; its ``pose`` is then the
        identity and its ``view_direction`` the scanner's viewing direction
        in the world frame. False: each scan in its own frame (scanner
        looking along -z), with the ``bun.conf`` pose as its ``pose``.

    Returns
    -------
    list of RangeImage
        Named ``bun000``, ``bun045``, ``bun090``, ``bun180``, ``bun270``,
        ``top2``, ``top3``, ``bun315``, ``chin``, ``ear_back``; grids of
        400 rows and 512 columns, 30,000 to 40,000 valid cells each. The
        files are parsed once per process; every call returns fresh arrays.

    Raises
    ------
    DataUnavailableError, ChecksumError
        See :func:`fetch`.

    Examples
    --------
    >>> scans = load_bunny_scans()  # doctest: +SKIP
    >>> [s.name for s in scans][:3], scans[0].shape  # doctest: +SKIP
    (['bun000', 'bun045', 'bun090'], (400, 512))
    """
    from ..scans.range_images import RangeImage

    poses = _cached_conf(_file_key(fetch("stanford_bunny/data/bun.conf")))
    missing = [s for s in BUNNY_SCANS if s not in poses]
    if missing:
        raise ValueError(f"bun.conf has no pose for {', '.join(missing)}")
    scans = []
    for name in poses:
        grid = _cached_scan(_file_key(fetch(f"stanford_bunny/data/{name}.ply")))
        scan = RangeImage(grid, pose=poses[name], view_direction=(0.0, 0.0, -1.0), name=name)
        scans.append(scan.to_world() if aligned else scan)
    return scans


def load_model(name):
    """A test mesh: ``"fandisk"``, ``"rocker-arm"``, ``"armadillo"`` or ``"stanford-bunny"``.

    ``fandisk`` (6,475 vertices, sharp edges) and ``rocker-arm`` (10,044)
    are closed, from the common 3D test models; ``armadillo`` is a closed
    25,002-vertex decimation of the Stanford armadillo; ``stanford-bunny``
    is ``bun_zipper.ply``'s mesh as an OBJ file (35,947 vertices, 34,834 of
    them used; not closed). See the data credits page for their sources.

    Parameters
    ----------
    name : str

    Returns
    -------
    vertices : ndarray of float64, shape (n, 3)
        All ``v`` lines of the file.
    faces : ndarray of int64, shape (m, 3)

    Raises
    ------
    ValueError
        If the name is unknown.
    DataUnavailableError, ChecksumError
        See :func:`fetch`.

    Examples
    --------
    >>> vertices, faces = load_model("fandisk")  # doctest: +SKIP
    >>> vertices.shape, faces.shape  # doctest: +SKIP
    ((6475, 3), (12946, 3))
    """
    if name not in MODELS:
        raise ValueError(f"unknown model {name!r}; choose one of {', '.join(MODELS)}")
    vertices, faces = _cached_mesh(_file_key(fetch(MODELS[name])))
    return vertices.copy(), faces.copy()


def load_powercrust_sample(name):
    """A sample input of Amenta's power crust program: ``"hotdogs"`` or ``"knot"``.

    Parameters
    ----------
    name : str

    Returns
    -------
    points : ndarray of float64, shape (n, 3)
        1,748 points (hotdogs) or 1,281 (knot).

    Raises
    ------
    ValueError
        If the name is unknown.
    DataUnavailableError, ChecksumError
        See :func:`fetch`.

    Examples
    --------
    >>> load_powercrust_sample("knot").shape  # doctest: +SKIP
    (1281, 3)
    """
    if name not in POWERCRUST_SAMPLES:
        raise ValueError(f"unknown sample {name!r}; choose one of {', '.join(POWERCRUST_SAMPLES)}")
    return _cached_points(_file_key(fetch(POWERCRUST_SAMPLES[name]))).copy()


# Random test shapes live in their own module; they subclass Surface above.
from .random_shapes import Blob, Warped, blob, random_rigid_motion, warped  # noqa: E402
