"""Tests of surfrec_edu.alpha_shapes: alpha values, complexes and shapes in 2D and 3D.

The alpha values are checked against their definition, the radius of the
smallest circumsphere with no point inside, found for every simplex by a
small convex optimisation over all points (not the local coface test the
module uses). The rest are properties: the filtration grows with alpha and
is a simplicial complex, it ends with the Delaunay triangulation and the
convex hull, it starts with isolated points, and on dense samples of a
circle and a sphere the alpha shape is the polygon of adjacent samples and
a closed surface.
"""

import numpy as np
import pytest
from scipy.spatial import ConvexHull, Delaunay, cKDTree

from surfrec_edu import datasets
from surfrec_edu.foundations import mesh
from surfrec_edu.curves.alpha_shapes import alpha_complex, alpha_filtration, alpha_shape
from surfrec_edu.curves.crust2d import edge_difference, polygon_edges


def _rows(array):
    return set(map(tuple, np.sort(np.asarray(array), axis=1).tolist()))


def _smallest_empty_sphere(points, simplex):
    """Radius of the smallest sphere through ``simplex``'s vertices with no point inside.

    The centres of spheres through the vertices are x = c0 + B y, with c0 the
    centre of the smallest one (in the simplex's affine hull) and B an
    orthonormal basis of the directions orthogonal to it; the radius is
    sqrt(r0^2 + |y|^2). No other point w inside is the linear condition
    |x - w|^2 >= |x - p0|^2, i.e. 2 (x . (w - p0)) <= |w|^2 - |p0|^2. So:
    minimise |y| over a polyhedron in at most two dimensions, exactly, by
    trying every point where zero, one or two constraints are tight.
    """
    corners = points[simplex]
    p0 = corners[0]
    a = corners[1:] - p0
    z = np.linalg.solve(2 * a @ a.T, (a * a).sum(1))
    c0 = p0 + a.T @ z
    r0 = np.linalg.norm(c0 - p0)
    _, _, vt = np.linalg.svd(a)
    basis = vt[len(a):].T                                  # (d, d - k)
    others = np.delete(points, simplex, axis=0)
    normals = 2 * (others - p0) @ basis                    # constraints normals . y <= bounds
    bounds = (others * others).sum(1) - p0 @ p0 - 2 * (others - p0) @ c0
    m = basis.shape[1]
    candidates = [np.zeros(m)]
    if m >= 1:
        for g, h in zip(normals, bounds):
            candidates.append(g * h / (g @ g))
    if m == 2:
        for i in range(len(normals)):
            for j in range(i + 1, len(normals)):
                matrix = np.array([normals[i], normals[j]])
                if abs(np.linalg.det(matrix)) > 1e-12:
                    candidates.append(np.linalg.solve(matrix, [bounds[i], bounds[j]]))
    scale = np.abs(bounds).max() + 1.0
    feasible = [y for y in candidates if np.all(normals @ y <= bounds + 1e-9 * scale)]
    assert feasible, "not a Delaunay simplex"
    return float(np.sqrt(r0**2 + min(y @ y for y in feasible)))


@pytest.mark.parametrize("dim, n, seed", [(2, 30, 0), (2, 40, 1), (3, 18, 2), (3, 22, 3)])
def test_alpha_values_are_smallest_empty_circumsphere_radii(dim, n, seed):
    points = np.random.default_rng(seed).random((n, dim))
    f = alpha_filtration(points)
    groups = [(f.edges, f.edge_alpha), (f.triangles, f.triangle_alpha)]
    if dim == 3:
        groups.append((f.tetrahedra, f.tetrahedron_alpha))
    for simplices, values in groups:
        expected = np.array([_smallest_empty_sphere(points, s) for s in simplices])
        assert np.allclose(values, expected, rtol=1e-5, atol=1e-7)


@pytest.mark.parametrize("dim", [2, 3])
def test_attached_means_a_point_inside_the_smallest_circumsphere(dim):
    points = np.random.default_rng(10 + dim).random((60, dim))
    f = alpha_filtration(points)
    tree = cKDTree(points)
    centre = points[f.edges].mean(axis=1)
    radius = 0.5 * np.linalg.norm(points[f.edges[:, 0]] - points[f.edges[:, 1]], axis=1)
    inside = np.array([len(tree.query_ball_point(c, r * (1 - 1e-9))) > 0
                       for c, r in zip(centre, radius)])
    assert np.array_equal(inside, f.edge_attached)
    # Unattached edges get their own radius, attached ones something larger.
    assert np.allclose(f.edge_alpha[~f.edge_attached], radius[~f.edge_attached])
    assert np.all(f.edge_alpha[f.edge_attached] > radius[f.edge_attached])
    if dim == 2:
        assert not f.triangle_attached.any()


