"""Tests of surfrec_edu.icp: the closed-form rigid fit, ICP, multi-view registration."""

import numpy as np
import pytest
from scipy.spatial import ConvexHull, cKDTree
from scipy.spatial.transform import Rotation

from surfrec_edu import datasets
from surfrec_edu.scans import _icp_steps as steps
from surfrec_edu.scans.icp import (
    ICPResult,
    besl_mckay,
    best_rigid_transform,
    icp,
    kabsch,
    point_to_plane_step,
    refine_multiview,
    register_sequential,
    rotation_angle,
    transform_points,
)
from surfrec_edu.foundations.mesh import sphere_mesh, vertex_normals
from surfrec_edu.foundations.normals import estimate_normals
from surfrec_edu.scans import icp as icp_module
from surfrec_edu.scans.range_images import RangeImage, pixel_normals

from datafiles import data_file


def motion(rotation, translation):
    T = np.eye(4)
    T[:3, :3] = rotation
    T[:3, 3] = translation
    return T


def random_motion(rng, angle, shift):
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    direction = rng.normal(size=3)
    direction /= np.linalg.norm(direction)
    return motion(Rotation.from_rotvec(angle * axis).as_matrix(), shift * direction)


def motion_error(T, truth):
    """Rotation angle (rad) and translation difference between two rigid motions."""
    D = np.linalg.inv(truth) @ T
    return rotation_angle(D), float(np.linalg.norm(T[:3, 3] - truth[:3, 3]))


# ---------------------------------------------------------------------------
# best_rigid_transform


def test_best_rigid_transform_exact_on_random_motions():
    rng = np.random.default_rng(0)
    worst = 0.0
    for trial in range(50):
        a = rng.normal(size=(rng.integers(3, 40), 3)) * rng.uniform(0.1, 10)
        # angles up to and very close to pi, where the rotation axis flips
        angle = np.pi - 10.0 ** -rng.uniform(0, 9) if trial % 2 else rng.uniform(0, np.pi)
        truth = random_motion(rng, angle, rng.uniform(0, 5))
        T = best_rigid_transform(a, transform_points(truth, a))
        assert np.linalg.det(T[:3, :3]) == pytest.approx(1.0, abs=1e-12)
        np.testing.assert_array_equal(T[3], [0, 0, 0, 1])
        worst = max(worst, np.abs(T - truth).max() / max(1.0, np.abs(truth).max()))
    assert worst < 1e-11


def test_best_rigid_transform_three_points_and_exact_180():
    a = np.array([[0.0, 0, 0], [1, 0, 0], [0, 2, 0]])
    truth = motion(np.diag([-1.0, -1.0, 1.0]), [0.5, 0, 1])      # 180 degrees about z
    np.testing.assert_allclose(best_rigid_transform(a, transform_points(truth, a)), truth, atol=1e-14)


def test_best_rigid_transform_minimises_the_weighted_error():
    rng = np.random.default_rng(1)
    a = rng.normal(size=(30, 3))
    b = transform_points(random_motion(rng, 0.7, 1.0), a) + 0.05 * rng.normal(size=(30, 3))
    w = rng.uniform(0, 2, 30)

    def cost(T):
        return np.sum(w * np.sum((transform_points(T, a) - b) ** 2, axis=1))

    T = best_rigid_transform(a, b, w)
    best = cost(T)
    for _ in range(200):  # small random perturbations never do better
        delta = random_motion(rng, rng.uniform(0, 0.05), rng.uniform(0, 0.05))
        assert cost(delta @ T) >= best - 1e-12
    # the weighted fit differs from the unweighted one, and scaling weights changes nothing
    assert not np.allclose(T, best_rigid_transform(a, b))
    np.testing.assert_allclose(T, best_rigid_transform(a, b, 7.5 * w), atol=1e-12)


def test_best_rigid_transform_zero_weights_ignore_points():
    rng = np.random.default_rng(2)
    a = rng.normal(size=(20, 3))
    truth = random_motion(rng, 1.0, 2.0)
    b = transform_points(truth, a)
    b[:5] += 10 * rng.normal(size=(5, 3))   # corrupted pairs, weight zero
    w = np.r_[np.zeros(5), np.ones(15)]
    np.testing.assert_allclose(best_rigid_transform(a, b, w), truth, atol=1e-12)


