"""Ball pivoting (Bernardini et al. 1999): properties on samples of closed surfaces."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from surfrec_edu import datasets
from surfrec_edu.foundations import mesh
from surfrec_edu.curves import alpha_shapes
from surfrec_edu.implicit import ball_pivoting as bp
from surface_checks import assert_close_to_surface, assert_closed_manifold_of_genus

SURFACES = {
    "ellipsoid": (datasets.ellipsoid, 0, 3000),
    "torus": (datasets.torus, 1, 3000),
    "double_torus": (datasets.double_torus, 2, 5000),
}


@pytest.fixture(scope="module", params=list(SURFACES))
def reconstruction(request):
    """One dense even sample per genus, with exact normals, reconstructed once."""
    make, genus, n = SURFACES[request.param]
    surface = make()
    points, normals = surface.sample(n, seed=1)
    result = bp.ball_pivoting(points, normals=normals, return_details=True)
    return request.param, surface, genus, points, normals, result


def test_dense_samples_give_closed_oriented_manifolds_of_the_right_genus(reconstruction):
    name, _, genus, points, _, result = reconstruction
    assert mesh.is_edge_manifold(result.faces), name
    assert mesh.is_oriented(result.faces), name
    assert np.unique(result.faces).size >= 0.95 * len(points), name
    # On these dense, even samples the balls close the whole surface.
    assert_closed_manifold_of_genus(points, result.faces, genus, name, min_used=0.95)


def test_output_is_close_to_the_true_surface(reconstruction):
    name, surface, _, points, _, result = reconstruction
    assert_close_to_surface(surface, points, result.faces, name, fraction=0.01)


def test_every_triangle_has_an_empty_ball_touching_its_vertices(reconstruction):
    name, _, _, points, _, result = reconstruction
    corners = points[result.faces]                                   # (m, 3, 3)
    distance = np.linalg.norm(corners - result.centers[:, None, :], axis=2)
    assert np.allclose(distance, result.face_radius[:, None], rtol=1e-6), name
    nearest, _ = cKDTree(points).query(result.centers)
    assert np.all(nearest >= result.face_radius * (1 - 1e-6)), name


def test_triangles_face_the_way_the_normals_point(reconstruction):
    name, _, _, points, normals, result = reconstruction
    face_normals = mesh.face_normals(points, result.faces)
    for corner in range(3):
        dots = np.einsum("ij,ij->i", face_normals, normals[result.faces[:, corner]])
        assert np.all(dots > 0), name
    # ... and every ball sits on the outer side of its triangle.
    lift = np.einsum("ij,ij->i", face_normals, result.centers - points[result.faces[:, 0]])
    assert np.all(lift > 0), name


def test_every_triangle_is_in_the_alpha_complex_of_its_radius(reconstruction):
    """Bernardini et al.'s observation: BPA triangles belong to the alpha complex."""
    name, _, _, points, _, result = reconstruction
    filtration = alpha_shapes.alpha_filtration(points)
    value = {tuple(t): a for t, a in zip(np.sort(filtration.triangles, axis=1).tolist(),
                                          filtration.triangle_alpha)}
    for face, rho in zip(np.sort(result.faces, axis=1).tolist(), result.face_radius):
        assert tuple(face) in value, (name, face)           # a Delaunay triangle
        assert value[tuple(face)] <= rho * (1 + 1e-9), (name, face)


def test_estimated_normals_also_give_a_good_manifold():
    points, _ = datasets.torus().sample(3000, seed=2)
    faces = bp.ball_pivoting(points)
    assert mesh.is_edge_manifold(faces) and mesh.is_oriented(faces)
    assert np.unique(faces).size >= 0.95 * len(points)
    # The estimated normals were oriented outward, so is the mesh.
    assert mesh.signed_volume(points, faces) > 0


