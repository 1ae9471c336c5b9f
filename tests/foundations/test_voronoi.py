"""Tests of surfrec_edu.voronoi: properties of Voronoi diagrams and Delaunay triangulations.

Every test asserts a geometric property (equidistance, empty circumspheres,
duality, tiling, agreement with an independent construction), never a
hard-coded output of the module.
"""

from fractions import Fraction

import numpy as np
import pytest
from scipy.spatial import ConvexHull, Delaunay, Voronoi, cKDTree

from surfrec_edu.foundations import voronoi

SEEDS = [0, 1, 2]


def random_points(n, d, seed):
    return np.random.default_rng(seed).random((n, d))


def simplex_set(simplices):
    return set(map(tuple, np.sort(np.asarray(simplices), axis=1)))


def simplex_measure(points, simplices):
    """Unsigned area (2D) or volume (3D) of each simplex."""
    corners = points[simplices]
    d = points.shape[1]
    return np.abs(np.linalg.det(corners[:, 1:] - corners[:, :1])) / (2 if d == 2 else 6)


def exact_circumcenter(vertices):
    """Circumcentre in exact rational arithmetic (Cramer's rule on Fractions)."""
    p = [[Fraction(float(x)) for x in row] for row in vertices]
    d = len(p[0])
    rows = [[p[i][k] - p[0][k] for k in range(d)] for i in range(1, d + 1)]
    rhs = [sum(x * x for x in row) / 2 for row in rows]

    def det(m):
        if len(m) == 2:
            return m[0][0] * m[1][1] - m[0][1] * m[1][0]
        return sum((-1) ** j * m[0][j] * det([r[:j] + r[j + 1:] for r in m[1:]]) for j in range(3))

    full = det(rows)
    center = []
    for k in range(d):
        replaced = [row[:k] + [rhs[i]] + row[k + 1:] for i, row in enumerate(rows)]
        center.append(p[0][k] + det(replaced) / full)
    return np.array([float(c) for c in center])


# ------------------------------------------------------------------ delaunay


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("seed", SEEDS)
def test_delaunay_uses_every_point_and_is_delaunay(d, seed):
    points = random_points(300, d, seed)
    tri = voronoi.delaunay(points)
    assert isinstance(tri, Delaunay)
    assert np.array_equal(np.unique(tri.simplices), np.arange(len(points)))
    assert not voronoi.empty_circumsphere_violations(points, tri.simplices).any()
    # The simplices tile the convex hull.
    assert np.isclose(simplex_measure(points, tri.simplices).sum(), ConvexHull(points).volume)


@pytest.mark.parametrize(
    "bad, match",
    [
        (np.zeros(5), "shape"),
        (np.zeros((5, 4)), "columns"),
        (np.zeros((5, 1)), "columns"),
        (np.zeros((2, 5, 2)), "shape"),
        ([[0, 0], [1, 0], [0, np.nan], [1, 1]], "NaN"),
        ([[0, 0], [1, 0], [0, np.inf], [1, 1]], "NaN or infinite"),
        ([[0, 0], [1, 0]], "at least 3"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], "at least 4"),
        ([[0, 0], [1, 0], [0, 1], [1, 0]], "duplicate"),
        ([[0, 0], [1, 1], [2, 2], [3, 3.0]], "collinear"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [2, 3, 0]], "coplanar"),
        ([[0, 0.1], [1, 0.4], [2, 0.7], [5, 1.6]], "collinear"),  # up to rounding
    ],
)
def test_delaunay_rejects_bad_input(bad, match):
    with pytest.raises(ValueError, match=match):
        voronoi.delaunay(bad)


@pytest.mark.parametrize("bad", [[["a", "b"], ["c", "d"], ["e", "f"]],
                                 np.ones((4, 2), dtype=complex),
                                 np.array([[0, 0], [1, 0], [0, 1]], dtype=object),
                                 "points"])
def test_delaunay_rejects_non_numbers(bad):
    with pytest.raises(TypeError):
        voronoi.delaunay(bad)


