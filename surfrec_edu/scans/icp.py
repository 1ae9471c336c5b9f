"""Rigid registration: the closed-form best fit and the iterative closest point method.

Two scans of the same object, taken from different positions, overlap in
part of the surface. Registering them means finding the rigid motion that
brings the overlap into coincidence. With known correspondences the best
motion in the least-squares sense has a closed form (:func:`kabsch`,
:func:`best_rigid_transform`: the singular value decomposition of a 3x3
cross-covariance matrix [3]_ [4]_). Without them, the iterative closest
point method of Besl and McKay [1]_ guesses them: pair each source point
with its closest target point, solve for the best motion, move, and repeat
(:func:`besl_mckay`, the method as published: every pair kept). Chen and
Medioni [2]_ minimise the distance to the target's tangent plane instead
(:func:`point_to_plane_step`), which lets the source slide along the
surface and converges in far fewer iterations.

Partial views need more than that, and :func:`icp`, the function to use,
adds it: a distance threshold that shrinks from the target's extent to its
sample spacing, rejection of pairs on the target's boundary [5]_ and of
pairs far beyond the median, and a stop as soon as the loop stops moving.

:func:`register_sequential` and :func:`refine_multiview` register a whole
set of scans: each against the union of those already placed, then each
against the union of all the others, over a few rounds.

References
----------
.. [1] P. J. Besl and N. D. McKay, "A method for registration of 3-D
   shapes", IEEE TPAMI 14(2), 1992.
.. [2] Y. Chen and G. Medioni, "Object modelling by registration of
   multiple range images", Image and Vision Computing 10(3), 1992.
.. [3] W. Kabsch, "A solution for the best rotation to relate two sets of
   vectors", Acta Crystallographica A32, 1976.
.. [4] S. Umeyama, "Least-squares estimation of transformation parameters
   between two point patterns", IEEE TPAMI 13(4), 1991.
.. [5] G. Turk and M. Levoy, "Zippered polygon meshes from range images",
   SIGGRAPH 1994.
.. [6] Z. Zhang, "Iterative point matching for registration of free-form
   curves and surfaces", IJCV 13(2), 1994.
"""

from typing import NamedTuple

import numpy as np
from scipy.spatial import cKDTree

from .._validation import as_integer, as_neighbour_count, as_number, as_points
from ..foundations.normals import pca_normals, unit_normals
from . import _icp_steps as steps
from .range_images import RangeImage

__all__ = [
    "ICPResult",
    "besl_mckay",
    "best_rigid_transform",
    "icp",
    "kabsch",
    "point_to_plane_step",
    "rotation_angle",
    "transform_points",
    "register_sequential",
    "refine_multiview",
]

#: Why the loop stopped, the values of ``ICPResult.reason``.
REASONS = ("converged", "cycle", "max_iterations", "too_few_pairs")


class ICPResult(NamedTuple):
    """The outcome of :func:`icp` and :func:`besl_mckay`.

    Attributes
    ----------
    transform : ndarray, shape (4, 4)
        The rigid motion mapping source points onto the target.
    rmse : float
        Root mean square distance from the accepted source points to their
        closest target points, at the last correspondence search (NaN if no
        pair was accepted).
    iterations : int
        Correspondence searches made (one nearest-neighbour query each).
    converged : bool
        True if the loop stopped because it stopped moving: ``reason`` is
        ``"converged"`` or ``"cycle"``.
    history : dict of str to ndarray
        Per iteration ``i`` (state before that iteration's update):
        ``"rmse"`` (closest-point RMS of the accepted pairs), ``"pairs"``
        (accepted pairs), ``"max_distance"`` (the threshold used),
        ``"step_angle"`` and ``"step_translation"`` (size of the update, NaN
        for a search that made none) and ``"transform"`` (the initial
        transform followed by the transform after each update).
    reason : str
        Why it stopped: ``"converged"`` (a step below ``tolerance`` at the
        final threshold), ``"cycle"`` (back, within ``tolerance``, at a
        state of two to four iterations before: the pairs alternate and
        nothing more will change), ``"max_iterations"`` or
        ``"too_few_pairs"``.
    schedule : tuple of float
        ``(start, stop)`` of the distance threshold used.
    """

    transform: np.ndarray
    rmse: float
    iterations: int
    converged: bool
    history: dict
    reason: str = "converged"
    schedule: tuple = (np.inf, np.inf)


