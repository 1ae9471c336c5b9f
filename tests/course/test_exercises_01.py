"""The self-check of chapter 01's coding exercise accepts right answers only."""

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from surfrec_edu.foundations import mesh
from surfrec_edu.course import exercises


def count_boundary_loops(faces):
    """The chapter's solution, restated: components of the boundary-edge graph."""
    faces = np.asarray(faces)
    half = np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    edges, counts = np.unique(half, axis=0, return_counts=True)
    boundary = edges[counts == 1]
    if len(boundary) == 0:
        return 0
    used, index = np.unique(boundary, return_inverse=True)
    index = index.reshape(-1, 2)
    graph = coo_matrix((np.ones(len(boundary)), (index[:, 0], index[:, 1])),
                       shape=(len(used), len(used)))
    return connected_components(graph, directed=False)[0]


def by_walking(faces):
    """A different correct method: the package's own walk."""
    return len(mesh.boundary_loops(faces))


def quiet(func):
    messages = []
    return exercises.check_count_boundary_loops(func, out=messages.append), messages


def test_solution_passes():
    ok, messages = quiet(count_boundary_loops)
    assert ok and "all 8 checks passed" in messages[-1]


def test_another_correct_method_passes():
    assert quiet(by_walking)[0]


def test_the_cases_cover_several_loop_counts():
    counts = []
    exercises.check_count_boundary_loops(lambda f: counts.append(by_walking(f)) or counts[-1],
                                         out=lambda _: None)
    assert set(counts) >= {0, 1, 2, 3}


def test_stub_fails_with_a_reminder():
    def stub(faces):
        raise NotImplementedError

    ok, messages = quiet(stub)
    assert not ok and "not written yet" in messages[0]


def test_counting_boundary_edges_fails_with_a_hint():
    ok, messages = quiet(lambda faces: len(mesh.boundary_edges(faces)))
    assert not ok and any("Hint" in m for m in messages)


def test_counting_boundary_vertices_fails():
    def vertices(faces):
        return len(np.unique(mesh.boundary_edges(faces)))

    assert not quiet(vertices)[0]


def test_assuming_vertices_numbered_from_zero_fails():
    def dense(faces):
        faces = np.asarray(faces)
        boundary = mesh.boundary_edges(faces)
        if len(boundary) == 0:
            return 0
        n = len(np.unique(faces))  # wrong when vertex numbers have gaps
        boundary = boundary[(boundary < n).all(axis=1)]
        graph = coo_matrix((np.ones(len(boundary)), (boundary[:, 0], boundary[:, 1])), shape=(n, n))
        labels = connected_components(graph, directed=False)[1]
        return len(np.unique(labels[np.unique(boundary)]))

    assert not quiet(dense)[0]


def test_returning_a_list_fails():
    assert not quiet(lambda faces: [by_walking(faces)])[0]
