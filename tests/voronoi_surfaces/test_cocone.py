"""The cocone (Amenta, Choi, Dey, Leekha 2002): properties on dense samples of closed surfaces."""

import numpy as np
import pytest

from surfrec_edu import datasets
from surfrec_edu.foundations import mesh, voronoi
from surfrec_edu.voronoi_surfaces import cocone as cc
from surfrec_edu.curves.medial_axis import poles
from datafiles import data_file
from surface_checks import assert_close_to_surface, assert_closed_manifold_of_genus

SURFACES = {
    "ellipsoid": (datasets.ellipsoid, 0),
    "torus": (datasets.torus, 1),
    "double_torus": (datasets.double_torus, 2),
}


@pytest.fixture(scope="module", params=list(SURFACES))
def reconstruction(request):
    """One 15,000-point sample per genus, reconstructed once per module."""
    make, genus = SURFACES[request.param]
    surface = make()
    points = surface.sample(15000, seed=1).points
    result = cc.cocone(points, return_stages=True)
    return request.param, surface, genus, points, result


# (dense 15k-point case, shared module fixture)
def test_cocone_is_a_closed_oriented_manifold_of_the_right_genus(reconstruction):
    name, _, genus, points, result = reconstruction
    assert_closed_manifold_of_genus(points, result.faces, genus, name)


# (dense 15k-point case, shared module fixture)
def test_cocone_lies_close_to_the_true_surface(reconstruction):
    name, surface, _, points, result = reconstruction
    assert_close_to_surface(surface, points, result.faces, name)


# (dense 15k-point case, shared module fixture)
def test_candidates_contain_the_output(reconstruction):
    _, _, _, points, result = reconstruction
    key = lambda f: set(map(tuple, np.sort(f, axis=1).tolist()))
    faces, candidates = key(result.faces), key(result.candidates)
    # Only the pinch repair of the extraction may add non-candidates.
    if result.extraction.n_pinch_rounds == 0:
        assert faces <= candidates
    assert len(faces - candidates) <= 0.001 * len(faces)
    assert len(result.candidates) < result.n_delaunay_triangles


def test_result_does_not_depend_on_input_order():
    points = datasets.torus().sample(3000, seed=2).points
    faces = cc.cocone(points)
    perm = np.random.default_rng(0).permutation(len(points))
    faces_perm = cc.cocone(points[perm])
    mapped = perm[faces_perm]                  # back to the original indices
    key = lambda f: set(map(tuple, np.sort(f, axis=1).tolist()))
    assert key(mapped) == key(faces)
    assert mesh.is_closed(faces) and mesh.euler_characteristic(faces) == 0


def test_without_extraction_returns_all_candidates():
    points = datasets.ellipsoid().sample(2000, seed=3).points
    stages = cc.cocone(points, return_stages=True)
    raw = cc.cocone(points, extract_manifold=False)
    assert np.array_equal(np.sort(raw, axis=1), np.sort(stages.candidates, axis=1))
    assert len(raw) >= len(stages.faces)