def transform_points(transform, points):
    """Apply a 4x4 rigid motion to points (rows): ``points @ R.T + t``.

    Parameters
    ----------
    transform : array_like, shape (4, 4)
    points : array_like, shape (n, 3)

    Returns
    -------
    ndarray, shape (n, 3)
    """
    transform = steps.check_transform(transform, "transform")
    points = as_points(points, dim=3)
    return points @ transform[:3, :3].T + transform[:3, 3]


def rotation_angle(transform):
    """The rotation angle in radians of a 4x4 rigid motion or a 3x3 rotation.

    Computed as ``atan2(|axis part|, trace part)`` from the skew and the
    trace of ``R``, accurate for tiny angles (where ``arccos`` of the trace
    loses half the digits) as well as near ``pi``.

    Examples
    --------
    >>> float(rotation_angle(np.eye(4)))
    0.0
    """
    R = np.asarray(transform, dtype=np.float64)[:3, :3]
    skew = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return float(np.arctan2(np.linalg.norm(skew), np.trace(R) - 1.0))


def kabsch(H, ca, cb):
    """Best rigid motion from the cross-covariance ``H`` (3x3) and centroids.

    ``H = sum_i w_i (a_i - ca)(b_i - cb)^T``; returns the 4x4 motion taking
    ``a`` onto ``b``: ``R = V D U^T`` with ``D = diag(1, 1, det(V U^T))``
    (the reflection guard), ``t = cb - R ca``.
    """
    U, S, Vt = np.linalg.svd(H)
    d = np.sign(np.linalg.det(Vt.T @ U.T))
    if d == 0:
        d = 1.0
    D = np.diag([1.0, 1.0, d])          # the reflection guard
    R = Vt.T @ D @ U.T
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = cb - R @ ca
    return T


def best_rigid_transform(a, b, weights=None):
    """The rigid motion taking points ``a`` onto corresponding points ``b``.

    Minimises ``sum_i w_i |R a_i + t - b_i|^2`` over rotations ``R`` and
    translations ``t`` in closed form (Kabsch 1976, Umeyama 1991): with the
    weighted centroids ``a_bar``, ``b_bar`` and the cross-covariance ``H =
    sum w_i (a_i - a_bar)(b_i - b_bar)^T = U S V^T``, the best rotation is
    ``R = V diag(1, 1, det(V U^T)) U^T`` (the middle factor guards against
    returning a reflection) and ``t = b_bar - R a_bar``.

    Parameters
    ----------
    a, b : array_like, shape (n, 3)
        Corresponding points, ``n >= 3``.
    weights : array_like, shape (n,), optional
        Non-negative weights with a positive sum (uniform by default).

    Returns
    -------
    transform : ndarray of float64, shape (4, 4)
        ``[[R, t], [0, 0, 0, 1]]`` with ``det R = +1``.

    Raises
    ------
    ValueError
        If the shapes differ, there are fewer than 3 points, a value is NaN
        or infinite, a weight is negative, the weights sum to zero, or the
        (weighted) points ``a`` or ``b`` are collinear, so that the rotation
        about their line is undetermined.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> a = rng.normal(size=(10, 3))
    >>> c, s = np.cos(0.3), np.sin(0.3)
    >>> R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    >>> T = best_rigid_transform(a, a @ R.T + [1, 2, 3])
    >>> bool(np.allclose(T[:3, :3], R) and np.allclose(T[:3, 3], [1, 2, 3]))
    True
    """
    a = as_points(a, dim=3, name="a")
    b = as_points(b, dim=3, name="b")
    if a.shape != b.shape:
        raise ValueError(f"a and b must have the same shape, got {a.shape} and {b.shape}")
    if len(a) < 3:
        raise ValueError(f"a rigid motion needs at least 3 corresponding points, got {len(a)}")
    if weights is None:
        w = np.full(len(a), 1.0 / len(a))
    else:
        w = np.asarray(weights, dtype=np.float64)
        if w.shape != (len(a),):
            raise ValueError(f"weights must have shape ({len(a)},), got {w.shape}")
        if not np.all(np.isfinite(w)):
            raise ValueError("weights contains NaN or infinite values")
        if np.any(w < 0):
            raise ValueError("weights must be non-negative")
        total = w.sum()
        if not total > 0:
            raise ValueError("weights must have a positive sum")
        w = w / total
    for name, points in (("a", a), ("b", b)):
        active = points[w > 0]
        centred = active - w[w > 0] @ active
        s = np.linalg.svd(centred * np.sqrt(w[w > 0])[:, None], compute_uv=False)
        scale = max(np.abs(active).max(), 1e-300)
        if len(active) < 3 or s[1] <= 1e-10 * max(s[0], scale * 1e-300) or s[0] == 0:
            raise ValueError(
                f"degenerate correspondences: the points {name} (with positive weight) are "
                "collinear or coincide, so the rotation about their line is undetermined"
            )
    ca = w @ a
    cb = w @ b
    H = (a - ca).T @ ((b - cb) * w[:, None])      # 3x3 cross-covariance
    return kabsch(H, ca, cb)




