"""Private steps of :func:`surfrec_edu.scans.icp.icp`: inputs, schedule, pairs, sums, stop.

Nothing here is shown in the book. The sums are the fast paths of the
shown steps (``icp.kabsch`` fed by :func:`pair_moments`,
``icp.point_to_plane_step`` by :func:`plane_system`), accumulated in blocks
of rows; ``tests/scans/test_icp.py`` checks them against the shown versions
on random inputs.
"""

from typing import NamedTuple

import numpy as np

from .._validation import as_faces, as_number, as_points
from ..foundations.mesh import boundary_edges, vertex_normals
from ..foundations.normals import pca_normals
from .range_images import RangeImage, pixel_normals

__all__ = []

# Rows per block of the per-pair sums. Whole-array expressions over tens of
# thousands of pairs are about twice as slow (their temporaries leave the
# cache), and OpenBLAS runs a product over all the rows on several threads,
# which keep spinning after it returns and take the cores from the
# nearest-neighbour query that follows. Blocks this small stay on one thread.
BLOCK = 4096

# Pairs farther apart than this many times the median distance of the pairs
# within the threshold are dropped too (a scale-free rejection, after Zhang
# 1994): see ``icp``'s docstring.
MEDIAN_FACTOR = 3.0

# Weight of the point-to-point term added to the point-to-plane normal
# equations (relative, per pair): it fixes the motions the tangent planes
# leave free (a surface of revolution turning about its axis) without
# moving a well-constrained answer measurably.
POINT_WEIGHT = 1e-3

# The same while the threshold shrinks: far from the answer the tangent
# planes of wrong pairs let a nearly round shape spin; the point-to-point
# term holds it.
COARSE_POINT_WEIGHT = 0.1

# The source fraction of the coarse iterations with the default schedule:
# (spacing / final threshold)^2, so that the subset's own spacing is about
# the final threshold, below every coarse threshold.
COARSE_FRACTION = 0.25

# Points of the target whose nearest-neighbour distance sets the spacing.
SPACING_SAMPLE = 2000


def blocks(n):
    """Slices of at most ``BLOCK`` rows covering ``range(n)``."""
    return (slice(start, start + BLOCK) for start in range(0, n, BLOCK))


def move(points, T, out):
    """``points @ R.T + t`` (n, 3) into ``out``, in blocks of rows."""
    Rt = np.ascontiguousarray(T[:3, :3].T)
    for rows in blocks(len(points)):
        np.matmul(points[rows], Rt, out=out[rows])
    out += T[:3, 3]
    return out


def check_transform(transform, name):
    """A finite 4x4 rigid motion (orthonormal rotation, det +1), as float64."""
    transform = np.array(transform, dtype=np.float64)
    if transform.shape != (4, 4):
        raise ValueError(f"{name} must be a (4, 4) matrix, got shape {transform.shape}")
    if not np.all(np.isfinite(transform)):
        raise ValueError(f"{name} contains NaN or infinite values")
    R = transform[:3, :3]
    if not np.allclose(transform[3], [0, 0, 0, 1]) or np.linalg.det(R) < 0 \
            or not np.allclose(R.T @ R, np.eye(3), atol=1e-6):
        raise ValueError(f"{name} must be a rigid motion (orthonormal rotation, "
                         "det +1, last row 0 0 0 1)")
    return transform


# ---------------------------------------------------------------- inputs

def grid_boundary(image):
    """Valid cells of a range image with an empty 4-neighbour (or on the grid's edge)."""
    valid = image.valid
    padded = np.pad(valid, 1, constant_values=False)
    interior = (padded[:-2, 1:-1] & padded[2:, 1:-1] & padded[1:-1, :-2] & padded[1:-1, 2:])
    return (valid & ~interior)[valid]


class Flagged(NamedTuple):
    """Target points with boundary flags (internal, for multi-view registration)."""

    points: np.ndarray
    boundary: np.ndarray


def as_target(target, *, normals=False):
    """Target points, boundary flags and, if asked, surface normals (None where not known).

    A range image's normals come from its triangulation (``pixel_normals``),
    a mesh's are its vertex normals; NaN rows mark points in no triangle.
    """
    if isinstance(target, RangeImage):
        surface = None
        if normals:
            surface = pixel_normals(target)[target.valid] @ target.pose[:3, :3].T
        return target.world_points(), grid_boundary(target), surface
    if isinstance(target, Flagged):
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


def as_source(source):
    """The source's points: an array's rows, a mesh's vertices, a range image's valid cells."""
    if isinstance(source, RangeImage):
        return source.world_points()
    if isinstance(source, tuple) and len(source) == 2:
        return as_points(source[0], dim=3, name="source vertices")
    return as_points(source, dim=3, min_points=3, name="source")


