"""Checks of the exercises on implicit and other methods (chapters 15-19)."""

import numpy as np

from ... import datasets
from ...implicit.ball_pivoting import ball_centers
from .checking import Case, cases_from, run_checks

__all__ = ["check_tangent_plane_distance", "check_triharmonic_system",
           "check_staggered_divergence", "check_imls", "check_ball_center"]


# --------------------------------------------------------------------------
# Chapter 15: Hoppe's signed distance


def _brute_tangent_distance(query, centers, normals):
    nearest = np.argmin(((query[:, None, :] - centers[None, :, :]) ** 2).sum(-1), axis=1)
    return np.einsum("ij,ij->i", query - centers[nearest], normals[nearest])


def check_tangent_plane_distance(func, *, out=print):
    """Check a reader's ``tangent_plane_distance(query, centers, normals)`` (``ex-15-tangent-distance``).

    ``func`` returns, for query points ``(m, d)``, the signed distance
    ``(x - o_i) . n_i`` to the tangent plane of the nearest centre ``o_i``
    (centres and unit normals ``(n, d)``). It is run on one plane, on random
    planes in 2D and 3D, on query points at the centres themselves, and on
    the samples of an ellipsoid, against a brute-force answer.

    Returns
    -------
    bool
        True when every case passes.
    """
    rng = np.random.default_rng(1515)

    def unit(v):
        return v / np.linalg.norm(v, axis=1, keepdims=True)

    c1 = np.array([[0.0, 0.0, 0.0]])
    n1 = np.array([[0.0, 0.0, 1.0]])
    q1 = np.array([[0.3, -0.2, 0.5], [1.0, 2.0, -0.25]])
    c2, n2 = rng.normal(size=(30, 2)), unit(rng.normal(size=(30, 2)))
    q2 = rng.normal(size=(200, 2)) * 1.5
    c3, n3 = rng.normal(size=(50, 3)), unit(rng.normal(size=(50, 3)))
    q3 = rng.normal(size=(300, 3))
    c4, n4 = datasets.ellipsoid().sample(400, seed=15)
    q4 = c4 + 0.05 * rng.normal(size=c4.shape)
    examples = [
        ("one plane z = 0", (q1, c1, n1),
         "With one centre the answer is the height above its plane: (x - o) . n."),
        ("30 random lines in the plane", (q2, c2, n2),
         "Find the nearest centre of each query point (a k-d tree query), then "
         "take the dot product with that centre's normal."),
        ("50 random planes in space", (q3, c3, n3),
         "Keep the sign: points on the side the normal points to are positive."),
        ("query points at the centres", (c3.copy(), c3, n3),
         "A centre lies on its own plane: the distance there is 0."),
        ("400 ellipsoid samples, noisy queries", (q4, c4, n4),
         "Return one value per query point, an array of shape (m,)."),
    ]
    cases = cases_from(_brute_tangent_distance, examples, atol=1e-9)
    return run_checks(func, cases, name="tangent_plane_distance", out=out)


# --------------------------------------------------------------------------
# Chapter 16: radial basis functions


def _triharmonic_system(centres):
    centres = np.asarray(centres, dtype=float)
    n = len(centres)
    r = np.linalg.norm(centres[:, None] - centres[None], axis=2)
    P = np.c_[np.ones(n), centres]
    return np.block([[r**3, P], [P.T, np.zeros((4, 4))]])


def check_triharmonic_system(func, *, out=print):
    """Check a reader's ``triharmonic_system(centres)`` (exercise ``ex-16-system``).

    The function must return the ``(n + 4) x (n + 4)`` matrix
    ``[[A, P], [P^T, 0]]`` with ``A[i, j] = |c_i - c_j|^3`` and
    ``P = [1, x, y, z]`` (one row per centre), whose solution gives the
    triharmonic weights and the linear polynomial.

    Parameters
    ----------
    func : callable
        ``func(centres) -> ndarray``, centres of shape ``(n, 3)``.
    out : callable, optional
        Where feedback goes.

    Returns
    -------
    bool
        True when every case passes.
    """
    rng = np.random.default_rng(1616)
    examples = [
        ("two centres one unit apart", np.array([[0.0, 0, 0], [1.0, 0, 0]]),
         "A[i, j] is the distance cubed: 1 for these two centres, 0 on the diagonal."),
        ("the 4 corners of a tetrahedron", np.array([[0.0, 0, 0], [1.0, 0, 0],
                                                     [0, 1.0, 0], [0, 0, 1.0]]),
         "The polynomial block P has a column of ones, then x, y, z."),
        ("6 random centres", rng.normal(size=(6, 3)),
         "The matrix is symmetric: the lower left block is P transposed, the lower "
         "right 4 x 4 block is zero."),
        ("20 random centres, scaled by 5", 5 * rng.random((20, 3)),
         "Return shape (n + 4, n + 4)."),
    ]
    cases = cases_from(_triharmonic_system, [(d, (c,), h) for d, c, h in examples],
                       rtol=1e-9, atol=1e-9)
    return run_checks(func, cases, name="triharmonic_system", out=out)