def test_best_rigid_transform_reflection_guard():
    rng = np.random.default_rng(3)
    a = rng.normal(size=(25, 3))
    mirrored = a * [-1, 1, 1]            # no rotation maps a onto its mirror image
    T = best_rigid_transform(a, mirrored)
    assert np.linalg.det(T[:3, :3]) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-12)
    # it is the best proper rotation: no small perturbation improves it
    cost = np.sum((transform_points(T, a) - mirrored) ** 2)
    for _ in range(100):
        delta = random_motion(rng, rng.uniform(0, 0.05), rng.uniform(0, 0.05))
        assert np.sum((transform_points(delta @ T, a) - mirrored) ** 2) >= cost - 1e-10
    # a planar set mirrored across its own plane is matched exactly by a rotation
    flat = np.c_[rng.normal(size=(10, 2)), np.zeros(10)]
    T = best_rigid_transform(flat, flat * [1, 1, -1])
    np.testing.assert_allclose(transform_points(T, flat), flat, atol=1e-12)
    assert np.linalg.det(T[:3, :3]) > 0


@pytest.mark.parametrize(
    "a, b, weights, match",
    [
        (np.zeros((4, 3)), np.zeros((5, 3)), None, "same shape"),
        (np.zeros((2, 3)), np.zeros((2, 3)), None, "at least 3"),
        (np.zeros((4, 2)), np.zeros((4, 2)), None, "3 columns"),
        ([[0, 0, np.nan], [1, 0, 0], [0, 1, 0]], np.eye(3), None, "NaN"),
        (np.eye(3), np.eye(3), [1, -1, 1], "non-negative"),
        (np.eye(3), np.eye(3), [0, 0, 0], "positive sum"),
        (np.eye(3), np.eye(3), [1, 1], "shape"),
        (np.c_[np.arange(5.0), np.zeros(5), np.zeros(5)], np.random.default_rng(0).normal(size=(5, 3)),
         None, "collinear"),
        (np.random.default_rng(0).normal(size=(5, 3)), np.ones((5, 3)), None, "collinear or coincide"),
        (np.random.default_rng(0).normal(size=(5, 3)), np.random.default_rng(1).normal(size=(5, 3)),
         [1, 1, 0, 0, 0], "degenerate"),
    ],
)
def test_best_rigid_transform_bad_input(a, b, weights, match):
    with pytest.raises(ValueError, match=match):
        best_rigid_transform(a, b, weights)


def test_rotation_angle_accurate_for_small_and_large_angles():
    for angle in (1e-12, 1e-7, 0.3, 3.0, np.pi - 1e-9):
        R = Rotation.from_rotvec(angle * np.array([0.6, 0.0, 0.8])).as_matrix()
        assert rotation_angle(R) == pytest.approx(angle, rel=1e-6)


# ---------------------------------------------------------------------------
# ICP on two partial views cut from one sample set


def blob(n, seed=0):
    """A star-shaped, feature-rich closed surface sampled at n points, with a mesh."""
    rng = np.random.default_rng(seed)
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    w = rng.normal(size=(6, 3))
    phase = rng.uniform(0, 2 * np.pi, 6)
    radius = 1 + 0.15 * np.sin(1.5 * u @ w.T + phase).sum(axis=1)
    return u * radius[:, None], ConvexHull(u).simplices


def two_views(points, faces=None):
    """Views x < c + 0.25 L and x > c - 0.25 L; the first as a mesh when faces are given."""
    lo, hi = points[:, 0].min(), points[:, 0].max()
    middle, length = (lo + hi) / 2, hi - lo
    a = points[:, 0] < middle + 0.25 * length
    b = points[:, 0] > middle - 0.25 * length
    overlap = a & b
    assert overlap.sum() >= 0.5 * a.sum() and overlap.sum() >= 0.5 * b.sum()
    target = points[a]
    if faces is not None:
        remap = np.full(len(points), -1)
        remap[a] = np.arange(a.sum())
        target = (points[a], remap[faces[a[faces].all(axis=1)]])
    return target, points[b], int(overlap.sum())


