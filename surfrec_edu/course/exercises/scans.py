"""Checks of the exercises from scans to models (chapters 10-14)."""

import numpy as np
from scipy.spatial.transform import Rotation

from ...scans.icp import best_rigid_transform, transform_points
from ...scans.marching_cubes import cube_indices
from ...scans.range_images import RangeImage, triangulate
from ...scans.zipper import merge_walk
from .checking import Case, allclose_up_to_order, run_checks

__all__ = ["check_grid_triangulation", "check_best_rigid_transform",
           "check_merge_walk", "check_ray_zero_crossing", "check_cube_index"]


# --------------------------------------------------------------------------
# Chapter 10: range images


def _same_grid_triangles(got, expected):
    """The same triangles as sets of corners, in any order and orientation."""
    got = np.asarray(got)
    if got.ndim != 2 or got.shape[1:] != (3,) or len(got) != len(expected):
        return False
    if len(got) == 0:
        return True
    return allclose_up_to_order(got, expected)


def check_grid_triangulation(func, *, out=print):
    """Check a reader's ``my_triangulate(points)`` (exercise ``ex-10-grid``).

    ``func`` takes a range grid ``points`` of shape (H, W, 3), NaN where a
    cell is empty, and returns the triangles ``(m, 3)`` of its grid
    triangulation, as indices into the valid cells numbered row by row: each
    square with four valid corners split along its shorter diagonal, each
    square with three valid corners one triangle, no discontinuity test.
    Triangles are compared as sets of corners (order and orientation free)
    with :func:`surfrec_edu.range_images.triangulate` with ``max_edge=inf``
    and ``max_angle=None``.

    Returns
    -------
    bool
        True when every case passes.
    """
    rng = np.random.default_rng(1010)

    def grid(rows, cols, bumps):
        x, y = np.meshgrid(np.arange(cols, dtype=float), np.arange(rows, dtype=float))
        return np.dstack([x, y, bumps * rng.uniform(-1, 1, (rows, cols))])

    full = grid(3, 4, 0.3)
    steep = grid(5, 5, 2.0)
    holes = grid(6, 7, 0.4)
    holes[rng.random((6, 7)) < 0.25] = np.nan
    sparse = grid(3, 3, 0.2)
    sparse[[0, 1, 1, 2], [1, 0, 2, 1]] = np.nan  # a checkerboard: two valid corners per square
    examples = [
        ("a full 3 x 4 grid, gentle bumps", full,
         "Each of the (H-1)(W-1) squares gives two triangles, cut along its shorter diagonal "
         "(measured in 3D); number the valid cells row by row."),
        ("a 5 x 5 grid with large depth changes", steep,
         "Compare the 3D lengths |a - d| and |b - c| of the two diagonals and cut along the shorter."),
        ("a 6 x 7 grid with random holes", holes,
         "A square with exactly three valid corners gives one triangle; vertex i is the i-th valid "
         "cell in row-major order (np.flatnonzero of the valid mask)."),
        ("a grid where no square has three valid corners", sparse,
         "No triangles: return an empty integer array of shape (0, 3)."),
    ]
    cases = []
    for describe, points, hint in examples:
        _, faces = triangulate(RangeImage(points), max_edge=np.inf, max_angle=None)
        cases.append(Case(describe, (points.copy(),), faces, _same_grid_triangles, hint))
    return run_checks(func, cases, name="my_triangulate", out=out)


# --------------------------------------------------------------------------
# Chapter 11: ICP and the closed-form rigid fit


def _same_rigid_motion(got, expected):
    got = np.asarray(got, dtype=float)
    return got.shape == (4, 4) and np.allclose(got, expected, atol=1e-8)


def check_best_rigid_transform(func, *, out=print):
    """Check a reader's ``my_best_rigid_transform(a, b)`` (exercise ``ex-11-kabsch``).

    ``func`` takes corresponding points ``a`` and ``b`` of shape (n, 3) and
    returns the 4x4 rigid motion ``T`` (rotation ``R``, translation ``t``)
    minimising ``sum |R a_i + t - b_i|^2``. It is run on an exact motion, on
    noisy pairs, on a nearly planar set and on a mirrored set (where an
    unguarded SVD returns a reflection), and compared with
    :func:`surfrec_edu.icp.best_rigid_transform`.

    Returns
    -------
    bool
        True when every case passes.
    """
    rng = np.random.default_rng(1101)
    motion = np.eye(4)
    motion[:3, :3] = Rotation.from_rotvec([0.3, -0.5, 0.8]).as_matrix()
    motion[:3, 3] = [0.2, -1.0, 0.5]
    a1 = rng.normal(size=(20, 3))
    a2 = rng.normal(size=(200, 3)) * [2.0, 1.0, 0.5]
    a3 = rng.normal(size=(50, 3)) * [1.0, 1.0, 1e-3]
    a4 = rng.normal(size=(30, 3))
    pairs = [
        ("20 points moved by an exact rigid motion", a1, transform_points(motion, a1),
         "Subtract the centroids first; the rotation comes from the SVD of the 3x3 "
         "cross-covariance of the centred points."),
        ("200 noisy pairs", a2, transform_points(motion, a2) + 0.05 * rng.normal(size=a2.shape),
         "With noise there is no exact answer: return the least-squares one."),
        ("50 nearly coplanar points", a3, transform_points(motion, a3),
         "The smallest singular value is tiny here; the formula still works."),
        ("30 points and their mirror image", a4, a4 * [1.0, 1.0, -1.0] + 0.01 * rng.normal(size=a4.shape),
         "The best orthogonal matrix here is a reflection (det = -1). Flip the sign of the "
         "last column of V, the one of the smallest singular value, to get a rotation."),
    ]
    cases = [Case(describe, (a.copy(), b.copy()), best_rigid_transform(a, b), _same_rigid_motion, hint)
             for describe, a, b, hint in pairs]
    return run_checks(func, cases, name="my_best_rigid_transform", out=out)


