"""Tests of surfrec_edu.io: round trips, real files, polygons, bad files, atomic writes."""

import os

import numpy as np
import plyfile
import pytest

from surfrec_edu.foundations import io, mesh

from datafiles import data_file


@pytest.fixture
def cloud():
    rng = np.random.default_rng(7)
    points = rng.normal(size=(200, 3)) * [1.0, 1e-7, 1e5]  # values that need all 17 digits
    normals = rng.normal(size=(200, 3))
    return points, normals / np.linalg.norm(normals, axis=1, keepdims=True)


@pytest.fixture
def tetrahedron():
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [0.3, 0.3, 0.3]], dtype=float)
    faces = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])
    return vertices, faces  # vertex 4 is used by no face and must survive


# ---------------------------------------------------------------------------
# round trips


@pytest.mark.parametrize("name", ["p.ply", "p_ascii.ply", "p.xyz", "p.pts", "p.txt", "p.obj", "P.XYZ"])
@pytest.mark.parametrize("with_normals", [False, True])
def test_points_round_trip_exactly(tmp_path, cloud, name, with_normals):
    points, normals = cloud
    path = tmp_path / name
    io.write_points(path, points, normals if with_normals else None, binary="ascii" not in name)
    back, back_normals = io.read_points(path, return_normals=True)
    assert back.dtype == np.float64 and back.shape == points.shape
    np.testing.assert_array_equal(back, points)
    if with_normals:
        np.testing.assert_array_equal(back_normals, normals)
    else:
        assert back_normals is None
    np.testing.assert_array_equal(io.read_points(path), points)


@pytest.mark.parametrize("name,binary", [("m.ply", True), ("m.ply", False), ("m.obj", True)])
def test_mesh_round_trip_exactly(tmp_path, tetrahedron, name, binary):
    vertices, faces = tetrahedron
    path = tmp_path / name
    io.write_mesh(path, vertices, faces, binary=binary)
    back_vertices, back_faces = io.read_mesh(path)
    assert back_faces.dtype == np.int64 and back_vertices.dtype == np.float64
    np.testing.assert_array_equal(back_vertices, vertices)
    np.testing.assert_array_equal(back_faces, faces)


@pytest.mark.parametrize("binary", [True, False])
def test_written_ply_is_standard(tmp_path, tetrahedron, binary):
    """plyfile's own reader sees what we wrote (ASCII bodies are written by NumPy)."""
    vertices, faces = tetrahedron
    path = tmp_path / "m.ply"
    io.write_mesh(path, vertices, faces, binary=binary)
    data = plyfile.PlyData.read(str(path))
    assert data.text is (not binary)
    np.testing.assert_array_equal(np.column_stack([data["vertex"][c] for c in "xyz"]), vertices)
    np.testing.assert_array_equal(np.stack(data["face"]["vertex_indices"]), faces)


def test_write_replaces_atomically_and_leaves_no_temporary(tmp_path, cloud):
    points, _ = cloud
    path = tmp_path / "p.xyz"
    io.write_points(path, points[:10])
    io.write_points(path, points)
    np.testing.assert_array_equal(io.read_points(path), points)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.xyz"]


