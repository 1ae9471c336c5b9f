"""Properties of exact medial axes, the Voronoi approximation and the poles."""

import numpy as np
import pytest
from scipy.spatial import ConvexHull, cKDTree

from surfrec_edu import datasets
from surfrec_edu.foundations import voronoi
from surfrec_edu.curves import medial_axis as ma


def _same_segments(a, b, tol=1e-9):
    """Two segment sets equal up to order and orientation."""
    if a.shape != b.shape:
        return False
    canon = lambda s: np.array(sorted(tuple(np.sort(seg.round(9), axis=0).ravel()) for seg in s))
    return np.allclose(canon(a), canon(b), atol=tol)


def _edge_line_distances(polygon, points):
    """Distance from points to the line of each edge of a counter-clockwise convex polygon."""
    edge = np.roll(polygon, -1, axis=0) - polygon
    normal = np.stack([-edge[:, 1], edge[:, 0]], axis=1)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    return np.einsum("kd,nkd->nk", normal, points[:, None, :] - polygon[None])


def _random_convex_polygon(seed, n=40):
    points = np.random.default_rng(seed).normal(size=(n, 2))
    return points[ConvexHull(points).vertices]              # counter-clockwise


# ------------------------------------------------------------------ exact, 2D


@pytest.mark.parametrize("a,b", [(2.0, 1.0), (1.0, 3.0), (1.0, 1.0)])
def test_ellipse_medial_axis_ends_are_centres_of_curvature(a, b):
    e = datasets.ellipse(a, b, center=(0.5, -1.0))
    segment = ma.ellipse_medial_axis(a, b, center=(0.5, -1.0))[0]
    vertex_t = np.array([0.0, np.pi]) if a >= b else np.array([np.pi / 2, 3 * np.pi / 2])
    centres = e.point(vertex_t) - e.normal(vertex_t) / e.curvature(vertex_t)[:, None]
    assert np.allclose(np.sort(segment, axis=0), np.sort(centres, axis=0))
    assert np.allclose(np.sort(segment, axis=0), np.sort(e.medial_axis(), axis=0))


def test_rectangle_medial_axis_is_equidistant_from_two_sides():
    for width, height in [(4.0, 2.0), (1.0, 3.0), (2.0, 2.0)]:
        segments = ma.rectangle_medial_axis(width, height, center=(1.0, 2.0))
        assert len(segments) == (4 if width == height else 5)
        x = ma.sample_segments(segments, 0.01) - [1.0, 2.0]
        sides = np.stack([x[:, 0] + width / 2, width / 2 - x[:, 0],
                          x[:, 1] + height / 2, height / 2 - x[:, 1]], axis=1)
        assert np.all(sides >= -1e-12)                        # inside
        two = np.sort(sides, axis=1)[:, :2]
        assert np.allclose(two[:, 0], two[:, 1])              # two closest sides tie


def test_convex_polygon_medial_axis_of_a_rectangle_is_the_rectangle_formula():
    rectangle = np.array([[-2, -1], [2, -1], [2, 1], [-2, 1.0]])
    assert _same_segments(ma.convex_polygon_medial_axis(rectangle), ma.rectangle_medial_axis(4, 2))
    assert _same_segments(ma.convex_polygon_medial_axis(rectangle[::-1]), ma.rectangle_medial_axis(4, 2))


@pytest.mark.parametrize("seed", range(5))
def test_convex_polygon_medial_axis_properties(seed):
    polygon = _random_convex_polygon(seed)
    segments = ma.convex_polygon_medial_axis(polygon)
    assert len(segments) == 2 * len(polygon) - 3              # general position
    x = ma.sample_segments(segments, 0.002)
    lines = _edge_line_distances(polygon, x)
    assert np.all(lines >= -1e-9)                             # inside the polygon
    two = np.sort(lines, axis=1)[:, :2]
    assert np.allclose(two[:, 0], two[:, 1], atol=1e-9)       # two nearest edges tie
    # The Voronoi vertices of a dense boundary sample approach it.
    edge = np.roll(polygon, -1, axis=0) - polygon
    u = np.linspace(0, 1, 200, endpoint=False)[1:]
    boundary = (polygon[:, None] + u[None, :, None] * edge[:, None]).reshape(-1, 2)
    inner = ma.voronoi_medial_axis(boundary).inner
    perimeter = np.linalg.norm(edge, axis=1).sum()
    assert ma.distance_to_segments(inner, segments).max() < 1e-2 * perimeter


