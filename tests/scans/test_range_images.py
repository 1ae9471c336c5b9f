"""Tests of surfrec_edu.range_images: the RangeImage type, quaternions, the Stanford readers."""


import numpy as np
import plyfile
import pytest
from scipy.spatial.transform import Rotation

from surfrec_edu.foundations import io
from surfrec_edu.scans.range_images import (
    RangeImage,
    quaternion_to_matrix,
    read_stanford_conf,
    read_stanford_range_grid,
    rigid_pose,
)

from datafiles import data_file


def small_grid():
    grid = np.full((3, 4, 3), np.nan)
    grid[0, 1] = (1.0, 2.0, 3.0)
    grid[2, 3] = (-1.0, 0.5, 0.0)
    grid[1, 0] = (0.0, 0.0, 1.0)
    return grid


# ---------------------------------------------------------------------------
# quaternions and poses


def test_quaternion_examples():
    np.testing.assert_array_equal(quaternion_to_matrix([0, 0, 0, 1]), np.eye(3))
    s = np.sqrt(0.5)
    np.testing.assert_allclose(quaternion_to_matrix([0, 0, s, s]) @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(quaternion_to_matrix([1, 0, 0, 0]), np.diag([1, -1, -1]), atol=1e-15)


def test_quaternion_matches_scipy_and_is_normalised():
    q = np.random.default_rng(3).normal(size=(50, 4))
    R = quaternion_to_matrix(q)  # not unit length: normalised inside
    assert R.shape == (50, 3, 3)
    np.testing.assert_allclose(R, Rotation.from_quat(q).as_matrix(), atol=1e-14)  # scipy: scalar last
    np.testing.assert_allclose(np.einsum("nji,njk->nik", R, R), np.broadcast_to(np.eye(3), R.shape), atol=1e-14)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-14)
    np.testing.assert_allclose(quaternion_to_matrix(3 * q[0]), R[0], atol=1e-15)
    np.testing.assert_allclose(quaternion_to_matrix(-q[0]), R[0], atol=1e-15)  # q and -q: one rotation


@pytest.mark.parametrize("q,match", [
    ([0, 0, 0, 0], "zero quaternion"),
    ([0, 0, 1], "shape"),
    ([0, np.nan, 0, 1], "NaN"),
])
def test_quaternion_errors(q, match):
    with pytest.raises(ValueError, match=match):
        quaternion_to_matrix(q)


def test_rigid_pose():
    R = Rotation.from_euler("xyz", [10, 20, 30], degrees=True).as_matrix()
    pose = rigid_pose(R, [1, 2, 3])
    np.testing.assert_array_equal(pose[3], [0, 0, 0, 1])
    np.testing.assert_array_equal(pose[:3, 3], [1, 2, 3])
    with pytest.raises(ValueError, match="not orthonormal"):
        rigid_pose(2 * R, [0, 0, 0])


# ---------------------------------------------------------------------------
# RangeImage


def test_range_image_basics():
    image = RangeImage(small_grid(), name="tiny")
    assert image.shape == (3, 4)
    np.testing.assert_array_equal(image.valid, ~np.isnan(small_grid()[..., 0]))
    # valid points in row-major order
    np.testing.assert_array_equal(image.valid_points(), [[1, 2, 3], [0, 0, 1], [-1, 0.5, 0]])
    np.testing.assert_array_equal(image.world_points(), image.valid_points())  # identity pose
    np.testing.assert_array_equal(image.view_direction, [0, 0, -1])
    assert image.sensor_origin is None and image.name == "tiny"
    np.testing.assert_array_equal(image.lines_of_sight(), [[0, 0, -1]] * 3)