# -------------------------------------------------------------- schedule

def sample_spacing(points, tree):
    """Median distance from a point to its nearest other point (of up to 2,000 spread rows)."""
    rows = points[::max(1, len(points) // SPACING_SAMPLE)]
    distance = tree.query(rows, k=2)[0][:, 1]
    distance = distance[distance > 0]
    return float(np.median(distance)) if len(distance) else 0.0


def distance_schedule(max_distance, points, tree):
    """(start, stop) of the distance threshold: given, or from the target's extent and spacing.

    The default starts at a quarter of the target's bounding-box diagonal and
    stops at twice its sample spacing (median nearest-neighbour distance).
    ``np.inf`` keeps every pair.
    """
    if max_distance is None:
        size = float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))
        stop = 2.0 * sample_spacing(points, tree)
        if not stop > 0:                 # all points coincide: keep every pair
            return np.inf, np.inf
        return max(0.25 * size, stop), stop
    values = np.atleast_1d(np.asarray(max_distance, dtype=np.float64))
    if values.ndim != 1 or len(values) not in (1, 2) or not np.all(values > 0) \
            or np.isnan(values).any():
        raise ValueError(
            "max_distance must be a positive number or a pair (start, stop) of positive "
            f"numbers, got {max_distance!r}")
    start, stop = float(values[0]), float(values[-1])
    if stop > start:
        raise ValueError(f"a shrinking max_distance needs start >= stop, got ({start}, {stop})")
    return start, stop


def check_fraction(value, name):
    """None, or a number in (0, 1]."""
    if value is None:
        return None
    return as_number(value, name, low=0, high=1, low_open=True)


# ----------------------------------------------------------------- pairs

def accept_pairs(distance, index, threshold, boundary, trim, min_pairs):
    """Which pairs count: within the threshold and ``MEDIAN_FACTOR`` medians, off the boundary, trimmed."""
    accept = distance <= threshold
    if boundary is not None:
        accept &= ~boundary[np.minimum(index, len(boundary) - 1)]
    if accept.any():
        accept &= distance <= MEDIAN_FACTOR * np.median(distance[accept])
    if trim is not None and trim < 1:
        kept = np.flatnonzero(accept)
        count = max(int(np.ceil(trim * len(kept))), min(min_pairs, len(kept)))
        if count < len(kept):
            part = np.argpartition(distance[kept], count - 1)[:count]
            accept = np.zeros_like(accept)
            accept[kept[part]] = True
    return accept


class TargetNormals:
    """Target normals for point-to-plane: given, the surface's own, or PCA on demand.

    PCA normals of ``k`` neighbours are estimated only for the target points
    that get paired (reusing the tree): often a good part of the target never is.
    """

    def __init__(self, points, tree, normals, k, workers):
        self.points, self.tree, self.k, self.workers = points, tree, k, workers
        if normals is None:
            normals = np.empty_like(points)
            self.have = np.zeros(len(points), dtype=bool)
        else:
            self.have = np.isfinite(normals[:, 0])
        self.normals = normals
        if self.have.all():
            self.have = None

    def __call__(self, index):
        """The normals of the target points ``index``."""
        if self.have is not None:
            new = np.unique(index[~self.have[index]])
            if len(new):
                _, neighbours = self.tree.query(self.points[new], k=self.k, workers=self.workers)
                self.normals[new] = pca_normals(self.points, neighbours)[0]
                self.have[new] = True
        return np.take(self.normals, index, axis=0)


# ------------------------------------------------------------------ sums

def pair_moments(p, q, c):
    """Centroids and cross-covariance of the pairs ``p -> q``: ``(H, p_bar, q_bar)``.

    Every sum is in the 7x7 matrix ``X^T X`` of the rows ``[p - c, q - c,
    1]``, accumulated in blocks (a reference point ``c`` near both sets keeps
    the subtraction of the centroids' product accurate).
    """
    G = np.zeros((7, 7))
    for rows in blocks(len(p)):
        X = np.empty((len(p[rows]), 7))
        X[:, :3] = p[rows] - c
        X[:, 3:6] = q[rows] - c
        X[:, 6] = 1.0
        G += X.T @ X
    G /= len(p)                          # mean products
    ca, cb = G[:3, 6], G[3:6, 6]
    H = G[:3, 3:6] - np.outer(ca, cb)    # mean (p - p_bar)(q - q_bar)^T
    return H, ca + c, cb + c