# --------------------------------------------------------------------------
# Chapter 17: Poisson surface reconstruction


def _staggered_divergence(field, spacing):
    field = np.asarray(field, dtype=float)
    return sum(field[a] - np.roll(field[a], 1, axis=a) for a in range(3)) / spacing


def check_staggered_divergence(func, *, out=print):
    """Check a reader's ``divergence(field, spacing)`` (exercise ``ex-17-divergence``).

    ``field`` has shape ``(3, nx, ny, nz)``; component ``a`` sits half a cell
    along axis ``a`` past the nodes (as in
    :func:`surfrec_edu.poisson.splat_normals`). The divergence at node
    ``i`` is ``sum_a (field[a][i] - field[a][i - e_a]) / spacing`` on a
    periodic grid: the backward difference that pairs with the forward
    difference gradient.

    Parameters
    ----------
    func : callable
        ``func(field, spacing) -> ndarray of shape (nx, ny, nz)``.
    out : callable, optional
        Where feedback goes.

    Returns
    -------
    bool
        True when every case passes.
    """
    rng = np.random.default_rng(1717)
    one = np.zeros((3, 4, 4, 4))
    one[0, 1, 2, 3] = 1.0                        # flux through one face along x
    constant = np.ones((3, 5, 4, 3)) * np.array([1.0, -2.0, 0.5])[:, None, None, None]
    x = np.arange(6)
    ramp = np.zeros((3, 6, 5, 4))
    ramp[1] = np.sin(2 * np.pi * x / 6)[:, None, None] * np.ones((6, 5, 4))
    examples = [
        ("one nonzero x-component at node (1, 2, 3), spacing 1", (one, 1.0),
         "The face value leaves node (1, 2, 3) (+1 there) and enters node (2, 2, 3) (-1 there): "
         "subtract the value half a cell *before* the node, np.roll(f, 1, axis=a)."),
        ("a constant field: divergence zero", (constant, 0.5),
         "What flows into a node equals what flows out of it."),
        ("a y-component varying only along x: divergence zero", (ramp, 0.25),
         "Component a is differenced along axis a only."),
        ("a random field on a 5 x 4 x 6 grid, spacing 0.3", (rng.normal(size=(3, 5, 4, 6)), 0.3),
         "Divide by the spacing; the grid is periodic, so the first node's neighbour is the last."),
        ("a random field on a 7 x 3 x 4 grid, spacing 2", (rng.normal(size=(3, 7, 3, 4)), 2.0),
         "Return one value per node: shape (nx, ny, nz)."),
    ]
    cases = cases_from(_staggered_divergence, examples, atol=1e-9)
    return run_checks(func, cases, name="divergence", out=out)


# --------------------------------------------------------------------------
# Chapter 18: moving least squares


def _dense_imls(query, points, normals, h):
    d2 = ((query[:, None, :] - points[None, :, :]) ** 2).sum(-1)
    w = np.exp(-d2 / h**2)
    to_plane = np.einsum("mnd,nd->mn", query[:, None, :] - points[None], normals)
    return (w * to_plane).sum(1) / w.sum(1)