def test_range_image_pose_and_to_world():
    R = Rotation.from_euler("zyx", [30, -50, 80], degrees=True).as_matrix()
    t = np.array([0.1, -2.0, 3.0])
    image = RangeImage(small_grid(), pose=rigid_pose(R, t), view_direction=(0, 0, -2),
                       sensor_origin=(0, 0, 5), name="posed")
    np.testing.assert_allclose(image.view_direction, [0, 0, -1])  # normalised
    expected = image.valid_points() @ R.T + t
    np.testing.assert_allclose(image.world_points(), expected, atol=1e-14)
    world = image.to_world()
    np.testing.assert_array_equal(world.pose, np.eye(4))
    np.testing.assert_array_equal(world.valid, image.valid)
    np.testing.assert_allclose(world.valid_points(), expected, atol=1e-14)
    np.testing.assert_allclose(world.view_direction, R @ [0, 0, -1], atol=1e-15)
    np.testing.assert_allclose(world.sensor_origin, R @ [0, 0, 5] + t, atol=1e-14)
    # lines of sight of a perspective scanner move with the scan
    np.testing.assert_allclose(world.lines_of_sight(), image.lines_of_sight() @ R.T, atol=1e-14)
    assert np.allclose(np.linalg.norm(image.lines_of_sight(), axis=1), 1)


def test_range_image_copies_its_input():
    grid = small_grid()
    image = RangeImage(grid)
    grid[0, 0] = 1.0
    assert not image.valid[0, 0]


@pytest.mark.parametrize("change,error,match", [
    (lambda g: g[..., :2], ValueError, r"shape \(H, W, 3\)"),
    (lambda g: g[0], ValueError, r"shape \(H, W, 3\)"),
    (lambda g: np.full_like(g, np.nan), ValueError, "no valid pixels"),
    (lambda g: np.where(np.arange(3) == 2, np.nan, np.nan_to_num(g)), ValueError, "some but not all"),
    (lambda g: np.where(np.isnan(g), np.inf, g), ValueError, "infinite"),
    (lambda g: g.astype(str), TypeError, "real numbers"),
])
def test_range_image_bad_points(change, error, match):
    with pytest.raises(error, match=match):
        RangeImage(change(small_grid()))


@pytest.mark.parametrize("pose,match", [
    (np.eye(3), r"\(4, 4\)"),
    (np.diag([1.0, 1, 1, 2]), "last row"),
    (np.diag([2.0, 2, 2, 1]), "not orthonormal"),
    (np.diag([1.0, 1, -1, 1]), "reflection"),
    (np.where(np.eye(4) == 1, np.nan, 0.0), "NaN"),
])
def test_range_image_bad_pose(pose, match):
    with pytest.raises(ValueError, match=match):
        RangeImage(small_grid(), pose=pose)


def test_range_image_bad_vectors():
    with pytest.raises(ValueError, match="zero vector"):
        RangeImage(small_grid(), view_direction=(0, 0, 0))
    with pytest.raises(ValueError, match=r"view_direction must have shape \(3,\)"):
        RangeImage(small_grid(), view_direction=(0, 1))
    with pytest.raises(ValueError, match="sensor_origin contains NaN"):
        RangeImage(small_grid(), sensor_origin=(0, np.nan, 0))


# ---------------------------------------------------------------------------
# the Stanford range grid reader


def write_stanford_like(path, grid, *, obj_info=None, text=True, cells=None):
    """A Stanford-style range scan of ``grid`` (NaN = empty) written with plyfile."""
    rows, cols = grid.shape[:2]
    flat = grid.reshape(-1, 3)
    valid = ~np.isnan(flat[:, 0])
    vertex = np.empty(valid.sum(), dtype=[("x", "f4"), ("y", "f4"), ("z", "f4")])
    for i, c in enumerate("xyz"):
        vertex[c] = flat[valid, i]
    index = np.cumsum(valid) - 1
    n_cells = rows * cols if cells is None else cells
    lists = np.empty(n_cells, dtype=[("vertex_indices", "O")])
    lists["vertex_indices"] = [np.array([index[k]] if k < len(valid) and valid[k] else [], dtype="i4")
                               for k in range(n_cells)]
    info = [f"num_cols {cols}", f"num_rows {rows}"] if obj_info is None else obj_info
    plyfile.PlyData([plyfile.PlyElement.describe(vertex, "vertex"),
                     plyfile.PlyElement.describe(lists, "range_grid")],
                    text=text, obj_info=info).write(str(path))
    return path


