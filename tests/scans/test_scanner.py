"""Tests of surfrec_edu.scanner: the simulated orthographic range scanner."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from surfrec_edu import datasets
from surfrec_edu.foundations import mesh
from surfrec_edu.scans.range_images import RangeImage, rigid_pose, triangulate
from surfrec_edu.scans.scanner import rasterize_mesh, scan_grid, simulate_range_scan, trace_implicit

SURFACES = {
    "sphere": datasets.sphere(),
    "ellipsoid": datasets.ellipsoid(),
    "torus": datasets.torus(),
    "double_torus": datasets.double_torus(),
}

POSE = rigid_pose(Rotation.from_euler("xyz", [50, -20, 35], degrees=True).as_matrix(), [0.3, -0.2, 0.5])


def brute_force_first_hits(vertices, faces, origins, direction):
    """Moller-Trumbore against every triangle: the nearest hit of each ray (slow, exact)."""
    a, b, c = (vertices[faces[:, j]] for j in range(3))
    e1, e2 = b - a, c - a
    pvec = np.cross(direction, e2)
    det = np.einsum("ij,ij->i", e1, pvec)
    ok = np.abs(det) > 1e-14
    hits = np.full((len(origins), 3), np.nan)
    for i, o in enumerate(origins):
        tvec = o - a
        with np.errstate(divide="ignore", invalid="ignore"):
            u = np.einsum("ij,ij->i", tvec, pvec) / det
            q = np.cross(tvec, e1)
            v = (q @ direction) / det
            t = np.einsum("ij,ij->i", e2, q) / det
        inside = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)
        if inside.any():
            hits[i] = o + t[inside].min() * direction
    return hits


@pytest.mark.parametrize("name", SURFACES)
def test_scan_points_lie_on_the_surface_and_face_the_scanner(name):
    surface = SURFACES[name]
    scan = simulate_range_scan(surface, shape=(48, 48), pose=POSE)
    assert isinstance(scan, RangeImage) and scan.shape == (48, 48)
    np.testing.assert_array_equal(scan.pose, POSE)
    np.testing.assert_array_equal(scan.view_direction, [0, 0, -1])
    world = scan.world_points()
    assert len(world) > 100
    assert np.abs(surface.implicit(world)).max() < 1e-9 * surface.scale
    # what a scanner sees faces it: the outward normal points against the line of sight
    sight = POSE[:3, :3] @ scan.view_direction
    assert (surface.normal(world) @ sight <= 1e-9).all()


@pytest.mark.parametrize("name", SURFACES)
def test_scan_sees_the_first_hit(name):
    """No point of the surface lies on a line of sight between the scanner and the hit."""
    surface = SURFACES[name]
    scan = simulate_range_scan(surface, shape=(24, 24), pose=POSE)
    p = scan.valid_points()
    heights = np.linspace(0.0, 1.0, 400)[1:, None] * surface.scale * 2
    # points above each hit along +z of the scan frame, mapped to the world
    above = p[None, :, :] + heights[:, :, None] * np.array([0.0, 0.0, 1.0])
    world = above @ POSE[:3, :3].T + POSE[:3, 3]
    assert (surface.implicit(world) > 0).all()


def test_sphere_and_torus_against_closed_forms():
    scan = simulate_range_scan(datasets.sphere(), shape=(31, 31))
    x, y = scan.points[..., 0], scan.points[..., 1]
    seen = x**2 + y**2 < 1 - 1e-9
    # every line of sight through the disc hits; the height is the closed form
    inside = np.hypot(*np.meshgrid(*scan_grid(np.array([[-1, -1, -1], [1, 1, 1.0]]), shape=(31, 31)))) < 0.999
    np.testing.assert_array_equal(scan.valid, inside)
    np.testing.assert_allclose(scan.points[seen, 2], np.sqrt(1 - x[seen] ** 2 - y[seen] ** 2), atol=1e-12)
    torus = datasets.torus(1.0, 0.4)
    scan = simulate_range_scan(torus, shape=(41, 41))
    x, y, z = np.moveaxis(scan.points, -1, 0)
    gx, gy = np.meshgrid(*scan_grid(torus.bounds, shape=(41, 41)))
    rho = np.hypot(gx, gy)
    assert not scan.valid[np.abs(rho - 1.0) > 0.4 + 1e-9].any()         # the hole and the outside are empty
    assert scan.valid[np.abs(rho - 1.0) < 0.4 - 1e-9].all()
    np.testing.assert_allclose(z[scan.valid], np.sqrt(0.16 - (rho[scan.valid] - 1.0) ** 2), atol=1e-9)


def test_grid_geometry():
    scan = simulate_range_scan(datasets.sphere(), shape=(20, 30), pixel_size=0.05)
    x, y = scan.points[..., 0], scan.points[..., 1]
    valid = scan.valid
    cols = np.nonzero(valid)[1]
    rows = np.nonzero(valid)[0]
    # columns run along +x, rows along +y, one pixel_size apart, centred on the sphere
    np.testing.assert_allclose(x[valid], (cols - 14.5) * 0.05, atol=1e-12)
    np.testing.assert_allclose(y[valid], (rows - 9.5) * 0.05, atol=1e-12)
    # the default pixel size fits the bounding box with a margin: the border stays empty
    scan = simulate_range_scan(datasets.ellipsoid(), shape=(40, 60))
    assert scan.valid.any() and not scan.valid[[0, -1]].any() and not scan.valid[:, [0, -1]].any()


def test_noise_is_along_the_line_of_sight():
    clean = simulate_range_scan(datasets.sphere(), shape=(60, 60))
    noisy = simulate_range_scan(datasets.sphere(), shape=(60, 60), noise=0.01, seed=4)
    np.testing.assert_array_equal(noisy.valid, clean.valid)
    np.testing.assert_allclose(noisy.points[..., :2][noisy.valid], clean.points[..., :2][clean.valid])
    dz = (noisy.points[..., 2] - clean.points[..., 2])[clean.valid]
    n = dz.size
    assert abs(dz.mean()) < 4 * 0.01 / np.sqrt(n)
    assert abs(dz.std() / 0.01 - 1) < 4 / np.sqrt(2 * n)
    again = simulate_range_scan(datasets.sphere(), shape=(60, 60), noise=0.01, seed=4)
    np.testing.assert_array_equal(again.points, noisy.points)
    other = simulate_range_scan(datasets.sphere(), shape=(60, 60), noise=0.01, seed=5)
    assert not np.allclose(other.points[other.valid], noisy.points[noisy.valid])


def test_dropout_fraction():
    clean = simulate_range_scan(datasets.torus(), shape=(80, 80))
    dropped = simulate_range_scan(datasets.torus(), shape=(80, 80), dropout=0.3, seed=1)
    assert not (dropped.valid & ~clean.valid).any()
    n = clean.valid.sum()
    lost = 1 - dropped.valid.sum() / n
    assert abs(lost - 0.3) < 4 * np.sqrt(0.3 * 0.7 / n)


def test_grazing_angle_dropout():
    limit = np.deg2rad(60)
    sphere = datasets.sphere()
    scan = simulate_range_scan(sphere, shape=(60, 60), max_angle=limit)
    full = simulate_range_scan(sphere, shape=(60, 60))
    cosines = sphere.normal(full.valid_points())[:, 2]
    kept = scan.valid[full.valid]
    assert (cosines[kept] >= np.cos(limit) - 1e-9).all()
    assert (cosines[~kept] < np.cos(limit) + 1e-9).all()
    assert 0 < (~kept).sum() < kept.sum()


def test_mesh_scan_matches_brute_force_ray_casting():
    vertices, faces = mesh.torus_mesh(1.0, 0.4, n=24, m=12)
    scan = simulate_range_scan((vertices, faces), shape=(20, 20), pose=POSE)
    x, y = scan_grid((vertices - POSE[:3, 3]) @ POSE[:3, :3], shape=(20, 20))
    gx, gy = np.meshgrid(x, y)
    origins = np.stack([gx, gy, np.full_like(gx, 10.0)], -1).reshape(-1, 3)
    local = (vertices - POSE[:3, 3]) @ POSE[:3, :3]
    expected = brute_force_first_hits(local, faces, origins, np.array([0.0, 0.0, -1.0])).reshape(20, 20, 3)
    hit = np.isfinite(expected[..., 0])
    assert hit.sum() > 50
    # cells whose line of sight passes exactly through an edge may go either way; there are none here
    np.testing.assert_array_equal(scan.valid, hit)
    np.testing.assert_allclose(scan.points[hit], expected[hit], atol=1e-12)


def test_mesh_scan_of_a_sphere_mesh():
    vertices, faces = mesh.sphere_mesh(3)
    scan = simulate_range_scan((vertices, faces), shape=(50, 50), max_angle=np.deg2rad(80))
    p = scan.valid_points()
    assert mesh.point_mesh_distance(p, vertices, faces).max() < 1e-12
    assert (p[:, 2] > 0).all()
    verts, tris = triangulate(scan)
    assert (mesh.face_normals(verts, tris) @ scan.view_direction < 0).all()


def test_rasterize_mesh_keeps_the_nearest_layer():
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])
    vertices = np.concatenate([np.c_[square, np.zeros(4)], np.c_[square, np.ones(4)]])
    faces = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])
    x = y = np.linspace(0.1, 0.9, 5)
    depth, face = rasterize_mesh(vertices, faces, x, y)
    np.testing.assert_array_equal(depth, 1.0)
    assert set(face.ravel()) <= {2, 3}


def test_trace_implicit_misses_are_nan():
    hits = trace_implicit(datasets.sphere(), np.array([[0, 0, 5.0], [3, 0, 5.0]]), np.array([0, 0, -1.0]))
    np.testing.assert_allclose(hits[0], [0, 0, 1])
    assert np.isnan(hits[1]).all()


@pytest.mark.parametrize("kwargs,error,match", [
    ({"noise": -1}, ValueError, "noise"),
    ({"dropout": 1.0}, ValueError, "dropout"),
    ({"max_angle": 0}, ValueError, "max_angle"),
    ({"shape": (1, 5)}, ValueError, "shape"),
    ({"pixel_size": -0.1}, ValueError, "pixel_size"),
    ({"pose": np.diag([2.0, 1, 1, 1])}, ValueError, "rigid"),
])
def test_bad_arguments(kwargs, error, match):
    with pytest.raises(error, match=match):
        simulate_range_scan(datasets.sphere(), **kwargs)


def test_bad_surfaces():
    with pytest.raises(TypeError, match="analytic surface"):
        simulate_range_scan("sphere")
    with pytest.raises(ValueError, match="sees nothing"):
        simulate_range_scan(datasets.sphere(), shape=(2, 2), pixel_size=10.0)  # rays pass by it


# ---------------------------------------------------------------- regressions (issue #7)

def test_a_mesh_between_the_pixel_centres_is_seen_nowhere():
    """A triangle no pixel centre falls in used to raise IndexError inside the z-buffer."""
    vertices = np.array([[0.1, 0.1, 0.0], [0.4, 0.1, 0.0], [0.1, 0.4, 0.0]])
    depth, face = rasterize_mesh(vertices, [[0, 1, 2]], np.array([0.0, 1.0]), np.array([0.0, 1.0]))
    assert np.isnan(depth).all() and (face == -1).all()
    tiny = mesh.tetrahedron_mesh()
    with pytest.raises(ValueError, match="sees nothing"):
        simulate_range_scan((tiny.vertices * 1e-200, tiny.faces), shape=(8, 8))


@pytest.mark.parametrize("x, message", [
    (np.zeros(0), "at least 1"), (np.array([np.nan, 1.0]), "NaN"), (np.zeros((2, 2)), "1-D"),
    (np.array([1.0, 0.0]), "increasing"), ("ab", "1-D")])
def test_rasterize_mesh_checks_its_grid(x, message):
    v, f = mesh.tetrahedron_mesh()
    with pytest.raises(ValueError, match=message):
        rasterize_mesh(v, f, x, np.arange(3.0))
    with pytest.raises(ValueError, match="refers to vertex"):
        rasterize_mesh(v, f + 10, np.arange(3.0), np.arange(3.0))


@pytest.mark.parametrize("direction, message", [
    ([0.0, 0.0, 0.0], "zero vector"), ([np.nan, 0, -1], "NaN"), ([0, -1], r"shape \(3,\)"),
    ("down", "array of numbers")])
def test_trace_implicit_checks_the_direction(direction, message):
    with pytest.raises((ValueError, TypeError), match=message):
        trace_implicit(datasets.sphere(), [[0.0, 0.0, 3.0]], direction)
    with pytest.raises(ValueError, match="NaN"):
        trace_implicit(datasets.sphere(), [[0.0, np.nan, 3.0]], [0, 0, -1])


@pytest.mark.parametrize("shape", [(8.5, 8), (8.0, 8), (True, 8), "ab", (8,), (8, 8, 8), (1, 8)])
def test_scan_shape_must_be_two_integers(shape):
    with pytest.raises(ValueError, match="shape must be two integers"):
        simulate_range_scan(datasets.sphere(), shape=shape)


def test_huge_scan_grids_and_tiny_pixels_are_refused_before_allocating():
    with pytest.raises(ValueError, match="MAX_CELLS"):
        simulate_range_scan(datasets.sphere(), shape=(10**6, 10**6))
    with pytest.raises(ValueError, match="too small to separate"):
        simulate_range_scan(datasets.sphere(), shape=(4, 4), pixel_size=1e-300,
                            pose=rigid_pose(np.eye(3), [5.0, 0.0, 0.0]))
    assert simulate_range_scan(datasets.sphere(), shape=(np.int64(4), 4)).shape == (4, 4)


def test_a_fine_grid_on_a_huge_mesh_overflows_quietly():
    """Pixel indices of far corners overflowed to inf with a RuntimeWarning; they clip to the grid."""
    v, f = mesh.octahedron_mesh()
    depth, face = rasterize_mesh(v * 1e9, f, np.arange(4) * 1e-300, np.arange(4) * 1e-300)
    assert np.isfinite(depth).all() and (face >= 0).all()     # the grid lies inside one face


def test_triangles_seen_edge_on_are_skipped_quietly():
    """A face parallel to the lines of sight has infinite barycentric weights: inf - inf warned."""
    v, f = mesh.sphere_mesh(1)
    flip = np.array([[1.0, 0, 0, 0], [0, -1, 0, 0], [0, 0, -1, 1], [0, 0, 0, 1]])
    scan = simulate_range_scan((v, f), pose=flip, shape=(8, 8))
    world = scan.world_points()
    assert len(world) and mesh.point_mesh_distance(world, v, f).max() < 1e-9
    wall = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 0.0, 1.0]])   # edge-on along z
    depth, face = rasterize_mesh(wall, [[0, 1, 2]], np.linspace(0, 1, 5), np.array([-0.5, 0.0, 0.5]))
    assert np.isnan(depth).all() and (face == -1).all()


def test_a_subnormal_direction_component_does_not_overflow():
    """A pose with entries like 4e-309 made 1 / direction overflow (RuntimeWarning)."""
    surface = datasets.ellipsoid()
    origins = np.array([[0.0, 0.0, 3.0], [0.2, 0.1, 3.0]])
    hits = trace_implicit(surface, origins, [0.0, 4.45e-309, -1.0])
    np.testing.assert_allclose(hits, trace_implicit(surface, origins, [0.0, 0.0, -1.0]), atol=1e-12)
    pose = np.diag([-1.0, 1.0, -1.0, 1.0])
    pose[1, 2] = pose[2, 1] = 4.45e-309
    assert simulate_range_scan(surface, pose=pose, shape=(8, 8)).valid.any()