@pytest.mark.parametrize("n", [0, 1, 2, 3])
def test_delaunay_too_few_points_3d(n):
    with pytest.raises(ValueError, match="at least"):
        voronoi.delaunay(np.eye(3)[:n] if n else np.zeros((0, 3)))


def test_delaunay_smallest_inputs():
    triangle = voronoi.delaunay([[0, 0], [1, 0], [0, 1]])
    assert simplex_set(triangle.simplices) == {(0, 1, 2)}
    tetrahedron = voronoi.delaunay([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    assert simplex_set(tetrahedron.simplices) == {(0, 1, 2, 3)}


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("offset", [1e4, 1e8])
def test_delaunay_translates_points_far_from_the_origin(d, offset):
    """Far from the origin Qhull alone is wrong; the unit box makes it right."""
    base = random_points(200, d, 0)
    far = base + offset
    tri = voronoi.delaunay(far)
    assert np.array_equal(tri.points, far)
    assert np.unique(tri.simplices).size == len(far)
    # Delaunay for the points as given (checked relative to their box)
    assert not voronoi.empty_circumsphere_violations(
        far - far.min(axis=0), tri.simplices).any()


def test_plain_qhull_really_fails_far_from_the_origin():
    """The reason for the unit box: without it Qhull is silently wrong."""
    points = random_points(300, 2, 0)
    tri = Delaunay(points + 1e5)
    assert voronoi.empty_circumsphere_violations(points, tri.simplices).any()


@pytest.mark.parametrize("d", [2, 3])
def test_delaunay_accepts_moderate_offsets(d):
    points = random_points(200, d, 1) + 3.0
    tri = voronoi.delaunay(points)
    assert not voronoi.empty_circumsphere_violations(points, tri.simplices).any()


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("scale", [1e-8, 1e8])
def test_delaunay_is_scale_invariant(d, scale):
    points = random_points(200, d, 2)
    reference = simplex_set(voronoi.delaunay(points).simplices)
    scaled = points * scale
    tri = voronoi.delaunay(scaled)
    assert simplex_set(tri.simplices) == reference
    assert not voronoi.empty_circumsphere_violations(scaled, tri.simplices).any()


@pytest.mark.parametrize("d", [2, 3])
def test_delaunay_reports_points_qhull_drops(d):
    points = random_points(100, d, 3)
    near_duplicates = np.vstack([points, points[:3] + 1e-14])
    with pytest.raises(ValueError, match="left 3 of the 103 points out"):
        voronoi.delaunay(near_duplicates)
    # Plain scipy drops them without a word: the check is needed.
    tri = Delaunay(near_duplicates)
    assert np.unique(tri.simplices).size < len(near_duplicates)


def test_delaunay_turns_qhull_errors_into_value_errors():
    with pytest.raises(ValueError, match="Qhull could not triangulate"):
        voronoi.delaunay(random_points(20, 2, 0), qhull_options="Qxyz")


def test_delaunay_joggle_option():
    points = random_points(50, 3, 4)
    tri = voronoi.delaunay(points, qhull_options="QJ")
    assert np.unique(tri.simplices).size == len(points)


def regular_polygon(k):
    angles = 2 * np.pi * np.arange(k) / k
    return np.column_stack([np.cos(angles), np.sin(angles)])


def regular_polygon_and_centre(k=8):
    return np.vstack([regular_polygon(k), [[0.0, 0.0]]])


def cube_corners(with_centre=False):
    corners = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], dtype=float)
    return np.vstack([corners, [[0.5, 0.5, 0.5]]]) if with_centre else corners


@pytest.mark.parametrize("points", [regular_polygon(8), regular_polygon_and_centre(7),
                                    np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]]),
                                    cube_corners(), cube_corners(with_centre=True)],
                         ids=["octagon", "heptagon+centre", "square", "cube", "cube+centre"])
def test_cospherical_input_gives_a_delaunay_triangulation(points):
    """Without general position Qhull returns *a* triangulation; it is Delaunay in the closed sense."""
    tri = voronoi.delaunay(points)
    assert np.unique(tri.simplices).size == len(points)
    measure = simplex_measure(points, tri.simplices)
    assert np.all(measure > 1e-12)
    assert np.isclose(measure.sum(), ConvexHull(points).volume)
    assert not voronoi.empty_circumsphere_violations(points, tri.simplices).any()
    # The same holds for the lifting construction.
    lifted = voronoi.delaunay_by_lifting(points)
    assert np.isclose(simplex_measure(points, lifted).sum(), ConvexHull(points).volume)
    assert not voronoi.empty_circumsphere_violations(points, lifted).any()