# ---------------------------------------------------------------------------
# The two steps and the plain loop (the book shows these)


def _motion_from_twist(x, centre):
    """The rigid motion turning by ``x[:3]`` (Rodrigues) about ``centre``, then moving by ``x[3:]``."""
    omega = x[:3]
    angle = np.linalg.norm(omega)
    R = np.eye(3)
    if angle > 1e-300:
        k = omega / angle
        K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        R = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * (K @ K)
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = centre + x[3:] - R @ centre
    return T


def point_to_plane_step(p, q, n, centre=None):
    """Chen-Medioni linearised step: minimise sum ((R p + t - q) . n)^2.

    With ``R ~ I + [omega]_x`` about ``centre`` (the mean of ``p`` by
    default, for conditioning), the residual ``(p - q) . n + omega . ((p -
    c) x n) + t . n`` is linear in ``(omega, t)``: one least-squares solve,
    then an exact rotation by ``omega``.

    Parameters
    ----------
    p, q, n : ndarray, shape (k, 3)
        Source points, their target points and the target normals.
    centre : ndarray, shape (3,), optional

    Returns
    -------
    ndarray, shape (4, 4)
    """
    c = p.mean(axis=0) if centre is None else centre
    A = np.c_[np.cross(p - c, n), n]              # rows: rotation, translation
    b = np.einsum("ij,ij->i", q - p, n)           # minus the plane distances
    x = np.linalg.lstsq(A, b, rcond=None)[0]
    return _motion_from_twist(x, c)


def besl_mckay(source, target, init=None, *, max_iterations=50, tolerance=1e-9):
    """Plain ICP as Besl and McKay (1992) published it: every pair kept.

    Pair each source point with its closest target point, move the source by
    the best rigid motion of the pairs (:func:`kabsch`), repeat until a step
    turns by less than ``tolerance`` radians and moves the source's centroid
    by less than ``tolerance`` times the target's bounding-box diagonal.
    Right when the source sees nothing the target does not; on partial
    views the pairs outside the overlap pull it off (use :func:`icp`).

    Returns
    -------
    ICPResult
        ``history`` holds ``"rmse"`` and ``"transform"`` only.
    """
    src = as_points(source, dim=3, min_points=3, name="source")
    tgt = as_points(target, dim=3, min_points=3, name="target")
    T = np.eye(4) if init is None else steps.check_transform(init, "init")
    max_iterations = as_integer(max_iterations, "max_iterations", minimum=1)
    tree = cKDTree(tgt)
    size = np.linalg.norm(tgt.max(axis=0) - tgt.min(axis=0))
    rmse, transforms, reason = [], [T], "max_iterations"
    for _ in range(max_iterations):
        moved = src @ T[:3, :3].T + T[:3, 3]
        distance, index = tree.query(moved)          # closest points
        rmse.append(np.sqrt(np.mean(distance ** 2)))
        paired = tgt[index]
        ca, cb = moved.mean(axis=0), paired.mean(axis=0)
        H = (moved - ca).T @ (paired - cb) / len(moved)
        step = kabsch(H, ca, cb)                     # best motion for the pairs
        T = step @ T
        transforms.append(T)
        shift = np.linalg.norm(step[:3, :3] @ ca + step[:3, 3] - ca)
        if rotation_angle(step) < tolerance and shift < tolerance * size:
            reason = "converged"
            break
    history = {"rmse": np.array(rmse), "transform": np.array(transforms)}
    return ICPResult(T, float(rmse[-1]), len(rmse), reason == "converged",
                     history, reason)