# --------------------------------------------------------------------------- the filtration


@pytest.mark.parametrize("dim", [2, 3])
def test_the_filtration_is_a_growing_simplicial_complex(dim):
    points = np.random.default_rng(20 + dim).normal(size=(120, dim))
    f = alpha_filtration(points)
    previous = None
    for alpha in np.quantile(f.critical_values, [0, 0.1, 0.3, 0.5, 0.8, 1.0]):
        c = f.complex(alpha)
        edges, triangles, tetrahedra = _rows(c.edges), _rows(c.triangles), _rows(c.tetrahedra)
        # Closed under faces.
        for t in triangles:
            assert {(t[0], t[1]), (t[0], t[2]), (t[1], t[2])} <= edges
        for t in tetrahedra:
            assert {(t[0], t[1], t[2]), (t[0], t[1], t[3]), (t[0], t[2], t[3]),
                    (t[1], t[2], t[3])} <= triangles
        # Monotone in alpha.
        if previous is not None:
            assert previous[0] <= edges and previous[1] <= triangles and previous[2] <= tetrahedra
        previous = edges, triangles, tetrahedra
        assert len(c.vertices) == len(points)


@pytest.mark.parametrize("dim", [2, 3])
def test_infinite_alpha_gives_delaunay_and_the_convex_hull(dim):
    points = np.random.default_rng(30 + dim).random((80, dim))
    c = alpha_complex(points, np.inf)
    top = Delaunay(points).simplices
    assert _rows(c.tetrahedra if dim == 3 else c.triangles) == _rows(top)
    hull = ConvexHull(points).simplices
    assert _rows(alpha_shape(points, np.inf)) == _rows(hull)
    assert _rows(alpha_shape(points, 1e6)) == _rows(hull)


@pytest.mark.parametrize("dim", [2, 3])
def test_small_alpha_gives_isolated_points(dim):
    points = np.random.default_rng(40 + dim).random((100, dim))
    distance, _ = cKDTree(points).query(points, k=2)
    half = 0.5 * distance[:, 1].min()
    c = alpha_complex(points, 0.999 * half)
    assert len(c.edges) == len(c.triangles) == len(c.tetrahedra) == 0
    assert len(alpha_shape(points, 0.999 * half)) == 0
    assert len(alpha_complex(points, 1.001 * half).edges) >= 1  # the closest pair
    assert alpha_complex(points, 0.0).betti_numbers() == (100, 0) if dim == 2 else True


# --------------------------------------------------------------------------- shapes of samples


def test_alpha_shape_of_a_dense_circle_sample_is_the_polygon():
    rng = np.random.default_rng(5)
    n = 200
    t = 2 * np.pi * (np.arange(n) + rng.uniform(-0.3, 0.3, n)) / n
    radius = 2.0
    points = radius * np.column_stack([np.cos(t), np.sin(t)]) + [3.0, 1.0]
    half_chords = 0.5 * np.linalg.norm(points - np.roll(points, -1, axis=0), axis=1)
    f = alpha_filtration(points)
    for alpha in np.linspace(1.01 * half_chords.max(), 0.99 * radius, 5):
        missing, extra = edge_difference(f.shape(alpha), polygon_edges(n))
        assert len(missing) == len(extra) == 0
        assert f.complex(alpha).betti_numbers() == (1, 1)
        assert len(f.shape(alpha, singular=False)) == 0   # no triangle yet: all singular
    # Just below the longest gap the polygon is broken there.
    missing, extra = edge_difference(f.shape(0.99 * half_chords.max()), polygon_edges(n))
    assert len(missing) >= 1 and len(extra) == 0
    # Past the radius the disc fills in: the shape is the convex polygon again, now regular.
    missing, extra = edge_difference(f.shape(1.01 * radius, singular=False), polygon_edges(n))
    assert len(missing) == len(extra) == 0
    assert f.complex(1.01 * radius).betti_numbers() == (1, 0)