@pytest.mark.parametrize("text", [True, False])
def test_reader_puts_points_in_their_cells(tmp_path, text):
    grid = small_grid()
    path = write_stanford_like(tmp_path / "scan7.ply", grid, text=text)
    image = read_stanford_range_grid(path)
    assert image.name == "scan7" and image.shape == (3, 4)
    np.testing.assert_array_equal(np.isnan(image.points), np.isnan(grid))
    np.testing.assert_array_equal(image.points[image.valid], grid[image.valid])
    np.testing.assert_array_equal(image.view_direction, [0, 0, -1])


def test_reader_errors(tmp_path):
    grid = small_grid()
    with pytest.raises(ValueError, match="num_cols"):
        read_stanford_range_grid(write_stanford_like(tmp_path / "a.ply", grid, obj_info=["num_rows 3"]))
    with pytest.raises(ValueError, match="has 11 cells, but num_rows x num_cols = 3 x 4 = 12"):
        read_stanford_range_grid(write_stanford_like(tmp_path / "b.ply", grid, cells=11))
    path = tmp_path / "c.ply"
    io.write_points(path, [[0, 0, 0], [1, 1, 1]])
    with pytest.raises(ValueError, match="no 'obj_info num_cols"):
        read_stanford_range_grid(path)
    path = tmp_path / "d.ply"
    path.write_text("ply\nformat ascii 1.0\nobj_info num_cols 2\nobj_info num_rows 1\n"
                    "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                    "end_header\n0 0 0\n")
    with pytest.raises(ValueError, match="no 'range_grid' element"):
        read_stanford_range_grid(path)
    path.write_text("ply\nformat ascii 1.0\nobj_info num_cols 2\nobj_info num_rows 1\n"
                    "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                    "element range_grid 2\nproperty list uchar int vertex_indices\n"
                    "end_header\n0 0 0\n1 0\n1 1\n")
    with pytest.raises(ValueError, match="vertex that does not exist"):
        read_stanford_range_grid(path)
    with pytest.raises(FileNotFoundError):
        read_stanford_range_grid(tmp_path / "absent.ply")


def test_bun000_grid_orientation():
    """x = 0.0005 column - 0.1275 (+ 0.00025 on odd rows): the column axis is x."""
    path = data_file("stanford_bunny/data/bun000.ply")
    scan = read_stanford_range_grid(path)
    assert scan.shape == (400, 512)
    rows, cols = np.nonzero(scan.valid)
    x = scan.points[rows, cols, 0]
    predicted = 0.0005 * cols - 0.1275 + 0.00025 * (rows % 2)
    assert np.abs(x - predicted).max() < 1e-6  # float32 file values
    # the transposed reading would not fit at all
    assert np.abs(x - (0.0005 * rows - 0.1275)).max() > 0.01
    # y grows with the row index (row 0 is the bottom of the picture)
    assert np.corrcoef(scan.points[rows, cols, 1], rows)[0, 1] > 0.99
    # every vertex of the file sits in exactly one cell, in file order
    vertices = io.read_points(path)
    assert int(scan.valid.sum()) == len(vertices) == 40256
    np.testing.assert_array_equal(scan.valid_points(), vertices)


def test_bun000_surface_faces_the_scanner():
    """Grid normals (column x row) point to +z, toward the scanner: against the view direction."""
    scan = read_stanford_range_grid(data_file("stanford_bunny/data/bun000.ply"))
    p = scan.points
    normals = np.cross(p[:-1, 1:] - p[:-1, :-1], p[1:, :-1] - p[:-1, :-1]).reshape(-1, 3)
    normals = normals[np.isfinite(normals).all(axis=1)]
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    assert np.median(normals @ scan.view_direction) < -0.5


# ---------------------------------------------------------------------------
# bun.conf


def test_read_bun_conf():
    path = data_file("stanford_bunny/data/bun.conf")
    poses = read_stanford_conf(path)
    assert list(poses) == ["bun000", "bun045", "bun090", "bun180", "bun270",
                           "top2", "top3", "bun315", "chin", "ear_back"]
    np.testing.assert_array_equal(poses["bun000"], np.eye(4))
    for line in path.read_text().splitlines():
        parts = line.split()
        if parts and parts[0] == "bmesh":
            values = np.array(parts[2:], dtype=float)
            pose = poses[parts[1].removesuffix(".ply")]
            R = Rotation.from_quat(values[3:]).as_matrix()  # scipy normalises, scalar last
            np.testing.assert_allclose(pose[:3, :3], R.T, atol=1e-15)  # world = R^T p + t
            np.testing.assert_array_equal(pose[:3, 3], values[:3])
            np.testing.assert_allclose(pose[:3, :3] @ pose[:3, :3].T, np.eye(3), atol=1e-15)
    # bun045 is the scan 45 degrees round the turntable (about the y axis)
    angle = np.degrees(Rotation.from_matrix(poses["bun045"][:3, :3]).magnitude())
    assert 30 < angle < 50


def test_conf_errors(tmp_path):
    path = tmp_path / "x.conf"
    path.write_text("camera 0 0 0 0 0 0 1\n")
    with pytest.raises(ValueError, match="no 'bmesh' lines"):
        read_stanford_conf(path)
    path.write_text("bmesh a.ply 0 0 0 0 0 0\n")
    with pytest.raises(ValueError, match="line 1: expected 'bmesh"):
        read_stanford_conf(path)
    path.write_text("bmesh a.ply 0 0 0 0 0 0 zero\n")
    with pytest.raises(ValueError, match="must be numbers"):
        read_stanford_conf(path)
    path.write_text("bmesh a.ply 0 0 0 0 0 0 0\n")
    with pytest.raises(ValueError, match="zero quaternion"):
        read_stanford_conf(path)
    path.write_text("bmesh a.ply 0 0 0 0 0 0 1\n\nbmesh a 1 0 0 0 0 0 1\n")
    with pytest.raises(ValueError, match="line 3: scan 'a' is listed twice"):
        read_stanford_conf(path)
    with pytest.raises(FileNotFoundError):
        read_stanford_conf(tmp_path / "absent.conf")


# ---------------------------------------------------------------------------
# triangulation, normals and confidence (chapter 10)

from surfrec_edu.foundations import mesh  # noqa: E402
from surfrec_edu.scans.range_images import (  # noqa: E402
    confidence,
    grid_spacing,
    pixel_normals,
    pixel_vertex_index,
    triangulate,
    valid_pixel_index,
)


def height_field(z, spacing=1.0, **kwargs):
    """A range image of the height field z[r, c] over x = c spacing, y = r spacing."""
    rows, cols = z.shape
    x, y = np.meshgrid(np.arange(cols) * spacing, np.arange(rows) * spacing)
    return RangeImage(np.dstack([x, y, z]), **kwargs)


def face_edges(faces):
    return np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)


