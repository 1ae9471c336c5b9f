"""Tests of surfrec_edu.crust2d: the crust and the NN-crust of plane curve samples.

The main property: for an r-sample of smooth closed curves (r <= 0.25 for the
crust, r < 1/3 for the NN-crust) the reconstruction joins exactly the samples
adjacent along each curve. The curves are random (datasets.fourier_curve),
sampled with sampling.r_sample, one or several components at once; the
sampling ratio of every sample is checked before it is used.
"""

import numpy as np
import pytest
from scipy.spatial import Delaunay, cKDTree

from surfrec_edu import datasets
from surfrec_edu.foundations import voronoi
from surfrec_edu.curves import crust2d, sampling
from surfrec_edu.curves.crust2d import (crust, edge_difference, nn_crust, polygon_edges,
                                 union_sampling_ratio, voronoi_filtering)


# --------------------------------------------------------------------------- helpers


def _same_edges(got, expected):
    missing, extra = edge_difference(got, expected)
    return len(missing) == 0 and len(extra) == 0


def _r_sample(curve, r, seed):
    points, t = sampling.r_sample(curve, r, seed=seed)
    assert sampling.sampling_ratio(curve, t) <= r
    return points, t


def _two_components(kind, r, seed):
    """Samples of two disjoint or nested random curves, curve by curve in order."""
    rng = np.random.default_rng(seed)
    if kind == "nested":
        curves = [datasets.fourier_curve(rng, amplitude=0.25),
                  datasets.fourier_curve(rng, amplitude=0.25, scale=0.4)]
    else:
        curves = [datasets.fourier_curve(rng, amplitude=0.25, center=(-1.5, 0.0)),
                  datasets.fourier_curve(rng, amplitude=0.25, scale=0.7, center=(1.2, 0.3))]
    # Sampled one by one, the curves ignore each other; sample them more
    # densely until the union is an r-sample (by the bound above).
    wanted = r
    for _ in range(6):
        parts = [sampling.r_sample(c, wanted, seed=rng) for c in curves]
        points = np.vstack([p for p, _ in parts])
        ratio = union_sampling_ratio(curves, [t for _, t in parts])
        if ratio <= r:
            break
        wanted *= 0.95 * r / ratio
    return points, [len(p) for p, _ in parts], ratio


def _brute_force_crust(points):
    """The crust straight from its definition, by exhaustive search.

    A pair p, q of samples is a crust edge when some circle through p and q
    has no sample and no Voronoi vertex strictly inside. Circles through p
    and q have centres m + s u on the bisector (m the midpoint, u the unit
    normal of pq); a point w = m + a u + b e lies strictly inside the circle
    of parameter s iff a^2 + b^2 - 2 a s < h^2 (h = |pq| / 2). So each point
    on the + side (a > 0) excludes s > (a^2 + b^2 - h^2) / (2a), each on the
    - side excludes s < (same), and a point strictly between p and q on the
    segment excludes everything; the pair is an edge iff what is left is
    not empty.
    """
    tri = Delaunay(points)
    a_, b_, c_ = (points[tri.simplices[:, k]] for k in range(3))
    d = 2 * ((b_ - a_)[:, 0] * (c_ - a_)[:, 1] - (b_ - a_)[:, 1] * (c_ - a_)[:, 0])
    b2 = ((b_ - a_) ** 2).sum(1)
    c2 = ((c_ - a_) ** 2).sum(1)
    ux = ((c_ - a_)[:, 1] * b2 - (b_ - a_)[:, 1] * c2) / d
    uy = ((b_ - a_)[:, 0] * c2 - (c_ - a_)[:, 0] * b2) / d
    voronoi_vertices = a_ + np.column_stack([ux, uy])
    everything = np.vstack([points, voronoi_vertices])
    edges = []
    n = len(points)
    for i in range(n):
        for j in range(i + 1, n):
            p, q = points[i], points[j]
            m = (p + q) / 2
            e = (q - p) / np.linalg.norm(q - p)
            u = np.array([-e[1], e[0]])
            h = np.linalg.norm(q - p) / 2
            others = np.delete(everything, [i, j], axis=0) - m
            a, b = others @ u, others @ e
            level = a * a + b * b - h * h
            scale = np.abs(level) + h * h
            on_line = np.abs(a) <= 1e-12 * np.sqrt(scale)
            if np.any(on_line & (np.abs(b) < h)):
                continue
            plus, minus = (a > 0) & ~on_line, (a < 0) & ~on_line
            high = np.min(level[plus] / (2 * a[plus])) if plus.any() else np.inf
            low = np.max(level[minus] / (2 * a[minus])) if minus.any() else -np.inf
            if low <= high:
                edges.append((i, j))
    return np.array(edges, dtype=np.int64).reshape(-1, 2)