@pytest.mark.parametrize("method", ["point_to_point", "point_to_plane"])
def test_icp_recovers_known_motion_between_partial_views(method):
    points, faces = blob(3000)
    target, source, overlap = two_views(points, faces)
    size = np.linalg.norm(points.max(axis=0) - points.min(axis=0))
    rng = np.random.default_rng(4)
    for _ in range(4):
        truth = random_motion(rng, np.radians(20), 0.1 * size)
        moved = transform_points(truth, source)
        result = icp(moved, target, method=method, reject_boundary=True, max_iterations=500)
        assert isinstance(result, ICPResult) and result.converged
        angle, shift = motion_error(result.transform, np.linalg.inv(truth))
        assert angle <= 1e-6 and shift <= 1e-6 * size
        assert result.rmse < 1e-9 * size
        # the shared points are exactly the accepted pairs at the end (boundary ones excepted)
        assert 0.8 * overlap <= result.history["pairs"][-1] <= overlap


def test_point_to_plane_on_ellipsoid_views_with_shrinking_threshold():
    points, _ = datasets.ellipsoid().sample(3000, seed=3)
    target, source, overlap = two_views(points)
    size = np.linalg.norm(points.max(axis=0) - points.min(axis=0))
    spacing = np.median(cKDTree(points).query(points, k=2)[0][:, 1])
    rng = np.random.default_rng(5)
    for _ in range(3):
        truth = random_motion(rng, np.radians(20), 0.1 * size)
        result = icp(transform_points(truth, source), target, method="point_to_plane",
                     max_distance=(0.5 * size, 0.3 * spacing))
        angle, _ = motion_error(result.transform, np.linalg.inv(truth))
        assert result.converged and angle <= 1e-6
        assert result.history["pairs"][-1] == overlap   # only the exact twins survive 0.3 spacing
        assert result.history["max_distance"][0] == pytest.approx(0.5 * size)
        assert result.history["max_distance"][-1] == pytest.approx(0.3 * spacing)
        assert np.all(np.diff(result.history["max_distance"]) <= 0)


def test_coarse_sample_reaches_the_same_registration():
    points, _ = datasets.ellipsoid().sample(3000, seed=3)
    target, source, overlap = two_views(points)
    size = np.linalg.norm(points.max(axis=0) - points.min(axis=0))
    spacing = np.median(cKDTree(points).query(points, k=2)[0][:, 1])
    truth = random_motion(np.random.default_rng(16), np.radians(15), 0.05 * size)
    moved = transform_points(truth, source)
    schedule = (0.5 * size, 0.3 * spacing)
    full = icp(moved, target, method="point_to_plane", max_distance=schedule, coarse_sample=1)
    sampled = icp(moved, target, method="point_to_plane", max_distance=schedule, coarse_sample=0.2)
    assert sampled.converged and motion_error(sampled.transform, np.linalg.inv(truth))[0] <= 1e-6
    np.testing.assert_allclose(sampled.transform, full.transform, atol=1e-9)
    coarse = sampled.history["max_distance"] > 0.3 * spacing * (1 + 1e-9)
    assert coarse.any() and np.all(sampled.history["pairs"][coarse] <= 0.2 * len(source) + 1)
    assert sampled.history["pairs"][-1] == overlap


def test_point_to_plane_needs_fewer_iterations_than_point_to_point():
    rng = np.random.default_rng(6)
    target = rng.normal(size=(2000, 3)) * [1.0, 0.7, 0.4]
    truth = random_motion(rng, 0.2, 0.1)
    source = transform_points(np.linalg.inv(truth), target)
    normals = None
    p2p = icp(source, target, method="point_to_point", max_iterations=200)
    p2l = icp(source, target, method="point_to_plane", target_normals=normals, max_iterations=200)
    for result in (p2p, p2l):
        assert motion_error(result.transform, truth)[0] < 1e-6
    assert p2l.iterations <= p2p.iterations