# --------------------------------------------------------------------------
# Chapter 12: zippering range images


def _same_triangles(got, expected):
    """The same oriented triangles, in any order (each rotated to its smallest index)."""
    def canon(tris):
        tris = np.asarray(tris, dtype=np.int64).reshape(-1, 3)
        shift = np.argmin(tris, axis=1)
        rolled = np.stack([np.roll(t, -k) for t, k in zip(tris, shift)]) if len(tris) else tris
        return sorted(map(tuple, rolled.tolist()))
    try:
        return canon(got) == canon(expected)
    except (ValueError, TypeError):
        return False


def check_merge_walk(func, *, out=print):
    """Check a reader's ``my_merge_walk(s, a, points)`` (exercise ``ex-12-merge-walk``).

    ``func`` gets a chain ``s`` of vertex indices (in its mesh's boundary
    direction), the facing chain ``a`` (in *its* boundary direction, so
    ``a[-1]`` is near ``s[0]``) and the points, and returns the strip's
    triangles as :func:`surfrec_edu.zipper.merge_walk` does: advance on the
    side whose new cross edge is shorter (ties on ``s``), triangles
    ``(s[i+1], s[i], a'[j])`` and ``(a'[j], a'[j+1], s[i])`` with
    ``a' = a[::-1]``. Cases: two equal chains, chains of different lengths,
    a chain of one vertex (a fan), and two random wavy chains in space.

    Returns
    -------
    bool
        True when every case passes.
    """
    rng = np.random.default_rng(1212)

    def band(p, q, wobble=0.0):
        x1, x2 = np.linspace(0, 1, p), np.sort(rng.uniform(0, 1, q))
        x2[0], x2[-1] = 0.0, 1.0
        lower = np.stack([x1, wobble * rng.normal(size=p), np.zeros(p)], axis=1)
        upper = np.stack([x2, 0.3 + wobble * rng.normal(size=q), wobble * rng.normal(size=q)], axis=1)
        points = np.concatenate([lower, upper])
        return np.arange(p), np.arange(p, p + q)[::-1], points

    examples = [
        ("two chains of 5 vertices", band(5, 5),
         "Walk both chains from the same end: s forward and a backward (a[::-1])."),
        ("chains of 7 and 3 vertices", band(7, 3),
         "Compare the two possible new cross edges and advance on the side of the shorter one."),
        ("a chain of one vertex facing 6", band(1, 6),
         "When one chain is used up, keep advancing on the other: a fan."),
        ("two wavy chains of 12 and 9 vertices in space", band(12, 9, wobble=0.05),
         "Orientation matters: advancing on s gives (s[i+1], s[i], a'[j]), on a gives "
         "(a'[j], a'[j+1], s[i])."),
    ]
    cases = [Case(describe, (s.copy(), a.copy(), p.copy()), merge_walk(s, a, p), _same_triangles, hint)
             for describe, (s, a, p), hint in examples]
    return run_checks(func, cases, name="my_merge_walk", out=out)


# --------------------------------------------------------------------------
# Chapter 13: Curless-Levoy volumetric merging


def _ray_zero_crossing(z, depths, weights):
    """The reference answer: the zero crossing of the weighted average of
    ``z - depth_i`` along a ray, by linear interpolation between samples."""
    z = np.asarray(z, dtype=float)
    depths = np.asarray(depths, dtype=float)
    weights = np.asarray(weights, dtype=float)
    D = (weights[None, :] * (z[:, None] - depths[None, :])).sum(1) / weights.sum()
    k = np.flatnonzero((D[:-1] < 0) & (D[1:] >= 0))[0]
    return float(z[k] - D[k] * (z[k + 1] - z[k]) / (D[k + 1] - D[k]))