def test_convex_polygon_medial_axis_bad_input():
    with pytest.raises(ValueError, match="at least 3"):
        ma.convex_polygon_medial_axis([[0, 0], [1, 0]])
    with pytest.raises(ValueError, match="convex"):
        ma.convex_polygon_medial_axis([[0, 0], [2, 0], [1, 0.5], [2, 2], [0, 2]])
    with pytest.raises(ValueError, match="convex"):
        ma.convex_polygon_medial_axis([[0, 0], [1, 0], [2, 0], [1, 1]])
    with pytest.raises(ValueError, match="repeats"):
        ma.convex_polygon_medial_axis([[0, 0], [1, 0], [1, 0], [0, 1]])
    with pytest.raises(ValueError, match="NaN"):
        ma.convex_polygon_medial_axis([[0, 0], [1, np.nan], [0, 1]])


def test_distance_to_segments_matches_brute_force():
    rng = np.random.default_rng(0)
    segments = rng.normal(size=(6, 2, 3))
    points = rng.normal(size=(300, 3)) * 2
    dense = ma.sample_segments(segments, 1e-4)
    brute, _ = cKDTree(dense).query(points)
    assert np.allclose(ma.distance_to_segments(points, segments), brute, atol=1e-4)
    with pytest.raises(ValueError, match="shape"):
        ma.distance_to_segments(points, segments[..., :2])
    with pytest.raises(ValueError, match="empty"):
        ma.distance_to_segments(points, np.zeros((0, 2, 3)))


@pytest.mark.parametrize("a,b", [(2.0, 1.0), (1.0, 0.2), (1.0, 1.0), (1.0, 0.0)])
def test_distance_to_ellipse_matches_brute_force(a, b):
    rng = np.random.default_rng(1)
    points = np.concatenate([rng.uniform(-2.5, 2.5, size=(500, 2)),
                             np.c_[rng.uniform(-2, 2, 50), np.zeros(50)],    # on the axes
                             np.c_[np.zeros(50), rng.uniform(-2, 2, 50)]])
    t = np.linspace(0, 2 * np.pi, 400_000, endpoint=False)
    curve = np.c_[a * np.cos(t), b * np.sin(t)]
    brute, _ = cKDTree(curve).query(points)
    assert np.allclose(ma.distance_to_ellipse(points, a, b), brute, atol=1e-4)


# ---------------------------------------------------- exact, analytic surfaces


def test_distance_to_medial_axis_of_simple_shapes():
    assert np.allclose(ma.distance_to_medial_axis(datasets.sphere(2.0, center=(1, 0, 0)),
                                                  [[1, 0, 0], [1, 0, 3]]), [0, 3])
    torus = datasets.torus(1.0, 0.3)
    # Core circle inside, axis of revolution outside.
    assert np.allclose(ma.distance_to_medial_axis(torus, [[1.0, 0, 0.2], [0, 0.1, 5], [0.5, 0, 0]]),
                       [0.2, 0.1, 0.5])
    e = datasets.ellipse(2.0, 1.0)
    assert np.allclose(ma.distance_to_medial_axis(e, [[0, 1], [2, 0]]), [1, 0.5])
    with pytest.raises(TypeError, match="not known"):
        ma.distance_to_medial_axis(datasets.fourier_curve(0), [[0, 0]])


def test_ellipsoid_medial_axis_is_where_the_inner_poles_go():
    # The claimed medial axis (an elliptic disk) against the data: the inner poles of a
    # dense sample lie on it, and they cover it up to its boundary ellipse.
    shape = datasets.ellipsoid(1.5, 1.0, 0.6)
    points, _ = shape.sample(6000, seed=0)
    inner = ma.poles(points).minus
    assert ma.distance_to_medial_axis(shape, inner).max() < 5e-3
    a, b, c = shape.axes
    rim_t = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    rim = np.c_[(a * a - c * c) / a * np.cos(rim_t), (b * b - c * c) / b * np.sin(rim_t), 0 * rim_t]
    assert cKDTree(inner).query(rim)[0].max() < 0.1


# ------------------------------------------------------- 2D Voronoi approximation


def test_voronoi_medial_axis_of_an_ellipse():
    e = datasets.ellipse(2.0, 1.0)
    points, _, _ = e.sample(800, random=True, seed=2)
    result = ma.voronoi_medial_axis(points)
    assert len(result.outer) == 0                                # convex: no outer part
    assert np.array_equal(result.inside, e.inside(result.vertices))
    assert ma.distance_to_segments(result.inner, e.medial_axis()[None]).max() < 1e-3
    # Empty circles: no sample strictly inside a Voronoi vertex's circle.
    inside = cKDTree(points).query_ball_point(result.vertices, result.radii * (1 - 1e-9),
                                              return_length=True)
    assert np.all(inside == 0)