@pytest.mark.parametrize("n", [7, 4096, 10001])
def test_steps_summed_in_blocks_equal_the_shown_steps(n):
    """The loop's fast sums give what the book's steps give, on random pairs.

    Point-to-point: Kabsch of the blocked moments is the closed-form best
    rigid motion, even far from the origin. Point-to-plane: the blocked
    normal equations give the shown ``point_to_plane_step``; with the
    point-to-point term, the least-squares solution of the stacked rows.
    """
    rng = np.random.default_rng(n)
    offset = np.array([1e4, -2e4, 5e3])
    p = rng.normal(size=(n, 3)) + offset
    truth = random_motion(rng, 0.3, 0.5)
    q = transform_points(truth, p - offset) + offset + 1e-3 * rng.normal(size=(n, 3))
    c = p.mean(axis=0) + 0.1
    step = kabsch(*steps.pair_moments(p, q, c))
    closed_form = best_rigid_transform(p, q)
    assert rotation_angle(np.linalg.inv(closed_form) @ step) < 1e-9
    assert np.abs(step[:3, 3] - closed_form[:3, 3]).max() < 1e-6 * np.abs(offset).max()

    p = rng.normal(size=(n, 3)) * rng.uniform(0.1, 10)
    normals = rng.normal(size=(n, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    q = p + 0.01 * rng.normal(size=(n, 3))
    c = p.mean(axis=0)
    shown = point_to_plane_step(p, q, normals, c)
    M, rhs = steps.plane_system(p, q, normals, c)
    fast = icp_module._motion_from_twist(np.linalg.solve(M, rhs), c)
    np.testing.assert_allclose(fast, shown, atol=1e-9)
    # with the point-to-point term: rows [-[p - c]_x, I] for q - p, weighted
    w = 0.3
    M, rhs = steps.plane_system(p, q, normals, c, w)
    d = q - p
    rows = [np.c_[np.cross(p - c, normals), normals]]
    right = [np.einsum("ij,ij->i", d, normals)]
    for axis in range(3):
        e = np.zeros(3)
        e[axis] = 1.0
        rows.append(np.sqrt(w) * np.c_[np.cross(p - c, e), np.tile(e, (n, 1))])
        right.append(np.sqrt(w) * d[:, axis])
    x = np.linalg.lstsq(np.vstack(rows), np.concatenate(right), rcond=None)[0]
    np.testing.assert_allclose(np.linalg.solve(M, rhs), x, atol=1e-9)


def test_icp_history_is_consistent():
    points, faces = blob(1500, seed=1)
    target, source, _ = two_views(points, faces)
    truth = random_motion(np.random.default_rng(7), np.radians(10), 0.1)
    result = icp(transform_points(truth, source), target, method="point_to_plane", reject_boundary=True)
    h = result.history
    n = result.iterations
    assert all(len(h[key]) == n for key in ("rmse", "pairs", "max_distance", "step_angle", "step_translation"))
    assert h["transform"].shape == (n + 1, 4, 4)
    np.testing.assert_allclose(h["transform"][0], np.eye(4))
    np.testing.assert_allclose(h["transform"][-1], result.transform)
    assert result.rmse == h["rmse"][-1]
    assert h["rmse"][-1] < h["rmse"][0]


def test_icp_init_is_used_and_identity_fixed_point():
    rng = np.random.default_rng(8)
    target = rng.normal(size=(500, 3))
    result = icp(target, target)
    np.testing.assert_allclose(result.transform, np.eye(4), atol=1e-12)
    assert result.converged and result.rmse == 0.0 and result.iterations <= 3
    truth = random_motion(rng, 2.5, 3.0)     # far outside any basin of convergence
    started = icp(transform_points(np.linalg.inv(truth), target), target, init=truth)
    np.testing.assert_allclose(started.transform, truth, atol=1e-10)


def test_icp_trim_and_the_default_reject_outliers():
    rng = np.random.default_rng(9)
    target = rng.normal(size=(1000, 3))
    truth = random_motion(rng, 0.1, 0.05)
    source = transform_points(np.linalg.inv(truth), target)
    source = np.r_[source, rng.uniform(5, 6, size=(50, 3))]           # 50 far outliers
    plain = besl_mckay(source, target, max_iterations=200)
    trimmed = icp(source, target, trim=0.9, max_distance=np.inf, max_iterations=200)
    default = icp(source, target)
    assert motion_error(trimmed.transform, truth)[0] < 1e-8
    assert motion_error(default.transform, truth)[0] < 1e-8 and default.converged
    assert motion_error(plain.transform, truth)[0] > 1e-4


def test_icp_stops_without_pairs():
    rng = np.random.default_rng(10)
    target = rng.normal(size=(100, 3))
    result = icp(target + 100.0, target, max_distance=1.0)
    assert not result.converged and result.history["pairs"][-1] == 0 and np.isnan(result.rmse)
    assert result.reason == "too_few_pairs"
    np.testing.assert_array_equal(result.transform, np.eye(4))


def test_icp_bad_input():
    rng = np.random.default_rng(11)
    pts = rng.normal(size=(50, 3))
    with pytest.raises(ValueError, match="method"):
        icp(pts, pts, method="point_to_line")
    with pytest.raises(ValueError, match="reject_boundary"):
        icp(pts, pts, reject_boundary=True)
    with pytest.raises(ValueError, match="init"):
        icp(pts, pts, init=np.diag([2.0, 1, 1, 1]))
    with pytest.raises(ValueError, match="init"):
        icp(pts, pts, init=np.full((4, 4), np.nan))
    with pytest.raises(ValueError, match="max_distance"):
        icp(pts, pts, max_distance=-1.0)
    with pytest.raises(ValueError, match="start >= stop"):
        icp(pts, pts, max_distance=(0.1, 1.0))
    with pytest.raises(ValueError, match="trim"):
        icp(pts, pts, trim=1.5)
    with pytest.raises(ValueError, match="shrink"):
        icp(pts, pts, shrink=1.0)
    with pytest.raises(ValueError, match="coarse_sample"):
        icp(pts, pts, coarse_sample=0.0)
    with pytest.raises(ValueError, match="target_normals"):
        icp(pts, pts, method="point_to_plane", target_normals=np.ones((10, 3)))
    zero = np.ones((50, 3))
    zero[7] = 0.0
    with pytest.raises(ValueError, match="zero-length.*row 7"):
        icp(pts, pts, method="point_to_plane", target_normals=zero)
    with pytest.raises(ValueError, match="NaN"):
        icp(np.r_[pts, [[np.nan, 0, 0]]], pts)
    with pytest.raises(ValueError, match="3 columns"):
        icp(pts[:, :2], pts)
    with pytest.raises(ValueError, match="target faces"):
        icp(pts, (pts, [[0, 1, 99]]), reject_boundary=True)


# ---------------------------------------------------------------------------
# the real scans


def _bunny_pair():
    data_file("stanford_bunny/data/bun.conf")
    scans = datasets.load_bunny_scans(aligned=False)
    by_name = {scan.name: scan for scan in scans}
    return scans, by_name["bun000"], by_name["bun045"]


def test_point_to_plane_registers_bun045_onto_bun000():
    _, bun000, bun045 = _bunny_pair()
    truth = np.linalg.inv(bun000.pose) @ bun045.pose        # bun045's frame to bun000's, per bun.conf
    source = bun045.valid_points()
    target = RangeImage(bun000.points, name="bun000")       # bun000 in its own frame
    centre = transform_points(truth, source).mean(axis=0)
    rng = np.random.default_rng(12)
    for _ in range(1):          # (the defaults from another start: test_default_point_to_plane_...)
        # perturb bun.conf by 10 degrees about the overlap's centre and 1 cm
        perturb = random_motion(rng, np.radians(10), 0.0)
        direction = rng.normal(size=3)
        perturb[:3, 3] = centre - perturb[:3, :3] @ centre + 0.01 * direction / np.linalg.norm(direction)
        init = perturb @ truth
        assert np.degrees(motion_error(init, truth)[0]) == pytest.approx(10.0)
        result = icp(source, target, init, method="point_to_plane", max_distance=(0.02, 0.001))
        angle, shift = motion_error(result.transform, truth)
        assert result.converged
        assert np.degrees(angle) < 0.1 and shift < 0.5e-3
        assert result.rmse < 0.5e-3    # closest-point RMS, set mostly by the 0.5 mm grid spacing


def test_reject_boundary_on_range_image_drops_boundary_pairs():
    _, bun000, bun045 = _bunny_pair()
    truth = np.linalg.inv(bun000.pose) @ bun045.pose
    source = bun045.valid_points()
    target = RangeImage(bun000.points, name="bun000")
    kept = icp(source, target, truth, max_distance=0.002, max_iterations=1, reject_boundary=False)
    rejected = icp(source, target, truth, max_distance=0.002, max_iterations=1)   # by default
    assert rejected.history["pairs"][0] < kept.history["pairs"][0]


def test_multiview_registration_of_the_bunny_scans():
    scans, _, _ = _bunny_pair()
    scans = [scans[i] for i in (0, 1, 2, 7)]                  # bun000, bun045, bun090, bun315
    rng = np.random.default_rng(13)
    truth = [scan.pose.copy() for scan in scans]
    # perturb every pose but the first by 3 degrees and 3 mm about the scan's centre
    for scan in scans[1:]:
        centre = transform_points(scan.pose, scan.valid_points()).mean(axis=0)
        perturb = random_motion(rng, np.radians(3), 0.0)
        perturb[:3, 3] = centre - perturb[:3, :3] @ centre + 0.003 * rng.normal(size=3) / np.sqrt(3)
        scan.pose = perturb @ scan.pose
    poses, results = register_sequential(scans)
    assert results[0] is None and all(r.converged for r in results[1:])
    sequential = [r.rmse for r in results[1:]]
    poses, history = refine_multiview(scans, poses, rounds=2)
    errors = [np.degrees(motion_error(p, t)[0]) for p, t in zip(poses, truth)]
    assert errors[0] == 0.0                   # the first scan fixes the frame
    assert max(errors) < 0.5                  # bun.conf itself is a registration, not ground truth
    assert np.all(np.isnan(history[:, 0])) and np.nanmax(history) < 0.5e-3
    assert np.all(history[1, 1:] <= history[0, 1:] + 1e-6)    # a second round does not undo the first
    assert len(sequential) == 3


def test_multiview_bad_input():
    with pytest.raises(ValueError, match="at least two scans"):
        register_sequential([np.zeros((5, 3))])
    pts = np.random.default_rng(0).normal(size=(50, 3))
    with pytest.raises(ValueError, match="one entry per scan"):
        refine_multiview([pts, pts], [np.eye(4)])


def test_multiview_on_point_arrays_recovers_known_motions():
    points, _ = datasets.ellipsoid().sample(3000, seed=14)
    spacing = np.median(cKDTree(points).query(points, k=2)[0][:, 1])
    angle = np.arctan2(points[:, 1], points[:, 0])
    rng = np.random.default_rng(15)
    views, truths = [], []
    for k in range(3):     # three overlapping wedges around the z axis, the first fixed
        keep = np.cos(angle - 2 * np.pi * k / 3) > -0.3
        truth = np.eye(4) if k == 0 else random_motion(rng, np.radians(5), 0.05)
        views.append(transform_points(np.linalg.inv(truth), points[keep]))   # view k's own frame
        truths.append(truth)
    schedule = (0.3, 0.3 * spacing)
    poses, results = register_sequential(views, max_distance=schedule, tolerance=1e-10, max_iterations=200)
    poses, history = refine_multiview(views, poses, rounds=1, max_distance=0.3 * spacing, tolerance=1e-10)
    for pose, truth in zip(poses, truths):
        angle_error, shift = motion_error(pose, truth)
        assert angle_error < 1e-6 and shift < 1e-6
    assert np.nanmax(history) < 1e-9


def test_reject_boundary_on_a_mesh_target():
    # a 5 x 5 grid of vertices on z = 0, triangulated; the 16 outer vertices are on the boundary
    g = np.arange(5.0)
    vertices = np.c_[np.repeat(g, 5), np.tile(g, 5), np.zeros(25)]
    quads = np.array([[5 * i + j, 5 * i + j + 1, 5 * (i + 1) + j, 5 * (i + 1) + j + 1]
                      for i in range(4) for j in range(4)])
    faces = np.r_[quads[:, [0, 1, 3]], quads[:, [0, 3, 2]]]
    source = vertices + [0.1, 0.1, 0.05]
    kept = icp(source, (vertices, faces), max_iterations=1, max_distance=0.5, reject_boundary=False)
    rejected = icp(source, (vertices, faces), max_iterations=1, max_distance=0.5, reject_boundary=True)
    assert kept.history["pairs"][0] == 25
    assert rejected.history["pairs"][0] == 9          # the interior 3 x 3 vertices
    # an isolated vertex (in no face) counts as boundary too
    extra = np.r_[vertices, [[10.0, 10.0, 0.0]]]
    lonely = icp(np.r_[source, [[10.0, 10.0, 0.1]]], (extra, faces), max_iterations=1,
                 max_distance=0.5, reject_boundary=True)
    assert lonely.history["pairs"][0] == 9


def test_point_to_plane_takes_a_range_image_targets_own_normals():
    # the grid's triangulation gives the normals: the same registration as
    # passing them, in the world frame, by hand; the cells in no triangle
    # (NaN there) fall back to PCA, so a plain point target, with PCA
    # normals everywhere, ends at a slightly different pose
    _, bun000, bun045 = _bunny_pair()
    truth = np.linalg.inv(bun000.pose) @ bun045.pose
    source = bun045.valid_points()
    target = RangeImage(bun000.points, pose=random_motion(np.random.default_rng(13), 0.5, 0.1),
                        name="bun000")
    init = target.pose @ truth
    options = dict(method="point_to_plane", max_distance=(0.01, 0.001), max_iterations=4)
    own = icp(source, target, init, **options)
    normals = pixel_normals(target)[target.valid] @ target.pose[:3, :3].T
    missing = np.isnan(normals[:, 0])
    assert 0 < missing.sum() < 0.02 * len(normals)
    normals[missing] = estimate_normals(target.world_points(), 12)[missing]
    given = icp(source, target, init, target_normals=normals, **options)
    np.testing.assert_allclose(own.transform, given.transform, atol=1e-12)
    plain = icp(source, target.world_points(), init, **options)
    assert not np.allclose(own.transform, plain.transform, atol=1e-12)


def test_point_to_plane_takes_a_mesh_targets_vertex_normals():
    # a coarse sphere mesh: its vertex normals are the radial directions, which
    # PCA of 12 neighbours on so few vertices gets only roughly
    vertices, faces = sphere_mesh(2)
    rng = np.random.default_rng(14)
    motion = random_motion(rng, np.radians(5), 0.05)
    source = transform_points(np.linalg.inv(motion), vertices)
    own = icp(source, (vertices, faces), method="point_to_plane", max_iterations=1)
    given = icp(source, vertices, method="point_to_plane", max_iterations=1,
                target_normals=vertex_normals(vertices, faces))
    np.testing.assert_allclose(own.transform, given.transform, atol=1e-12)


# ---------------------------------------------------------------------------
# The defaults on generated families: partial views of smooth surfaces


SURFACES = {
    "double torus": lambda: datasets.warped(datasets.double_torus(), amplitude=0.1, seed=1),
    "blob": lambda: datasets.blob(seed=2),
    "torus": lambda: datasets.warped(datasets.torus(), amplitude=0.1, seed=3),
}
_SAMPLES = {}


def sample_of(name, n=1500):
    """One even sample of a generated surface (cached: sampling is the slow part)."""
    if name not in _SAMPLES:
        _SAMPLES[name] = SURFACES[name]().sample(n, seed=0)[0]
    return _SAMPLES[name]


def partial_views(points, rng):
    """Two views cut by a random plane; each at least half inside their overlap.

    View A keeps the points below the (1/2 + f) quantile along a random
    direction, view B those above the (1/2 - f) quantile, f in [0.18, 0.3]:
    the overlap is 2f of the points, at least half of each view.
    """
    direction = rng.normal(size=3)
    x = points @ (direction / np.linalg.norm(direction))
    f = rng.uniform(0.18, 0.3)
    a, b = x < np.quantile(x, 0.5 + f), x > np.quantile(x, 0.5 - f)
    overlap = a & b
    assert overlap.sum() >= 0.5 * max(a.sum(), b.sum())
    return points[a], points[b], int(overlap.sum())


def family(seeds):
    """(surface, seed, target view, moved source view, truth, size, overlap) cases."""
    for name in SURFACES:
        points = sample_of(name)
        size = float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))
        for seed in seeds:
            rng = np.random.default_rng(seed)
            target, source, overlap = partial_views(points, rng)
            motion = datasets.random_rigid_motion(max_angle=20, max_translation=0.15,
                                                  scale=size, seed=rng)
            yield name, seed, target, transform_points(motion, source), \
                np.linalg.inv(motion), size, overlap


