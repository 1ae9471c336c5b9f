"""The self-check of chapter 15's coding exercise accepts right answers only."""

import numpy as np
from scipy.spatial import cKDTree

from surfrec_edu.implicit import hoppe
from surfrec_edu.course import exercises


def tangent_plane_distance(query, centers, normals):
    """The chapter's solution."""
    query = np.asarray(query, dtype=float)
    _, nearest = cKDTree(centers).query(query)
    return np.einsum("ij,ij->i", query - centers[nearest], normals[nearest])


def quiet(func):
    messages = []
    return exercises.check_tangent_plane_distance(func, out=messages.append), messages


def test_solution_passes():
    ok, messages = quiet(tangent_plane_distance)
    assert ok and "all 5 checks passed" in messages[-1]


def test_the_package_function_passes():
    def with_package(query, centers, normals):
        return hoppe.signed_distance(query, centers, normals, center="sample",
                                     max_distance=np.inf, radius=np.finfo(float).max)
    assert quiet(with_package)[0]


def test_stub_fails_with_a_reminder():
    def stub(query, centers, normals):
        raise NotImplementedError

    ok, messages = quiet(stub)
    assert not ok and "not written yet" in messages[0]


def test_unsigned_distance_fails():
    ok, messages = quiet(lambda q, c, n: np.abs(tangent_plane_distance(q, c, n)))
    assert not ok and any("Hint" in m for m in messages)


def test_distance_to_the_centre_fails():
    def to_centre(query, centers, normals):
        d, _ = cKDTree(centers).query(query)
        return d

    assert not quiet(to_centre)[0]


def test_first_centre_instead_of_nearest_fails():
    def first(query, centers, normals):
        return (np.asarray(query) - centers[0]) @ normals[0]

    assert not quiet(first)[0]
