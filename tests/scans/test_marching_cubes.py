"""Properties of marching cubes: the derived case table and the meshes it gives.

The case table is checked against its own definition (the symmetries of the
cube and the face rule), every case is run in isolation, and the meshes of
analytic and random smooth fields are checked for closedness, manifoldness,
topology (against the exact value and scikit-image's on the same field; on
busy fields of filtered noise, against the trilinear interpolant itself,
whose topology does not change when it is sampled finer), area, orientation
and the placement of vertices. Tunnels through cells are checked against a
brute-force sampling of the interpolant, cell by cell.
"""

import itertools

import numpy as np
from scipy import ndimage
import pytest
from scipy.spatial import cKDTree

from surfrec_edu import datasets
from surfrec_edu.foundations import mesh
from surfrec_edu.scans import marching_cubes as mc

skimage_measure = pytest.importorskip("skimage.measure")


# --------------------------------------------------------------------------- helpers


def gaussian_field(seed, n=24, bumps=12):
    """A seeded sum of Gaussians on [0, 1]^3 whose 0.5 level set stays inside."""
    rng = np.random.default_rng(seed)
    x = np.linspace(0.0, 1.0, n)
    X, Y, Z = np.meshgrid(x, x, x, indexing="ij")
    field = np.zeros((n, n, n))
    for _ in range(bumps):
        c = rng.uniform(0.3, 0.7, 3)
        s = rng.uniform(0.05, 0.12)
        field += np.exp(-((X - c[0]) ** 2 + (Y - c[1]) ** 2 + (Z - c[2]) ** 2) / (2 * s * s))
    # Negative inside, as a signed distance: level set {field = 0.5} becomes {f = 0}.
    f = 0.5 - field
    faces_of_box = [f[0], f[-1], f[:, 0], f[:, -1], f[:, :, 0], f[:, :, -1]]
    assert min(face.min() for face in faces_of_box) > 0, "level set reaches the boundary"
    return f


def assert_closed_surface(vertices, faces):
    assert len(faces) > 0
    assert mesh.is_edge_manifold(faces), "an edge has more than two triangles"
    assert mesh.is_vertex_manifold(faces), "a vertex is pinched"
    assert mesh.is_closed(faces), f"{len(mesh.boundary_edges(faces))} boundary edges"
    assert mesh.is_oriented(faces), "neighbouring triangles disagree on orientation"
    assert len(np.unique(faces)) == len(vertices), "unused vertices"


def grid_edges_of(vertices, spacing, origin):
    """For each vertex: the grid edge it lies on (axis, start index) and its parameter t."""
    p = (vertices - origin) / spacing
    frac = np.abs(p - np.round(p))
    axis = np.argmax(frac, axis=1)
    rows = np.arange(len(p))
    other = frac.copy()
    other[rows, axis] = 0
    assert other.max() < 1e-9, "a vertex is not on a grid edge"
    start = np.round(p).astype(np.int64)
    start[rows, axis] = np.floor(p[rows, axis]).astype(np.int64)
    t = p[rows, axis] - start[rows, axis]
    return axis, start, t


def boundary_of(triangles):
    """Directed edges used once by a set of triangles (the polygons' sides)."""
    directed = {(int(a), int(b)) for t in triangles for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))}
    return {e for e in directed if (e[1], e[0]) not in directed}


def polygon_sides(polygons):
    return {(p[i], p[(i + 1) % len(p)]) for p in polygons for i in range(len(p))}


def corner_components(case, *, positive, adjacency):
    """Components of a case's positive (or negative) corners: 'edge' or 'face' (edge + face diagonal)."""
    corners = [c for c in range(8) if ((case >> c) & 1) == positive]
    limit = 1 if adjacency == "edge" else 2
    parent = {c: c for c in corners}

    def find(c):
        while parent[c] != c:
            c = parent[c]
        return c

    for a, b in itertools.combinations(corners, 2):
        if bin(a ^ b).count("1") <= limit:
            parent[find(a)] = find(b)
    return len({find(c) for c in corners})


# --------------------------------------------------------------------------- symmetries and classes


def test_symmetry_group():
    sym = mc.cube_symmetries()
    assert len(sym.corners) == 48 and (sym.det == 1).sum() == 24
    assert len({tuple(g) for g in sym.corners}) == 48
    assert list(sym.corners[0]) == list(range(8)), "identity first"
    table = {tuple(g) for g in sym.corners}
    for g, h in itertools.product(sym.corners[::5], sym.corners[::7]):
        assert tuple(g[h]) in table, "not closed under composition"
    for g, e, det, m in zip(sym.corners, sym.edges, sym.det, sym.matrices):
        assert sorted(e) == list(range(12))
        # edge maps agree with corner maps
        assert np.array_equal(np.sort(g[mc.EDGES], axis=1), np.sort(mc.EDGES[e], axis=1))
        assert round(np.linalg.det(m)) == det
        # the matrix moves corner positions as the corner map says
        moved = ((2 * mc.CORNERS - 1) @ m.T + 1) // 2
        assert np.array_equal(moved, mc.CORNERS[g])
    rotations = mc.cube_symmetries(reflections=False)
    assert len(rotations.corners) == 24 and (rotations.det == 1).all()


@pytest.mark.parametrize("reflections, complement, known", [
    (False, True, 15), (True, True, 14), (False, False, 23), (True, False, 22)])
def test_class_counts_match_burnside(reflections, complement, known):
    classes = mc.case_classes(reflections=reflections, complement=complement)
    count = mc.burnside_count(reflections=reflections, complement=complement)
    assert len(classes.representatives) == count == known
    assert classes.sizes.sum() == 256
    assert np.array_equal(np.bincount(classes.labels), classes.sizes)
    # every image of a case under the group is in the same class
    sym = mc.cube_symmetries(reflections=reflections)
    for g in sym.corners:
        images = mc.transform_cases(np.arange(256), g)
        assert np.array_equal(classes.labels[images], classes.labels)
        if complement:
            assert np.array_equal(classes.labels[255 - images], classes.labels)
    # representatives belong to their own class and have the fewest positive corners in it
    assert np.array_equal(classes.labels[classes.representatives], np.arange(count))
    pop = np.array([bin(c).count("1") for c in range(256)])
    for k, r in enumerate(classes.representatives):
        assert pop[r] == pop[classes.labels == k].min()