def test_triangulate_full_grid():
    rng = np.random.default_rng(0)
    image = height_field(0.05 * rng.standard_normal((7, 9)))
    vertices, faces = triangulate(image)
    np.testing.assert_array_equal(vertices, image.valid_points())
    assert faces.shape == (2 * 6 * 8, 3)
    assert mesh.is_edge_manifold(faces) and mesh.is_oriented(faces)
    assert len(mesh.boundary_edges(faces)) == 2 * (6 + 8)      # the frame of the grid
    assert (mesh.face_normals(vertices, faces) @ image.view_direction < 0).all()
    # every triangle joins cells of one grid square
    pixels = valid_pixel_index(image)[faces]                   # (m, 3, 2)
    assert (np.ptp(pixels, axis=1) <= 1).all()


def test_vertex_pixel_maps_are_inverse():
    grid = small_grid()
    image = RangeImage(grid)
    pixels = valid_pixel_index(image)
    index = pixel_vertex_index(image)
    np.testing.assert_array_equal(index[pixels[:, 0], pixels[:, 1]], np.arange(len(pixels)))
    assert (index[~image.valid] == -1).all()
    np.testing.assert_array_equal(image.points[pixels[:, 0], pixels[:, 1]], image.valid_points())


def test_triangulate_uses_shorter_diagonal():
    rng = np.random.default_rng(1)
    image = height_field(rng.uniform(-0.6, 0.6, (6, 6)))
    vertices, faces = triangulate(image, max_edge=np.inf, max_angle=None)
    edges = {tuple(e) for e in face_edges(faces)}
    index = pixel_vertex_index(image)
    checked = 0
    for r in range(5):
        for c in range(5):
            a, b, cc, d = index[r, c], index[r, c + 1], index[r + 1, c], index[r + 1, c + 1]
            ad = np.linalg.norm(vertices[a] - vertices[d])
            bc = np.linalg.norm(vertices[b] - vertices[cc])
            if abs(ad - bc) < 1e-9:
                continue
            shorter, longer = ((a, d), (b, cc)) if ad < bc else ((b, cc), (a, d))
            assert tuple(sorted(shorter)) in edges and tuple(sorted(longer)) not in edges
            checked += 1
    assert checked > 20