def test_alpha_shape_of_a_dense_sphere_sample_is_a_closed_surface():
    points = datasets.sphere(1.5).sample(600, seed=1).points
    f = alpha_filtration(points)
    shape = f.shape(0.75)
    assert len(shape) > 0
    assert mesh.is_closed(shape)
    assert mesh.euler_characteristic(shape) == 2
    assert len(np.unique(shape)) == len(points)
    assert _rows(shape) == _rows(ConvexHull(points).simplices)   # the sphere's hull
    # No tetrahedron yet (all have the sphere as circumsphere): all triangles singular.
    assert len(f.shape(0.75, singular=False)) == 0
    # A smaller alpha, which only some of these triangles have reached, leaves holes.
    values = f.triangle_alpha[f.triangle_alpha <= 0.75]
    partial = f.shape(np.median(values))
    assert 0 < len(partial) < len(shape) and not mesh.is_closed(partial)


def test_alpha_shape_of_a_solid_ball_sample_bounds_the_kept_tetrahedra():
    rng = np.random.default_rng(6)
    points = rng.normal(size=(3000, 3))
    points = points[np.linalg.norm(points, axis=1) < 2.0]
    shape = alpha_shape(points, 0.8, singular=False)
    assert mesh.is_closed(shape)
    c = alpha_complex(points, 0.8)
    # Each shape triangle is a face of exactly one kept tetrahedron.
    faces = np.sort(c.tetrahedra[:, [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]].reshape(-1, 3), axis=1)
    unique, counts = np.unique(faces, axis=0, return_counts=True)
    assert _rows(unique[counts == 1]) == _rows(shape)


def test_betti_numbers_see_holes():
    # Two rings of samples: two holes while alpha is between spacing and radius.
    t = np.linspace(0, 2 * np.pi, 80, endpoint=False)
    ring = np.column_stack([np.cos(t), np.sin(t)])
    points = np.vstack([ring, ring + [3.0, 0.0]])
    assert alpha_complex(points, 0.2).betti_numbers() == (2, 2)
    # The rings are 1 apart: at 0.7 they are joined, and their insides (radius 1) still open.
    assert alpha_complex(points, 0.7).betti_numbers() == (1, 2)
    assert alpha_complex(points, np.inf).betti_numbers() == (1, 0)
    with pytest.raises(ValueError, match="planar"):
        alpha_complex(np.random.default_rng(0).random((10, 3)), 1.0).betti_numbers()


# --------------------------------------------------------------------------- bad input


@pytest.mark.parametrize("func", [alpha_complex, alpha_shape])
@pytest.mark.parametrize("points, message", [
    ([[0.0, 0.0], [1.0, 0.0]], "at least 3"),
    ([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 0.0]], "duplicate"),
    ([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]], "collinear"),
    ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], "coplanar"),
    ([[0.0], [1.0], [2.0]], "2 or 3 columns"),
    ([[0.0, np.nan], [1.0, 0.0], [0.0, 1.0]], "NaN"),
])
def test_bad_points(func, points, message):
    with pytest.raises(ValueError, match=message):
        func(points, 1.0)


@pytest.mark.parametrize("alpha", [-1.0, np.nan])
def test_bad_alpha(alpha):
    with pytest.raises(ValueError, match="alpha"):
        alpha_complex([[0, 0], [1, 0], [0, 1]], alpha)


def test_alpha_must_be_a_number():
    with pytest.raises(TypeError, match="alpha"):
        alpha_shape([[0, 0], [1, 0], [0, 1]], "big")


# --------------------------------------------------------------------------- drawing


def test_plot_alpha_complex_draws_the_complex():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from surfrec_edu.course import plotting

    points = np.random.default_rng(9).random((40, 2))
    f = alpha_filtration(points)
    alpha = float(np.median(f.critical_values))
    c = f.complex(alpha)
    fig, ax = plt.subplots()
    plotting.plot_alpha_complex(points, c, ax=ax, shape=f.shape(alpha))
    kinds = [type(collection).__name__ for collection in ax.collections]
    assert "EllipseCollection" in kinds                     # the disks
    assert kinds.count("LineCollection") == 2               # complex edges and shape
    assert "PolyCollection" in kinds if len(c.triangles) else True
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "union of disks" in labels and "alpha shape" in labels
    plt.close(fig)