def test_lorensen_cline_cases_are_the_fifteen_classes():
    classes = mc.case_classes()
    labels = classes.labels[list(mc.LORENSEN_CLINE_CASES)]
    assert sorted(labels) == list(range(15))
    pop = [bin(c).count("1") for c in mc.LORENSEN_CLINE_CASES]
    assert pop == [0, 1, 2, 2, 2, 3, 3, 3, 4, 4, 4, 4, 4, 4, 4]
    # cases 11 and 14 are mirror images, not rotations of each other
    c11, c14 = mc.LORENSEN_CLINE_CASES[11], mc.LORENSEN_CLINE_CASES[14]
    mirror = mc.case_classes(reflections=True, complement=True).labels
    assert mirror[c11] == mirror[c14] and classes.labels[c11] != classes.labels[c14]
    # case 3: two corners on a face diagonal (one ambiguous face); case 13: six ambiguous faces
    assert len(mc.ambiguous_faces(mc.LORENSEN_CLINE_CASES[3])) == 1
    assert len(mc.ambiguous_faces(mc.LORENSEN_CLINE_CASES[13])) == 6


# --------------------------------------------------------------------------- the table


@pytest.mark.parametrize("method", ["resolved", "naive"])
def test_table_uses_exactly_the_crossed_edges(method):
    table = mc.case_table(method=method)
    assert len(table) == 256
    for case, triangles in enumerate(table):
        crossed = {e for e, (a, b) in enumerate(mc.EDGES) if ((case >> a) & 1) != ((case >> b) & 1)}
        assert set(np.unique(triangles).tolist()) == crossed
        assert len(triangles) == 0 or (triangles[:, 0] != triangles[:, 1]).all()


def test_resolved_table_follows_the_face_rule():
    table = mc.case_table()
    for case, triangles in enumerate(table):
        expected = mc.case_polygons(case, separate="positive")
        assert boundary_of(triangles) == polygon_sides(expected)
        # each polygon filled with n - 2 triangles
        assert len(triangles) == sum(len(p) - 2 for p in expected)
        # no interior side joins two edges of a cube face (it could be shared by the neighbour)
        sides = {frozenset(map(int, s)) for t in triangles for s in ((t[0], t[1]), (t[1], t[2]), (t[0], t[2]))}
        interior = sides - {frozenset(s) for s in boundary_of(triangles)}
        for side in interior:
            a, b = side
            shared = [f for f in range(6) if {mc.EDGES[a][0], mc.EDGES[a][1]} <= set(mc.FACES[f])
                      and {mc.EDGES[b][0], mc.EDGES[b][1]} <= set(mc.FACES[f])]
            assert not shared, f"case {case}: diagonal {side} lies on face {shared}"


def test_naive_table_complements_the_big_cases():
    table = mc.case_table(method="naive")
    for case, triangles in enumerate(table):
        if bin(case).count("1") <= 3:
            expected = mc.case_polygons(case, separate="positive")
        elif bin(case).count("1") >= 5:
            expected = mc.case_polygons(case, separate="negative")
        else:
            continue
        assert boundary_of(triangles) == polygon_sides(expected)


@pytest.mark.parametrize("method, reflections", [("resolved", True), ("naive", False)])
def test_table_is_invariant_under_the_symmetries(method, reflections):
    """table[g(case)] is g(table[case]), up to the triangulation of each polygon."""
    table = mc.case_table(method=method)
    sym = mc.cube_symmetries(reflections=reflections)
    for g, e, det in zip(sym.corners, sym.edges, sym.det):
        images = mc.transform_cases(np.arange(256), g)
        for case in range(256):
            moved = e[table[case]]
            if det < 0:
                moved = moved[:, ::-1]
            assert boundary_of(moved) == boundary_of(table[images[case]])
            assert len(table[images[case]]) == len(table[case])


def test_naive_and_resolved_differ_only_where_a_face_is_ambiguous():
    naive, resolved = mc.case_table(method="naive"), mc.case_table()
    differ = [c for c in range(256) if boundary_of(naive[c]) != boundary_of(resolved[c])]
    assert differ, "the two tables should differ"
    assert all(mc.ambiguous_faces(c) and bin(c).count("1") >= 4 for c in differ)


def test_table_polygons_are_oriented_toward_positive_corners():
    """In the unit cube, each triangle's normal points toward the positive side of the plane
    through its vertices (tested on the cases with a single polygon with a planar-ish fit)."""
    for case in range(1, 255):
        triangles = mc.case_table()[case]
        p = mc.EDGE_MIDPOINTS
        for t in triangles:
            n = np.cross(p[t[1]] - p[t[0]], p[t[2]] - p[t[0]])
            centre = p[t].mean(axis=0)
            # the nearest cube corner on the side the normal points to must be positive
            corners = mc.CORNERS.astype(float)
            side = (corners - centre) @ n
            ahead = corners[side > 1e-12]
            behind = corners[side < -1e-12]
            idx_ahead = [int(c[0] + 2 * c[1] + 4 * c[2]) for c in ahead]
            idx_behind = [int(c[0] + 2 * c[1] + 4 * c[2]) for c in behind]
            pos_ahead = any((case >> c) & 1 for c in idx_ahead)
            neg_behind = any(not (case >> c) & 1 for c in idx_behind)
            assert pos_ahead and neg_behind, f"case {case}, triangle {t}"


# --------------------------------------------------------------------------- every case in isolation