@pytest.mark.parametrize("method", ["point_to_point", "point_to_plane"])
def test_default_icp_registers_random_partial_views_exactly(method):
    for name, seed, target, source, truth, size, overlap in family(range(3)):
        result = icp(source, target, method=method)
        angle, shift = motion_error(result.transform, truth)
        where = f"{name}, seed {seed}: {angle:.1e} rad after {result.iterations} ({result.reason})"
        assert angle <= 1e-6 and shift <= 1e-6 * size, where
        assert result.converged and result.reason in ("converged", "cycle"), where
        assert result.iterations < 100, where
        # only the overlap's twins are left at the end, and all of them
        assert result.history["pairs"][-1] <= overlap and result.rmse < 1e-9 * size, where
        assert result.history["pairs"][-1] >= 0.9 * overlap, where


def test_besl_mckay_exact_on_full_views_and_off_on_partial_ones():
    worst_full, best_partial = 0.0, np.inf
    for name, seed, target, source, truth, size, _ in family([7]):
        # the same points moved: every pair has a twin, and plain ICP finds it
        moved = transform_points(np.linalg.inv(truth), target)
        full = besl_mckay(moved, target)
        assert full.converged and full.reason == "converged"
        assert np.all(np.diff(full.history["rmse"]) <= 1e-12)         # monotone
        worst_full = max(worst_full, motion_error(full.transform, truth)[0])
        # partial views: the pairs outside the overlap hold it off the answer
        partial = besl_mckay(source, target, max_iterations=200)
        assert np.all(np.diff(partial.history["rmse"]) <= 1e-12)
        best_partial = min(best_partial, motion_error(partial.transform, truth)[0])
        fixed = icp(source, target)
        assert motion_error(fixed.transform, truth)[0] <= 1e-6
    assert worst_full <= 1e-6 and best_partial > 1e-3