# ---------------------------------------------------------------------------
# ICP as a user should run it


class _Problem(NamedTuple):
    """What the loop of :func:`icp` works with, checked once."""

    method: str
    source: np.ndarray
    coarse: np.ndarray          # the source subset of the coarse iterations, or None
    target: np.ndarray
    tree: cKDTree
    boundary: np.ndarray        # True for target points whose pairs are rejected, or None
    normals: object             # steps.TargetNormals for point-to-plane, or None
    start: float
    stop: float
    size: float                 # the target's bounding-box diagonal
    radius: float               # RMS distance of the source from its centroid
    centre: np.ndarray          # the source's centroid
    trim: float
    min_pairs: int
    workers: int


def _prepare(source, target, method, options):
    """Check the input of :func:`icp` once and set up the tree, normals and schedule."""
    if method not in ("point_to_point", "point_to_plane"):
        raise ValueError("method must be 'point_to_point' or 'point_to_plane', "
                         f"got {method!r}")
    src = steps.as_source(source)
    plane = method == "point_to_plane"
    given = options["target_normals"]
    shrinking = options["max_distance"] is None or np.size(options["max_distance"]) == 2
    tgt, boundary, surface = steps.as_target(
        target, normals=(plane or shrinking) and given is None)
    reject = options["reject_boundary"]
    if reject and boundary is None:
        raise ValueError("reject_boundary needs to know the target's boundary: give the "
                         "target as a mesh (vertices, faces) or a RangeImage")
    if reject is None:
        reject = boundary is not None
    trim = steps.check_fraction(options["trim"], "trim")
    min_pairs = options["min_pairs"]
    min_pairs = (6 if plane else 3) if min_pairs is None else as_integer(
        min_pairs, "min_pairs", minimum=3)
    workers = as_integer(options["workers"], "workers", minimum=-1)
    tree = cKDTree(tgt)
    normals = None
    if plane or shrinking:
        k = as_neighbour_count(options["normal_k"], len(tgt), name="normal_k")
        if given is not None:
            surface = unit_normals(given, len(tgt), name="target_normals")
        normals = steps.TargetNormals(tgt, tree, surface, k, workers)
    start, stop = steps.distance_schedule(options["max_distance"], tgt, tree)
    fraction = steps.check_fraction(options["coarse_sample"], "coarse_sample")
    if fraction is None and options["max_distance"] is None:
        fraction = steps.COARSE_FRACTION
    coarse = steps.coarse_subset(src, fraction, min_pairs, options["seed"], start > stop)
    size = float(np.linalg.norm(tgt.max(axis=0) - tgt.min(axis=0))) or 1.0
    return _Problem(method, src, coarse, tgt, tree, boundary if reject else None, normals,
                    start, stop, size, steps.rms_radius(src), src.mean(axis=0), trim,
                    min_pairs, workers)


class _Pairs(NamedTuple):
    p: np.ndarray               # moved source points
    q: np.ndarray               # their closest target points
    index: np.ndarray           # of q in the target
    distance: np.ndarray


