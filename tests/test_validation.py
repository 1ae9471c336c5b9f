import numpy as np
import pytest

from surfrec_edu._validation import (
    as_delaunay_input,
    as_edges,
    as_faces,
    as_points,
    check_full_dimensional,
    check_unique,
)


def test_as_points_converts_to_float64_contiguous():
    pts = as_points(np.arange(6, dtype=np.int32).reshape(3, 2), dim=2)
    assert pts.dtype == np.float64 and pts.flags.c_contiguous and pts.shape == (3, 2)


@pytest.mark.parametrize(
    "value, error, match",
    [
        ("abc", TypeError, "array of numbers"),
        ([["a", "b"]], TypeError, "real numbers"),
        (np.array([[1 + 2j, 0]]), TypeError, "real numbers"),
        ([[0, 0], [1]], ValueError, "rectangular"),
        (np.zeros(3), ValueError, r"shape \(n, d\)"),
        (np.zeros((2, 4)), ValueError, "2 or 3 columns"),
        (np.array([[0.0, np.nan]]), ValueError, "NaN or infinite"),
        (np.array([[0.0, 0.0], [np.inf, 1.0]]), ValueError, "first at index 1"),
    ],
)
def test_as_points_rejects_bad_input(value, error, match):
    with pytest.raises(error, match=match):
        as_points(value, dim=(2, 3))


def test_as_points_min_points():
    with pytest.raises(ValueError, match="at least 3 points, got 2"):
        as_points(np.zeros((2, 2)), min_points=3)


def test_check_unique_names_first_pair():
    pts = np.array([[0.0, 0], [1, 0], [0, 1], [1, 0]])
    with pytest.raises(ValueError, match=r"1 duplicate point\(s\) \(first: rows 1 and 3\)"):
        check_unique(pts)
    check_unique(pts[:3])


@pytest.mark.parametrize(
    "pts, kind",
    [
        (np.c_[np.arange(5.0), 2 * np.arange(5.0)], "collinear"),
        (np.c_[np.random.default_rng(0).random((9, 2)), np.zeros(9)], "coplanar"),
        (np.c_[np.arange(5.0), np.arange(5.0), np.arange(5.0)], "collinear"),
    ],
)
def test_check_full_dimensional(pts, kind):
    with pytest.raises(ValueError, match=kind):
        check_full_dimensional(pts)


def test_check_full_dimensional_is_scale_invariant():
    rng = np.random.default_rng(1)
    for scale in (1e-9, 1.0, 1e9):
        check_full_dimensional(scale * rng.random((10, 3)) + 1e3 * scale)


def test_as_delaunay_input_order_of_checks():
    with pytest.raises(ValueError, match="at least 4 points"):
        as_delaunay_input(np.eye(3))
    with pytest.raises(ValueError, match="duplicate"):
        as_delaunay_input([[0, 0], [1, 0], [0, 1], [0, 1]])
    pts = as_delaunay_input([[0, 0], [1, 0], [0, 1]])
    assert pts.shape == (3, 2)


def test_as_faces_checks_indices():
    assert as_faces([[0, 1, 2]], n_vertices=3).dtype == np.int64
    assert as_faces(np.zeros((0, 3))).shape == (0, 3)
    assert as_faces([]).shape == (0, 3)
    with pytest.raises(ValueError, match="only 3 vertices"):
        as_faces([[0, 1, 3]], n_vertices=3)
    with pytest.raises(ValueError, match="negative"):
        as_faces([[0, -1, 2]])
    with pytest.raises(ValueError, match="repeating a vertex"):
        as_faces([[0, 1, 1]])
    with pytest.raises(TypeError, match="integer"):
        as_faces([[0, 1, 2.5]])
    with pytest.raises(ValueError, match=r"shape \(m, 3\)"):
        as_faces([[0, 1]])
    assert as_edges([[0, 1]]).shape == (1, 2)


@pytest.mark.parametrize("module, function, what", [("crust3d", "crust", "crust"),
                                                    ("cocone", "cocone", "cocone")])
def test_reconstructions_refuse_at_once_what_does_not_fit(monkeypatch, module, function, what):
    """The memory check of as_reconstruction_input comes before any work."""
    import importlib

    from surfrec_edu import _validation, datasets
    from surfrec_edu.foundations import mesh

    module = importlib.import_module(f"surfrec_edu.{module}")
    reconstruct = getattr(module, function)
    points = datasets.ellipsoid().sample(1500, seed=0).points
    monkeypatch.setattr(_validation, "available_memory", lambda: 2**20)
    started = []
    monkeypatch.setattr(module.voronoi, "delaunay", lambda *a, **k: started.append(1))
    with pytest.raises(MemoryError, match=rf"^{what} of 1,500 points would need about \d+ MiB "
                                          r"of memory, but only 1 MiB is available.*subsample"):
        reconstruct(points)
    assert not started                                   # refused before any work
    monkeypatch.undo()
    monkeypatch.setattr(_validation, "available_memory",
                        lambda: module.MEMORY_PER_POINT * len(points))
    assert mesh.is_closed(reconstruct(points))           # an estimate that just fits passes