def test_triangulate_three_corners_give_one_triangle():
    z = np.zeros((2, 2))
    for missing in range(4):
        grid = height_field(z).points
        grid[np.unravel_index(missing, (2, 2))] = np.nan
        vertices, faces = triangulate(RangeImage(grid))
        assert faces.shape == (1, 3) and sorted(faces[0]) == [0, 1, 2]
    grid[0, 0] = np.nan  # two corners left: nothing
    assert triangulate(RangeImage(grid))[1].shape == (0, 3)


def test_triangulate_cuts_depth_steps():
    """Two flat pieces at different depths: no kept edge joins them; without the test, many do."""
    z = np.zeros((10, 20))
    z[:, 10:] = -8.0
    image = height_field(z)
    near = np.zeros(image.shape, dtype=bool)
    near[:, :10] = True
    side = near[image.valid]
    vertices, faces, rejected = triangulate(image, return_rejected=True)
    edges = face_edges(faces)
    assert not (side[edges[:, 0]] != side[edges[:, 1]]).any()
    assert len(faces) == 2 * 9 * 9 * 2 and len(rejected) == 2 * 9
    _, everything = triangulate(image, max_edge=np.inf, max_angle=None)
    edges = face_edges(everything)
    assert (side[edges[:, 0]] != side[edges[:, 1]]).sum() > 0
    # each criterion alone removes the wall: it is long and seen edge-on
    assert len(triangulate(image, max_angle=None)[1]) == len(faces)
    assert len(triangulate(image, max_edge=np.inf)[1]) == len(faces)


@pytest.mark.parametrize("degrees,kept", [(70, True), (80, False)])
def test_triangulate_angle_test(degrees, kept):
    slope = np.tan(np.deg2rad(degrees))
    z = slope * np.arange(6)[None, :] * np.ones((5, 1))
    image = height_field(z)
    _, faces = triangulate(image, max_edge=np.inf)  # default max_angle: 75 degrees
    assert (len(faces) == 2 * 4 * 5) is kept and (len(faces) == 0) is (not kept)


def test_triangulate_faces_scanner_in_any_frame():
    """After a rotation into the world frame (aligned scans), faces still face the scanner."""
    rng = np.random.default_rng(2)
    image = height_field(0.1 * rng.standard_normal((8, 8)),
                         pose=rigid_pose(Rotation.from_rotvec([0.4, -1.2, 2.0]).as_matrix(), [1, 2, 3]))
    world = image.to_world()
    vertices, faces = triangulate(world)
    np.testing.assert_allclose(vertices, image.world_points())
    assert len(faces) == 2 * 7 * 7
    assert (mesh.face_normals(vertices, faces) @ world.view_direction < 0).all()