@pytest.mark.parametrize("pad", [-1.0, 1.0])
def test_every_case_alone_gives_a_closed_surface(pad):
    # Values +-1: every face saddle is exactly at the level (a tie, which
    # separates the positive corners); faces only, the inside may tunnel
    # (that is tested with the trilinear interpolant below).
    for case in range(1, 255):
        volume = np.full((4, 4, 4), pad)
        for c in range(8):
            volume[1 + (c & 1), 1 + ((c >> 1) & 1), 1 + ((c >> 2) & 1)] = 1.0 if (case >> c) & 1 else -1.0
        vertices, faces = mc.isosurface(volume, method="decider")
        assert_closed_surface(vertices, faces)
        # the positive corners are joined only along cube edges, the negative ones also across
        # face diagonals (the face rule); with the pad on the other side, each group is a sphere
        if pad < 0:
            k = corner_components(case, positive=1, adjacency="edge")
        else:
            k = corner_components(case, positive=0, adjacency="face")
        assert mesh.euler_characteristic(faces) == 2 * k, f"case {case}"
        assert mesh.genus(faces) == 0
        assert int(mesh.connected_components(faces).max()) + 1 == k
        # normals toward increasing values: outward around positive islands, inward around negative
        volume_sign = np.sign(mesh.signed_volume(vertices, faces))
        assert volume_sign == (-1 if pad < 0 else 1), f"case {case}"


def test_naive_table_leaves_a_hole_on_the_ambiguity_example():
    volume = mc.ambiguity_example()
    cases = mc.cube_indices(volume)
    left, right = int(cases[1, 1, 1]), int(cases[2, 1, 1])
    classes = mc.case_classes()
    assert classes.representatives[classes.labels[left]] == mc.LORENSEN_CLINE_CASES[6]
    assert bin(left).count("1") == 3
    assert classes.representatives[classes.labels[right]] == mc.LORENSEN_CLINE_CASES[3]
    assert bin(right).count("1") == 6                       # so it is the complement of case 3
    # the shared face (x = 1 of the left cell, x = 0 of the right) is ambiguous in both
    assert 1 in mc.ambiguous_faces(left) and 0 in mc.ambiguous_faces(right)

    vertices, faces = mc.isosurface(volume, method="naive")
    hole = mesh.boundary_edges(faces)
    assert len(hole) > 0, "the naive table should leave a hole"
    # the hole lies on the shared face, the plane x = 2
    assert np.allclose(vertices[np.unique(hole)][:, 0], 2.0)
    vertices, faces = mc.isosurface(volume)
    assert_closed_surface(vertices, faces)


def test_naive_table_is_fine_without_ambiguous_faces():
    f = -datasets.sphere(0.6).implicit(
        np.stack(np.meshgrid(*[np.linspace(-1, 1, 24)] * 3, indexing="ij"), axis=-1))
    # no ambiguous face: both tables give the same closed surface
    cases = mc.cube_indices(f)
    assert not any(mc.ambiguous_faces(int(c)) for c in np.unique(cases))
    a = mc.isosurface(f, method="naive")
    b = mc.isosurface(f)
    assert_closed_surface(*a)
    assert np.allclose(a[0], b[0])


# --------------------------------------------------------------------------- analytic surfaces


ANALYTIC = {
    "sphere": (datasets.sphere(1.0), 2),
    "torus": (datasets.torus(1.0, 0.4), 0),
    "double torus": (datasets.double_torus(), -2),
}


@pytest.mark.parametrize("name", list(ANALYTIC))
def test_analytic_surfaces_closed_with_the_right_topology(name):
    surface, chi = ANALYTIC[name]
    resolution = 96 if name == "double torus" else 48
    volume, spacing, origin = mc.sample_implicit(surface.implicit, surface.bounds, resolution)
    vertices, faces = mc.isosurface(volume, spacing=spacing, origin=origin)
    assert_closed_surface(vertices, faces)
    assert mesh.euler_characteristic(faces) == chi
    assert mesh.genus(faces) == surface.genus
    assert mesh.signed_volume(vertices, faces) > 0, "normals should point outward"
    sk_vertices, sk_faces, _, _ = skimage_measure.marching_cubes(volume, 0.0)
    assert mesh.euler_characteristic(sk_faces) == chi
    # the vertices lie near the surface: within a small fraction of the spacing
    assert np.abs(surface.distance_estimate(vertices)).max() < 0.25 * spacing[0]


@pytest.mark.parametrize("name", ["sphere", "torus"])
def test_areas_within_one_percent_at_64(name):
    surface, _ = ANALYTIC[name]
    volume, spacing, origin = mc.sample_implicit(surface.implicit, surface.bounds, 64)
    vertices, faces = mc.isosurface(volume, spacing=spacing, origin=origin)
    error = mesh.surface_area(vertices, faces) / surface.exact_area - 1
    assert abs(error) < 0.01


def test_sphere_area_converges_at_second_order():
    surface = datasets.sphere(1.0, center=(0.013, -0.021, 0.007))  # off-grid
    errors, steps = [], []
    for n in (16, 32, 64):
        volume, spacing, origin = mc.sample_implicit(surface.implicit, surface.bounds, n)
        vertices, faces = mc.isosurface(volume, spacing=spacing, origin=origin)
        errors.append(abs(mesh.surface_area(vertices, faces) / surface.exact_area - 1))
        steps.append(spacing[0])
    order = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert 1.5 < order < 2.5


def test_spacing_and_origin_map_to_world_coordinates():
    f = gaussian_field(3, n=20)
    v1, f1 = mc.isosurface(f)
    spacing, origin = np.array([0.5, 2.0, 1.5]), np.array([-3.0, 1.0, 10.0])
    v2, f2 = mc.isosurface(f, spacing=spacing, origin=origin)
    assert np.array_equal(f1, f2)
    assert np.allclose(v2, origin + spacing * v1)
    # a sphere sampled on an anisotropic grid
    ax = [np.linspace(-1, 1, n) for n in (20, 31, 43)]
    pts = np.stack(np.meshgrid(*ax, indexing="ij"), axis=-1)
    vol = np.linalg.norm(pts, axis=-1) - 0.7
    steps = [a[1] - a[0] for a in ax]
    v, faces = mc.isosurface(vol, spacing=steps, origin=(-1, -1, -1))
    assert_closed_surface(v, faces)
    assert np.abs(np.linalg.norm(v, axis=1) - 0.7).max() < 0.5 * max(steps) ** 2