def test_grid_gives_flat_tetrahedra_which_are_flagged():
    """A cubic grid is far from general position: Qhull's triangulated output
    contains flat tetrahedra; they have no circumsphere and are flagged, the
    others are Delaunay; the lifting construction drops them."""
    g = np.arange(4.0)
    points = np.array(np.meshgrid(g, g, g)).reshape(3, -1).T
    tri = voronoi.delaunay(points)
    volume = simplex_measure(points, tri.simplices)
    flat = volume == 0
    centers, radii = voronoi.circumspheres(points, tri.simplices)
    assert np.array_equal(np.isinf(radii), flat) and np.all(np.isnan(centers[flat]))
    assert np.isclose(volume.sum(), 27.0)
    violated = voronoi.empty_circumsphere_violations(points, tri.simplices)
    assert np.array_equal(violated, flat)
    lifted = voronoi.delaunay_by_lifting(points)
    assert np.isclose(simplex_measure(points, lifted).sum(), 27.0)
    assert not voronoi.empty_circumsphere_violations(points, lifted).any()


@pytest.mark.parametrize("k", [4, 8, 13])
def test_regular_polygon_triangles_share_one_circumcircle(k):
    """All sites cocircular: k - 2 triangles, one circumcircle, one Voronoi vertex."""
    points = regular_polygon(k)
    tri = voronoi.delaunay(points)
    assert len(tri.simplices) == k - 2
    centers, radii = voronoi.circumspheres(points, tri.simplices)
    assert np.allclose(centers, 0, atol=1e-12) and np.allclose(radii, 1)
    edges = voronoi.voronoi_edges_2d(tri)
    assert np.allclose(edges.end[edges.bounded], edges.start[edges.bounded], atol=1e-12)


@pytest.mark.parametrize("k", [7, 8])
def test_polygon_with_centre_is_a_fan(k):
    """The centre lies inside the rim's circle, so every Delaunay triangle uses it."""
    points = np.vstack([regular_polygon(k), [[0.0, 0.0]]])
    tri = voronoi.delaunay(points)
    assert len(tri.simplices) == k and np.all(np.any(tri.simplices == k, axis=1))


# ------------------------------------------------------------- circumspheres


@pytest.mark.parametrize("d", [2, 3])
def test_circumcenters_match_exact_rational_arithmetic(d):
    rng = np.random.default_rng(10 + d)
    points = rng.normal(size=(5 * (d + 1), d))
    simplices = np.arange(len(points)).reshape(-1, d + 1)
    centers = voronoi.circumcenters(points, simplices)
    for center, simplex in zip(centers, simplices):
        exact = exact_circumcenter(points[simplex])
        assert np.allclose(center, exact, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("d", [2, 3])
def test_circumcenters_are_equidistant(d):
    rng = np.random.default_rng(d)
    points = rng.random((4000, d))
    simplices = rng.permuted(np.tile(np.arange(4000), (d + 1, 1)), axis=1).T[:1000]
    simplices = simplices[np.all(np.diff(np.sort(simplices, axis=1), axis=1) > 0, axis=1)]
    centers, radii = voronoi.circumspheres(points, simplices)
    distances = np.linalg.norm(points[simplices] - centers[:, None, :], axis=2)
    # Random simplices include some thin ones; the relative spread stays tiny.
    spread = (distances.max(axis=1) - distances.min(axis=1)) / radii
    assert np.median(spread) < 1e-13
    assert np.all(spread < 1e-9)
    assert np.allclose(distances[:, 0], radii, rtol=1e-12)


def test_circumcenter_known_shapes():
    # A right triangle's circumcentre is the midpoint of its hypotenuse (Thales).
    right = np.array([[0, 0], [3, 0], [0, 4.0]])
    assert np.allclose(voronoi.circumcenters(right, [[0, 1, 2]]), [[1.5, 2.0]])
    assert np.allclose(voronoi.circumradii(right, [[0, 1, 2]]), [2.5])
    # A regular tetrahedron's circumcentre is its centroid, radius sqrt(3/8) times the edge.
    regular = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1.0]])
    assert np.allclose(voronoi.circumcenters(regular, [[0, 1, 2, 3]]), 0, atol=1e-15)
    assert np.allclose(voronoi.circumradii(regular, [[0, 1, 2, 3]]), np.sqrt(3 / 8) * np.sqrt(8))
    # An obtuse triangle's circumcentre lies outside it, beyond the long side.
    obtuse = np.array([[0, 0], [4, 0], [2, 0.5]])
    assert voronoi.circumcenters(obtuse, [[0, 1, 2]])[0, 1] < 0