def test_triangulate_perspective_faces_the_sensor():
    # a dome seen from a sensor above it; rows and columns reversed so the grid winds backwards
    x, y = np.meshgrid(np.linspace(1, -1, 9), np.linspace(1, -1, 9))
    z = 1.0 - 0.3 * (x**2 + y**2)
    image = RangeImage(np.dstack([x, y, z]), sensor_origin=(0.0, 0.0, 5.0))
    vertices, faces = triangulate(image)
    normals = mesh.face_normals(vertices, faces)
    to_sensor = np.array([0.0, 0.0, 5.0]) - vertices[faces].mean(axis=1)
    assert len(faces) == 2 * 8 * 8 and (np.einsum("ij,ij->i", normals, to_sensor) > 0).all()


def test_triangulate_bun000():
    scan = read_stanford_range_grid(data_file("stanford_bunny/data/bun000.ply"))
    spacing = grid_spacing(scan)
    assert 0.0004 < spacing < 0.001                    # about 0.5 mm by 0.7 mm cells
    vertices, faces, rejected = triangulate(scan, return_rejected=True)
    assert len(vertices) == scan.valid.sum()
    lengths = np.linalg.norm(vertices[face_edges(faces)[:, 0]] - vertices[face_edges(faces)[:, 1]], axis=1)
    assert lengths.max() <= 4 * spacing
    assert (mesh.face_normals(vertices, faces) @ scan.view_direction < 0).all()
    assert mesh.is_edge_manifold(faces) and mesh.is_oriented(faces)
    assert 0 < len(rejected) < 0.1 * len(faces)        # the discontinuities are a small fraction


def test_triangulate_errors():
    image = RangeImage(small_grid())
    with pytest.raises(TypeError, match="RangeImage"):
        triangulate(small_grid())
    with pytest.raises(ValueError, match="max_edge"):
        triangulate(image, max_edge=0)
    with pytest.raises(ValueError, match="max_angle"):
        triangulate(image, max_angle=2.0)
    with pytest.raises(ValueError, match="adjacent"):
        grid_spacing(image)


def test_pixel_normals_of_a_tilted_plane():
    angle = np.deg2rad(30)
    z = np.tan(angle) * np.arange(8)[None, :] * np.ones((6, 1))
    image = height_field(z)
    normals = pixel_normals(image)
    expected = np.array([-np.sin(angle), 0.0, np.cos(angle)])   # facing +z, the scanner's side
    np.testing.assert_allclose(normals[image.valid], np.broadcast_to(expected, (48, 3)), atol=1e-12)


def test_confidence_flat_plane_taper():
    image = height_field(np.zeros((21, 21)))
    weights = confidence(image, boundary_taper=4)
    assert weights.shape == (21, 21) and weights.min() >= 0 and weights.max() <= 1
    border = np.zeros((21, 21), dtype=bool)
    border[[0, -1]] = border[:, [0, -1]] = True
    assert (weights[border] == 0).all()
    np.testing.assert_allclose(weights[4:-4, 4:-4], 1.0)
    # the weight grows with the distance from the border, up to full weight
    profile = weights[10, :11]
    np.testing.assert_allclose(profile[:5], [0, 0.25, 0.5, 0.75, 1.0])
    assert np.all(np.diff(profile) >= 0)
    # without the taper, a face-on plane has weight one wherever a triangle is
    assert (confidence(image, boundary_taper=0) == 1).all()


def test_confidence_is_cosine_of_view_angle():
    for degrees in (0, 20, 45, 60):
        z = np.tan(np.deg2rad(degrees)) * np.arange(15)[None, :] * np.ones((15, 1))
        weights = confidence(height_field(z), boundary_taper=3)
        np.testing.assert_allclose(weights[5:-5, 5:-5], np.cos(np.deg2rad(degrees)), atol=1e-12)


def test_confidence_falls_off_around_holes_and_steps():
    z = np.zeros((30, 30))
    z[:, 15:] = -10.0                          # a depth step between columns 14 and 15
    grid = height_field(z).points
    grid[5:8, 5:8] = np.nan                    # a hole
    image = RangeImage(grid)
    weights = confidence(image, boundary_taper=3)
    assert (weights[~image.valid] == 0).all()
    assert (weights[5:8, 4] == 0).all() and (weights[4, 5:8] == 0).all()  # the hole's rim
    assert (weights[:, 14] == 0).all() and (weights[:, 15] == 0).all()    # both sides of the step
    assert weights[20, 7] == 1.0 and weights[20, 22] == 1.0