def test_segment_meets_cocone_against_dense_sampling():
    rng = np.random.default_rng(4)
    k, theta = 4000, np.pi / 8
    start = rng.normal(size=(k, 3))
    step = rng.normal(size=(k, 3))
    sites = rng.normal(size=(k, 3)) * 0.3
    normals = rng.normal(size=(k, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    ray = rng.random(k) < 0.3
    got = cc.segment_meets_cocone(start, step, sites, normals, theta, ray=ray)
    # Brute force: many points along each segment (rays cut far out).
    t = np.linspace(0, 1, 2001)
    t = np.where(ray[:, None], np.tan(t * (np.pi / 2 - 1e-3)) * 50, t[None, :])
    x = start[:, None] + t[..., None] * step[:, None] - sites[:, None]
    cos = np.abs(np.einsum("ktj,kj->kt", x, normals)) / np.linalg.norm(x, axis=2)
    dense = (cos <= np.sin(theta)).any(axis=1)
    # Dense sampling can only miss short hits: it never finds one that got misses.
    assert not np.any(dense & ~got)
    assert np.mean(got == dense) > 0.99
    assert 0.1 < got.mean() < 0.9              # both outcomes occur


def test_cocone_candidates_near_the_tangent_plane():
    """Candidate dual edges pass near each vertex's tangent plane (theta = pi/8)."""
    points = datasets.ellipsoid().sample(2000, seed=5).points
    points = points - points.mean(axis=0)
    tri = voronoi.delaunay(points)
    p = poles(points, tri=tri)
    mask, edges = cc.cocone_candidates(points, tri=tri, pole_data=p)
    assert 0 < mask.sum() < len(mask)
    # A triangle whose three vertex normals all lie within 60 degrees of its own
    # normal is usual for the candidates (they are nearly tangent).
    f = edges.facets[mask]
    q = points[f]
    normal = np.cross(q[:, 1] - q[:, 0], q[:, 2] - q[:, 0])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    cos = np.abs(np.einsum("mj,mkj->mk", normal, p.normal_plus[f]))
    assert np.mean(cos.min(axis=1) > 0.5) > 0.99


@pytest.mark.parametrize("bad, message", [
    (np.random.default_rng(0).normal(size=(4, 3)), "at least 5"),
    (np.c_[np.random.default_rng(0).normal(size=(50, 2)), np.zeros(50)], "coplanar"),
    (np.repeat(np.random.default_rng(0).normal(size=(25, 3)), 2, axis=0), "duplicate"),
    (np.full((10, 3), np.nan), "NaN|finite"),
])
def test_bad_input_is_refused_clearly(bad, message):
    with pytest.raises(ValueError, match=message):
        cc.cocone(bad)


@pytest.mark.parametrize("theta", [0.0, np.pi / 2, -1.0])
def test_bad_theta(theta):
    points = datasets.ellipsoid().sample(200, seed=0).points
    with pytest.raises(ValueError, match="theta"):
        cc.cocone(points, theta=theta)


def test_open_sample_gives_an_oriented_manifold():
    """An ellipsoid with a cap cut off (outside the guarantee): no crash, still a manifold.

    The cut lies on the convex hull, so hull triangles spanning it can be
    candidates and the output may close the hole; either way it is an
    edge-manifold, oriented surface on nearly all the samples.
    """
    points = datasets.ellipsoid().sample(4000, seed=4).points
    points = points[points[:, 0] < 1.2]
    result = cc.cocone(points, return_stages=True)
    faces = result.faces
    assert mesh.is_edge_manifold(faces) and mesh.is_oriented(faces)
    assert mesh.is_vertex_manifold(faces)
    assert np.unique(faces).size >= 0.95 * len(points)
    assert len(mesh.boundary_loops(faces)) <= 1


def test_the_open_bunny_gives_one_oriented_2_manifold():
    """The bunny's base is open: the extraction walks, and the repair must leave
    an edge- and vertex-manifold, oriented surface in one piece on the samples
    (the walk alone left pinched vertices)."""
    data_file("stanford_bunny/reconstruction/bun_zipper.ply")
    points = datasets.load_bunny().points
    result = cc.cocone(points, return_stages=True)
    faces = result.faces
    assert result.extraction.method == "walk"
    assert mesh.is_edge_manifold(faces) and mesh.is_vertex_manifold(faces)
    assert mesh.is_oriented(faces) and not mesh.is_closed(faces)
    assert mesh.connected_components(faces).max() == 0
    assert np.unique(faces).size >= 0.995 * len(points)
    # Repair only adds candidates to the walk and removes pinches.
    key = lambda f: set(map(tuple, np.sort(f, axis=1).tolist()))
    assert key(faces) <= key(result.candidates) | key(result.extraction.faces)