def _correspond(problem, T, threshold, final):
    """Closest target points of the moved source, the rejected pairs dropped.

    Returns ``(pairs, count, rmse)``; ``pairs`` is None with fewer than
    ``min_pairs`` accepted.
    """
    points = problem.source if problem.coarse is None or final else problem.coarse
    moved = steps.move(points, T, out=np.empty_like(points))
    bound = threshold * 1.0000001 if np.isfinite(threshold) else np.inf
    distance, index = problem.tree.query(moved, distance_upper_bound=bound,
                                         workers=problem.workers)
    accept = steps.accept_pairs(distance, index, threshold, problem.boundary,
                                problem.trim, problem.min_pairs)
    count = int(np.count_nonzero(accept))
    if count < problem.min_pairs:
        return None, count, np.nan
    if count < len(moved):                 # (np.take: faster than moved[kept])
        kept = np.flatnonzero(accept)
        distance, index, moved = distance[kept], index[kept], np.take(moved, kept, axis=0)
    rmse = float(np.sqrt(np.einsum("i,i->", distance, distance) / count))
    q = np.take(problem.target, index, axis=0)
    return _Pairs(moved, q, index, distance), count, rmse


def _fit(problem, pairs, centre, mode):
    """The step for the pairs in one of the loop's three modes.

    ``"own"``: the method's own step, Kabsch (point-to-point) or the
    linearised plane step; ``"slide"``: the plane step (with the small
    point-to-point term); ``"coarse"``: the plane step with an equal
    point-to-point term, while the threshold shrinks.
    """
    if problem.method == "point_to_point" and (mode == "own" or problem.normals is None):
        return kabsch(*steps.pair_moments(pairs.p, pairs.q, centre))
    n = problem.normals(pairs.index)
    weight = steps.COARSE_POINT_WEIGHT if mode == "coarse" else steps.POINT_WEIGHT
    M, rhs = steps.plane_system(pairs.p, pairs.q, n, centre, weight)
    try:
        x = np.linalg.solve(M, rhs)
        if not np.all(np.isfinite(x)):
            raise np.linalg.LinAlgError
    except np.linalg.LinAlgError:  # a planar or linear target: minimum-norm step
        x = np.linalg.lstsq(M, rhs, rcond=None)[0]
    return _motion_from_twist(x, centre)


def _stopped(history, step, centre, tolerance, size):
    """``"converged"`` (a step below tolerance), ``"cycle"`` (back at an earlier state) or None."""
    angle, shift = steps.step_size(step, centre)
    if angle < tolerance and shift < tolerance * size:
        return "converged"
    if steps.returned(history.transforms, centre, tolerance, size):
        return "cycle"
    return None


