"""Tests of surfrec_edu.datasets.stanford and catalogue: the real data and its loaders."""

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from surfrec_edu import datasets as ds
from surfrec_edu.datasets import fetching, stanford

from datafiles import DATA, data_file


SCAN_SIZES = {"bun000": 40256, "bun045": 40097, "bun090": 30379, "bun180": 40251, "bun270": 31701,
              "top2": 38298, "top3": 36023, "bun315": 35336, "chin": 37738, "ear_back": 32193}


@pytest.fixture(scope="module")
def bunny():
    data_file("stanford_bunny/reconstruction/bun_zipper.ply")
    return ds.load_bunny()


@pytest.fixture(scope="module")
def scans():
    data_file("stanford_bunny/data/bun.conf")
    return ds.load_bunny_scans(), ds.load_bunny_scans(aligned=False)


def test_load_bunny(bunny):
    points, (vertices, faces) = bunny
    assert points.shape == (35947, 3) and points.dtype == np.float64
    assert faces.shape == (69451, 3) and faces.dtype == np.int64
    np.testing.assert_array_equal(points, vertices)
    assert bunny.vertices is vertices and bunny.faces is faces
    again = ds.load_bunny()
    again.points[:] = 0  # a fresh copy each call: the cache stays intact
    np.testing.assert_array_equal(ds.load_bunny().points, vertices)


def test_bunny_scans_in_conf_order(scans):
    aligned, raw = scans
    assert [s.name for s in aligned] == list(SCAN_SIZES) == [s.name for s in raw]
    for scan in aligned:
        assert scan.shape == (400, 512) and int(scan.valid.sum()) == SCAN_SIZES[scan.name]
        np.testing.assert_array_equal(scan.pose, np.eye(4))
    assert sum(int(s.valid.sum()) for s in aligned) == 362272


def test_aligned_scans_lie_on_the_zippered_bunny(bunny, scans):
    """Median distance to bun_zipper.ply below 0.7 mm for every scan: the quaternion convention is right."""
    tree = cKDTree(bunny.points)
    aligned, raw = scans
    for scan, unaligned in zip(aligned, raw):
        assert np.median(tree.query(scan.valid_points())[0]) < 0.0007, scan.name
        # the same points, moved by the pose
        np.testing.assert_allclose(unaligned.world_points(), scan.valid_points(), atol=1e-12)
    # a scan taken 45 degrees round the turntable is far off before alignment
    bun045 = raw[[s.name for s in raw].index("bun045")]
    assert np.median(tree.query(bun045.valid_points())[0]) > 0.01


def test_aligned_view_directions_look_at_the_surface(bunny, scans):
    """Lines of sight travel against the zippered mesh's outward normals where a scan sees it."""
    points, (vertices, faces) = bunny
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    face_normals = np.cross(b - a, c - a)
    vertex_normals = np.zeros_like(vertices)
    for i in range(3):
        np.add.at(vertex_normals, faces[:, i], face_normals)
    used = np.linalg.norm(vertex_normals, axis=1) > 0
    tree = cKDTree(vertices[used])
    normals = vertex_normals[used] / np.linalg.norm(vertex_normals[used], axis=1, keepdims=True)
    for scan in scans[0]:
        np.testing.assert_allclose(np.linalg.norm(scan.view_direction), 1.0)
        _, nearest = tree.query(scan.valid_points())
        assert np.median(normals[nearest] @ scan.view_direction) < -0.5, scan.name


def test_unaligned_scans_carry_the_conf_poses(scans):
    from surfrec_edu.scans.range_images import read_stanford_conf

    poses = read_stanford_conf(data_file("stanford_bunny/data/bun.conf"))
    for aligned, raw in zip(*scans):
        np.testing.assert_array_equal(raw.pose, poses[raw.name])
        np.testing.assert_array_equal(raw.view_direction, [0, 0, -1])
        np.testing.assert_allclose(aligned.view_direction, poses[raw.name][:3, :3] @ [0, 0, -1])


def test_scans_are_parsed_once(scans):
    before = stanford._cached_scan.cache_info()
    again = ds.load_bunny_scans()
    after = stanford._cached_scan.cache_info()
    assert after.misses == before.misses and after.hits == before.hits + 10
    again[0].points[:] = 0
    assert np.isfinite(ds.load_bunny_scans()[0].points).any()


@pytest.mark.parametrize("name,shape", [("fandisk", (6475, 12946)), ("rocker-arm", (10044, 20088)),
                                        ("armadillo", (25002, 50000)), ("stanford-bunny", (35947, 69451))])
def test_load_model(name, shape):
    data_file(ds.MODELS[name])
    vertices, faces = ds.load_model(name)
    assert (len(vertices), len(faces)) == shape
    assert faces.max() < len(vertices)


def test_load_powercrust_sample():
    data_file("powercrust_samples/knot.pts")
    assert ds.load_powercrust_sample("hotdogs").shape == (1748, 3)
    assert ds.load_powercrust_sample("knot").shape == (1281, 3)


def test_unknown_names():
    with pytest.raises(ValueError, match="unknown model 'cow'.*fandisk"):
        ds.load_model("cow")
    with pytest.raises(ValueError, match="unknown sample"):
        ds.load_powercrust_sample("bagels")
    with pytest.raises(ValueError, match="unknown data file"):
        ds.fetch("stanford_bunny/data/bun999.ply")


def test_packaged_checksums_cover_every_remote_file():
    sums = fetching._checksums()
    assert set(ds.REMOTE_FILES) <= set(sums)
    shared = DATA / "SHA256SUMS.txt"
    if shared.is_file():
        assert (Path(ds.__file__).parents[1] / "data" / "SHA256SUMS.txt").read_text() == shared.read_text()