@pytest.mark.parametrize("d", [2, 3])
def test_circumspheres_are_similarity_equivariant(d):
    rng = np.random.default_rng(5)
    points = rng.random((40, d))
    simplices = np.arange(40 - 40 % (d + 1)).reshape(-1, d + 1)
    centers, radii = voronoi.circumspheres(points, simplices)
    rotation, _ = np.linalg.qr(rng.normal(size=(d, d)))
    shift = rng.normal(size=d)
    for scale in (1e-8, 1.0, 1e8):
        moved = scale * (points @ rotation.T + shift)
        moved_centers, moved_radii = voronoi.circumspheres(moved, simplices)
        expected = scale * (centers @ rotation.T + shift)
        assert np.allclose(moved_centers, expected, rtol=0, atol=scale * 1e-9 * radii.max())
        assert np.allclose(moved_radii, scale * radii, rtol=1e-9)


@pytest.mark.parametrize("d", [2, 3])
def test_circumspheres_far_from_the_origin(d):
    """Computed relative to a vertex: a 1e8 offset costs only the final rounding."""
    points = random_points(60, d, 6) + 1e8
    simplices = np.arange(60 - 60 % (d + 1)).reshape(-1, d + 1)
    centers, radii = voronoi.circumspheres(points, simplices)
    local_centers, local_radii = voronoi.circumspheres(points - 1e8, simplices)  # exact subtraction
    assert np.allclose(centers - 1e8, local_centers, rtol=0, atol=1e-7)
    assert np.allclose(radii, local_radii, rtol=1e-12)


def test_flat_simplices_are_flagged_not_hidden():
    points2 = np.array([[0, 0], [1, 1], [2, 2], [0, 1.0]])
    centers, radii = voronoi.circumspheres(points2, [[0, 1, 2], [0, 0, 3], [0, 1, 3]])
    assert np.all(np.isnan(centers[:2])) and np.all(np.isinf(radii[:2]))
    assert np.all(np.isfinite(centers[2])) and np.isfinite(radii[2])
    points3 = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0, 0, 1.0]])
    centers, radii = voronoi.circumspheres(points3, [[0, 1, 2, 3], [0, 1, 2, 4]])
    assert np.all(np.isnan(centers[0])) and np.isinf(radii[0])
    assert np.all(np.isfinite(centers[1]))


def test_slivers_have_far_but_finite_centres():
    # A triangle of height 1e-9 over a unit base: the centre is ~1e8 away.
    thin = np.array([[0, 0], [1, 0], [0.3, 1e-9]])
    center, radius = (a[0] for a in voronoi.circumspheres(thin, [[0, 1, 2]]))
    assert np.all(np.isfinite(center)) and radius > 1e7
    distances = np.linalg.norm(thin - center, axis=1)
    assert np.allclose(distances, radius, rtol=1e-6)


@pytest.mark.parametrize(
    "simplices, error, match",
    [([[0, 1]], ValueError, "shape"), ([[0, 1, 7]], ValueError, "only 4"),
     ([[0, 1, -1]], ValueError, "negative"), ([[0, 1, 2.5]], TypeError, "integer")],
)
def test_circumspheres_reject_bad_simplices(simplices, error, match):
    points = [[0, 0], [1, 0], [0, 1], [1, 1]]
    with pytest.raises(error, match=match):
        voronoi.circumspheres(points, simplices)


