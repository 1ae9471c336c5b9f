"""Rigid registration: the closed-form best fit and the iterative closest point method.

Two scans of the same object, taken from different positions, overlap in
part of the surface. Registering them means finding the rigid motion that
brings the overlap into coincidence. With known correspondences the best
motion in the least-squares sense has a closed form
(:func:`best_rigid_transform`, via the singular value decomposition of a
3x3 cross-covariance matrix [3]_ [4]_). Without them, the iterative closest
point method of Besl and McKay [1]_ guesses them: pair each source point
with its closest target point, solve for the best motion, move, and repeat
(:func:`icp`). Chen and Medioni [2]_ minimise the distance to the target's
tangent plane instead of to the target point (``method="point_to_plane"``),
which lets the source slide along the surface and converges in far fewer
iterations. Pairs that are too far apart, or whose target point lies on the
boundary of the target scan, are rejected: they pair parts of the source
that the target never saw [5]_.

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
"""

from typing import NamedTuple

import numpy as np
from scipy.spatial import cKDTree

from .._validation import as_faces, as_neighbour_count, as_points
from ..foundations.normals import pca_normals, unit_normals

__all__ = [
    "ICPResult",
    "best_rigid_transform",
    "icp",
    "rotation_angle",
    "transform_points",
    "register_sequential",
    "refine_multiview",
]


class ICPResult(NamedTuple):
    """The outcome of :func:`icp`.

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
        True if the last step moved the source by less than ``tolerance``
        once the distance threshold had reached its final value.
    history : dict of str to ndarray
        Per iteration ``i`` (state before that iteration's update):
        ``"rmse"`` (closest-point RMS of the accepted pairs), ``"pairs"``
        (accepted pairs), ``"max_distance"`` (the threshold used),
        ``"step_angle"`` and ``"step_translation"`` (size of the update) and
        ``"transform"`` (shape ``(iterations + 1, 4, 4)``: the initial
        transform followed by the transform after each update).
    """

    transform: np.ndarray
    rmse: float
    iterations: int
    converged: bool
    history: dict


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
    transform = _check_transform(transform, "transform")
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
    R = np.asarray(transform, dtype=np.float64)
    R = R[:3, :3]
    skew = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return float(np.arctan2(np.linalg.norm(skew), np.trace(R) - 1.0))


def _check_transform(transform, name):
    transform = np.array(transform, dtype=np.float64)
    if transform.shape != (4, 4):
        raise ValueError(f"{name} must be a (4, 4) matrix, got shape {transform.shape}")
    if not np.all(np.isfinite(transform)):
        raise ValueError(f"{name} contains NaN or infinite values")
    R = transform[:3, :3]
    if not np.allclose(transform[3], [0, 0, 0, 1]) or not np.allclose(R.T @ R, np.eye(3), atol=1e-6) \
            or np.linalg.det(R) < 0:
        raise ValueError(f"{name} must be a rigid motion (orthonormal rotation, det +1, last row 0 0 0 1)")
    return transform