def test_larger_radii_only_add_triangles_to_what_the_first_made():
    points, normals = datasets.ellipsoid().sample(1500, seed=3, even=False)
    s = bp.sample_spacing(points)
    small = bp.ball_pivoting(points, radii=[1.0 * s], normals=normals)
    both = bp.ball_pivoting(points, radii=[1.0 * s, 2.5 * s], normals=normals)
    as_set = lambda f: {tuple(r) for r in np.sort(f, axis=1).tolist()}  # noqa: E731
    assert as_set(small) < as_set(both)
    assert len(mesh.boundary_loops(small)) > len(mesh.boundary_loops(both))
    assert np.unique(both).size > np.unique(small).size


def test_a_radius_too_small_leaves_holes():
    points, normals = datasets.ellipsoid().sample(1500, seed=4)
    s = bp.sample_spacing(points)
    faces = bp.ball_pivoting(points, radii=[0.55 * s], normals=normals)
    assert mesh.is_edge_manifold(faces)
    assert np.unique(faces).size < 0.5 * len(points)
    assert not mesh.is_closed(faces)


def test_an_undersampled_patch_is_a_hole_not_a_bridge():
    surface = datasets.ellipsoid()
    points, normals = surface.sample(3000, seed=5)
    cap = points[:, 0] > 1.2                          # cut the cap off the long end
    kept, kept_normals = points[~cap], normals[~cap]
    radii = bp.default_radii(kept)
    faces = bp.ball_pivoting(kept, radii=radii, normals=kept_normals)
    assert mesh.is_edge_manifold(faces) and mesh.is_oriented(faces)
    loops = mesh.boundary_loops(faces)
    assert len(loops) >= 1
    # No edge is longer than the largest ball's diameter: the hole stays open.
    lengths = np.linalg.norm(kept[mesh.edges(faces)[:, 0]] - kept[mesh.edges(faces)[:, 1]], axis=1)
    assert lengths.max() <= 2 * radii[-1] * (1 + 1e-9)
    # The largest boundary loop runs around the cut, near x = 1.2.
    longest = max(loops, key=len)
    assert np.all(kept[longest, 0] > 1.0)


def test_first_contact_is_where_the_ball_first_touches():
    rng = np.random.default_rng(6)
    rho, r_c = 1.0, 0.6
    m, u, v = np.zeros(3), np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0])
    candidates = rng.uniform(-1.8, 1.8, size=(200, 3))
    angles = bp.first_contact(m, u, v, r_c, rho, candidates)

    def centre(t):
        return m + r_c * (np.cos(t)[..., None] * u + np.sin(t)[..., None] * v)

    hit = np.isfinite(angles)
    assert hit.any() and (~hit).any()
    inside_at_start = np.linalg.norm(candidates - centre(np.array(0.0)), axis=1) < rho
    touched = hit & ~inside_at_start
    # At its contact angle the ball's sphere passes through the candidate ...
    d = np.linalg.norm(candidates[touched] - centre(angles[touched]), axis=1)
    assert np.allclose(d, rho, atol=1e-9)
    # ... and before it, on a fine grid of angles, the candidate was outside.
    grid = np.linspace(0, 2 * np.pi, 721)
    dist = np.linalg.norm(candidates[:, None, :] - centre(grid)[None], axis=2)  # (k, 721)
    before = grid[None, :] < angles[:, None] - 1e-6
    assert np.all(dist[touched][before[touched]] >= rho - 1e-9)
    # Candidates never reached stay outside the ball all the way round.
    assert np.all(dist[~hit] >= rho - 1e-9)


def test_pivot_circle_2d_goes_round_a_dense_closed_curve():
    points, normals, _ = datasets.ellipse(2.0, 1.0).sample(120)
    roll = bp.pivot_circle_2d(points, 0.15, normals)
    assert len(roll.edges) == len(points)
    assert set(roll.edges.ravel().tolist()) == set(range(len(points)))
    nearest, _ = cKDTree(points).query(roll.centers)
    assert np.all(nearest >= 0.15 * (1 - 1e-6))
    # Each edge joins consecutive samples along the curve.
    step = np.abs(np.diff(roll.edges, axis=1).ravel()) % (len(points) - 1)
    assert np.all((step == 1) | (step == 0))