# --------------------------------------------------------------------------- the theorems


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("r", [0.25, 0.15])
def test_crust_of_an_r_sample_joins_exactly_adjacent_samples(seed, r):
    curve = datasets.fourier_curve(seed)
    points, _ = _r_sample(curve, r, seed)
    assert _same_edges(crust(points), polygon_edges(len(points)))


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("r", [0.33, 0.25])
def test_nn_crust_of_an_r_sample_joins_exactly_adjacent_samples(seed, r):
    curve = datasets.fourier_curve(seed + 100)
    points, _ = _r_sample(curve, r, seed)
    assert _same_edges(nn_crust(points), polygon_edges(len(points)))


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("kind", ["nested", "disjoint"])
def test_several_components(kind, seed):
    points, sizes, ratio = _two_components(kind, 0.25, seed)
    assert ratio <= 0.25, f"the test's own sample is only a {ratio:.3f}-sample"
    expected = polygon_edges(sizes)
    assert _same_edges(crust(points), expected)
    assert _same_edges(nn_crust(points), expected)


def test_ellipse_with_high_curvature_ends():
    curve = datasets.ellipse(3.0, 0.5)
    points, _ = _r_sample(curve, 0.25, 0)
    assert _same_edges(crust(points), polygon_edges(len(points)))
    assert _same_edges(nn_crust(points), polygon_edges(len(points)))


@pytest.mark.parametrize("n", [10, 20])
def test_coarse_samples_do_go_wrong(n):
    """The theorems are not vacuous: a thin ellipse sampled far too sparsely fails."""
    curve = datasets.ellipse(3.0, 0.3)
    sample = curve.sample(n)
    assert sampling.sampling_ratio(curve, sample.t) > 1
    expected = polygon_edges(n)
    for func in (crust, nn_crust):
        _, extra = edge_difference(func(sample.points), expected)
        assert len(extra) > 0  # edges across the thin ellipse


# --------------------------------------------------------------------------- the definition


@pytest.mark.parametrize("seed", range(4))
def test_crust_matches_its_definition_on_random_points(seed):
    points = np.random.default_rng(seed).random((25 + 5 * seed, 2))
    assert _same_edges(crust(points), _brute_force_crust(points))


@pytest.mark.parametrize("seed", range(2))
def test_crust_matches_its_definition_on_a_coarse_curve_sample(seed):
    curve = datasets.fourier_curve(seed, amplitude=0.5)
    points = curve.sample(20, random=True, seed=seed).points
    assert _same_edges(crust(points), _brute_force_crust(points))


def test_certificate_circles_are_empty():
    curve = datasets.fourier_curve(7)
    points, _ = _r_sample(curve, 0.3, 7)
    result = voronoi_filtering(points)
    assert _same_edges(result.edges, crust(points))
    p, q = points[result.edges[:, 0]], points[result.edges[:, 1]]
    c, radius = result.circle_centers, result.circle_radii
    scale = np.linalg.norm(np.ptp(points, axis=0))
    assert np.allclose(np.linalg.norm(p - c, axis=1), radius, atol=1e-9 * scale)
    assert np.allclose(np.linalg.norm(q - c, axis=1), radius, atol=1e-9 * scale)
    everything = np.vstack([points, result.voronoi_vertices])
    nearest, _ = cKDTree(everything).query(c)
    assert np.all(nearest >= radius * (1 - 1e-9) - 1e-12 * scale)
    # The smallest such circle: no larger than the circumcircles of the edge's
    # triangles in Del(S u V), and no smaller than the circle with the edge as diameter.
    half = 0.5 * np.linalg.norm(p - q, axis=1)
    assert np.all(radius >= half * (1 - 1e-12))
    tri_centers, tri_radii = voronoi.circumspheres(everything, result.simplices)
    for k, (i, j) in enumerate(result.edges):
        has = np.flatnonzero((result.simplices == i).any(1) & (result.simplices == j).any(1))
        assert radius[k] <= tri_radii[has].min() * (1 + 1e-12)
    # On a dense sample most crust edges are certified by their diametral circle.
    assert np.sum(np.isclose(radius, half)) > len(radius) // 2