def test_voronoi_medial_axis_inner_and_outer_of_a_nonconvex_curve():
    curve = datasets.fourier_curve(2, amplitude=0.6, n_terms=5)
    points, _, _ = curve.sample(600)
    default = ma.voronoi_medial_axis(points)
    analytic = ma.voronoi_medial_axis(points, inside=curve.inside)
    assert len(default.outer) > 0 and len(default.inner) > 0
    assert np.mean(default.inside == analytic.inside) > 0.99


def test_voronoi_medial_axis_of_an_annulus():
    # Two components: the solid between two circles; its medial axis is the middle circle.
    t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    outer = 2.0 * np.c_[np.cos(t), np.sin(t)]
    inner = 1.0 * np.c_[np.cos(t + 0.003), np.sin(t + 0.003)]
    result = ma.voronoi_medial_axis([outer, inner])
    radius = np.linalg.norm(result.inner, axis=1)
    assert len(result.inner) > 0 and np.allclose(radius, 1.5, atol=1e-3)
    assert np.all(np.linalg.norm(result.outer, axis=1) < 1.0 + 1e-9)   # the hole's centre


def test_voronoi_convergence_is_quadratic():
    study = ma.voronoi_convergence(datasets.ellipse(2.0, 1.0), [100, 200, 400, 800, 1600], seed=0)
    assert np.all(np.diff(study.max_distance) < 0)
    slope, _ = ma.fit_rate(study.sizes, study.max_distance)
    assert slope < -1.5
    slope, _ = ma.fit_rate(study.sizes, study.coverage)
    assert slope < -0.8                                        # the vertices fill the axis too


def test_fit_rate_and_points_inside():
    slope, intercept = ma.fit_rate([1, 10, 100], [3.0, 0.3, 0.03])
    assert np.isclose(slope, -1) and np.isclose(intercept, np.log(3))
    with pytest.raises(ValueError, match="positive"):
        ma.fit_rate([1, 2], [0, 1])
    square = np.array([[0, 0], [4, 0], [4, 4], [0, 4.0]])
    hole = square / 2 + 1
    inside = ma.points_inside([[0.5, 0.5], [2, 2], [5, 5]], [square, hole])
    assert inside.tolist() == [True, False, False]


# ------------------------------------------------------------------------ poles


def _brute_poles(points, tri):
    """For each site, the farthest Voronoi vertex of its cell, by a plain loop."""
    centers = voronoi.circumcenters(points, tri.simplices)
    farthest = np.zeros(len(points))
    for i in range(len(points)):
        mine = np.flatnonzero(np.any(tri.simplices == i, axis=1))
        farthest[i] = np.linalg.norm(centers[mine] - points[i], axis=1).max()
    return farthest


def test_poles_are_the_farthest_voronoi_vertices():
    points, _ = datasets.torus(1.0, 0.4).sample(600, seed=3)
    result = ma.poles(points, far=1e6)
    inner = ~result.unbounded
    assert inner.sum() > 50
    brute = _brute_poles(points, result.tri)
    assert np.allclose(result.radius_plus[inner], brute[inner])
    assert np.allclose(np.linalg.norm(result.plus - points, axis=1), result.radius_plus)
    assert np.allclose(np.linalg.norm(result.minus - points, axis=1), result.radius_minus)


@pytest.mark.parametrize("shape", [datasets.ellipsoid(), datasets.torus()], ids=["ellipsoid", "torus"])
def test_poles_on_opposite_sides_and_empty_polar_balls(shape):
    points, _ = shape.sample(1500, seed=1)
    result = ma.poles(points)
    ok = result.index_minus >= 0
    assert ok.mean() > 0.99
    side = np.einsum("ij,ij->i", result.minus[ok] - points[ok], result.plus[ok] - points[ok])
    assert np.all(side < 0)
    tree = cKDTree(points)
    for centre, radius, valid in [(result.plus, result.radius_plus, ~result.clipped_plus),
                                  (result.minus, result.radius_minus, ok & ~result.clipped_minus)]:
        count = tree.query_ball_point(centre[valid], radius[valid] * (1 - 1e-9), return_length=True)
        assert np.all(count == 0)                             # polar balls are empty


def test_pole_vectors_approximate_normals_better_with_density():
    shape = datasets.ellipsoid()
    medians, worst = [], []
    for n in (500, 2000, 8000):
        points, normals = shape.sample(n, seed=0)
        angle = np.degrees(ma.angle_to_normals(ma.poles(points).normal_plus, normals))
        medians.append(np.median(angle))
        worst.append(angle.max())
    assert medians[0] > medians[1] > medians[2]
    assert worst[0] > worst[2]
    assert worst[-1] < 3.0