# --------------------------------------------------------------------------- random smooth fields


@pytest.mark.parametrize("seed", range(6))
def test_random_fields_closed_and_like_scikit_image(seed):
    f = gaussian_field(seed)
    vertices, faces = mc.isosurface(f)
    assert_closed_surface(vertices, faces)
    assert mesh.signed_volume(vertices, faces) > 0
    sk_vertices, sk_faces, _, _ = skimage_measure.marching_cubes(f, 0.0)
    assert mesh.euler_characteristic(faces) == mesh.euler_characteristic(sk_faces)
    # the same vertices: one per crossed grid edge, placed by linear interpolation
    # (scikit-image computes in float32)
    assert len(vertices) == len(sk_vertices)
    assert cKDTree(sk_vertices).query(vertices)[0].max() < 1e-5


@pytest.mark.parametrize("seed", range(3))
def test_vertices_are_unique_and_on_the_interpolated_level(seed):
    f = gaussian_field(seed + 10, n=20)
    spacing, origin = np.array([0.3, 0.2, 0.25]), np.array([1.0, -2.0, 0.5])
    vertices, faces = mc.isosurface(f, spacing=spacing, origin=origin)
    assert len(np.unique(vertices, axis=0)) == len(vertices)
    axis, start, t = grid_edges_of(vertices, spacing, origin)
    ids = np.ravel_multi_index(start.T, f.shape) * 3 + axis
    assert len(np.unique(ids)) == len(ids), "two vertices on one grid edge"
    end = start.copy()
    end[np.arange(len(end)), axis] += 1
    v0, v1 = f[tuple(start.T)], f[tuple(end.T)]
    assert ((v0 > 0) != (v1 > 0)).all(), "a vertex on an edge that does not cross the level"
    assert np.allclose(v0 + t * (v1 - v0), 0.0, atol=1e-9)
    # and every crossed grid edge has its vertex
    crossed = sum(int(((f[1:] > 0) != (f[:-1] > 0)).sum()) if a == 0 else
                  int(((f[:, 1:] > 0) != (f[:, :-1] > 0)).sum()) if a == 1 else
                  int(((f[:, :, 1:] > 0) != (f[:, :, :-1] > 0)).sum()) for a in range(3))
    assert crossed == len(vertices)


def test_orientation_follows_the_field():
    f = gaussian_field(1)
    v, faces = mc.isosurface(f)
    v2, faces2 = mc.isosurface(-f, 0.0)
    assert mesh.signed_volume(v, faces) > 0 > mesh.signed_volume(v2, faces2)
    # triangle normals point along the gradient of the field
    normals = mesh.face_normals(v, faces)
    grad = np.stack(np.gradient(f), axis=-1)
    centres = np.clip(np.round(v[faces].mean(axis=1)).astype(int), 0, f.shape[0] - 1)
    agree = np.einsum("ij,ij->i", normals, grad[tuple(centres.T)]) > 0
    assert agree.mean() > 0.95


def test_float32_and_integer_volumes():
    f = gaussian_field(2, n=20)
    v64, f64 = mc.isosurface(f)
    v32, f32 = mc.isosurface(f.astype(np.float32))
    assert v32.dtype == np.float64 and f32.dtype == np.int64
    assert len(v32) == len(v64) and np.abs(v32 - v64).max() < 1e-4
    vi, fi = mc.isosurface(np.round(f * 1000).astype(np.int16), 0.5)
    assert_closed_surface(vi, fi)


def test_level_outside_the_range_gives_an_empty_mesh():
    f = gaussian_field(0, n=12)
    for level in (f.max(), f.max() + 1, f.min() - 1):
        vertices, faces = mc.isosurface(f, level)
        assert vertices.shape == (0, 3) and faces.shape == (0, 3)
        assert faces.dtype == np.int64
    vertices, faces = mc.isosurface(f, f.min())   # the minimum counts as below the level
    assert len(faces) == 0 or mesh.is_edge_manifold(faces)


def test_cube_indices_match_the_definition():
    rng = np.random.default_rng(5)
    volume = rng.normal(size=(4, 5, 6))
    cases = mc.cube_indices(volume, 0.1)
    assert cases.shape == (3, 4, 5) and cases.dtype == np.uint8
    for i, j, k in itertools.product(range(3), range(4), range(5)):
        expected = sum(int(volume[i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1)] > 0.1) << c
                       for c in range(8))
        assert cases[i, j, k] == expected


def test_sample_implicit():
    surface = datasets.torus(1.0, 0.3)
    volume, spacing, origin = mc.sample_implicit(surface.implicit, surface.bounds, 40, margin=0.1)
    assert max(volume.shape) == 40 and np.allclose(spacing, spacing[0])
    top = origin + spacing * (np.array(volume.shape) - 1)
    low, high = surface.bounds
    assert (origin < low).all() and (top > high).all()
    assert np.allclose(0.5 * (origin + top), 0.5 * (low + high))
    with pytest.raises(ValueError, match="resolution"):
        mc.sample_implicit(surface.implicit, surface.bounds, 1)
    with pytest.raises(ValueError, match="bounds"):
        mc.sample_implicit(surface.implicit, [[0, 0, 0], [1, -1, 1]], 10)


# --------------------------------------------------------------------------- bad input


@pytest.mark.parametrize("volume, error, match", [
    (np.zeros((4, 4)), ValueError, "3D"),
    (np.zeros((4, 4, 4, 1)), ValueError, "3D"),
    (np.zeros((1, 4, 4)), ValueError, "2 x 2 x 2"),
    (np.zeros((4, 4, 1)), ValueError, "2 x 2 x 2"),
    (np.full((3, 3, 3), np.nan), ValueError, "NaN"),
    (np.where(np.eye(3, dtype=bool)[None].repeat(3, 0), np.inf, 0.0), ValueError, "infinite"),
    (np.zeros((3, 3, 3), dtype=bool), TypeError, "real numbers"),
    (np.zeros((3, 3, 3), dtype=complex), TypeError, "real numbers"),
    ("volume", TypeError, "array of numbers"),
])
def test_bad_volumes(volume, error, match):
    with pytest.raises(error, match=match):
        mc.isosurface(volume)
    with pytest.raises(error, match=match):
        mc.cube_indices(volume)