def _kabsch(H, ca, cb):
    """Best rigid motion from the cross-covariance ``H`` (3x3) and centroids.

    ``H = sum_i w_i (a_i - ca)(b_i - cb)^T``; returns the 4x4 motion taking
    ``a`` onto ``b`` and the singular values of ``H``.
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
    return T, S


# Rows per block of the per-pair sums in the ICP loop. Whole-array
# expressions over tens of thousands of pairs are about twice as slow (their
# temporaries leave the cache), and OpenBLAS runs a product over all the rows
# on several threads, which keep spinning for a while after it returns and
# take the cores from the nearest-neighbour query that follows. Blocks this
# small stay in the cache and on one thread.
_BLOCK = 4096


def _blocks(n):
    """Slices of at most ``_BLOCK`` rows covering ``range(n)``."""
    return (slice(start, start + _BLOCK) for start in range(0, n, _BLOCK))


def _move(points, T, out):
    """``points @ R.T + t`` (n, 3) into ``out``, in blocks of rows."""
    Rt = np.ascontiguousarray(T[:3, :3].T)
    for rows in _blocks(len(points)):
        np.matmul(points[rows], Rt, out=out[rows])
    out += T[:3, 3]
    return out


def _point_to_point_step(p, q, c):
    """Besl-McKay step: the best rigid motion of the pairs ``p -> q``.

    Every sum it needs is in the 7x7 matrix ``X^T X`` of the rows ``[p - c,
    q - c, 1]``: the centroids and the 3x3 cross-covariance that
    :func:`_kabsch` decomposes. (A reference point ``c`` near both sets
    keeps the subtraction of the centroids' product accurate.)
    """
    G = np.zeros((7, 7))
    for rows in _blocks(len(p)):
        X = np.empty((len(p[rows]), 7))
        X[:, :3] = p[rows] - c
        X[:, 3:6] = q[rows] - c
        X[:, 6] = 1.0
        G += X.T @ X
    G /= len(p)                          # mean products
    ca, cb = G[:3, 6], G[3:6, 6]
    H = G[:3, 3:6] - np.outer(ca, cb)    # mean (p - p_bar)(q - q_bar)^T
    T, _ = _kabsch(H, ca + c, cb + c)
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
    T, _ = _kabsch(H, ca, cb)
    return T


# ---------------------------------------------------------------------------
# ICP


def _rotation_from_vector(omega):
    """Rodrigues' formula: the rotation by ``|omega|`` about ``omega``."""
    angle = np.linalg.norm(omega)
    if angle < 1e-300:
        return np.eye(3)
    k = omega / angle
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * (K @ K)


def _point_to_plane_step(p, q, n, c=None):
    """Chen-Medioni linearised step: minimise sum ((R p + t - q) . n)^2.

    With ``R ~ I + [omega]_x`` the residual ``(p - q) . n + omega . (p x n) +
    t . n`` is linear in ``(omega, t)``; solve the 6x6 normal equations
    (points centred for conditioning), then build an exact rotation.
    """
    if c is None:
        c = p.mean(axis=0)
    # G = A^T A for the rows [(p - c) x n, n, r], summed in blocks of rows:
    # M = G[:6, :6] and rhs = G[:6, 6] are the normal equations
    G = np.zeros((7, 7))
    for rows in _blocks(len(p)):
        pr, qr, nr = p[rows], q[rows], n[rows]
        A = np.empty((len(pr), 7))
        x, y, z = (pr - c).T
        nx, ny, nz = nr.T
        A[:, 0] = y * nz - z * ny      # (p - c) x n: rotation columns
        A[:, 1] = z * nx - x * nz
        A[:, 2] = x * ny - y * nx
        A[:, 3:6] = nr                 # translation columns
        A[:, 6] = np.einsum("ij,ij->i", qr - pr, nr)    # r = -(p - q) . n
        G += A.T @ A
    M, rhs = G[:6, :6], G[:6, 6]
    try:
        solution = np.linalg.solve(M, rhs)
        if not np.all(np.isfinite(solution)):
            raise np.linalg.LinAlgError
    except np.linalg.LinAlgError:  # a planar or linear target: minimum-norm step
        solution = np.linalg.lstsq(M, rhs, rcond=None)[0]
    R = _rotation_from_vector(solution[:3])
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = c + solution[3:] - R @ c
    return T


def _grid_boundary(image):
    """Valid cells of a range image with an empty 4-neighbour (or on the grid's edge)."""
    valid = image.valid
    padded = np.pad(valid, 1, constant_values=False)
    interior = (padded[:-2, 1:-1] & padded[2:, 1:-1] & padded[1:-1, :-2] & padded[1:-1, 2:])
    return (valid & ~interior)[valid]


class _Flagged(NamedTuple):
    """Target points with boundary flags (internal, for multi-view registration)."""

    points: np.ndarray
    boundary: np.ndarray


def _as_target(target, *, normals=False):
    """Target points, boundary flags and, if asked, surface normals (None where not known).

    A range image's normals come from its triangulation
    (:func:`~surfrec_edu.range_images.pixel_normals`), a mesh's are its
    vertex normals; NaN rows mark points in no triangle.
    """
    from ..foundations.mesh import boundary_edges, vertex_normals
    from .range_images import RangeImage, pixel_normals

    if isinstance(target, RangeImage):
        surface = None
        if normals:
            surface = pixel_normals(target)[target.valid] @ target.pose[:3, :3].T
        return target.world_points(), _grid_boundary(target), surface
    if isinstance(target, _Flagged):
        return target.points, target.boundary, None
    if isinstance(target, tuple) and len(target) == 2:
        vertices = as_points(target[0], dim=3, name="target vertices")
        faces = as_faces(target[1], n_vertices=len(vertices), name="target faces")
        # vertices on a boundary edge, and those no face uses (isolated points)
        boundary = np.ones(len(vertices), dtype=bool)
        boundary[faces.reshape(-1)] = False
        boundary[boundary_edges(faces).reshape(-1)] = True
        surface = None
        if normals:
            surface = vertex_normals(vertices, faces)
            surface[~surface.any(axis=1)] = np.nan
        return vertices, boundary, surface
    return as_points(target, dim=3, min_points=3, name="target"), None, None


def _as_source(source):
    from .range_images import RangeImage

    if isinstance(source, RangeImage):
        return source.world_points()
    if isinstance(source, tuple) and len(source) == 2:
        return as_points(source[0], dim=3, name="source vertices")
    return as_points(source, dim=3, min_points=3, name="source")


def _schedule(max_distance):
    """(start, stop) of the distance threshold."""
    if max_distance is None:
        return np.inf, np.inf
    values = np.atleast_1d(np.asarray(max_distance, dtype=np.float64))
    if values.ndim != 1 or len(values) not in (1, 2) or not np.all(values > 0):
        raise ValueError(
            "max_distance must be a positive number or a pair (start, stop) of positive numbers, "
            f"got {max_distance!r}"
        )
    start, stop = values[0], values[-1]
    if stop > start:
        raise ValueError(f"a shrinking max_distance needs start >= stop, got ({start}, {stop})")
    return float(start), float(stop)


def icp(source, target, init=None, *, method="point_to_point", max_iterations=50, tolerance=1e-9,
        max_distance=None, shrink=0.7, settle=0.1, trim=None, target_normals=None, normal_k=12,
        reject_boundary=False, min_pairs=None, coarse_sample=None, seed=0, workers=1):
    """Iterative closest point registration of ``source`` onto ``target``.

    Repeat: move the source by the current transform, pair each source
    point with its closest target point (one k-d tree over the target, built
    once), reject the pairs farther apart than the threshold (and, with
    ``reject_boundary``, those whose target point is on the target's
    boundary; with ``trim``, all but the closest fraction), and update the
    transform by the best step for the accepted pairs:

    - ``"point_to_point"`` (Besl and McKay 1992): the closed-form best
      rigid motion (:func:`best_rigid_transform`);
    - ``"point_to_plane"`` (Chen and Medioni 1992): the motion minimising
      the squared distances to the target points' tangent planes, linearised
      for small rotations and solved as 6x6 least squares.

    Stop when a step moves the source by less than ``tolerance`` (rotation
    angle in radians, and translation relative to the target's bounding-box
    diagonal) once the threshold has shrunk to its final value (converged),
    after ``max_iterations``, or when fewer than ``min_pairs`` pairs survive
    (not converged; the transform is then the last one computed).

    Parameters
    ----------
    source : array_like (n, 3), mesh ``(vertices, faces)`` or RangeImage
        The points to move (a mesh's vertices, a range image's
        :meth:`~surfrec_edu.range_images.RangeImage.world_points`).
    target : array_like (m, 3), mesh ``(vertices, faces)`` or RangeImage
        The fixed points. A mesh or range image also tells which points are
        on the boundary (vertices on boundary edges or in no face; valid
        cells with an empty neighbour), for ``reject_boundary``.
    init : array_like, shape (4, 4), optional
        Initial guess of the transform (identity by default).
    method : {"point_to_point", "point_to_plane"}
    max_iterations : int, optional
    tolerance : float, optional
        Convergence threshold on the step size.
    max_distance : float or (float, float), optional
        Reject pairs farther apart than this. A pair ``(start, stop)``
        shrinks the threshold geometrically by ``shrink`` from ``start`` down
        to ``stop``, a coarse-to-fine schedule: far pairs help at first, then
        only the true overlap should count (see also ``settle``). None: keep
        all pairs.
    shrink : float, optional
        Factor in ``(0, 1)`` by which the threshold shrinks.
    settle : float, optional
        The threshold shrinks only after a step that moved the source by
        less than ``settle`` times the threshold (about ``angle * radius +
        shift``), so it does not outrun a slowly converging registration.
        Use ``np.inf`` to shrink at every iteration.
    trim : float, optional
        Keep only this fraction in ``(0, 1]`` of the accepted pairs, the
        closest ones (trimmed ICP).
    target_normals : array_like, shape (m, 3), optional
        Target normals for point-to-plane (one per target point: per
        vertex for a mesh, per valid cell for a range image). When omitted,
        the target's own surface gives them where it has one: a mesh's
        vertex normals (:func:`surfrec_edu.mesh.vertex_normals`), a range
        image's normals from its triangulation
        (:func:`surfrec_edu.range_images.pixel_normals`; Chen and Medioni
        took them from the range image too). Plain points, and points in no
        triangle, get PCA normals of ``normal_k`` neighbours
        (:func:`surfrec_edu.normals.estimate_normals`, reusing the tree),
        estimated only for the target points that get paired.
    normal_k : int, optional
    reject_boundary : bool, optional
        Reject pairs whose closest target point is on the target's boundary
        (Turk and Levoy 1994). Needs a mesh or range image target.
    min_pairs : int, optional
        Stop (not converged) when fewer pairs survive; 3 for point-to-point
        and 6 for point-to-plane by default.
    coarse_sample : float, optional
        While a shrinking threshold is above its final value, use only this
        fraction in ``(0, 1]`` of the source points, a fixed random subset
        (Rusinkiewicz and Levoy 2001: the coarse steps need few points);
        every point once the threshold is final. All points by default.
    seed : int, optional
        Seed of that random subset.
    workers : int, optional
        Threads for the nearest-neighbour queries (``cKDTree.query``).

    Returns
    -------
    ICPResult
        ``(transform, rmse, iterations, converged, history)``.

    Raises
    ------
    ValueError
        For an unknown method, bad shapes or NaN, a non-rigid ``init``, a
        bad threshold, ``trim`` or ``shrink`` out of range, normals of the
        wrong shape or of zero length, or ``reject_boundary`` with a plain point target.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> target = rng.normal(size=(500, 3))
    >>> c, s = np.cos(0.1), np.sin(0.1)
    >>> motion = np.array([[c, -s, 0, 0.05], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    >>> source = transform_points(np.linalg.inv(motion), target)
    >>> result = icp(source, target)
    >>> bool(np.allclose(result.transform, motion, atol=1e-8)), result.converged
    (True, True)
    """
    if method not in ("point_to_point", "point_to_plane"):
        raise ValueError(f"method must be 'point_to_point' or 'point_to_plane', got {method!r}")
    src = _as_source(source)
    own_normals = method == "point_to_plane" and target_normals is None
    tgt, boundary, surface_normals = _as_target(target, normals=own_normals)
    if reject_boundary and boundary is None:
        raise ValueError(
            "reject_boundary needs to know the target's boundary: give the target as a mesh "
            "(vertices, faces) or a RangeImage"
        )
    T = np.eye(4) if init is None else _check_transform(init, "init")
    max_iterations = int(max_iterations)
    if max_iterations < 1:
        raise ValueError(f"max_iterations must be at least 1, got {max_iterations}")
    start, stop = _schedule(max_distance)
    if not 0 < shrink < 1:
        raise ValueError(f"shrink must lie in (0, 1), got {shrink}")
    if not settle > 0:
        raise ValueError(f"settle must be positive, got {settle}")
    if trim is not None and not 0 < trim <= 1:
        raise ValueError(f"trim must lie in (0, 1], got {trim}")
    if min_pairs is None:
        min_pairs = 3 if method == "point_to_point" else 6

    tree = cKDTree(tgt)
    normals = have_normal = None
    if method == "point_to_plane":
        if target_normals is None:
            # The surface's own normals where the target has them; the rest
            # estimated lazily, only for the target points that get paired
            # (reusing the tree): often a good part of the target never is.
            if surface_normals is None:
                normals = np.empty_like(tgt)
                have_normal = np.zeros(len(tgt), dtype=bool)
            else:
                normals = surface_normals
                have_normal = np.isfinite(normals[:, 0])
                if have_normal.all():
                    have_normal = None
            normal_k = as_neighbour_count(normal_k, len(tgt), name="normal_k")
        else:
            normals = unit_normals(target_normals, len(tgt), name="target_normals")
    size = float(np.linalg.norm(tgt.max(axis=0) - tgt.min(axis=0))) or 1.0
    upper = np.inf if np.isinf(start) else start
    # RMS distance of the source points from their centroid (rotation invariant):
    # a step of angle a moves a typical point by about a * radius.
    src_centre = src.mean(axis=0)
    coarse = None
    if coarse_sample is not None:
        if not 0 < coarse_sample <= 1:
            raise ValueError(f"coarse_sample must lie in (0, 1], got {coarse_sample}")
        count = max(min_pairs, int(round(coarse_sample * len(src))))
        if count < len(src) and start > stop:
            chosen = np.random.default_rng(seed).choice(len(src), count, replace=False)
            coarse = src[np.sort(chosen)]
    radius = float(np.sqrt(np.mean(np.sum((src - src_centre) ** 2, axis=1))))

    hist = {k: [] for k in ("rmse", "pairs", "max_distance", "step_angle", "step_translation")}
    transforms = [T.copy()]
    converged = False
    threshold = start
    iterations = 0
    moved_src = np.empty_like(src)     # the moved points, reused
    moved_coarse = None if coarse is None else np.empty_like(coarse)
    for iteration in range(max_iterations):
        if coarse is not None and threshold > stop:
            moved = _move(coarse, T, out=moved_coarse)
        else:
            moved = _move(src, T, out=moved_src)
        distance, index = tree.query(moved, distance_upper_bound=upper * 1.0000001, workers=workers)
        iterations += 1
        accept = distance <= threshold
        if reject_boundary:
            accept &= ~boundary[np.minimum(index, len(tgt) - 1)]
        if trim is not None and trim < 1:
            kept = np.flatnonzero(accept)
            count = max(int(np.ceil(trim * len(kept))), min(min_pairs, len(kept)))
            if count < len(kept):
                part = np.argpartition(distance[kept], count - 1)[:count]
                accept = np.zeros_like(accept)
                accept[kept[part]] = True
        pairs = int(np.count_nonzero(accept))
        hist["pairs"].append(pairs)
        hist["max_distance"].append(threshold)
        if pairs < min_pairs:
            hist["rmse"].append(np.nan)
            hist["step_angle"].append(np.nan)
            hist["step_translation"].append(np.nan)
            break
        if pairs == len(moved):        # every pair accepted: no copies
            d, j, p = distance, index, moved
        else:                          # (np.take: faster than moved[kept])
            kept = np.flatnonzero(accept)
            d, j, p = distance[kept], index[kept], np.take(moved, kept, axis=0)
        hist["rmse"].append(float(np.sqrt(np.einsum("i,i->", d, d) / pairs)))
        q = np.take(tgt, j, axis=0)
        # Centre for conditioning and for measuring the step: the moved
        # source centroid (O(1), close enough to the pairs' centroid).
        centre = T[:3, :3] @ src_centre + T[:3, 3]
        if method == "point_to_point":
            step = _point_to_point_step(p, q, centre)
            centre = p.mean(axis=0)
        else:
            if have_normal is not None:
                new = np.unique(j[~have_normal[j]])
                if len(new):
                    _, neighbours = tree.query(tgt[new], k=normal_k, workers=workers)
                    normals[new] = pca_normals(tgt, neighbours)[0]
                    have_normal[new] = True
            n = np.take(normals, j, axis=0)
            step = _point_to_plane_step(p, q, n, centre)
        T = step @ T
        transforms.append(T.copy())
        angle = rotation_angle(step)
        shift = float(np.linalg.norm(step[:3, 3] + step[:3, :3] @ centre - centre))
        hist["step_angle"].append(angle)
        hist["step_translation"].append(shift)
        final = threshold <= stop
        if final and angle < tolerance and shift < tolerance * size:
            converged = True
            break
        # Shrink only once the source has nearly stopped moving at this
        # threshold: the largest displacement of a pair is about
        # angle * radius + shift.
        if not final and angle * radius + shift < settle * threshold:
            threshold = max(stop, threshold * shrink)
            upper = threshold
    history = {key: np.asarray(value, dtype=float) for key, value in hist.items()}
    history["pairs"] = history["pairs"].astype(np.int64)
    history["transform"] = np.array(transforms)
    rmse = history["rmse"][-1] if len(history["rmse"]) else np.nan
    return ICPResult(T, float(rmse), iterations, converged, history)


# ---------------------------------------------------------------------------
# multi-view registration


def _scan_points(scan):
    """Points of a scan in its own frame, and its pose (identity for arrays)."""
    from .range_images import RangeImage

    if isinstance(scan, RangeImage):
        return scan.valid_points(), scan.pose, _grid_boundary(scan)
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
        return icp(source_local, _Flagged(target, flags), init, reject_boundary=True, **options)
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
        poses = [_check_transform(p, "poses[i]") for p in poses]
        if len(poses) != len(local):
            raise ValueError(f"poses must have one entry per scan: {len(poses)} != {len(local)}")
    options = dict(options, method=method, max_distance=max_distance, tolerance=tolerance)
    normals = _scan_normals(local, options)
    history = np.full((int(rounds), len(local)), np.nan)
    for r in range(int(rounds)):
        for i in range(len(local)):
            if i == fixed:
                continue
            target, flags, target_normals = _union_target(local, poses, boundaries, normals, exclude={i})
            result = _register_one(local[i], target, flags, target_normals, poses[i], options, reject_boundary)
            poses[i] = result.transform
            history[r, i] = result.rmse
    return poses, history