def icp(source, target, init=None, *, method="point_to_point", max_iterations=100,
        tolerance=1e-9, max_distance=None, shrink=0.7, settle=0.1, trim=None,
        target_normals=None, normal_k=12, reject_boundary=None, min_pairs=None,
        coarse_sample=None, seed=0, workers=1):
    """Iterative closest point registration of ``source`` onto ``target``: use this one.

    Repeat: move the source by the current transform, pair each source
    point with its closest target point (one k-d tree over the target, built
    once), drop the pairs that cannot be right, and update the transform by
    the best step for the rest:

    - ``"point_to_point"`` (Besl and McKay 1992): the closed-form best
      rigid motion of the pairs (:func:`kabsch`);
    - ``"point_to_plane"`` (Chen and Medioni 1992): the motion minimising
      the squared distances to the target points' tangent planes, linearised
      (:func:`point_to_plane_step`), plus ``1e-3`` times the point-to-point
      equations, which fix the motions the planes leave free (a surface of
      revolution turning about its axis) and change nothing where the
      planes decide.

    The pairs dropped, and where the defaults come from:

    1. farther apart than a distance threshold, which shrinks by ``shrink``
       each time the source has settled at it, from a quarter of the
       target's bounding-box diagonal down to twice the target's sample
       spacing (the median distance from a target point to its nearest
       neighbour): far pairs help at first, then only the overlap counts;
    2. at that final threshold, also those farther apart than 3 times the
       median distance of the pairs within it (Zhang 1994). On views cut
       from one sample the overlap's pairs end at distance 0 and every other
       pair a spacing away, so only the overlap is left and the answer is
       exact; on real scans the median is about a third of the spacing;
    3. those whose target point is on the target's boundary (Turk and Levoy
       1994), by default whenever the target knows its boundary (a mesh or
       a RangeImage): they pair parts of the source the target never saw;
    4. with ``trim``, all but the closest fraction.

    The loop stops when it stops moving, and ``reason`` says how: a step
    below ``tolerance`` at the final threshold (``"converged"``), or back
    within ``tolerance`` at a state of two to four iterations before
    (``"cycle"``: two pair sets that each lead to the other, so more
    iterations only repeat them; also converged); otherwise
    ``"max_iterations"`` or ``"too_few_pairs"`` (not converged).

    Parameters
    ----------
    source : array_like (n, 3), mesh ``(vertices, faces)`` or RangeImage
        The points to move (a mesh's vertices, a range image's
        :meth:`~surfrec_edu.range_images.RangeImage.world_points`).
    target : array_like (m, 3), mesh ``(vertices, faces)`` or RangeImage
        The fixed points. A mesh or range image also tells which points are
        on the boundary (vertices on boundary edges or in no face; valid
        cells with an empty neighbour).
    init : array_like, shape (4, 4), optional
        Initial guess of the transform (identity by default).
    method : {"point_to_point", "point_to_plane"}
    max_iterations : int, optional
    tolerance : float, optional
        Step size (radians, and fraction of the target's diagonal) below
        which the loop has stopped moving.
    max_distance : float or (float, float), optional
        A fixed threshold, or ``(start, stop)`` of a shrinking one, instead
        of the default schedule above; ``np.inf`` keeps every pair.
    shrink : float, optional
        Factor in ``(0, 1)`` by which the threshold shrinks (at once down to
        the farthest accepted pair, if that is closer).
    settle : float, optional
        The threshold shrinks only after a step that moved the source by
        less than ``settle`` times the threshold (``angle * radius +
        shift``). Use ``np.inf`` to shrink at every iteration.
    trim : float, optional
        Keep only this fraction in ``(0, 1]`` of the accepted pairs, the
        closest ones (trimmed ICP).
    target_normals : array_like, shape (m, 3), optional
        Target normals for point-to-plane. By default a mesh's vertex
        normals, a range image's from its triangulation
        (:func:`surfrec_edu.range_images.pixel_normals`), and PCA normals of
        ``normal_k`` neighbours for plain points and points in no triangle,
        estimated only for the target points that get paired.
    normal_k : int, optional
    reject_boundary : bool, optional
        Reject pairs on the target's boundary; by default whenever the
        target is a mesh or a RangeImage (True with plain points is an error).
    min_pairs : int, optional
        Stop (not converged) when fewer pairs survive; 3 for point-to-point
        and 6 for point-to-plane by default.
    coarse_sample : float, optional
        While the threshold shrinks, use only this fraction in ``(0, 1]`` of
        the source points, a fixed random subset (Rusinkiewicz and Levoy
        2001); every point at the final threshold. With the default schedule
        a quarter by default, ``(spacing / final threshold)^2``: the subset's
        spacing is then about the final threshold, below every coarse one.
        Otherwise all points (also with ``coarse_sample=1``).
    seed : int, optional
        Seed of that subset.
    workers : int, optional
        Threads for the nearest-neighbour queries (``cKDTree.query``).

    Returns
    -------
    ICPResult
        ``(transform, rmse, iterations, converged, history, reason, schedule)``.

    Raises
    ------
    ValueError
        For an unknown method, bad shapes or NaN, a non-rigid ``init``, a
        bad threshold, ``trim`` or ``shrink`` out of range, normals of the
        wrong shape or of zero length, or ``reject_boundary`` with a plain
        point target.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> target = rng.normal(size=(500, 3))
    >>> c, s = np.cos(0.1), np.sin(0.1)
    >>> motion = np.array([[c, -s, 0, 0.05], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    >>> source = transform_points(np.linalg.inv(motion), target)
    >>> result = icp(source, target)
    >>> bool(np.allclose(result.transform, motion, atol=1e-8)), result.reason
    (True, 'converged')
    """
    problem = _prepare(source, target, method, dict(
        max_distance=max_distance, trim=trim, target_normals=target_normals,
        normal_k=normal_k, reject_boundary=reject_boundary, min_pairs=min_pairs,
        coarse_sample=coarse_sample, seed=seed, workers=workers))
    T = np.eye(4) if init is None else steps.check_transform(init, "init")
    max_iterations = as_integer(max_iterations, "max_iterations", minimum=1)
    tolerance = as_number(tolerance, "tolerance", low=0, low_open=True)
    shrink = as_number(shrink, "shrink", low=0, high=1, low_open=True, high_open=True)
    if settle != np.inf:
        as_number(settle, "settle", low=0, low_open=True)
    history = steps.History(T)
    threshold, reason, stop = problem.start, "max_iterations", problem.stop
    last, sliding = np.inf, method == "point_to_point" and problem.normals is not None
    for _ in range(max_iterations):
        mode = "coarse" if threshold > stop else "slide" if sliding else "own"
        pairs, count, rmse = _correspond(problem, T, threshold, mode != "coarse")
        history.pairs(threshold, count, rmse)
        if pairs is None:
            reason = "too_few_pairs"
            break
        centre = T[:3, :3] @ problem.centre + T[:3, 3]
        step = _fit(problem, pairs, centre, mode)
        T = step @ T
        history.step(T, *steps.step_size(step, centre))
        moved = history.values["step_angle"][-1] * problem.radius \
            + history.values["step_translation"][-1]
        if mode == "coarse":
            if steps.settled(moved, last, settle * threshold):
                threshold = max(stop, min(threshold * shrink, float(pairs.distance.max())))
            last = moved
            continue
        reason = _stopped(history, step, centre, tolerance, problem.size)
        if reason and mode == "slide":      # point-to-point: now its own steps
            reason, sliding = None, False
        if reason:
            break
    reason = reason or "max_iterations"
    record = history.as_dict()
    rmse = float(record["rmse"][-1])
    return ICPResult(T, rmse, len(record["rmse"]), reason in ("converged", "cycle"),
                     record, reason, (problem.start, stop))