def test_bad_options():
    f = gaussian_field(0, n=10)
    with pytest.raises(ValueError, match="spacing must be positive"):
        mc.isosurface(f, spacing=(1, 0, 1))
    with pytest.raises(ValueError, match="spacing must be positive"):
        mc.isosurface(f, spacing=-1.0)
    with pytest.raises(ValueError, match="spacing must be a number or 3 numbers"):
        mc.isosurface(f, spacing=(1, 1))
    with pytest.raises(ValueError, match="origin must be finite"):
        mc.isosurface(f, origin=(0, np.nan, 0))
    with pytest.raises(ValueError, match="level must be finite"):
        mc.isosurface(f, np.nan)
    with pytest.raises(TypeError, match="level must be a real number"):
        mc.isosurface(f, "0.5")
    with pytest.raises(ValueError, match="method"):
        mc.isosurface(f, method="lewiner")      # scikit-image's name: the drop-in's only
    with pytest.raises(ValueError, match="method"):
        mc.case_table(method="fast")
    with pytest.raises(ValueError, match="case must be from 0 to 255"):
        mc.case_polygons(256)
    with pytest.raises(TypeError, match="case must be an integer"):
        mc.triangulate_case(1.5)


# --------------------------------------------------------------------------- the asymptotic decider


def complex_field(seed, n=32):
    """More, smaller bumps than gaussian_field: a level set with many ambiguous faces."""
    rng = np.random.default_rng(seed)
    x = np.linspace(0.0, 1.0, n)
    X, Y, Z = np.meshgrid(x, x, x, indexing="ij")
    total = np.zeros((n, n, n))
    for _ in range(20):
        c = rng.uniform(0.2, 0.8, 3)
        s = rng.uniform(0.04, 0.08)
        total += np.exp(-((X - c[0]) ** 2 + (Y - c[1]) ** 2 + (Z - c[2]) ** 2) / (2 * s * s))
    f = 0.5 - total
    assert min(f[0].min(), f[-1].min(), f[:, 0].min(), f[:, -1].min(),
               f[:, :, 0].min(), f[:, :, -1].min()) > 0
    return f


def test_decider_table_follows_the_choices():
    table = mc.decider_table()
    assert len(table) == 256 * 64
    used = 0
    for case in range(256):
        faces = mc.ambiguous_faces(case)
        for mask in range(64):
            triangles = table[64 * case + mask]
            joined = [f for f in range(6) if (mask >> f) & 1]
            if not set(joined) <= set(faces) or case in (0, 255):
                assert len(triangles) == 0
                continue
            used += 1
            polygons = mc.case_polygons(case, joined=joined)
            assert boundary_of(triangles) == polygon_sides(polygons)
            if mask == 0:
                assert boundary_of(triangles) == boundary_of(mc.case_table()[case])
            spokes = triangles[(triangles == mc.CENTRE).any(axis=1)]
            if len(spokes):
                # one polygon fanned from the centre: one triangle per side
                ring = set(spokes.ravel().tolist()) - {mc.CENTRE}
                fanned = [p for p in polygons if set(p) == ring]
                assert len(fanned) == 1 and len(spokes) == len(fanned[0])
                others = [p for p in polygons if p is not fanned[0]]
                assert len(triangles) - len(spokes) == sum(len(p) - 2 for p in others)
    assert used == sum(2 ** len(mc.ambiguous_faces(c)) for c in range(1, 255))


def test_decider_matches_the_bilinear_interpolant():
    """On random ambiguous faces, 'joined' is whether the positive corners are connected."""
    from scipy import ndimage

    rng = np.random.default_rng(7)
    checked = 0
    for _ in range(200):
        values = rng.uniform(0.05, 1.0, 8) * np.where(rng.random(8) < 0.5, 1, -1)
        case = sum(int(values[c] > 0) << c for c in range(8))
        if not mc.ambiguous_faces(case):
            continue
        mask = int(mc.decider_joins(values[None])[0] @ (1 << np.arange(6)))
        u, v = np.meshgrid(np.linspace(0, 1, 301), np.linspace(0, 1, 301), indexing="ij")
        for face in mc.ambiguous_faces(case):
            a, b, c, d = values[mc.FACES[face]]
            field = a * (1 - u) * (1 - v) + b * u * (1 - v) + c * u * v + d * (1 - u) * v
            if abs(a * c - b * d) < 0.02:
                continue
            labels, _ = ndimage.label(field > 0)
            positive_pair = ((0, 0), (-1, -1)) if a > 0 else ((-1, 0), (0, -1))
            joined = labels[positive_pair[0]] == labels[positive_pair[1]]
            assert bool((mask >> face) & 1) == joined
            checked += 1
    assert checked > 50


@pytest.mark.parametrize("method", ["resolved", "decider"])
def test_every_case_with_random_values_gives_a_closed_surface(method):
    rng = np.random.default_rng(3)
    for pad in (-1.0, 1.0):
        for case in range(1, 255):
            volume = np.full((4, 4, 4), pad)
            for c in range(8):
                m = rng.uniform(0.1, 1.0)
                volume[1 + (c & 1), 1 + ((c >> 1) & 1), 1 + ((c >> 2) & 1)] = m if (case >> c) & 1 else -m
            vertices, faces = mc.isosurface(volume, method=method)
            assert_closed_surface(vertices, faces)
            assert np.sign(mesh.signed_volume(vertices, faces)) == pad