def test_failed_write_keeps_the_old_file(tmp_path, cloud, monkeypatch):
    points, _ = cloud
    path = tmp_path / "p.xyz"
    io.write_points(path, points[:5])
    before = path.read_bytes()

    def broken(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(np, "savetxt", broken)
    with pytest.raises(OSError, match="disk full"):
        io.write_points(path, points)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.xyz"]


def test_written_files_follow_the_umask(tmp_path, cloud):
    old = os.umask(0o022)
    try:
        io.write_points(tmp_path / "p.ply", cloud[0])
    finally:
        os.umask(old)
    assert (tmp_path / "p.ply").stat().st_mode & 0o777 == 0o644


def test_write_into_missing_folder(tmp_path, cloud):
    with pytest.raises(FileNotFoundError, match="does not exist"):
        io.write_points(tmp_path / "nope" / "p.xyz", cloud[0])


# ---------------------------------------------------------------------------
# OBJ and PLY details


def test_obj_forms_negative_indices_and_polygons(tmp_path):
    path = tmp_path / "forms.obj"
    path.write_text(
        "# a comment\n"
        "o thing\n"
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
        "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n"
        "f 1/1/1 2/2/1 3/3/1\n"      # v/vt/vn
        "f 1//1 3//1 4//1\n"         # v//vn
        "v 0 0 1\nv 1 0 1\n"
        "f -2 -1 2 1\n"              # negative = relative to the vertices so far: 5 6 2 1
        "f 1/1 2/2 3/3 4/4\n"        # a quad with v/vt, fan-triangulated
        "f 1 2 3 4 5 \\\n 6\n"       # a continued line: a hexagon
        "l 1 2\n"
    )
    vertices, faces = io.read_mesh(path)
    assert vertices.shape == (6, 3)
    expected = [[0, 1, 2], [0, 2, 3], [4, 5, 1], [4, 1, 0], [0, 1, 2], [0, 2, 3],
                [0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 5]]
    np.testing.assert_array_equal(faces, expected)


@pytest.mark.parametrize("text", [True, False])
def test_ply_polygons_are_fan_triangulated(tmp_path, text):
    vertex = np.array([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0.5, 1.5, 0)],
                      dtype=[("x", "f4"), ("y", "f4"), ("z", "f4")])
    face = np.empty(2, dtype=[("vertex_indices", "O")])
    face["vertex_indices"] = [np.array([0, 1, 2, 4, 3], dtype="i4"), np.array([0, 1, 3], dtype="i4")]
    path = tmp_path / "poly.ply"
    plyfile.PlyData([plyfile.PlyElement.describe(vertex, "vertex"),
                     plyfile.PlyElement.describe(face, "face")], text=text).write(str(path))
    vertices, faces = io.read_mesh(path)
    np.testing.assert_array_equal(faces, [[0, 1, 2], [0, 2, 4], [0, 4, 3], [0, 1, 3]])
    np.testing.assert_array_equal(vertices, np.column_stack([vertex[c] for c in "xyz"]))


def test_ply_with_extra_properties_and_vertex_index_name(tmp_path):
    path = tmp_path / "extra.ply"
    path.write_text(
        "ply\nformat ascii 1.0\ncomment hi\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nproperty uchar red\nproperty float nx\nproperty float ny\nproperty float nz\n"
        "element face 1\nproperty list uchar int vertex_index\nend_header\n"
        "0 0 0 255 0 0 1\n1 0 0 0 0 0 1\n0 1 0 9 0 0 1\n3 0 1 2\n"
    )
    vertices, faces = io.read_mesh(path)
    np.testing.assert_array_equal(faces, [[0, 1, 2]])
    points, normals = io.read_points(path, return_normals=True)
    np.testing.assert_array_equal(normals, [[0, 0, 1]] * 3)


# ---------------------------------------------------------------------------
# real files


def count_v_lines(path):
    with open(path) as stream:
        return sum(1 for line in stream if line.startswith("v "))


@pytest.mark.parametrize("relative,n_faces", [
    ("common-3d-test-models/fandisk.obj", 12946),
    ("common-3d-test-models/rocker-arm.obj", 20088),
    ("common-3d-test-models/stanford-bunny.obj", 69451),
    ("armadillo_decimated/armadillo.obj", 50000),
])
def test_real_obj_files_keep_every_vertex(relative, n_faces):
    path = data_file(relative)
    vertices, faces = io.read_mesh(path)
    assert len(vertices) == count_v_lines(path)
    assert faces.shape == (n_faces, 3)
    assert faces.min() >= 0 and faces.max() < len(vertices)
    np.testing.assert_array_equal(io.read_points(path), vertices)


def test_bun_zipper_matches_plyfile():
    path = data_file("stanford_bunny/reconstruction/bun_zipper.ply")
    vertices, faces = io.read_mesh(path)
    reference = plyfile.PlyData.read(str(path))
    assert vertices.shape == (35947, 3) and faces.shape == (69451, 3)
    np.testing.assert_array_equal(vertices, np.column_stack([reference["vertex"][c] for c in "xyz"]))
    np.testing.assert_array_equal(faces, np.stack(reference["face"]["vertex_indices"]))
    assert len(np.unique(faces)) == 34834  # faces use fewer vertices than the file holds


def test_stanford_obj_and_ply_agree():
    ply_vertices, ply_faces = io.read_mesh(data_file("stanford_bunny/reconstruction/bun_zipper.ply"))
    obj_vertices, obj_faces = io.read_mesh(data_file("common-3d-test-models/stanford-bunny.obj"))
    np.testing.assert_allclose(obj_vertices, ply_vertices, atol=1e-6)
    np.testing.assert_array_equal(obj_faces, ply_faces)