def plane_system(p, q, n, c, point_weight=0.0):
    """Normal equations ``M x = rhs`` of the linearised point-to-plane step about ``c``.

    Rows ``[(p - c) x n, n]`` with right-hand side ``(q - p) . n``, summed in
    blocks; ``point_weight`` adds that multiple of the linearised
    point-to-point equations (rows ``[-[p - c]_x, I]``, right-hand side ``q - p``).
    """
    G = np.zeros((7, 7))
    S = np.zeros((3, 3))
    s1, s2, s3 = np.zeros(3), np.zeros(3), np.zeros(3)
    for rows in blocks(len(p)):
        pr, qr, nr = p[rows] - c, q[rows], n[rows]
        d = qr - p[rows]
        A = np.empty((len(pr), 7))
        A[:, :3] = np.cross(pr, nr)      # rotation columns
        A[:, 3:6] = nr                   # translation columns
        A[:, 6] = np.einsum("ij,ij->i", d, nr)
        G += A.T @ A
        if point_weight:
            S += pr.T @ pr
            s1 += pr.sum(axis=0)
            s2 += d.sum(axis=0)
            s3 += np.cross(pr, d).sum(axis=0)
    M, rhs = G[:6, :6].copy(), G[:6, 6].copy()
    if point_weight:
        w = point_weight
        skew = np.array([[0, -s1[2], s1[1]], [s1[2], 0, -s1[0]], [-s1[1], s1[0], 0]])
        M[:3, :3] += w * (np.trace(S) * np.eye(3) - S)
        M[:3, 3:] += w * skew
        M[3:, :3] += w * skew.T
        M[3:, 3:] += w * len(p) * np.eye(3)
        rhs[:3] += w * s3
        rhs[3:] += w * s2
    return M, rhs


# ------------------------------------------------------------------ stop

def step_size(step, centre):
    """Rotation angle and the displacement of ``centre`` of a step."""
    R = step[:3, :3]
    skew = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    angle = float(np.arctan2(np.linalg.norm(skew), np.trace(R) - 1.0))
    return angle, float(np.linalg.norm(step[:3, 3] + R @ centre - centre))


def settled(moved, last, bound):
    """Whether the source has (nearly) stopped moving: what is left of its way is below ``bound``.

    Steps that shrink by a ratio ``rho`` add up to ``moved / (1 - rho)``
    still to go: a slowly converging loop (point-to-point sliding along a
    surface) takes small steps long before it arrives.
    """
    rho = min(moved / last, 0.999) if last > 0 else 0.0
    return moved / (1.0 - rho) < bound


def returned(transforms, centre, tolerance, size, period=4):
    """Whether the last transform is back (within tolerance) at one of the ``period`` before.

    A state two to ``period`` iterations back: the loop is cycling, and
    further iterations only repeat the cycle.
    """
    last = transforms[-1]
    for back in range(3, min(period + 1, len(transforms)) + 1):
        difference = last @ np.linalg.inv(transforms[-back])
        angle, shift = step_size(difference, centre)
        if angle < tolerance and shift < tolerance * size:
            return True
    return False


class History:
    """Per-iteration records of the loop, returned in ``ICPResult.history``."""

    KEYS = ("rmse", "pairs", "max_distance", "step_angle", "step_translation")

    def __init__(self, T):
        self.values = {key: [] for key in self.KEYS}
        self.transforms = [T.copy()]

    def pairs(self, threshold, count, rmse):
        self.values["max_distance"].append(threshold)
        self.values["pairs"].append(count)
        self.values["rmse"].append(rmse)

    def step(self, T, angle, shift):
        self.transforms.append(T.copy())
        self.values["step_angle"].append(angle)
        self.values["step_translation"].append(shift)

    def as_dict(self):
        history = {key: np.asarray(value, dtype=float) for key, value in self.values.items()}
        n = len(history["rmse"])
        for key in ("step_angle", "step_translation"):     # a last search without a step
            history[key] = np.r_[history[key], np.full(n - len(history[key]), np.nan)]
        history["pairs"] = history["pairs"].astype(np.int64)
        history["transform"] = np.array(self.transforms)
        return history


def coarse_subset(src, fraction, min_pairs, seed, shrinking):
    """A fixed random subset of the source for the coarse iterations, or None."""
    if fraction is None:
        return None
    count = max(min_pairs, int(round(fraction * len(src))))
    if count >= len(src) or not shrinking:
        return None
    chosen = np.random.default_rng(seed).choice(len(src), count, replace=False)
    return src[np.sort(chosen)]


def rms_radius(points):
    """RMS distance of points from their centroid (a step of angle a moves one by about a * it)."""
    return float(np.sqrt(np.mean(np.sum((points - points.mean(axis=0)) ** 2, axis=1))))