def test_crust_edges_are_delaunay_edges():
    points = np.random.default_rng(3).random((200, 2))
    tri = Delaunay(points)
    delaunay = crust2d._unique_edges(tri.simplices)
    missing, _ = edge_difference(delaunay, crust(points))
    assert len(missing) == 0  # every crust edge is a Delaunay edge


def test_nn_crust_contains_every_nearest_neighbour_edge_and_the_half_neighbours():
    points = np.random.default_rng(4).random((300, 2))
    edges, nearest, half = nn_crust(points, return_neighbours=True)
    _, index = cKDTree(points).query(points, k=2)
    assert np.array_equal(nearest, index[:, 1])
    n = len(points)
    keys = set(map(tuple, edges.tolist()))
    assert all(tuple(sorted((i, int(nearest[i])))) in keys for i in range(n))
    has = half >= 0
    dots = ((points[half[has]] - points[has]) * (points[nearest[has]] - points[has])).sum(1)
    assert np.all(dots < 0)
    # No Delaunay neighbour in the opposite half-plane is closer than the half-neighbour.
    delaunay = crust2d._unique_edges(Delaunay(points).simplices)
    for a, b in ((0, 1), (1, 0)):
        p, q = delaunay[:, a], delaunay[:, b]
        opposite = ((points[q] - points[p]) * (points[nearest[p]] - points[p])).sum(1) < 0
        assert np.all(half[p[opposite]] >= 0)
        length = np.linalg.norm(points[q] - points[p], axis=1)
        best = np.linalg.norm(points[half[p]] - points[p], axis=1)
        assert np.all(best[opposite] <= length[opposite] + 1e-15)


# --------------------------------------------------------------------------- order and degeneracy


def _permuted_result(func, points, seed):
    order = np.random.default_rng(seed).permutation(len(points))
    edges = func(points[order])
    return np.sort(order[edges], axis=1)


@pytest.mark.parametrize("func", [crust, nn_crust])
def test_result_does_not_depend_on_the_input_order(func):
    points, _, _ = _two_components("nested", 0.3, 5)
    reference = func(points)
    for seed in range(3):
        assert _same_edges(_permuted_result(func, points, seed), reference)
    circle = datasets.circle().sample(60).points  # cocircular: a degenerate Delaunay
    reference = func(circle)
    for seed in range(3):
        assert _same_edges(_permuted_result(func, circle, seed), reference)


@pytest.mark.parametrize("func", [crust, nn_crust])
def test_output_format(func):
    points = datasets.ellipse().sample(50, random=True, seed=1).points
    edges = func(points)
    assert edges.dtype == np.int64 and edges.shape[1] == 2
    assert np.all(edges[:, 0] < edges[:, 1])
    assert np.array_equal(edges, np.unique(edges, axis=0))  # sorted, no repeats


@pytest.mark.parametrize("n", [5, 16, 200, 1000])
def test_cocircular_samples(n):
    """All Voronoi vertices of a regular polygon coincide: they must be merged, not fail."""
    t = 2 * np.pi * np.arange(n) / n
    points = 3.0 * np.column_stack([np.cos(t), np.sin(t)]) + [100.0, -50.0]
    result = voronoi_filtering(points)
    assert _same_edges(result.edges, polygon_edges(n))
    assert len(result.voronoi_vertices) == 1
    assert np.allclose(result.voronoi_vertices[0], [100.0, -50.0])
    assert _same_edges(nn_crust(points), polygon_edges(n))


def test_grid_with_many_coincident_voronoi_vertices():
    x, y = np.meshgrid(np.arange(12.0), np.arange(9.0))
    points = np.column_stack([x.ravel(), y.ravel()])
    result = voronoi_filtering(points)
    # Every grid square's four corners share a Voronoi vertex: one per square.
    assert len(result.voronoi_vertices) == 11 * 8
    used = np.zeros(len(points) + len(result.voronoi_vertices), bool)
    used[result.simplices.ravel()] = True
    assert used[: len(points)].all()


