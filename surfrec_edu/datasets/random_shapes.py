"""Random test shapes that nobody tuned an algorithm to: warped surfaces, motions.

A method checked only on a sphere and a round torus may lean on their
symmetry or convexity. :func:`warped` bends any analytic surface by a random
smooth map that is a diffeomorphism with a closed-form inverse, so the result
is again a smooth closed surface of the same genus, with an exact implicit
function and exact normals, but strongly non-convex and without symmetry.
:func:`blob` is a star-shaped genus-0 surface whose radius varies by a given
fraction, and :func:`random_rigid_motion` a rigid motion of bounded size.

The warp is triangular, ``(x, y, z) -> (x, y + a(x), z + b(x, y))``, with
``a`` and ``b`` short random sums of sines over the surface's extent; its
inverse is ``(x, y - a(x), z - b(x, y - a(x)))``. A random rotation before
and after hides the axes.
"""

import numpy as np
from scipy.spatial.transform import Rotation

from .surfaces import Surface
from .._validation import as_integer, as_number, as_positive

__all__ = ["Warped", "warped", "Blob", "blob", "random_rigid_motion"]

_WAVES = 2          # sine terms in each of a and b


def _rng(seed):
    return seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)


def _unit(v):
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, norm, out=np.zeros_like(v), where=norm > 0)


class Warped(Surface):
    """A surface bent by a random triangular diffeomorphism (see the module).

    Parameters
    ----------
    base : Surface
        The surface to bend; the genus is kept.
    amplitude : float
        Height of the bends, as a fraction of the base's bounding-box
        diagonal. Above about 0.15 the sheets of thin shapes may come close.
    seed : int or numpy.random.Generator
    """

    def __init__(self, base, amplitude, seed):
        rng = _rng(seed)
        self.base, self.genus = base, base.genus
        low, high = base.bounds
        self._centre = (low + high) / 2
        size = float(np.linalg.norm(high - low))
        self._rotation = Rotation.random(random_state=rng).as_matrix()
        height = amplitude * size / _WAVES
        extent = np.abs(self._rotation.T).dot((high - low) / 2).max() * 2
        # a(x) = sum h sin(w x + p);  b(x, y) = sum h sin(w1 x + w2 y + p)
        self._a = (height * rng.uniform(0.5, 1, _WAVES),
                   2 * np.pi / extent * rng.uniform(1.0, 2.0, _WAVES),
                   rng.uniform(0, 2 * np.pi, _WAVES))
        self._b = (height * rng.uniform(0.5, 1, _WAVES),
                   2 * np.pi / extent * rng.uniform(-2.0, 2.0, (_WAVES, 2)),
                   rng.uniform(0, 2 * np.pi, _WAVES))
        corners = self._forward(base._candidates(4000, np.random.default_rng(0)))
        pad = 0.05 * (corners.max(axis=0) - corners.min(axis=0))
        self._bounds = np.stack([corners.min(axis=0) - pad, corners.max(axis=0) + pad])

    # the warp, in the rotated frame of the base
    def _a_of(self, x):
        h, w, p = self._a
        s = np.sin(np.multiply.outer(x, w) + p)
        c = np.cos(np.multiply.outer(x, w) + p)
        return s @ h, c @ (h * w)

    def _b_of(self, x, y):
        h, w, p = self._b
        t = np.multiply.outer(x, w[:, 0]) + np.multiply.outer(y, w[:, 1]) + p
        return np.sin(t) @ h, np.cos(t) @ (h * w[:, 0]), np.cos(t) @ (h * w[:, 1])

    def _to_frame(self, points):
        return (np.asarray(points, dtype=float) - self._centre) @ self._rotation

    def _from_frame(self, q):
        return q @ self._rotation.T + self._centre

    def _inverse(self, points):
        """``psi(points)`` in the base's coordinates, and its Jacobian (..., 3, 3)."""
        x, y, z = np.moveaxis(self._to_frame(points), -1, 0)
        a, da = self._a_of(x)
        u = y - a
        b, bx, bu = self._b_of(x, u)
        q = np.stack([x, u, z - b], -1)
        jac = np.zeros(q.shape + (3,))
        jac[..., 0, 0] = jac[..., 1, 1] = jac[..., 2, 2] = 1
        jac[..., 1, 0] = -da
        jac[..., 2, 0] = -bx + bu * da
        jac[..., 2, 1] = -bu
        rotation = self._rotation
        # psi = base_frame^-1 o inverse warp o frame: chain the rotations
        return self._from_frame(q), rotation @ jac @ rotation.T

    def implicit(self, points):
        q, _ = self._inverse(points)
        return self.base.implicit(q)

    def gradient(self, points):
        q, jac = self._inverse(points)
        return np.einsum("...ji,...j->...i", jac, self.base.gradient(q))

    def _forward(self, points):
        x, y, z = np.moveaxis(self._to_frame(points), -1, 0)
        bent = np.stack([x, y + self._a_of(x)[0], z + self._b_of(x, y)[0]], -1)
        return self._from_frame(bent)

    @property
    def bounds(self):
        # The box of 4,000 mapped base points, padded by 5 % of its size.
        return self._bounds.copy()

    def _candidates(self, m, rng):
        # The base's points, mapped: on the surface, not uniform per area
        # (even sampling evens them out).
        return self._forward(self.base._candidates(m, rng))


