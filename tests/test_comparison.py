"""The comparison harness: standard cases with their truths, and honest measurements."""

import numpy as np
import pytest

from surfrec_edu import comparison, datasets
from surfrec_edu.foundations import mesh


@pytest.fixture(scope="module")
def cases():
    return comparison.standard_cases(size="tiny")


def test_standard_cases(cases):
    names = [c.name for c in cases]
    assert names == ["smooth", "bunny", "noisy", "undersampled", "sharp"]
    torus = datasets.torus()
    for case in cases:
        assert case.points.ndim == 2 and case.points.shape[1] == 3
        assert len(np.unique(case.points, axis=0)) == len(case.points)
        if case.normals is not None:
            assert case.normals.shape == case.points.shape
    smooth, bunny, noisy, under, sharp = cases
    assert np.abs(torus.implicit(smooth.truth)).max() < 1e-6          # truth on the torus
    assert smooth.genus == noisy.genus == under.genus == 1 and bunny.genus is None
    # The noise is about half the spacing: the points leave the surface by that much.
    spacing = np.sqrt(4 * np.pi**2 * 0.4 / len(noisy.points))
    off = np.abs(torus.distance_estimate(noisy.points)) if hasattr(torus, "distance_estimate") else None
    if off is not None:
        assert 0.3 * spacing < np.sqrt(np.mean(off**2)) / np.sqrt(1 / 3) < 1.0 * spacing
    assert isinstance(sharp.truth, tuple) and mesh.is_closed(sharp.truth[1])
    with pytest.raises(ValueError, match="size"):
        comparison.standard_cases(size="huge")


def test_evaluate_a_perfect_and_a_broken_mesh():
    vertices, faces = mesh.torus_mesh(n=48, m=24)
    truth = mesh.sample_surface(vertices, faces, n=20_000, seed=1)[0]
    case = comparison.Case("t", vertices, None, truth, 1, "")
    good = comparison.evaluate(vertices, faces, case)
    assert good["closed"] and good["edge_manifold"] and good["genus"] == 1 and good["genus_right"]
    assert good["hausdorff"] < 0.02 and good["holes"] == 0 and good["samples_used"] == 1.0
    assert 0 < good["quality_min"] <= good["quality_median"] <= 1
    half = faces[vertices[faces].mean(axis=1)[:, 0] > 0]                 # the x > 0 half
    broken = comparison.evaluate(vertices, half, case)
    assert not broken["closed"] and broken["holes"] >= 1 and broken["genus_right"] is False
    assert broken["hausdorff"] > 5 * good["hausdorff"]                  # half the torus is missing
    empty = comparison.evaluate(vertices, faces[:0], case)
    assert empty["faces"] == 0 and empty["hausdorff"] is None and empty["genus_right"] is False


def test_compare_runs_methods_and_records_refusals(cases):
    rows = comparison.compare(cases[:1], ["cocone", "crust"], samples=5000)
    assert [r["method"] for r in rows] == ["cocone", "crust"]
    for row in rows:
        assert row["error"] is None and row["seconds"] > 0
        assert row["closed"] and row["genus_right"] and row["hausdorff"] < 0.03
    flat = comparison.Case("flat", np.c_[np.random.default_rng(0).random((30, 2)), np.zeros(30)],
                           None, np.zeros((10, 3)), None, "")
    refused = comparison.compare([flat], ["cocone"])
    assert refused[0]["error"] and "faces" not in refused[0]


def test_crust_1998_table():
    assert [row[1] for row in comparison.CRUST_1998] == [939, 16_864, 20_021, 35_947]
    assert len(datasets.load_bunny().points) == comparison.CRUST_1998[-1][1]