def test_circumspheres_of_no_simplices():
    centers, radii = voronoi.circumspheres(np.zeros((3, 3)), np.zeros((0, 4), dtype=int))
    assert centers.shape == (0, 3) and radii.shape == (0,)


# ------------------------------------------------- incidence and the hull


@pytest.mark.parametrize("d", [2, 3])
def test_site_voronoi_vertices_are_the_incident_simplices(d):
    points = random_points(80, d, 7)
    tri = voronoi.delaunay(points)
    indptr, indices = voronoi.site_voronoi_vertices(tri)
    assert indptr.shape == (81,) and indptr[-1] == tri.simplices.size
    centers, radii = voronoi.circumspheres(points, tri.simplices)
    tree = cKDTree(points)
    for site in range(len(points)):
        mine = indices[indptr[site]:indptr[site + 1]]
        brute = np.flatnonzero(np.any(tri.simplices == site, axis=1))   # independent
        assert np.array_equal(np.sort(mine), brute)
        # Each of the cell's vertices is at distance r from the site, and no
        # site is nearer: it is a vertex of the site's Voronoi cell.
        assert np.allclose(np.linalg.norm(centers[mine] - points[site], axis=1), radii[mine])
        nearest, _ = tree.query(centers[mine])
        assert np.allclose(nearest, radii[mine])


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("seed", SEEDS)
def test_hull_sites_are_the_convex_hull_vertices(d, seed):
    points = random_points(100, d, seed)
    tri = voronoi.delaunay(points)
    mask = voronoi.hull_sites(tri)
    assert set(np.flatnonzero(mask)) == set(ConvexHull(points).vertices)


@pytest.mark.parametrize("seed", SEEDS)
def test_unbounded_cells_agree_with_scipy_voronoi(seed):
    points = random_points(100, 2, seed)
    vor = Voronoi(points)
    unbounded = np.array([-1 in vor.regions[vor.point_region[i]] for i in range(len(points))])
    assert np.array_equal(voronoi.unbounded_cells(voronoi.delaunay(points)), unbounded)


def test_hull_sites_include_points_on_a_hull_edge():
    points = np.array([[0, 0], [1, 0], [2, 0], [2, 2], [0, 2], [1, 1.2]])
    mask = voronoi.hull_sites(voronoi.delaunay(points))
    assert mask[1] and not mask[5]


def test_functions_refuse_non_triangulations():
    with pytest.raises(TypeError, match="Delaunay"):
        voronoi.site_voronoi_vertices(np.zeros((4, 3)))
    with pytest.raises(TypeError, match="Delaunay"):
        voronoi.voronoi_edges([[0, 1, 2]])


@pytest.mark.parametrize("seed", SEEDS)
def test_delaunay_counts_follow_euler(seed):
    """In 2D: 2n - 2 - h triangles and 3n - 3 - h edges, h the number of hull sites."""
    points = random_points(150 + 50 * seed, 2, seed)
    tri = voronoi.delaunay(points)
    n, h = len(points), int(voronoi.hull_sites(tri).sum())
    assert len(tri.simplices) == 2 * n - 2 - h
    assert len(voronoi.delaunay_edges(tri)) == 3 * n - 3 - h


def test_delaunay_edges_are_the_simplex_edges():
    points = random_points(60, 3, 8)
    tri = voronoi.delaunay(points)
    edges = voronoi.delaunay_edges(tri)
    from_simplices = {tuple(sorted((int(s[a]), int(s[b])))) for s in tri.simplices
                      for a in range(4) for b in range(a + 1, 4)}
    assert set(map(tuple, edges)) == from_simplices
    assert np.all(edges[:, 0] < edges[:, 1])


# ------------------------------------------------------------------ duality


