"""The 3D crust (Amenta, Bern, Kamvysselis 1998): properties on dense samples of closed surfaces."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from surfrec_edu import datasets
from surfrec_edu.foundations import mesh, voronoi
from surfrec_edu.voronoi_surfaces import crust3d
from surfrec_edu.voronoi_surfaces.manifold import delaunay_triangles
from surfrec_edu.curves.medial_axis import poles
from surface_checks import assert_close_to_surface, assert_closed_manifold_of_genus

SURFACES = {
    "ellipsoid": (datasets.ellipsoid, 0),
    "torus": (datasets.torus, 1),
    "double_torus": (datasets.double_torus, 2),
}


def _key(faces):
    return set(map(tuple, np.sort(faces, axis=1).tolist()))


@pytest.fixture(scope="module", params=list(SURFACES))
def reconstruction(request):
    """One 15,000-point sample per genus (dense case), reconstructed once per module."""
    make, genus = SURFACES[request.param]
    surface = make()
    points = surface.sample(15000, seed=1).points
    result = crust3d.crust(points, return_stages=True)
    return request.param, surface, genus, points, result


def test_crust_is_a_closed_oriented_manifold_of_the_right_genus(reconstruction):
    name, _, genus, points, result = reconstruction
    assert_closed_manifold_of_genus(points, result.faces, genus, name)


def test_crust_lies_close_to_the_true_surface(reconstruction):
    name, surface, _, points, result = reconstruction
    assert_close_to_surface(surface, points, result.faces, name)


def test_stages_shrink_and_the_output_is_made_of_candidates(reconstruction):
    name, _, _, points, result = reconstruction
    c = result.counts
    assert c["candidates"] >= c["normal_filter"] >= c["trim"] >= c["manifold"] > 0, c
    assert c["poles"] > 0
    assert _key(result.filtered) <= _key(result.candidates)
    assert _key(result.trimmed) <= _key(result.filtered)
    # The surface has about 2 n triangles (Euler: F = 2V - 2 chi); candidates are more.
    assert c["candidates"] > len(points) * 2 * 0.995
    if result.extraction.n_pinch_rounds == 0:
        assert _key(result.faces) <= _key(result.trimmed)


def test_candidates_have_sample_vertices_only_and_are_delaunay():
    """Crust triangles have circumspheres empty of samples (they are Delaunay triangles of the samples)."""
    points = datasets.ellipsoid().sample(1500, seed=2).points
    points = points - points.mean(axis=0)
    p = poles(points)
    faces, n_poles = crust3d.crust_candidates(points, p)
    assert faces.min() >= 0 and faces.max() < len(points)
    assert n_poles <= 2 * len(points)
    tri = voronoi.delaunay(points)
    delaunay_faces, _ = delaunay_triangles(tri)
    assert len(_key(faces) - _key(delaunay_faces)) <= 0.001 * len(faces)


def test_pole_set_merges_near_duplicates():
    points = datasets.torus().sample(2000, seed=3).points
    points = points - points.mean(axis=0)
    p = poles(points)
    merged = crust3d.pole_set(points, p, merge_tol=1e-3)
    diagonal = np.linalg.norm(points.max(axis=0) - points.min(axis=0))
    # One representative per cluster of poles chained within the tolerance:
    # representatives of different clusters are farther apart than that.
    assert len(cKDTree(merged).query_pairs(0.999e-3 * diagonal)) == 0
    assert np.all(np.isfinite(merged))
    # Nothing is lost but near-duplicates: every pole is near a kept one.
    every = np.vstack([p.plus, p.minus])
    every = every[np.isfinite(every).all(axis=1)]
    near_sample = cKDTree(points).query(every)[0] <= 1e-3 * diagonal
    assert cKDTree(merged).query(every[~near_sample])[0].max() < 0.1 * diagonal
    assert len(merged) < 2 * len(points)
    assert cKDTree(points).query(merged)[0].min() > 1e-3 * diagonal


def test_normal_filter_keeps_tangent_triangles_and_drops_steep_ones():
    pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1.0]])
    normals = np.tile([0, 0, 1.0], (4, 1))
    keep = crust3d.filter_by_normals(pts, np.array([[0, 1, 2], [0, 1, 3]]), normals, np.pi / 8)
    assert keep.tolist() == [True, False]
    # Sign of the pole vectors does not matter.
    assert crust3d.filter_by_normals(pts, np.array([[0, 1, 2]]), -normals, np.pi / 8).tolist() == [True]


def test_normal_filter_angle_rule():
    """theta at the largest-angle corner, 3 theta / 2 at the others."""
    pts = np.array([[0, 0, 0], [2, 0, 0], [0, 2, 0]], float)    # right angle at vertex 0
    theta = np.radians(20)
    tilt = lambda deg: [np.sin(np.radians(deg)), 0, np.cos(np.radians(deg))]
    face = np.array([[0, 1, 2]])
    ok = lambda n0, n1: crust3d.filter_by_normals(pts, face, np.array([n0, n1, [0, 0, 1]]), theta)[0]
    assert ok(tilt(19), tilt(29))         # within theta at 0, within 1.5 theta at 1
    assert not ok(tilt(21), tilt(0))      # beyond theta at the largest angle
    assert not ok(tilt(0), tilt(31))      # beyond 1.5 theta elsewhere


def test_result_does_not_depend_on_input_order():
    points = datasets.torus().sample(3000, seed=2).points
    faces = crust3d.crust(points)
    perm = np.random.default_rng(0).permutation(len(points))
    mapped = perm[crust3d.crust(points[perm])]
    assert _key(mapped) == _key(faces)
    assert mesh.is_closed(faces) and mesh.euler_characteristic(faces) == 0


def test_options_switch_stages_off():
    points = datasets.ellipsoid().sample(2000, seed=3).points
    raw = crust3d.crust(points, normal_filter=False, trim=False, extract_manifold=False)
    stages = crust3d.crust(points, return_stages=True)
    assert _key(raw) == _key(stages.candidates)


@pytest.mark.parametrize("bad, message", [
    (np.random.default_rng(0).normal(size=(4, 3)), "at least 5"),
    (np.c_[np.random.default_rng(0).normal(size=(50, 2)), np.zeros(50)], "coplanar"),
    (np.repeat(np.random.default_rng(0).normal(size=(25, 3)), 2, axis=0), "duplicate"),
    (np.full((10, 3), np.nan), "NaN|finite"),
])
def test_bad_input_is_refused_clearly(bad, message):
    with pytest.raises(ValueError, match=message):
        crust3d.crust(bad)


def test_open_sample_is_walked_not_leaked():
    """An ellipsoid with a cap cut off: the flood fill would leak, the walk stops at the hole."""
    points = datasets.ellipsoid().sample(4000, seed=4).points
    points = points[points[:, 0] < 1.2]
    result = crust3d.crust(points, return_stages=True)
    faces = result.faces
    assert result.extraction.method == "walk"
    assert result.extraction.flood_used_fraction < 0.9
    assert mesh.is_edge_manifold(faces) and mesh.is_oriented(faces)
    assert len(mesh.boundary_loops(faces)) == 1 and mesh.euler_characteristic(faces) == 1
    assert np.unique(faces).size >= 0.95 * len(points)