# ---------------------------------------------------------------------------
# multi-view registration


def _scan_points(scan):
    """Points of a scan in its own frame, and its pose (identity for arrays)."""
    if isinstance(scan, RangeImage):
        return scan.valid_points(), scan.pose, steps.grid_boundary(scan)
    return as_points(scan, dim=3, min_points=3, name="scan"), np.eye(4), None


def _union_target(local, poses, boundaries, normals, exclude):
    """The other scans' points in the world frame, their boundary flags and normals."""
    keep = [i for i in range(len(local)) if i not in exclude]
    points = np.concatenate([local[i] @ poses[i][:3, :3].T + poses[i][:3, 3] for i in keep])
    flags = np.concatenate(
        [np.zeros(len(local[i]), bool) if boundaries[i] is None else boundaries[i] for i in keep]
    )
    rotated = None
    if normals is not None:
        rotated = np.concatenate([normals[i] @ poses[i][:3, :3].T for i in keep])
    return points, flags, rotated


def _scan_normals(local, options):
    """Each scan's PCA normals in its own frame, once (rotated with the pose later)."""
    if options.get("method", "point_to_point") != "point_to_plane" or "target_normals" in options:
        return None
    k = options.get("normal_k", 12)
    return [pca_normals(points, cKDTree(points).query(points, k=as_neighbour_count(k, len(points), name="normal_k"))[1])[0]
            for points in local]


def _register_one(source_local, target, flags, normals, init, options, reject_boundary):
    """ICP of a scan (own frame, pose ``init``) onto world points; returns the new pose."""
    options = dict(options)
    if normals is not None:
        options["target_normals"] = normals
    if reject_boundary:
        return icp(source_local, steps.Flagged(target, flags), init, reject_boundary=True, **options)
    return icp(source_local, target, init, **options)