@pytest.mark.parametrize("seed", SEEDS)
def test_voronoi_edges_2d_are_dual_to_delaunay_edges(seed):
    points = random_points(120, 2, seed)
    tri = voronoi.delaunay(points)
    e = voronoi.voronoi_edges_2d(tri)
    # Independently: scipy's Voronoi lists which pairs of sites share a Voronoi edge.
    assert set(map(tuple, e.facets)) == set(map(tuple, np.sort(Voronoi(points).ridge_points, axis=1)))
    p, q = points[e.facets[:, 0]], points[e.facets[:, 1]]
    b = e.bounded
    # Bounded edges: perpendicular to their Delaunay edge, endpoints equidistant to its sites.
    edge_vectors = e.end[b] - e.start[b]
    assert np.allclose(np.einsum("ij,ij->i", edge_vectors, (q - p)[b]), 0, atol=1e-9)
    for ends in (e.start[b], e.end[b]):
        assert np.allclose(np.linalg.norm(ends - p[b], axis=1), np.linalg.norm(ends - q[b], axis=1))
    # Rays: from a hull edge outward, perpendicular to it; far along the ray the two
    # sites are still (jointly) the nearest ones.
    assert (~b).sum() == voronoi.hull_sites(tri).sum()
    assert np.allclose(np.linalg.norm(e.direction[~b], axis=1), 1)
    assert np.allclose(np.einsum("ij,ij->i", e.direction[~b], (q - p)[~b]), 0, atol=1e-12)
    far = e.start[~b] + 10.0 * e.direction[~b]
    nearest, _ = cKDTree(points).query(far)
    assert np.allclose(nearest, np.linalg.norm(far - p[~b], axis=1))
    assert np.allclose(nearest, np.linalg.norm(far - q[~b], axis=1))
    assert np.all(np.isnan(e.end[~b])) and np.all(e.simplices[~b, 1] == -1)
    assert e.segments(2.0).shape == (len(e.facets), 2, 2)


def test_voronoi_edges_3d_are_dual_to_delaunay_triangles():
    points = random_points(150, 3, 9)
    tri = voronoi.delaunay(points)
    e = voronoi.voronoi_edges(tri)
    m = len(tri.simplices)
    # Each tetrahedron has 4 triangles; interior ones are shared by two.
    assert 2 * e.bounded.sum() + (~e.bounded).sum() == 4 * m
    a, b, c = (points[e.facets[:, i]] for i in range(3))
    vector = np.where(e.bounded[:, None], e.end - e.start, e.direction)
    for side in (b - a, c - a):
        assert np.allclose(np.einsum("ij,ij->i", vector, side), 0, atol=1e-8)
    for ends in (e.start, np.where(e.bounded[:, None], e.end, e.start + e.direction)):
        da, db, dc = (np.linalg.norm(ends - x, axis=1) for x in (a, b, c))
        assert np.allclose(da, db) and np.allclose(da, dc)
    # Rays point away from the hull: their far ends are outside it.
    hull = ConvexHull(points)
    far = e.start[~e.bounded] + 10.0 * e.direction[~e.bounded]
    assert np.all((far @ hull.equations[:, :3].T + hull.equations[:, 3]).max(axis=1) > 0)


def test_voronoi_edges_2d_refuses_3d():
    with pytest.raises(ValueError, match="2D"):
        voronoi.voronoi_edges_2d(voronoi.delaunay(random_points(10, 3, 0)))


# -------------------------------------------------------------- clipped cells


def point_in_convex(polygon, probe, tol=1e-12):
    edges = np.roll(polygon, -1, axis=0) - polygon
    cross = edges[:, 0] * (probe[1] - polygon[:, 1]) - edges[:, 1] * (probe[0] - polygon[:, 0])
    return np.all(cross >= -tol)


@pytest.mark.parametrize("seed", SEEDS)
def test_clipped_cells_tile_the_box_and_contain_their_sites(seed):
    points = random_points(200, 2, seed)
    box = np.array([[-0.5, -0.25], [1.25, 1.5]])
    cells = voronoi.clipped_voronoi_cells(points, box=box)
    assert len(cells) == len(points)
    areas = np.array([voronoi.polygon_area(c) for c in cells])
    assert np.all(areas > 0)                                 # counter-clockwise, not empty
    assert np.isclose(areas.sum(), np.prod(box[1] - box[0]), rtol=1e-12)
    for site, cell in zip(points, cells):
        assert point_in_convex(cell, site)
        assert np.all(cell >= box[0] - 1e-12) and np.all(cell <= box[1] + 1e-12)