@pytest.mark.parametrize("seed", range(4))
def test_decider_on_complex_fields(seed):
    f = complex_field(seed)
    vertices, faces = mc.isosurface(f, method="decider")
    assert_closed_surface(vertices, faces)
    assert mesh.signed_volume(vertices, faces) > 0
    assert len(np.unique(vertices, axis=0)) == len(vertices)
    _, sk_faces, _, _ = skimage_measure.marching_cubes(f, 0.0)
    assert mesh.euler_characteristic(faces) == mesh.euler_characteristic(sk_faces)
    # the same surface for -f: the decider does not prefer a sign
    v2, f2 = mc.isosurface(-f, method="decider")
    assert len(v2) == len(vertices) and np.allclose(np.sort(v2, axis=0), np.sort(vertices, axis=0))
    assert mesh.euler_characteristic(f2) == mesh.euler_characteristic(faces)
    assert mesh.signed_volume(v2, f2) < 0
    # the resolved table is closed too, but its topology may differ here
    assert_closed_surface(*mc.isosurface(f, method="resolved"))


def noise_field(seed, n, sigma):
    """Gaussian-filtered white noise (unit variance) framed by +10: a busy, closed level set at 0."""
    from scipy import ndimage

    rng = np.random.default_rng(seed)
    field = ndimage.gaussian_filter(rng.normal(size=(n, n, n)), sigma, mode="wrap")
    return np.pad(field / field.std(), 1, constant_values=10.0)


def test_interior_ambiguity_table():
    """The cells listed by interior_ambiguous_cells, case by case and face choice by choice."""
    table = mc.interior_table()
    classes = mc.case_classes(reflections=False, complement=True)
    number = {int(classes.labels[r]): i for i, r in enumerate(mc.LORENSEN_CLINE_CASES)}
    flagged_classes = set()
    for case in range(256):
        faces = mc.ambiguous_faces(case)
        every = sum(1 << f for f in faces)
        for mask in range(64):
            if mask & ~every:
                assert not table[64 * case + mask]
                continue
            flag = bool(table[64 * case + mask])
            # f and -f: the complement swaps the signs and each face's choice
            assert flag == bool(table[64 * (255 - case) + (every ^ mask)])
            if flag:
                flagged_classes.add(number[int(classes.labels[case])])
    # Chernyaev's cases with an interior test, and no others
    assert flagged_classes == {4, 6, 7, 10, 12, 13}
    # case 4 (a body diagonal) always; case 3 (a face diagonal) never
    assert table[64 * mc.LORENSEN_CLINE_CASES[4]]
    assert not table[64 * mc.LORENSEN_CLINE_CASES[3]:64 * mc.LORENSEN_CLINE_CASES[3] + 64].any()


# --------------------------------------------------------------------------- inside the cell: tunnels


def trilinear_components(values, n=33):
    """Brute force: which corners of one cell the trilinear interpolant joins.

    Samples the interpolant of the eight values (corner c at CORNERS[c]) on
    an n^3 grid and labels its positive and its non-positive samples.
    Returns (8, 8) bool: corners in one component of the same sign set.
    """
    t = np.linspace(0.0, 1.0, n)
    X, Y, Z = np.meshgrid(t, t, t, indexing="ij")
    f = sum(values[c] * (X if x else 1 - X) * (Y if y else 1 - Y) * (Z if z else 1 - Z)
            for c, (x, y, z) in enumerate(mc.CORNERS))
    same = np.zeros((8, 8), dtype=bool)
    at = tuple(mc.CORNERS.T * (n - 1))
    for part in (f > 0, f <= 0):
        labels, _ = ndimage.label(part)
        corner = labels[at]
        same |= (corner[:, None] == corner[None, :]) & (corner[:, None] > 0)
    return same


def cell_volume(values, pad):
    """A 4^3 volume: the cell's eight values in the middle, ``pad`` around."""
    volume = np.full((4, 4, 4), pad)
    for c, (x, y, z) in enumerate(mc.CORNERS):
        volume[1 + x, 1 + y, 1 + z] = values[c]
    return volume


def test_interior_joins_agree_with_brute_force():
    """Random cells: a tube exactly where the interpolant joins two patches inside.

    For each cell, the corners the trilinear interpolant joins (sampled on a
    33^3 grid, 129^3 where that disagrees) against the decider's patches on the cube's surface joined by
    tunnel_cells' tube: the same partition of the corners, in every cell.
    """
    rng = np.random.default_rng(21)
    values = rng.normal(size=(6000, 8))
    ambiguous = np.array([len(mc.interior_ambiguous_cells(cell_volume(v, -10.0))) > 0
                          for v in values])
    assert ambiguous.sum() > 1000
    tunnels = 0
    for v in np.concatenate([values[ambiguous][:1200], values[~ambiguous][:300]]):
        volume = cell_volume(v, -10.0)
        case = int((v > 0) @ (1 << np.arange(8)))
        faces = mc.ambiguous_faces(case)
        joins = mc.decider_joins(v[None])[0]
        joined = frozenset(f for f in faces if joins[f])
        patch = mc.surface_patches(case, joined)
        tube = len(mc.tunnel_cells(volume)) == 1
        truth = trilinear_components(v)
        surface = patch[:, None] == patch[None, :]
        if tube:
            tunnels += 1
            (a, b), = {tuple(sorted((int(patch[i]), int(patch[j]))))
                       for i, j in zip(*np.nonzero(truth & ~surface))}
            surface |= np.isin(patch, (a, b))[:, None] & np.isin(patch, (a, b))[None, :]
        if not np.array_equal(surface, truth):      # a thin neck the samples miss?
            truth = trilinear_components(v, 129)
        assert np.array_equal(surface, truth), (v.tolist(), tube)
    assert tunnels >= 10


def test_tube_entries_are_annuli_between_two_polygons():
    """Every tube of the table, as a little mesh of its own: oriented, manifold,
    each polygon side once and every other edge twice, Euler characteristic
    (number of polygons) - 2, the ring's edges only inside the cell."""
    codes, entries = mc.tunnel_table()
    assert len(codes) == len(np.unique(codes)) > 100
    for code, (triangles, ring) in zip(codes, entries):
        key, a, b = code // 64, code % 64 // 8, code % 8
        case, mask = key // 64, key % 64
        joined = [f for f in range(6) if mask >> f & 1]
        polygons = mc.case_polygons(case, joined=joined)
        sides = {(p[i], p[(i + 1) % len(p)]) for p in polygons for i in range(len(p))}
        half = [(t[i], t[(i + 1) % 3]) for t in triangles for i in range(3)]
        assert len(set(half)) == len(half)                       # oriented, no edge thrice
        for u, v in half:
            if (u, v) not in sides:
                assert (v, u) in half                            # an inner edge: twice
        assert sides <= set(half)                                # every polygon side once
        assert mesh.euler_characteristic(triangles) == len(polygons) - 2
        assert len(ring) >= 3 and (ring < 12).all() and set(ring.ravel()) <= set(sum(polygons, []))
        for u, v in half:       # no diagonal on a face: the next cell could use it too
            if u < 12 and v < 12 and (u, v) not in sides and (v, u) not in sides:
                assert not mc.COFACIAL[u, v], (case, mask, a, b, u, v)