def check_ray_zero_crossing(func, *, out=print):
    """Check a reader's ``ray_zero_crossing(z, depths, weights)`` (exercise ``ex-13-zero-crossing``).

    ``func`` takes the sample heights ``z`` along one line of sight
    (increasing, toward the scanner), the depths ``d_i`` at which the scans
    saw the surface on that line and their weights ``w_i``, and returns the
    height where the cumulative signed distance
    ``D(z) = sum_i w_i (z - d_i) / sum_i w_i`` crosses zero, found as
    marching cubes finds it: by linear interpolation between the two samples
    around the sign change. By the chapter's theorem the answer is the
    weighted mean of the depths.

    Returns
    -------
    bool
        True when every case passes.
    """
    rng = np.random.default_rng(1301)
    z = np.linspace(-1.0, 1.0, 21)
    examples = [
        ("one scan at depth 0.3", (z, [0.3], [1.0]),
         "With one scan D(z) = z - d: its zero is the scan's own depth."),
        ("two equal scans at -0.2 and 0.4", (z, [-0.2, 0.4], [1.0, 1.0]),
         "Average the signed distances z - d_i, then find where the average changes sign."),
        ("two scans, the second three times as confident", (z, [0.0, 0.2], [1.0, 3.0]),
         "Weight each distance by w_i and divide by the sum of the weights."),
        ("five noisy scans on a coarse ray", (np.linspace(-1, 1, 6), 0.1 + 0.05 * rng.normal(size=5),
                                            rng.uniform(0.2, 1.0, 5)),
         "Interpolate linearly between the two samples on either side of the sign change."),
        ("samples that are not evenly spaced", (np.sort(rng.uniform(-1, 1, 15)), [0.05, -0.1],
                                                [0.5, 2.0]),
         "Use the actual heights of the two samples around the crossing, not a fixed step."),
    ]

    def close(got, expected):
        return np.ndim(got) == 0 and abs(float(got) - expected) < 1e-9

    cases = [Case(describe, tuple(np.array(a, dtype=float) for a in args),
                  _ray_zero_crossing(*args), close, hint)
             for describe, args, hint in examples]
    return run_checks(func, cases, name="ray_zero_crossing", out=out)


# --------------------------------------------------------------------------
# Chapter 14: marching cubes


def _same_integers(got, expected):
    got = np.asarray(got)
    expected = np.asarray(expected)
    return (got.shape == expected.shape and np.issubdtype(got.dtype, np.integer)
            and np.array_equal(got.astype(np.int64), expected.astype(np.int64)))


def check_cube_index(func, *, out=print):
    """Check a reader's ``cube_index(volume, level)`` (exercise ``ex-14-cube-index``).

    The function must return, for a volume of shape ``(nx, ny, nz)``, an
    integer array of shape ``(nx - 1, ny - 1, nz - 1)`` whose entry
    ``(i, j, k)`` has bit ``c`` set when the sample at corner ``c`` of that
    cell, ``(i + (c & 1), j + (c >> 1 & 1), k + (c >> 2 & 1))``, is greater
    than ``level``.

    Parameters
    ----------
    func : callable
        ``func(volume, level) -> ndarray``.
    out : callable, optional
        Where feedback goes.

    Returns
    -------
    bool
        True when every case passes.
    """
    rng = np.random.default_rng(1414)
    single = np.zeros((2, 2, 2))
    single[1, 0, 1] = 1.0                       # corner 1 + 4 = 5: bit 5, index 32
    tie = np.array([[[0.5, 0.0], [0.0, 0.0]], [[0.0, 0.0], [0.0, 1.0]]])  # corner 0 equals level
    volumes = [
        ("one cell, only corner 5 = (1, 0, 1) above the level", single, 0.5,
         "Corner c sits at offsets (c & 1, c >> 1 & 1, c >> 2 & 1): bit 0 is the offset along "
         "axis 0. Corner (1, 0, 1) is corner 5, so the index is 2**5 = 32."),
        ("one cell with a sample exactly at the level", tie, 0.5,
         "A sample equal to the level counts as below it: use `>`, not `>=`."),
        ("a random 3 x 4 x 5 volume", rng.normal(size=(3, 4, 5)), 0.2,
         "The result has one entry per cell: shape (nx - 1, ny - 1, nz - 1)."),
        ("a random 2 x 3 x 6 volume (different sizes along each axis)",
         rng.normal(size=(2, 3, 6)), -0.3,
         "Check that axis 0 of the volume gives bit 0, axis 1 bit 1 and axis 2 bit 2."),
        ("a volume entirely above the level", rng.uniform(1, 2, size=(3, 3, 3)), 0.0,
         "Every corner positive: every cell has index 255."),
        ("a larger random volume", rng.normal(size=(7, 6, 5)), 0.0,
         "Slices such as volume[1:, :-1, 1:] give one corner of every cell at once."),
    ]
    cases = [Case(describe, (volume, level), cube_indices(volume, level), _same_integers, hint)
             for describe, volume, level, hint in volumes]
    return run_checks(func, cases, name="cube_index", out=out)