@pytest.mark.parametrize("seed", SEEDS)
def test_clipped_cells_hold_the_points_nearest_to_their_site(seed):
    points = random_points(150, 2, seed)
    cells = voronoi.clipped_voronoi_cells(points)
    tree = cKDTree(points)
    # Every vertex of cell i is at least as close to site i as to any other site.
    for i, cell in enumerate(cells):
        nearest, _ = tree.query(cell)
        assert np.allclose(np.linalg.norm(cell - points[i], axis=1), nearest, rtol=1e-9, atol=1e-12)
    # Random probes lie in the cell of their nearest site.
    low, high = points.min(axis=0) - 0.25 * np.ptp(points, axis=0), points.max(axis=0) + 0.25 * np.ptp(points, axis=0)
    probes = np.random.default_rng(100 + seed).uniform(low, high, size=(500, 2))
    _, owner = tree.query(probes)
    assert all(point_in_convex(cells[o], x, tol=1e-10) for o, x in zip(owner, probes))


def test_clipped_cells_default_box_area():
    points = random_points(100, 2, 4)
    size = np.ptp(points, axis=0)
    total = sum(voronoi.polygon_area(c) for c in voronoi.clipped_voronoi_cells(points))
    assert np.isclose(total, np.prod(1.5 * size))


def test_clipped_cells_match_scipy_voronoi_regions():
    points = random_points(200, 2, 5)
    cells = voronoi.clipped_voronoi_cells(points, box=[[-10, -10], [11, 11]])
    vor = Voronoi(points)
    compared = 0
    for i in range(len(points)):
        region = vor.regions[vor.point_region[i]]
        if -1 in region or np.abs(vor.vertices[region]).max() > 9:
            continue
        hull = ConvexHull(vor.vertices[region])
        assert np.isclose(voronoi.polygon_area(cells[i]), hull.volume, rtol=1e-9)
        compared += 1
    assert compared > 100


def test_clipped_cells_of_a_grid_are_squares():
    """Cocircular sites (a grid): many Voronoi vertices of degree 4, cells still exact."""
    g = np.arange(6.0)
    points = np.array(np.meshgrid(g, g)).reshape(2, -1).T
    cells = voronoi.clipped_voronoi_cells(points, box=[[-0.5, -0.5], [5.5, 5.5]])
    assert np.allclose([voronoi.polygon_area(c) for c in cells], 1.0)


def test_clipped_cells_with_a_box_that_misses_sites():
    points = random_points(100, 2, 6)
    box = np.array([[0.2, 0.2], [0.5, 0.6]])
    cells = voronoi.clipped_voronoi_cells(points, box=box)
    areas = np.array([voronoi.polygon_area(c) for c in cells])
    assert np.isclose(areas.sum(), 0.3 * 0.4)
    assert any(len(c) == 0 for c in cells)


def test_clipped_cells_far_voronoi_vertices():
    """Nearly collinear hull sites put Voronoi vertices ~1e9 away; clipping stays exact."""
    points = np.array([[0, 0], [1, 1e-9], [2, 0], [1, 1], [0.5, 0.5], [1.5, 0.4]])
    assert voronoi.circumradii(points, [[0, 1, 2]])[0] > 1e8
    cells = voronoi.clipped_voronoi_cells(points, box=[[-1, -1], [3, 2]])
    assert np.isclose(sum(voronoi.polygon_area(c) for c in cells), 12.0)


@pytest.mark.parametrize("box", [[[0, 0, 0], [1, 1, 1]], [[1, 0], [0, 1]], [[0, 0], [np.inf, 1]]])
def test_clipped_cells_reject_bad_boxes(box):
    with pytest.raises(ValueError, match="box"):
        voronoi.clipped_voronoi_cells(random_points(10, 2, 0), box=box)


def test_clipped_cells_need_2d():
    with pytest.raises(ValueError, match="2 columns"):
        voronoi.clipped_voronoi_cells(random_points(10, 3, 0))