@pytest.mark.filterwarnings("ignore:loadtxt:UserWarning")  # plyfile, on empty lists
def test_ascii_ply_fast_path_matches_plyfile():
    """The NumPy parse of an ASCII body gives plyfile's values, dtypes and lists."""
    path = data_file("stanford_bunny/data/bun045.ply")
    _, elements = io.read_ply_elements(path)
    reference = plyfile.PlyData.read(str(path))
    for c in "xyz":
        assert elements["vertex"][c].dtype == reference["vertex"][c].dtype
        np.testing.assert_array_equal(elements["vertex"][c], reference["vertex"][c])
    lists = elements["range_grid"]["vertex_indices"]
    expected = reference["range_grid"]["vertex_indices"]
    np.testing.assert_array_equal(lists.lengths, [len(x) for x in expected])
    np.testing.assert_array_equal(lists.values, np.concatenate(list(expected)))


def test_powercrust_pts():
    points = io.read_points(data_file("powercrust_samples/hotdogs.pts"))
    assert points.shape == (1748, 3)


# ---------------------------------------------------------------------------
# bad files


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="no such file"):
        io.read_points(tmp_path / "absent.ply")
    with pytest.raises(FileNotFoundError, match="no such file"):
        io.read_mesh(tmp_path / "absent.obj")


@pytest.mark.parametrize("name", ["a.stl", "a", "a.off"])
def test_unknown_suffix(tmp_path, name):
    path = tmp_path / name
    path.write_text("x")
    with pytest.raises(ValueError, match="unknown point file type"):
        io.read_points(path)
    with pytest.raises(ValueError, match="unknown mesh file type"):
        io.read_mesh(path)
    with pytest.raises(ValueError, match="unknown point file type"):
        io.write_points(path, [[0, 0, 0]])


@pytest.mark.parametrize("name", ["e.ply", "e.obj", "e.xyz", "e.pts"])
def test_empty_file(tmp_path, name):
    path = tmp_path / name
    path.write_bytes(b"")
    with pytest.raises(ValueError, match=f"{name}: the file is empty"):
        io.read_points(path)


def test_comment_only_xyz_has_no_points(tmp_path):
    path = tmp_path / "c.xyz"
    path.write_text("# nothing here\n\n")
    with pytest.raises(ValueError, match="no points"):
        io.read_points(path)


def test_not_a_ply_file(tmp_path):
    path = tmp_path / "fake.ply"
    path.write_text("OFF\n3 1 0\n")
    with pytest.raises(ValueError, match="fake.ply: not a PLY file"):
        io.read_points(path)


def test_broken_ply_header(tmp_path):
    path = tmp_path / "broken.ply"
    path.write_text("ply\nformat ascii 1.0\nelement vertex three\nend_header\n")
    with pytest.raises(ValueError, match="broken.ply: not a valid PLY file"):
        io.read_points(path)


def ply_text(tmp_path, header, body, name="t.ply"):
    path = tmp_path / name
    path.write_text("ply\nformat ascii 1.0\n" + header + "end_header\n" + body)
    return path


def test_ply_without_vertex_element(tmp_path):
    path = ply_text(tmp_path, "element point 1\nproperty float x\n", "0\n")
    with pytest.raises(ValueError, match="no 'vertex' element"):
        io.read_points(path)


def test_ply_without_z(tmp_path):
    path = ply_text(tmp_path, "element vertex 1\nproperty float x\nproperty float y\n", "0 0\n")
    with pytest.raises(ValueError, match="no z coordinate"):
        io.read_points(path)


def test_ply_face_with_two_corners(tmp_path):
    path = ply_text(
        tmp_path,
        "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 2\nproperty list uchar int vertex_indices\n",
        "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n2 0 1\n",
    )
    with pytest.raises(ValueError, match="not a list of triangles or polygons: face 1 has 2"):
        io.read_mesh(path)


def test_obj_face_with_two_corners(tmp_path):
    path = tmp_path / "two.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n")
    with pytest.raises(ValueError, match="not a list of triangles or polygons"):
        io.read_mesh(path)


def test_face_index_out_of_range(tmp_path):
    path = tmp_path / "range.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n")
    with pytest.raises(ValueError, match="range.obj: .*refers to vertex 3 but there are only 3"):
        io.read_mesh(path)
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n")
    with pytest.raises(ValueError, match="index 0"):
        io.read_mesh(path)
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n")
    with pytest.raises(ValueError, match="before the first vertex"):
        io.read_mesh(path)


def test_mesh_file_without_faces(tmp_path, cloud):
    io.write_points(tmp_path / "p.ply", cloud[0])
    with pytest.raises(ValueError, match="no 'face' element"):
        io.read_mesh(tmp_path / "p.ply")
    io.write_points(tmp_path / "p.obj", cloud[0])
    with pytest.raises(ValueError, match="no faces"):
        io.read_mesh(tmp_path / "p.obj")