def test_confidence_errors():
    image = height_field(np.zeros((4, 4)))
    with pytest.raises(ValueError, match="boundary_taper"):
        confidence(image, boundary_taper=-1)
    with pytest.raises(ValueError, match="normals"):
        confidence(image, normals=np.zeros((3, 3, 3)))
    with pytest.raises(TypeError, match="RangeImage"):
        confidence(np.zeros((4, 4, 3)))


def test_confidence_without_triangles_is_zero():
    weights = confidence(RangeImage(small_grid()))
    assert weights.shape == (3, 4) and not weights.any()


def test_plot_range_image():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from surfrec_edu.course import plotting

    grid = np.full((40, 50, 3), np.nan)
    grid[10:20, 5:30] = (0.0, 0.0, 2.0)
    image = RangeImage(grid)
    ax = plotting.plot_range_image(image, title="depth")
    picture = ax.get_images()[0].get_array()
    assert picture.shape == (40, 50) and picture.mask.sum() == 40 * 50 - 250
    left, right = ax.get_xlim()
    assert 0 < left < 5 and 29 < right < 35                      # cropped to the valid cells
    with pytest.raises(ValueError, match="grid's shape"):
        plotting.plot_range_image(image, np.zeros((3, 3)))
    plt.close("all")


# ---------------------------------------------------------------- regressions (issue #7)

def _flat(rows=3, cols=4):
    x, y = np.meshgrid(np.arange(float(cols)), np.arange(float(rows)))
    return np.dstack([x, y, np.zeros_like(x)])


def test_a_point_at_the_sensor_origin_is_refused():
    """Its line of sight has no direction (it was NaN, with a RuntimeWarning)."""
    with pytest.raises(ValueError, match="is the sensor_origin"):
        RangeImage(_flat(), sensor_origin=[1.0, 2.0, 0.0])
    image = RangeImage(_flat(), sensor_origin=[1.0, 2.0, 5.0])
    assert np.allclose(np.linalg.norm(image.lines_of_sight(), axis=1), 1.0)


@pytest.mark.parametrize("rotation, translation, error, message", [
    (np.eye(2), [0, 0], ValueError, r"rotation must have shape \(3, 3\)"),
    (np.eye(3), [0, 0], ValueError, r"translation must have shape \(3,\)"),
    (None, None, TypeError, "rotation must hold real numbers"),
    (np.eye(3, dtype=complex), [0, 0, 0], TypeError, "rotation must hold real numbers"),
    (np.eye(3), "abc", TypeError, "translation must be an array of numbers"),
])
def test_rigid_pose_names_the_bad_argument(rotation, translation, error, message):
    with pytest.raises(error, match=message):
        rigid_pose(rotation, translation)


def test_complex_and_text_poses_are_type_errors():
    with pytest.raises(TypeError, match="pose must hold real numbers"):
        RangeImage(_flat(), pose=np.eye(4, dtype=complex))
    with pytest.raises(TypeError, match="view_direction must be an array of numbers"):
        RangeImage(_flat(), view_direction="down")


def test_confidence_checks_its_faces():
    from surfrec_edu.scans.range_images import confidence

    with pytest.raises(TypeError, match="integer vertex indices"):
        confidence(RangeImage(_flat()), faces=[[0.5, 1, 2]])
    with pytest.raises(ValueError, match="refers to vertex 99"):
        confidence(RangeImage(_flat()), faces=[[0, 1, 99]])


def test_triangulating_coincident_points_asks_for_max_edge():
    """The default max_edge was 0 and the message blamed max_edge, which nobody passed."""
    from surfrec_edu.scans.range_images import triangulate

    image = RangeImage(np.zeros((3, 3, 3)))
    with pytest.raises(ValueError, match="grid spacing 0.*give max_edge"):
        triangulate(image)
    vertices, faces = triangulate(image, max_edge=1.0)
    assert len(vertices) == 9 and len(faces) == 0          # zero-area triangles are dropped