@pytest.mark.parametrize("inside, tunnel", [(-0.2, True), (-1.0, False)])
def test_a_tunnel_through_a_cell(inside, tunnel):
    """Case 4: two positive corners opposite through the cell, the other six at ``inside``.

    The trilinear interpolant at the centre is the mean of the corners, (2 + 6
    inside) / 8: above 0 it joins the two corners by a tunnel, one sphere
    (as scikit-image's Lewiner table draws it too); else two spheres.
    """
    volume = np.full((4, 4, 4), -1.0)
    volume[1:3, 1:3, 1:3] = inside
    volume[1, 1, 1] = volume[2, 2, 2] = 1.0
    assert mc.interior_ambiguous_cells(volume).tolist() == [[1, 1, 1]]
    assert mc.tunnel_cells(volume).tolist() == ([[1, 1, 1]] if tunnel else [])
    vertices, faces = mc.isosurface(volume)
    assert_closed_surface(vertices, faces)
    assert mesh.euler_characteristic(faces) == (2 if tunnel else 4)
    assert mesh.euler_characteristic(mc.isosurface(volume, method="decider")[1]) == 4
    _, sk_faces, _, _ = skimage_measure.marching_cubes(volume, 0.0)
    assert mesh.euler_characteristic(sk_faces) == (2 if tunnel else 4)
    # the ring vertices are inside the cell
    inner = vertices[(np.abs(vertices - np.round(vertices)) > 1e-9).sum(axis=1) > 1]
    assert len(inner) == (3 if tunnel else 0) and np.all((inner > 1) & (inner < 2))


def refine(volume, r):
    return mc.resample_trilinear(volume, r)


def test_resample_trilinear_is_the_same_function():
    rng = np.random.default_rng(8)
    volume = rng.normal(size=(3, 4, 5))
    fine = mc.resample_trilinear(volume, 3)
    assert fine.shape == (7, 10, 13)
    np.testing.assert_array_equal(fine[::3, ::3, ::3], volume)
    # a trilinear function is reproduced exactly, at any factor
    x, y, z = np.meshgrid(*(np.arange(s, dtype=float) for s in (3, 4, 5)), indexing="ij")
    f = 1 + 2 * x - y + 0.5 * z + x * y - 3 * y * z + 0.25 * x * y * z
    X, Y, Z = np.meshgrid(*(np.arange((s - 1) * 4 + 1) / 4 for s in (3, 4, 5)), indexing="ij")
    F = 1 + 2 * X - Y + 0.5 * Z + X * Y - 3 * Y * Z + 0.25 * X * Y * Z
    np.testing.assert_allclose(mc.resample_trilinear(f, 4), F, atol=1e-12)
    with pytest.raises(ValueError, match="factor"):
        mc.resample_trilinear(volume, 0)
    with pytest.raises(ValueError, match="factor"):
        mc.resample_trilinear(volume, 1.5)


def busy_fields():
    for n, sigma, seed in itertools.product((16, 24), (1.0, 1.5, 2.0), range(4)):
        yield (n, sigma, seed), noise_field(100 * n + 10 * seed + int(10 * sigma), n, sigma)


def test_busy_fields_topology_of_the_trilinear_interpolant():
    """Seeded Gaussian-filtered noise, 16^3 and 24^3: many components, handles and tunnels.

    Sampling the trilinear interpolant of a volume 2 or 3 times finer gives
    the same function, so its level set has the same topology: a method
    that follows the interpolant in every cell gives the same Euler
    characteristic on all three volumes. The default does, on every field;
    the decider (faces only) does not, and differs from the default by 2
    per tunnel cell. scikit-image (Lewiner et al.'s table) is not
    invariant either on these fields: its interior tests are not those of
    the interpolant everywhere (printed, not asserted).
    """
    decider_off = sk_off = sk_differs = 0
    for name, f in busy_fields():
        vertices, faces = mc.isosurface(f)
        assert_closed_surface(vertices, faces)
        chi = mesh.euler_characteristic(faces)
        for r in (2, 3):
            assert mesh.euler_characteristic(mc.isosurface(refine(f, r))[1]) == chi, (name, r)
        _, decider = mc.isosurface(f, method="decider")
        chi_decider = mesh.euler_characteristic(decider)
        assert chi_decider - chi == 2 * len(mc.tunnel_cells(f)), name
        decider_off += chi_decider != mesh.euler_characteristic(
            mc.isosurface(refine(f, 2), method="decider")[1])
        chi_sk = mesh.euler_characteristic(skimage_measure.marching_cubes(f, 0.0)[1])
        sk_differs += chi_sk != chi
        sk_off += chi_sk != mesh.euler_characteristic(
            skimage_measure.marching_cubes(refine(f, 2), 0.0)[1])
    print(f"24 busy fields: the default invariant under refinement on all; the decider on "
          f"{24 - decider_off}, scikit-image on {24 - sk_off}; scikit-image's chi differs "
          f"from ours on {sk_differs}")
    assert decider_off >= 5