def warped(surface, *, amplitude=0.1, seed=0):
    """``surface`` bent by a random smooth diffeomorphism: a :class:`Warped`.

    Parameters
    ----------
    surface : Surface
        Any analytic surface of the datasets (sphere, torus, double torus...).
    amplitude : float, optional
        Height of the bends as a fraction of the surface's diagonal.
    seed : int or numpy.random.Generator, optional

    Examples
    --------
    >>> from surfrec_edu import datasets
    >>> w = warped(datasets.torus(), amplitude=0.1, seed=3)
    >>> points, normals = w.sample(500, seed=1)
    >>> w.genus, bool(np.abs(w.implicit(points)).max() < 1e-9)
    (1, True)
    """
    as_number(amplitude, "amplitude", low=0, high=0.5)
    return Warped(surface, float(amplitude), seed)


class Blob(Surface):
    """A star-shaped genus-0 surface ``|x - c| = R r(u)``, ``u = (x - c)/|x - c|``.

    ``r(u) = 1 + sum_k h_k cos(w_k . u + p_k)``, rescaled so that ``r``
    ranges over about ``[1 - variation, 1 + variation]``. Implicit function:
    ``|x - c| - R r(u)`` (negative inside).
    """

    genus = 0

    def __init__(self, radius, variation, waves, seed):
        rng = _rng(seed)
        self.radius = radius
        self._w = rng.normal(size=(waves, 3)) * 2.0
        self._p = rng.uniform(0, 2 * np.pi, waves)
        h = rng.uniform(0.5, 1.0, waves)
        u = _unit(rng.normal(size=(20000, 3)))
        g = np.cos(u @ self._w.T + self._p) @ h
        mid, half = (g.max() + g.min()) / 2, (g.max() - g.min()) / 2
        self._h, self._offset = h * variation / half, mid * variation / half
        self._top = 1 + 1.2 * variation

    def _r(self, u):
        t = u @ self._w.T + self._p
        value = 1 + np.cos(t) @ self._h - self._offset
        grad = -(np.sin(t) * self._h) @ self._w          # d r / d u
        return value, grad

    def implicit(self, points):
        p = np.asarray(points, dtype=float)
        rho = np.linalg.norm(p, axis=-1)
        value, _ = self._r(_unit(p))
        return rho - self.radius * value

    def gradient(self, points):
        p = np.asarray(points, dtype=float)
        rho = np.linalg.norm(p, axis=-1, keepdims=True)
        u = _unit(p)
        _, grad = self._r(u)
        tangential = grad - np.sum(grad * u, axis=-1, keepdims=True) * u
        return u - self.radius * np.divide(tangential, rho, out=np.zeros_like(p),
                                           where=rho > 0)

    @property
    def bounds(self):
        r = self.radius * self._top
        return np.array([[-r] * 3, [r] * 3])

    def _candidates(self, m, rng):
        u = _unit(rng.normal(size=(m, 3)))
        return u * (self.radius * self._r(u)[0])[:, None]


def blob(*, radius=1.0, variation=0.3, waves=6, seed=0):
    """A random star-shaped genus-0 surface: a :class:`Blob`.

    Parameters
    ----------
    radius : float, optional
        The mean radius.
    variation : float, optional
        The radius varies by about ``+-variation`` (a fraction, below 0.6),
        which makes it strongly non-convex from about 0.2.
    waves : int, optional
        Cosine terms on the sphere of directions (more: busier).
    seed : int or numpy.random.Generator, optional

    Examples
    --------
    >>> b = blob(seed=2)
    >>> points, normals = b.sample(400, seed=0)
    >>> bool(np.abs(b.implicit(points)).max() < 1e-9)
    True
    """
    radius = as_positive(radius, "radius")
    variation = as_number(variation, "variation", low=0, high=0.6, high_open=True)
    waves = as_integer(waves, "waves", minimum=1)
    return Blob(radius, variation, waves, seed)


def random_rigid_motion(*, max_angle=20.0, max_translation=0.15, scale=1.0,
                        min_angle=None, seed=0):
    """A random rotation and translation of bounded size, as a 4 x 4 matrix.

    Parameters
    ----------
    max_angle : float, optional
        Largest rotation angle, in degrees; the angle is uniform in
        ``[min_angle, max_angle]`` (``min_angle`` defaults to a quarter of it)
        about a uniformly random axis.
    max_translation : float, optional
        Largest translation, as a fraction of ``scale``; its direction is
        uniform and its length uniform in ``[0, max_translation * scale]``.
    scale : float, optional
        The size of the shape being moved (its bounding-box diagonal, say).
    seed : int or numpy.random.Generator, optional

    Returns
    -------
    ndarray, shape (4, 4)
        ``[[R, t], [0, 1]]``: maps ``p`` to ``R p + t``.

    Examples
    --------
    >>> T = random_rigid_motion(seed=1)
    >>> bool(np.allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3)))
    True
    """
    rng = _rng(seed)
    max_angle = as_number(max_angle, "max_angle", low=0, high=180)
    low = max_angle / 4 if min_angle is None else as_number(
        min_angle, "min_angle", low=0, high=max_angle)
    scale = as_positive(scale, "scale")
    reach = as_number(max_translation, "max_translation", low=0) * scale
    angle = np.radians(rng.uniform(low, max_angle))
    axis = _unit(rng.normal(size=3))
    shift = _unit(rng.normal(size=3)) * rng.uniform(0, reach)
    motion = np.eye(4)
    motion[:3, :3] = Rotation.from_rotvec(angle * axis).as_matrix()
    motion[:3, 3] = shift
    return motion