def test_default_schedule_comes_from_the_targets_extent_and_spacing():
    rng = np.random.default_rng(21)
    for name, seed, target, source, truth, size, _ in family([11]):
        scale = 10.0 ** rng.uniform(-3, 3)           # any unit: the same registration
        result = icp(source * scale, target * scale, method="point_to_plane")
        diagonal = np.linalg.norm(target.max(axis=0) - target.min(axis=0)) * scale
        spacing = np.median(cKDTree(target).query(target, k=2)[0][:, 1]) * scale
        assert result.schedule[0] == pytest.approx(0.25 * diagonal)
        assert result.schedule[1] == pytest.approx(2 * spacing, rel=0.05)
        assert result.history["max_distance"][0] == result.schedule[0]
        assert result.history["max_distance"][-1] == result.schedule[1]
        assert np.all(np.diff(result.history["max_distance"]) <= 0)
        assert motion_error(result.transform, truth)[0] <= 1e-6


def test_a_return_to_an_earlier_state_is_a_cycle():
    rng = np.random.default_rng(22)
    a, b, c = (random_motion(rng, 0.3, 1.0) for _ in range(3))
    centre = np.zeros(3)
    assert steps.returned([a, b, a], centre, 1e-9, 1.0)           # period 2
    assert steps.returned([a, b, c, a], centre, 1e-9, 1.0)        # period 3
    assert not steps.returned([a, b, c], centre, 1e-9, 1.0)
    nudge = random_motion(rng, 1e-7, 0.0)
    assert not steps.returned([a, b, nudge @ a], centre, 1e-9, 1.0)
    # the remaining way of geometrically shrinking steps
    assert steps.settled(1e-3, 2e-3, 2.1e-3) and not steps.settled(1e-3, 1.01e-3, 1e-2)