@pytest.mark.parametrize("name,text", [
    ("n.xyz", "0 0 0\nnan 1 2\n"),
    ("n.obj", "v 0 0 0\nv nan 1 2\n"),
    ("n.ply", "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
              "property float z\nend_header\n0 0 0\nnan 1 2\n"),
])
def test_nan_coordinates(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(ValueError, match=f"{name}: .*NaN or infinite"):
        io.read_points(path)


def test_xyz_with_wrong_columns(tmp_path):
    path = tmp_path / "four.xyz"
    path.write_text("0 0 0 1\n1 1 1 1\n")
    with pytest.raises(ValueError, match="expected 3 columns"):
        io.read_points(path)
    path.write_text("3\n0 0 0\n1 1 1\n")  # a count line is not part of the format
    with pytest.raises(ValueError, match="four.xyz: not a table of numbers"):
        io.read_points(path)


def test_truncated_binary_ply(tmp_path, tetrahedron):
    path = tmp_path / "cut.ply"
    io.write_mesh(path, *tetrahedron)
    path.write_bytes(path.read_bytes()[:-5])
    with pytest.raises(ValueError, match="cut.ply: not a valid PLY file"):
        io.read_mesh(path)


def test_truncated_ascii_ply(tmp_path):
    path = ply_text(tmp_path, "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n",
                    "0 0 0\n1 0 0\n")
    with pytest.raises(ValueError, match="not a valid PLY file"):
        io.read_points(path)


def test_write_mesh_checks_its_input(tmp_path, tetrahedron):
    vertices, faces = tetrahedron
    with pytest.raises(ValueError, match="cannot store faces"):
        io.write_mesh(tmp_path / "m.xyz", vertices, faces)
    with pytest.raises(ValueError, match="refers to vertex 9"):
        io.write_mesh(tmp_path / "m.ply", vertices, [[0, 1, 9]])
    with pytest.raises(ValueError, match="NaN"):
        io.write_mesh(tmp_path / "m.ply", np.where(vertices == 1, np.nan, vertices), faces)
    with pytest.raises(ValueError, match="one row per point"):
        io.write_points(tmp_path / "p.ply", vertices, normals=vertices[:2])
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------- regressions (issue #7)

@pytest.mark.parametrize("binary", [False, True])
@pytest.mark.parametrize("element", ["vertex", "face"])
def test_huge_counts_in_the_header_fail_before_allocating(tmp_path, binary, element):
    """A count of 10**13 made plyfile try to allocate about 100 TiB (MemoryError)."""
    fmt = "binary_little_endian" if binary else "ascii"
    counts = {"vertex": 3, "face": 1, element: 10**13}
    header = (f"ply\nformat {fmt} 1.0\nelement vertex {counts['vertex']}\nproperty float x\n"
              "property float y\nproperty float z\n"
              f"element face {counts['face']}\nproperty list uchar int vertex_indices\nend_header\n")
    if binary:
        body = np.eye(3, dtype="<f4").tobytes() + b"\x03" + np.arange(3, dtype="<i4").tobytes()
    else:
        body = b"1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n"
    path = tmp_path / "huge.ply"
    path.write_bytes(header.encode() + body)
    with pytest.raises(ValueError, match=f"declares 10000000000000 '{element}' rows"):
        io.read_mesh(path)


def test_negative_counts_and_repeated_elements_are_invalid_ply(tmp_path):
    path = ply_text(tmp_path, "element vertex -2\nproperty float x\nproperty float y\n"
                    "property float z\n", "0 0 0\n")
    with pytest.raises(ValueError, match="not a valid PLY file.*negative count"):
        io.read_points(path)
    element = "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
    path = ply_text(tmp_path, element * 2, "0 0 0\n1 1 1\n", name="twice.ply")
    with pytest.raises(ValueError, match=r"twice\.ply: not a valid PLY file"):
        io.read_points(path)


@pytest.mark.parametrize("suffix", [".ply", ".obj"])
def test_meshes_with_collapsed_triangles_round_trip(tmp_path, suffix):
    """What scikit-image's marching cubes and Open3D write is read as is."""
    vertices, faces = mesh.torus_mesh(n=8, m=5)
    rng = np.random.default_rng(3)
    extra = faces[rng.choice(len(faces), 4, replace=False)]
    extra[:, 1] = extra[:, 0]                          # [a, a, c]
    faces = np.vstack([faces, extra])
    path = tmp_path / f"collapsed{suffix}"
    io.write_mesh(path, vertices, faces)
    v, f = io.read_mesh(path)
    assert np.array_equal(f, faces) and np.allclose(v, vertices)
    with pytest.warns(mesh.DegenerateFacesWarning, match="4 triangle"):
        assert mesh.genus(f) == 1
