"""Manifold extraction: sharp-edge pruning, the flood fill from infinity and the walk."""

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from surfrec_edu import datasets
from surfrec_edu.foundations import mesh, voronoi
from surfrec_edu.voronoi_surfaces import cocone, manifold


def _key(faces):
    return set(map(tuple, np.sort(faces, axis=1).tolist()))


@pytest.fixture(scope="module")
def convex():
    """A sample of a convex surface: its hull triangles are the true surface triangles."""
    points = datasets.ellipsoid().sample(1500, seed=0).points
    points = points - points.mean(axis=0)
    tri = voronoi.delaunay(points)
    faces, tets = manifold.delaunay_triangles(tri)
    return points, tri, faces, tets


def test_triangle_keys_ignore_corner_order():
    rng = np.random.default_rng(0)
    faces = rng.choice(1000, size=(500, 3), replace=True)
    shuffled = np.array([rng.permutation(f) for f in faces])
    assert np.array_equal(manifold.triangle_keys(faces, 1000), manifold.triangle_keys(shuffled, 1000))
    distinct = np.unique(np.sort(faces, axis=1), axis=0)
    assert len(np.unique(manifold.triangle_keys(distinct, 1000))) == len(distinct)


def test_delaunay_triangles_are_each_triangle_once(convex):
    points, tri, faces, tets = convex
    assert len(_key(faces)) == len(faces)
    # Every triangle of every tetrahedron is listed; hull triangles have one tetrahedron.
    every = tri.simplices[:, [[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]]].reshape(-1, 3)
    assert _key(every) == _key(faces)
    assert np.sum(tets[:, 1] < 0) == len(ConvexHull(points).simplices)


def test_dihedral_gaps_of_a_fan():
    """Triangles around the z axis at known angles: the largest gap is known."""
    angles = np.radians([0, 40, 100, 250])
    apex = np.c_[np.cos(angles), np.sin(angles), np.full(4, 0.5)]
    points = np.vstack([[0, 0, 0], [0, 0, 1], apex])
    faces = np.array([[0, 1, 2 + i] for i in range(4)])
    edges, gap, face_edges = manifold.edge_dihedral_gaps(points, faces)
    axis = np.flatnonzero((edges == [0, 1]).all(axis=1))[0]
    assert np.isclose(gap[axis], np.radians(150))         # from 100 to 250 degrees
    others = np.delete(gap, axis)
    assert np.allclose(others, 2 * np.pi)                  # single-triangle edges
    assert np.all(face_edges[:, :1] == axis)               # edge (f0, f1) of each face


def test_prune_keeps_a_smooth_closed_surface_and_removes_a_flap(convex):
    points, _, faces, tets = convex
    hull = faces[tets[:, 1] < 0]
    assert manifold.prune_sharp_edges(points, hull).all()
    # A flap: a triangle hanging off one hull edge, nearly folded onto the surface.
    a, b = hull[0, :2]
    outward = np.mean(points[hull[0]], axis=0)
    extra = np.vstack([points, 1.01 * outward + 0.01])
    flapped = np.vstack([hull, [[a, b, len(points)]]])
    keep = manifold.prune_sharp_edges(extra, flapped)
    assert not keep[-1] and keep[:-1].all()


def test_prune_eats_an_open_surface_from_its_rim(convex):
    points, _, faces, tets = convex
    hull = faces[tets[:, 1] < 0]
    cap = points[hull].mean(axis=1)[:, 0] > 0.8
    keep = manifold.prune_sharp_edges(points, hull[~cap])
    assert not keep.any()
    partial = manifold.prune_sharp_edges(points, hull[~cap], max_rounds=2)
    assert 0 < partial.sum() < (~cap).sum()


def test_flood_fill_of_a_convex_sample_gives_its_hull_oriented_outward(convex):
    points, tri, faces, tets = convex
    result = manifold.extract_manifold(tri, tets[:, 1] < 0)
    assert result.method == "flood" and result.used_fraction == 1.0
    assert _key(result.faces) == _key(faces[tets[:, 1] < 0])
    assert mesh.is_closed(result.faces) and mesh.is_oriented(result.faces)
    assert mesh.signed_volume(points, result.faces) > 0
    assert not result.outside.any()     # every tetrahedron is inside the hull


def test_candidates_as_triangles_and_unmatched_ones(convex):
    points, tri, faces, tets = convex
    hull = faces[tets[:, 1] < 0][:, ::-1]          # any corner order
    bogus = np.array([[0, 1, 2]]) if not {(0, 1, 2)} <= _key(faces) else np.zeros((0, 3), int)
    result = manifold.extract_manifold(tri, np.vstack([hull, bogus]))
    assert result.n_unmatched == len(bogus)
    assert _key(result.faces) == _key(hull)


def test_open_candidates_leak_the_flood_and_the_walk_stops_at_the_hole(convex):
    points, tri, faces, tets = convex
    hull_mask = tets[:, 1] < 0
    centre = points[faces].mean(axis=1)
    open_mask = hull_mask & (centre[:, 0] < 1.0)      # cut a cap off the ellipsoid's end
    flood = manifold.extract_manifold(tri, open_mask, method="flood")
    assert flood.used_fraction < 0.1                  # leaked: the documented limit
    auto = manifold.extract_manifold(tri, open_mask)
    assert auto.method == "walk"
    f = auto.faces
    assert mesh.is_edge_manifold(f) and mesh.is_oriented(f)
    assert len(mesh.boundary_loops(f)) == 1
    assert mesh.euler_characteristic(f) == 1          # a disc
    expected = _key(faces[open_mask])
    # Three rounds of pruning eat a few rings at the rim; without, the walk gets all.
    assert _key(f) <= expected and len(f) >= 0.85 * len(expected)
    exact = manifold.extract_manifold(tri, open_mask, method="walk", prune_rounds=0)
    assert _key(exact.faces) == expected and mesh.is_oriented(exact.faces)