def test_far_voronoi_vertices_of_a_nearly_flat_hull():
    """Nearly collinear hull samples have circumcentres far away; they are pulled in."""
    t = np.linspace(-1, 1, 41)
    top = np.column_stack([t, 1e-4 * np.cos(t)])       # very slightly convex
    bottom = np.column_stack([t[::-1][1:-1], -0.5 - 0.5 * np.cos(np.pi * t[::-1][1:-1] / 2)])
    points = np.vstack([top, bottom])
    result = voronoi_filtering(points)
    extent = np.linalg.norm(np.ptp(points, axis=0))
    middle = 0.5 * (points.min(0) + points.max(0))
    assert np.all(np.linalg.norm(result.voronoi_vertices - middle, axis=1)
                  <= crust2d.CLIP_DISTANCE * extent * (1 + 1e-12))
    assert _same_edges(result.edges, _brute_force_crust(points))


# --------------------------------------------------------------------------- bad input


@pytest.mark.parametrize("func", [crust, nn_crust, voronoi_filtering])
@pytest.mark.parametrize("points, message", [
    ([[0.0, 0.0], [1.0, 0.0]], "at least 3"),
    ([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 0.0]], "duplicate"),
    ([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]], "collinear"),
    ([[0.0, 0.0], [1.0, np.nan], [0.0, 1.0]], "NaN"),
    ([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], "2 columns"),
    ([0.0, 1.0, 2.0], "shape"),
])
def test_bad_input(func, points, message):
    with pytest.raises(ValueError, match=message):
        func(points)


def test_bad_input_type():
    with pytest.raises(TypeError):
        crust([["a", "b"], ["c", "d"], ["e", "f"]])


def test_nearly_coincident_samples_get_a_clear_error():
    rng = np.random.default_rng(0)
    t = np.sort(rng.uniform(0, 2 * np.pi, 2000))
    points = np.column_stack([np.cos(t), np.sin(t)])
    points = np.vstack([points, points[:50] + 1e-14 * rng.normal(size=(50, 2))])
    with pytest.raises(ValueError, match="Qhull left"):
        crust(points)


# --------------------------------------------------------------------------- helpers


def test_polygon_edges():
    assert polygon_edges(3).tolist() == [[0, 1], [0, 2], [1, 2]]
    edges = polygon_edges([5, 4])
    assert len(edges) == 9
    degree = np.bincount(edges.ravel())
    assert np.all(degree == 2)
    with pytest.raises(ValueError, match="at least 3"):
        polygon_edges([5, 2])


def test_edge_difference():
    missing, extra = edge_difference([[2, 1], [0, 1]], [[1, 0], [2, 0]])
    assert missing.tolist() == [[0, 2]]
    assert extra.tolist() == [[1, 2]]
    missing, extra = edge_difference(np.zeros((0, 2), int), [[0, 1]])
    assert missing.tolist() == [[0, 1]] and len(extra) == 0


def test_union_sampling_ratio_of_concentric_circles():
    """Between circles of radii 2 and 1 the medial axis is the circle of radius 1.5."""
    outer, inner = datasets.circle(2.0), datasets.circle(1.0)
    t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    expected = 4.0 * np.sin(np.pi / 400) / 0.5    # arc midpoint to its samples, over lfs = 0.5
    assert np.isclose(union_sampling_ratio([outer, inner], [t, t]), expected, rtol=1e-3)
    # Alone each circle is a much better sample.
    alone = sampling.sampling_ratio(outer, t)
    assert alone < 0.3 * expected
    assert np.isclose(union_sampling_ratio([outer], [t]), alone, rtol=1e-6)
    with pytest.raises(ValueError, match="one array"):
        union_sampling_ratio([outer, inner], [t])


# --------------------------------------------------------------------------- drawing


def test_plot_reconstruction_marks_wrong_and_missing_edges():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from surfrec_edu.course import plotting

    points = datasets.circle().sample(12).points
    expected = polygon_edges(12)
    edges = np.vstack([expected[1:], [[0, 6]]])             # one missing, one wrong
    fig, ax = plt.subplots()
    plotting.plot_reconstruction(points, edges, ax=ax, expected=expected)
    lines = [c for c in ax.collections if type(c).__name__ == "LineCollection"]
    counts = sorted(len(c.get_segments()) for c in lines)
    assert counts == [1, 1, 11]                             # wrong, missing, right
    labels = [c.get_label() for c in lines]
    assert "wrong edges (1)" in labels and "missing edges (1)" in labels
    plt.close(fig)