def register_sequential(scans, *, method="point_to_plane", max_distance=(0.02, 0.001),
                        reject_boundary=True, tolerance=1e-6, **options):
    """Register scans one after the other, each onto the union of those before.

    The first scan stays where its pose puts it. Scan ``i`` starts from its
    own pose (a rough initial alignment, for example from the turntable
    angle) and is registered by :func:`icp` onto the points of scans ``0 ..
    i-1`` in their registered poses.

    Parameters
    ----------
    scans : list of RangeImage or array_like (n_i, 3)
        Range images (points in their own frame, ``pose`` the initial guess)
        or point arrays (initial pose the identity).
    method, max_distance, tolerance : optional
        Passed to :func:`icp`; the default threshold shrinks from 2 cm to
        1 mm, which suits scans in metres such as the Stanford bunny. Each
        scan's normals are estimated once, in its own frame.
    reject_boundary : bool, optional
        Reject pairs on the boundary of a range image (ignored for arrays).
    **options
        Further keyword arguments of :func:`icp`.

    Returns
    -------
    poses : list of ndarray, shape (4, 4)
        The registered scan-to-world pose of each scan.
    results : list of ICPResult or None
        The ICP result of each scan (None for the first).

    Raises
    ------
    ValueError
        With fewer than two scans, or as :func:`icp`.
    """
    local, poses, boundaries = _unpack(scans)
    options = dict(options, method=method, max_distance=max_distance, tolerance=tolerance)
    normals = _scan_normals(local, options)
    results = [None]
    for i in range(1, len(local)):
        target, flags, target_normals = _union_target(
            local, poses, boundaries, normals, exclude=set(range(i, len(local)))
        )
        result = _register_one(local[i], target, flags, target_normals, poses[i], options, reject_boundary)
        poses[i] = result.transform
        results.append(result)
    return poses, results


def _unpack(scans):
    scans = list(scans)
    if len(scans) < 2:
        raise ValueError(f"multi-view registration needs at least two scans, got {len(scans)}")
    local, poses, boundaries = [], [], []
    for scan in scans:
        points, pose, boundary = _scan_points(scan)
        local.append(points)
        poses.append(np.array(pose, dtype=np.float64))
        boundaries.append(boundary)
    return local, poses, boundaries


def refine_multiview(scans, poses=None, *, rounds=3, method="point_to_plane", max_distance=0.002,
                     reject_boundary=True, fixed=0, tolerance=1e-6, **options):
    """Refine the poses of many scans: each against the union of all the others.

    A simple global refinement over the network of overlapping views: in
    each round, every scan but ``fixed`` is registered by :func:`icp` onto
    the points of all the other scans in their current poses (Gauss-Seidel:
    updated poses are used at once). Unlike sequential registration, every
    scan is pulled by all its neighbours, which spreads the accumulated
    error of a chain of pairwise registrations around the loop.

    Parameters
    ----------
    scans : list of RangeImage or array_like (n_i, 3)
    poses : list of array_like (4, 4), optional
        Starting poses, for example from :func:`register_sequential`; the
        scans' own poses by default.
    rounds : int, optional
    method, max_distance, tolerance : optional
        Passed to :func:`icp` (a fixed 2 mm threshold by default: the poses
        should already be close).
    reject_boundary : bool, optional
    fixed : int, optional
        The scan that stays put (fixes the world frame).
    **options
        Further keyword arguments of :func:`icp`.

    Returns
    -------
    poses : list of ndarray, shape (4, 4)
    history : ndarray, shape (rounds, n_scans)
        The closest-point RMS of each scan against the others, per round.

    Raises
    ------
    ValueError
        With fewer than two scans, mismatched poses, or as :func:`icp`.
    """
    local, own, boundaries = _unpack(scans)
    if poses is None:
        poses = own
    else:
        poses = [steps.check_transform(p, "poses[i]") for p in poses]
        if len(poses) != len(local):
            raise ValueError(f"poses must have one entry per scan: {len(poses)} != {len(local)}")
    options = dict(options, method=method, max_distance=max_distance, tolerance=tolerance)
    normals = _scan_normals(local, options)
    rounds = as_integer(rounds, "rounds", minimum=1)
    fixed = as_integer(fixed, "fixed", minimum=0, maximum=len(local) - 1)
    history = np.full((rounds, len(local)), np.nan)
    for r in range(rounds):
        for i in range(len(local)):
            if i == fixed:
                continue
            target, flags, target_normals = _union_target(local, poses, boundaries, normals, exclude={i})
            result = _register_one(local[i], target, flags, target_normals, poses[i], options, reject_boundary)
            poses[i] = result.transform
            history[r, i] = result.rmse
    return poses, history