def test_icp_stops_as_soon_as_it_stops_moving():
    # a state cycle or a tiny step ends the loop; it never runs to the cap for nothing
    for name, seed, target, source, truth, size, _ in family([5]):
        for method in ("point_to_point", "point_to_plane"):
            result = icp(source, target, method=method, tolerance=1e-15)
            assert result.converged and result.iterations < 100
            h = result.history
            if result.reason == "cycle":
                T = h["transform"]
                assert any(rotation_angle(np.linalg.inv(T[-k]) @ T[-1]) < 1e-15
                           for k in range(3, min(6, len(T) + 1)))


def test_default_point_to_plane_registers_bun045_onto_bun000():
    _, bun000, bun045 = _bunny_pair()
    truth = np.linalg.inv(bun000.pose) @ bun045.pose
    source = bun045.valid_points()
    target = RangeImage(bun000.points, name="bun000")
    centre = transform_points(truth, source).mean(axis=0)
    rng = np.random.default_rng(23)
    perturb = random_motion(rng, np.radians(10), 0.0)
    direction = rng.normal(size=3)
    perturb[:3, 3] = centre - perturb[:3, :3] @ centre + 0.01 * direction / np.linalg.norm(direction)
    result = icp(source, target, perturb @ truth, method="point_to_plane")
    angle, shift = motion_error(result.transform, truth)
    assert result.converged and np.degrees(angle) <= 0.1 and shift < 0.5e-3
    assert result.iterations < 100