def test_polygon_area_orientation():
    square = np.array([[0, 0], [2, 0], [2, 2], [0, 2.0]])
    assert voronoi.polygon_area(square) == 4.0
    assert voronoi.polygon_area(square[::-1]) == -4.0
    assert voronoi.polygon_area(square[:2]) == 0.0


# ------------------------------------------------------------------ lifting


def test_lift_puts_circles_on_planes():
    points = random_points(30, 2, 0)
    lifted = voronoi.lift(points)
    assert lifted.shape == (30, 3)
    assert np.allclose(lifted[:, 2], np.sum(points**2, axis=1))
    # Points on the circle |x - c| = r lift into the plane z = 2 c.x - |c|^2 + r^2.
    c, r = np.array([0.3, -0.2]), 0.7
    t = np.linspace(0, 2 * np.pi, 12)
    circle = voronoi.lift(c + r * np.column_stack([np.cos(t), np.sin(t)]))
    assert np.allclose(circle[:, 2], 2 * circle[:, :2] @ c - c @ c + r**2)


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("seed", SEEDS)
def test_lifting_gives_the_delaunay_triangulation(d, seed):
    points = random_points(200, d, seed)
    assert simplex_set(voronoi.delaunay_by_lifting(points)) == simplex_set(voronoi.delaunay(points).simplices)


def test_lifting_is_translation_safe():
    points = random_points(200, 2, 3)
    reference = simplex_set(voronoi.delaunay(points).simplices)
    assert simplex_set(voronoi.delaunay_by_lifting(points + 1e6)) == reference


def test_lifting_rejects_bad_input():
    with pytest.raises(ValueError, match="collinear"):
        voronoi.delaunay_by_lifting([[0, 0], [1, 1], [2, 2]])


# ------------------------------------------------------- empty circumspheres


def is_convex(quad):
    u, v = np.roll(quad, -1, 0) - quad, np.roll(quad, -2, 0) - np.roll(quad, -1, 0)
    turns = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    return bool(np.all(turns > 0) or np.all(turns < 0))


def test_flipping_a_delaunay_edge_creates_exactly_two_violations():
    points = random_points(60, 2, 11)
    tri = voronoi.delaunay(points)
    simplices = tri.simplices.copy()
    flipped = 0
    for s in range(len(simplices)):
        for j in range(3):
            t = tri.neighbors[s, j]
            if t < 0:
                continue
            a = simplices[s, j]                                  # opposite the shared edge
            b, c = simplices[s, (j + 1) % 3], simplices[s, (j + 2) % 3]
            d = next(v for v in simplices[t] if v not in (b, c))
            if not is_convex(points[[a, b, d, c]]):
                continue                                         # cannot flip
            new = simplices.copy()
            new[s], new[t] = [a, b, d], [a, d, c]
            violated = voronoi.empty_circumsphere_violations(points, new)
            assert set(np.flatnonzero(violated)) == {s, t}
            flipped += 1
            break
        if flipped >= 5:
            break
    assert flipped >= 5


def test_violations_of_flat_simplices_and_rtol():
    points = np.array([[0, 0], [1, 0], [2, 0], [0, 1.0]])
    assert voronoi.empty_circumsphere_violations(points, [[0, 1, 2]]).tolist() == [True]
    for rtol in (1.5, 0.0, -1e-9):
        with pytest.raises(ValueError, match="rtol"):
            voronoi.empty_circumsphere_violations(points, [[0, 1, 3]],
                                                  rtol=rtol)


def test_closed_versus_open_sense_on_cocircular_points():
    """Four cocircular points: the fourth is on the circle, which the closed test allows."""
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])
    for triangles in ([[0, 1, 2], [0, 2, 3]], [[0, 1, 3], [1, 2, 3]]):   # both diagonals
        assert not voronoi.empty_circumsphere_violations(square, triangles).any()
    # Nudging a vertex inward makes one diagonal wrong.
    nudged = square.copy()
    nudged[2] = [0.99, 0.99]
    assert voronoi.empty_circumsphere_violations(nudged, [[0, 1, 3], [1, 2, 3]]).any()
    assert not voronoi.empty_circumsphere_violations(nudged, [[0, 1, 2], [0, 2, 3]]).any()