def test_smooth_random_fields_topology_like_scikit_image():
    """Smooth random fields (noise filtered with sigma 3, 32^3 and 48^3).

    The Euler characteristic is scikit-image's on most fields, tunnels and
    all. Where the two differ, scikit-image's own surface of the same
    interpolant sampled twice as finely has ours, and so does ours: there
    it is scikit-image's table that changed the topology of the
    interpolant.
    """
    equal = tunnels = 0
    for n, seed in itertools.product((32, 48), range(5)):
        f = noise_field(7 * n + seed, n, 3.0)
        vertices, faces = mc.isosurface(f)
        assert_closed_surface(vertices, faces)
        chi = mesh.euler_characteristic(faces)
        assert mesh.euler_characteristic(mc.isosurface(refine(f, 2))[1]) == chi
        chi_sk = mesh.euler_characteristic(skimage_measure.marching_cubes(f, 0.0)[1])
        if chi_sk == chi:
            equal += 1
        else:
            finer = skimage_measure.marching_cubes(refine(f, 2), 0.0)[1]
            assert mesh.euler_characteristic(finer) == chi, (n, seed)
        tunnels += len(mc.tunnel_cells(f))
    assert equal >= 8
    assert tunnels > 0          # the comparison did cover tunnels


def tunnelled_fields(count=3):
    """Busy fields (24^3, sigma 1) with at least one tunnel cell."""
    fields = (noise_field(600 + seed, 24, 1.0) for seed in range(40))
    return list(itertools.islice((f for f in fields if len(mc.tunnel_cells(f))), count))


def test_trilinear_topology_is_invariant_under_the_cube_symmetries_and_the_sign():
    """Turning or mirroring the volume, or taking (-f, -level), turns the surface;
    the tunnels found by slicing along the last axis do not depend on the axis."""
    for f in tunnelled_fields():
        chi = mesh.euler_characteristic(mc.isosurface(f)[1])
        n_tunnels = len(mc.tunnel_cells(f))
        for axes in itertools.permutations(range(3)):
            for flip in ((), (0,), (1, 2)):
                g = np.ascontiguousarray(np.flip(np.transpose(f, axes), flip))
                assert mesh.euler_characteristic(mc.isosurface(g)[1]) == chi, (axes, flip)
                assert len(mc.tunnel_cells(g)) == n_tunnels
        assert mesh.euler_characteristic(mc.isosurface(-f)[1]) == chi
        assert len(mc.tunnel_cells(-f)) == n_tunnels


def test_topology_does_not_depend_on_the_scale_of_the_values():
    """The deciders' products neither overflow nor underflow: f times 2^k, from
    2^-1000 to 2^1000, gives the same faces, tunnels and triangles."""
    f = tunnelled_fields(1)[0]
    faces = mc.isosurface(f)[1]
    tunnels = mc.tunnel_cells(f).tolist()
    with np.errstate(all="raise"):
        for k in (-1000, -600, 600, 1000):
            g = np.ldexp(f, k)
            assert np.array_equal(mc.isosurface(g)[1], faces), k
            assert mc.tunnel_cells(g).tolist() == tunnels


def test_tunnel_cells_are_interior_ambiguous():
    for _, f in itertools.islice(busy_fields(), 6):
        tunnels = {tuple(c) for c in mc.tunnel_cells(f)}
        assert tunnels <= {tuple(c) for c in mc.interior_ambiguous_cells(f)}


def test_triangulate_case_with_a_tunnel():
    case4 = mc.LORENSEN_CLINE_CASES[4]          # corners 3 and 4
    tube = mc.triangulate_case(case4, tunnel=(3, 4))
    assert mesh.euler_characteristic(tube) == 0 and len(mesh.boundary_loops(tube)) == 2
    assert mc.tunnel_ring(case4, (3, 4)).shape == (3, 2)
    with pytest.raises(ValueError, match="one sign"):
        mc.triangulate_case(case4, tunnel=(3, 0))
    with pytest.raises(ValueError, match="already joined"):
        mc.triangulate_case(0b11, tunnel=(0, 1))
    with pytest.raises(ValueError, match="two corners"):
        mc.tunnel_ring(case4, (3, 9))


def test_centre_vertices_lie_inside_their_cells():
    """Cells whose decided polygons need a vertex inside (found among random cells)."""
    rng = np.random.default_rng(11)
    found = 0
    for _ in range(3000):
        values = rng.uniform(0.05, 1.0, 8) * np.where(rng.random(8) < 0.5, 1, -1)
        volume = np.full((4, 4, 4), -1.0)
        volume[1:3, 1:3, 1:3] = values.reshape(2, 2, 2, order="F")
        vertices, faces = mc.isosurface(volume, method="decider")
        p = vertices
        on_edge = (np.abs(p - np.round(p)) > 1e-9).sum(axis=1) <= 1
        if on_edge.all():
            continue
        found += 1
        assert_closed_surface(vertices, faces)
        inner = p[~on_edge]
        assert len(inner) == 1 and np.all((inner > 1) & (inner < 2))
        if found == 10:
            break
    assert found == 10, "too few cells needed a centre vertex"


# --------------------------------------------------------------------------- drawing the cases


def test_plot_cube_case_draws_the_table():
    pytest.importorskip("pyvista")
    from surfrec_edu.course import plotting

    case = mc.LORENSEN_CLINE_CASES[6]
    plotter = plotting.plot_cube_case(case, corner_labels=True, edge_labels=True, title="6")
    mappers = [a.GetMapper() for a in plotter.renderer.actors.values()
               if hasattr(a, "GetMapper")]
    meshes = [m.GetInput() for m in mappers if hasattr(m, "GetInput")]
    n_polys = [m.GetNumberOfPolys() for m in meshes if hasattr(m, "GetNumberOfPolys")]
    assert len(mc.case_table()[case]) in n_polys             # the triangles
    image = plotter.screenshot(return_img=True)
    assert image.std() > 0                                   # something was drawn
    plotter.close()
    with pytest.raises(ValueError, match="case"):
        plotting.plot_cube_case(256)


def test_cube_case_for_view_stays_in_the_rotation_class():
    from surfrec_edu.course import plotting

    rotations = mc.case_classes(reflections=False, complement=False).labels
    for case in mc.LORENSEN_CLINE_CASES + (255 - mc.LORENSEN_CLINE_CASES[6],):
        shown = plotting.cube_case_for_view(case)
        assert rotations[shown] == rotations[case]
