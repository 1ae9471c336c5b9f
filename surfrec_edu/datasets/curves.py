"""Analytic plane curves with exact normals, curvature and medial axes.

A :class:`Curve` is a smooth simple closed curve ``gamma(t)``, ``t`` in
``[0, 2 pi)``, that knows its derivatives, so its unit normals, curvature
and arc length are exact (arc length by Gauss-Legendre quadrature, near
machine precision), and that samples itself evenly or at random in arc
length or in the parameter. The :class:`Ellipse` (and the :class:`Circle`)
also knows its medial axis and local feature size exactly (the formula is
:func:`surfrec_edu.curves.medial_axis.ellipse_medial_axis`); the
:class:`FourierCurve` is a random star-shaped curve nobody tuned to.
"""

import functools
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .._validation import as_integer, as_number, as_positive
# The module, not its function: curves.medial_axis uses these shapes too, and
# binding modules only lets either side be imported first.
from ..curves import medial_axis
from ._common import as_center, as_coordinates, as_rng, unit

__all__ = [
    "Curve",
    "CurveSample",
    "Ellipse",
    "Circle",
    "FourierCurve",
    "circle",
    "ellipse",
    "fourier_curve",
]


def _as_parameters(t):
    t = np.asarray(t, dtype=np.float64)
    if not np.all(np.isfinite(t)):
        raise ValueError("curve parameters t must be finite")
    return t


# Gauss-Legendre nodes and weights on [-1, 1], for arc lengths.
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(8)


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
        return unit(self.derivative(t))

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
        TypeError
            If ``n`` is not an integer.
        ValueError
            If ``n < 3`` or ``uniform_in`` is not one of the two choices.

        Examples
        --------
        >>> points, normals, t = ellipse(2.0, 1.0).sample(100)
        >>> points.shape, normals.shape
        ((100, 2), (100, 2))
        """
        n = as_integer(n, "n", minimum=3)
        if uniform_in not in ("arclength", "parameter"):
            raise ValueError(f"uniform_in must be 'arclength' or 'parameter', got {uniform_in!r}")
        fractions = np.sort(as_rng(seed).random(n)) if random else np.arange(n) / n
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
        object.__setattr__(self, "a", as_positive(self.a, "a"))
        object.__setattr__(self, "b", as_positive(self.b, "b"))
        object.__setattr__(self, "center", as_center(self.center, 2))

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
        p = as_coordinates(points, 2) - np.asarray(self.center)
        return (p[..., 0] / self.a) ** 2 + (p[..., 1] / self.b) ** 2 < 1

    def medial_axis(self):
        """The exact medial axis: a segment along the major axis.

        Its ends are the centres of curvature at the ends of the major axis,
        ``x = +-(a^2 - b^2) / a`` when ``a >= b`` (for a circle, both ends
        are the centre). The outer medial axis of a convex curve is empty.

        Returns
        -------
        segment : ndarray, shape (2, 2)
            The two end points, from
            :func:`surfrec_edu.curves.medial_axis.ellipse_medial_axis`.
        """
        return medial_axis.ellipse_medial_axis(self.a, self.b, center=self.center)[0]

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
        radius = as_positive(radius, "radius")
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
        object.__setattr__(self, "scale", as_positive(self.scale, "scale"))
        object.__setattr__(self, "center", as_center(self.center, 2))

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
        p = as_coordinates(points, 2) - np.asarray(self.center)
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
    TypeError
        If ``amplitude`` is not a number or ``n_terms`` not an integer.
    ValueError
        If ``amplitude`` is not in ``(0, 1)`` or ``n_terms < 1``.

    Examples
    --------
    >>> curve = fourier_curve(seed=3)
    >>> bool(np.all(curve.radius(np.linspace(0, 2 * np.pi, 1000)) > 0))
    True
    """
    amplitude = as_number(amplitude, "amplitude", low=0, high=1, low_open=True, high_open=True)
    n_terms = as_integer(n_terms, "n_terms", minimum=1)
    rng = as_rng(seed)
    k = np.arange(2, n_terms + 2)
    coefficients = rng.normal(size=(2, n_terms)) * k ** (-float(decay))
    coefficients *= amplitude / np.abs(coefficients).sum()
    return FourierCurve(tuple(k), tuple(coefficients[0]), tuple(coefficients[1]), scale, center)