def test_walk_matches_the_flood_on_closed_surfaces():
    points = datasets.torus().sample(3000, seed=1).points
    points = points - points.mean(axis=0)
    tri = voronoi.delaunay(points)
    mask, _ = cocone.cocone_candidates(points, tri=tri)
    flood = manifold.extract_manifold(tri, mask, method="flood")
    walk = manifold.extract_manifold(tri, mask, method="walk")
    assert mesh.is_closed(flood.faces) and mesh.euler_characteristic(flood.faces) == 0
    assert _key(walk.faces) == _key(flood.faces)
    # Same orientation too: identical directed edges.
    assert _directed(walk.faces) == _directed(flood.faces)


def _directed(f):
    return set(map(tuple, np.vstack([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]).tolist()))


def test_walk_ignores_the_orientation_of_its_input():
    o = mesh.octahedron_mesh()
    seed = o.faces[:1]
    a = manifold.walk_manifold(o.vertices, o.faces, seed)
    b = manifold.walk_manifold(o.vertices, o.faces[:, ::-1], seed)
    assert mesh.is_closed(a) and mesh.is_oriented(a)
    assert _directed(a) == _directed(b)
    assert _directed(seed) <= _directed(a)                  # the seed keeps its orientation
    flipped = manifold.walk_manifold(o.vertices, o.faces, seed[:, ::-1])
    assert _directed(flipped) == _directed(a[:, ::-1])      # the seed decides the side


def test_bad_arguments(convex):
    points, tri, faces, _ = convex
    with pytest.raises(ValueError, match="shape"):
        manifold.extract_manifold(tri, np.ones(3, dtype=bool))
    with pytest.raises(ValueError, match="method"):
        manifold.extract_manifold(tri, np.ones(len(faces), dtype=bool), method="magic")
    with pytest.raises(ValueError, match="max_gap"):
        manifold.prune_sharp_edges(points, faces[:5], max_gap=1.0)


def test_remove_pinched_fans_keeps_the_largest_fan():
    # Two fans at vertex 0: a three-triangle fan and a single triangle.
    faces = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 5, 6]])
    assert not mesh.is_vertex_manifold(faces)
    out = manifold.remove_pinched_fans(faces)
    assert mesh.is_vertex_manifold(out)
    assert _key(out) == _key(faces[:3])
    # A surface that is already manifold is returned unchanged.
    o = mesh.octahedron_mesh()
    assert np.array_equal(manifold.remove_pinched_fans(o.faces), o.faces)


def test_remove_pinched_fans_on_two_octahedra_touching_at_a_vertex():
    o = mesh.octahedron_mesh()
    top = int(np.argmax(o.vertices[:, 2]))
    second = o.faces + len(o.vertices)
    second[second == top + len(o.vertices)] = top        # glue the copies at one vertex
    faces = np.vstack([o.faces, second])
    out = manifold.remove_pinched_fans(faces)
    assert mesh.is_vertex_manifold(out) and mesh.is_edge_manifold(out)
    assert len(out) == len(faces) - 4                     # one fan of four triangles goes


def test_fill_gaps_closes_holes_from_the_candidates(convex):
    points, _, faces, tets = convex
    hull = manifold.extract_manifold(voronoi.delaunay(points), tets[:, 1] < 0).faces
    rng = np.random.default_rng(3)
    # Punch holes of one to a few triangles (removing neighbours of a triangle too).
    holes = rng.choice(len(hull), size=15, replace=False)
    centre = points[hull].mean(axis=1)
    gone = np.zeros(len(hull), dtype=bool)
    for h in holes:
        gone |= np.linalg.norm(centre - centre[h], axis=1) < 0.05
    holed = hull[~gone]
    assert not mesh.is_closed(holed)
    candidates = hull[rng.permutation(len(hull))][:, ::-1]   # any order and orientation
    filled = manifold.fill_gaps(points, holed, candidates)
    assert _key(filled) == _key(hull)
    assert mesh.is_closed(filled) and mesh.is_oriented(filled)
    assert _directed(filled) == _directed(hull)               # the surface's orientation kept
    assert np.array_equal(filled[:len(holed)], holed)         # only additions


def test_fill_gaps_refuses_folds_and_long_edges(convex):
    points, _, faces, tets = convex
    hull = manifold.extract_manifold(voronoi.delaunay(points), tets[:, 1] < 0).faces
    holed = hull[1:]
    # The missing triangle is nearly flat with its neighbours: a tiny max_turn refuses it.
    assert len(manifold.fill_gaps(points, holed, hull[:1], max_turn=1e-4)) == len(holed)
    assert len(manifold.fill_gaps(points, holed, hull[:1], max_edge=1e-6)) == len(holed)
    assert len(manifold.fill_gaps(points, holed, hull[:1])) == len(hull)
    # A candidate that would pinch an interior vertex (not an ear) is refused.
    a, b, c = hull[0]
    interior = np.setdiff1d(np.arange(len(points)), hull[0])
    far = interior[np.argmax(np.linalg.norm(points[interior] - points[a], axis=1))]
    pinch = manifold.fill_gaps(points, holed, [[a, b, far]], max_edge=np.inf, max_turn=3.0)
    assert len(pinch) == len(holed)
    with pytest.raises(ValueError, match="max_turn"):
        manifold.fill_gaps(points, holed, hull[:1], max_turn=4.0)