def check_imls(func, *, out=print):
    """Check a reader's ``imls(query, points, normals, h)`` (exercise ``ex-18-imls``).

    ``func`` returns, for query points ``(m, d)``, the implicit MLS value
    ``sum_i w_i (x - p_i) . n_i / sum_i w_i`` with Gaussian weights
    ``w_i = exp(-|x - p_i|^2 / h^2)`` (no cutoff), for samples and unit
    normals ``(n, d)``. It is run on one plane, on a circle in 2D (inside,
    outside, at the samples), with a small and a large bandwidth, and on a
    noisy ellipsoid sample, against a dense computation.

    Returns
    -------
    bool
        True when every case passes.
    """
    rng = np.random.default_rng(1818)
    t = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    circle = np.c_[np.cos(t), np.sin(t)]
    ring = np.c_[np.cos(t[::7]), np.sin(t[::7])] * rng.uniform(0.8, 1.2, (9, 1))
    plane = np.c_[rng.random((20, 2)), np.zeros(20)]
    up = np.tile([0.0, 0.0, 1.0], (20, 1))
    above = np.c_[rng.random((5, 2)), rng.normal(size=5)]
    ell, ell_n = datasets.ellipsoid().sample(300, seed=18)
    noisy = datasets.add_noise(ell, 0.02, seed=19)
    examples = [
        ("20 samples of the plane z = 0", (above, plane, up, 0.3),
         "With every normal (0, 0, 1) and every sample at z = 0, the value is the "
         "height z of the query point, whatever the weights."),
        ("a circle, points inside and outside", (ring, circle, circle, 0.2),
         "Weight each sample's plane distance (x - p_i) . n_i by exp(-|x - p_i|^2 / h^2) "
         "and divide by the sum of the weights."),
        ("the circle's own samples, small h", (circle[:10], circle, circle, 0.01),
         "At a sample with a tiny h only its own plane counts: the value is about 0."),
        ("a large bandwidth", (ring, circle, circle, 5.0),
         "No cutoff: every sample contributes."),
        ("a noisy ellipsoid sample", (noisy[:50], noisy, ell_n, 0.15),
         "Return one value per query point, an array of shape (m,)."),
    ]
    cases = cases_from(_dense_imls, examples, rtol=1e-7, atol=1e-9)
    return run_checks(func, cases, name="imls", out=out)


# --------------------------------------------------------------------------
# Chapter 19: ball pivoting


def _same_center(got, expected):
    if expected is None:
        return got is None
    if got is None:
        return False
    got = np.asarray(got, dtype=float)
    return got.shape == (3,) and np.allclose(got, expected, rtol=1e-7, atol=1e-9)


def check_ball_center(func, *, out=print):
    """Check a reader's ``ball_center(a, b, c, rho, up)`` (exercise ``ex-19-ball-center``).

    ``func`` gets three points ``a, b, c`` (each shape ``(3,)``), a radius
    ``rho`` and a direction ``up``, and returns the centre ``(3,)`` of the
    ball of radius ``rho`` whose sphere passes through the three points, on
    the side of the triangle's plane that ``up`` points to; or ``None``
    when there is no such ball (the triangle's circumradius exceeds
    ``rho``). It is run on a right triangle in the plane ``z = 0`` with
    ``up`` either way, a tilted triangle in a shifted frame, a ball that
    just fits (centre in the plane), a triangle too big for the ball, and
    random triangles compared with :func:`surfrec_edu.ball_pivoting.ball_centers`.

    Parameters
    ----------
    func : callable
    out : callable, optional
        Where feedback goes.

    Returns
    -------
    bool
        True when every case passes.
    """
    def answer(a, b, c, rho, up):
        center = ball_centers(a, b, c, rho, up)[0]
        return None if np.isnan(center[0]) else center

    rng = np.random.default_rng(1919)
    o = np.zeros(3)
    x, y = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    frame = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    shift = rng.normal(size=3)
    tilted = [shift + frame @ p for p in (o, 0.8 * x, 0.3 * x + 0.7 * y)]
    equilateral = [np.array([np.cos(t), np.sin(t), 0.0]) for t in (0, 2 * np.pi / 3, 4 * np.pi / 3)]
    examples = [
        ("a right triangle in z = 0, up = +z", (o, x, y, 1.0, np.array([0.0, 0.0, 1.0])),
         "Start from the circumcentre of the triangle (for a right triangle: the middle of "
         "the hypotenuse), then go along the normal by sqrt(rho**2 - R**2)."),
        ("the same triangle, up = -z", (o, x, y, 1.0, np.array([0.0, 0.0, -1.0])),
         "The centre goes to the side of the plane that `up` points to."),
        ("a tilted triangle in a shifted frame", (*tilted, 0.9, frame @ np.array([0.2, -0.1, 1.0])),
         "Use the triangle's own normal, cross(b - a, c - a), not the z axis."),
        ("a unit equilateral triangle and rho = 1: the ball just fits",
         (*equilateral, 1.0, np.array([0.0, 0.0, 1.0])),
         "When rho equals the circumradius the centre is the circumcentre itself."),
        ("a triangle too big for the ball", (o, 3 * x, 3 * y, 1.0, np.array([0.0, 0.0, 1.0])),
         "Return None when the circumradius is larger than rho: no ball of that radius "
         "touches all three points."),
    ]
    for trial in range(4):
        a, b, c = rng.normal(size=(3, 3)) * 0.4
        examples.append((f"random triangle {trial + 1} with rho = 1.5",
                         (a, b, c, 1.5, rng.normal(size=3)),
                         "Check the circumcentre formula on a triangle that is not axis-aligned."))
    cases = [Case(describe, args, answer(*args), _same_center, hint)
             for describe, args, hint in examples]
    return run_checks(func, cases, name="ball_center", out=out)