def test_hull_samples_point_outward_along_the_averaged_facet_normal():
    points, normals = datasets.ellipsoid().sample(800, seed=5)
    result = ma.poles(points)
    assert np.array_equal(result.unbounded, voronoi.hull_sites(result.tri))
    assert result.unbounded.all()                              # convex surface
    assert np.all(result.clipped_plus) and np.all(result.index_plus == -1)
    assert np.all(np.einsum("ij,ij->i", result.normal_plus, normals) > 0.9)   # outward
    diagonal = np.linalg.norm(points.max(axis=0) - points.min(axis=0))
    assert np.allclose(result.radius_plus, 2 * diagonal)
    assert np.allclose(np.linalg.norm(result.normal_plus, axis=1), 1)


def test_poles_permute_with_the_input():
    points, _ = datasets.torus().sample(500, seed=2)
    order = np.random.default_rng(0).permutation(len(points))
    a, b = ma.poles(points), ma.poles(points[order])
    assert np.allclose(a.radius_plus[order], b.radius_plus)
    assert np.allclose(a.minus[order], b.minus, equal_nan=True)


def test_poles_in_2d_follow_the_medial_axis():
    e = datasets.ellipse(2.0, 1.0)
    points, normals, _ = e.sample(400, random=True, seed=0)
    result = ma.poles(points)
    assert result.unbounded.all()
    assert ma.distance_to_segments(result.minus, e.medial_axis()[None]).max() < 5e-3
    assert np.degrees(ma.angle_to_normals(result.normal_plus, normals)).max() < 5


def test_poles_reuse_a_triangulation():
    points, _ = datasets.torus().sample(300, seed=0)
    tri = voronoi.delaunay(points)
    assert np.allclose(ma.poles(points, tri=tri).radius_plus, ma.poles(points).radius_plus)
    with pytest.raises(ValueError, match="tri must be"):
        ma.poles(points[:-1], tri=tri)


def test_poles_bad_input():
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="at least 5"):
        ma.poles(rng.normal(size=(4, 3)))
    with pytest.raises(ValueError, match="coplanar"):
        ma.poles(np.c_[rng.normal(size=(20, 2)), np.zeros(20)])
    points = rng.normal(size=(20, 3))
    with pytest.raises(ValueError, match="duplicate"):
        ma.poles(np.concatenate([points, points[:2]]))
    with pytest.raises(ValueError, match="NaN"):
        ma.poles(np.where(np.arange(20)[:, None] == 3, np.nan, points))
    with pytest.raises(ValueError, match="far"):
        ma.poles(points, far=0)
    with pytest.raises(ValueError, match="columns"):
        ma.poles(rng.normal(size=(10, 4)))
    with pytest.raises(TypeError):
        ma.poles([["a", "b", "c"]] * 6)


def test_angle_to_normals():
    angle = ma.angle_to_normals([[1, 0, 0], [0, 0, -2]], [[0, 1, 0], [0, 0, 1]])
    assert np.allclose(angle, [np.pi / 2, 0])
    assert np.allclose(ma.angle_to_normals([[0, 0, -2]], [[0, 0, 1]], oriented=True), np.pi)
    with pytest.raises(ValueError, match="same shape"):
        ma.angle_to_normals([[1, 0]], [[1, 0, 0]])


def test_poles_of_coplanar_hull_points_are_finite():
    """Flat hull facets (Qhull's 'Qt' on coplanar hull points) give no NaN directions."""
    import warnings

    axis = np.linspace(-1, 1, 7)
    grid = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), -1).reshape(-1, 3)
    surface = grid[(np.abs(grid) == 1).any(axis=1)]            # the faces of a cube
    rng = np.random.default_rng(2)
    inner = rng.normal(size=(40, 3)) * 0.2
    points = np.vstack([surface, inner])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result = ma.poles(points)
    assert np.isfinite(result.normal_plus).all() and np.isfinite(result.plus).all()
    assert np.allclose(np.linalg.norm(result.normal_plus, axis=1), 1.0)
    # On a cube face (not an edge), the direction is that face's outward normal.
    face = (np.abs(surface) == 1).sum(axis=1) == 1
    outward = np.where(np.abs(surface[face]) == 1, np.sign(surface[face]), 0.0)
    assert (np.einsum("ij,ij->i", result.normal_plus[:len(surface)][face], outward) > 0.99).all()