def test_pivot_circle_2d_stops_at_a_gap_wider_than_the_circle():
    points, normals, _ = datasets.ellipse(2.0, 1.0).sample(120)
    keep = np.ones(len(points), dtype=bool)
    keep[40:50] = False                                   # a gap of 11 spacings
    roll = bp.pivot_circle_2d(points[keep], 0.15, normals[keep], start=60)
    assert 0 < len(roll.edges) < keep.sum()


def test_deterministic():
    points, normals = datasets.torus().sample(800, seed=7)
    a = bp.ball_pivoting(points, normals=normals)
    b = bp.ball_pivoting(points, normals=normals)
    assert np.array_equal(a, b)


def test_default_radii_follow_the_sample_spacing():
    points, _ = datasets.ellipsoid().sample(1000, seed=8)
    radii = bp.default_radii(points)
    assert np.all(np.diff(radii) > 0)
    assert np.allclose(radii / bp.sample_spacing(points), bp.DEFAULT_RADIUS_FACTORS)
    assert np.allclose(bp.default_radii(points * 3.0), 3.0 * radii)


def test_ball_centers_are_at_distance_rho_on_the_chosen_side():
    rng = np.random.default_rng(9)
    a, b, c = (rng.normal(size=(50, 3)) * 0.3 for _ in range(3))
    up = rng.normal(size=(50, 3))
    centers = bp.ball_centers(a, b, c, 1.0, up)
    ok = ~np.isnan(centers[:, 0])
    assert ok.any()
    for p in (a, b, c):
        assert np.allclose(np.linalg.norm(centers[ok] - p[ok], axis=1), 1.0)
    normal = np.cross(b - a, c - a)
    side = np.sign(np.einsum("ij,ij->i", normal, up))
    lift = np.einsum("ij,ij->i", normal, centers - a)
    assert np.all(side[ok] * lift[ok] >= 0)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(points=np.zeros((5, 2))), "columns"),
        (dict(points=[[0, 0, 0], [1, 0, 0]]), "at least 3"),
        (dict(points=[[0, 0, 0], [1, 0, 0], [np.nan, 0, 1]]), "NaN"),
        (dict(points=[[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0]]), "duplicate"),
        (dict(radii=[-1.0]), "positive"),
        (dict(radii=[0.2, 0.1]), "increasing"),
        (dict(radii=[np.nan]), "positive and finite"),
        (dict(normals=np.zeros((4, 3))), "zero-length"),
        (dict(normals=np.full((4, 3), np.nan)), "NaN"),
        (dict(normals=np.ones((3, 3))), "one row per point"),
        (dict(normals=None), "too few points"),
    ],
)
def test_bad_input_gets_a_clear_error(kwargs, match):
    args = dict(points=np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1.0]]),
                radii=None, normals=np.tile([0, 0, 1.0], (4, 1)))
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        bp.ball_pivoting(args["points"], radii=args["radii"], normals=args["normals"])


def test_text_radii_are_a_type_error():
    with pytest.raises(TypeError, match="radii"):
        bp.ball_pivoting(np.eye(3) + 1.0, radii="big", normals=np.eye(3))


def test_plot_circle_roll_draws_the_edges_found_so_far():
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    from surfrec_edu.course import plotting

    points, normals, _ = datasets.ellipse(2.0, 1.0).sample(60)
    roll = bp.pivot_circle_2d(points, 0.3, normals)
    ax = plotting.plot_circle_roll(points, roll, steps=10)
    lines = [c for c in ax.collections if isinstance(c, LineCollection)]
    assert len(lines) == 1 and len(lines[0].get_segments()) == 10
    with pytest.raises(ValueError, match="circles"):
        plotting.plot_circle_roll(points, roll, circles="some")
    plt.close("all")
