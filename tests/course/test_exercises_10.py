"""The self-check of chapter 10's coding exercise accepts right answers only."""

import numpy as np

from surfrec_edu.course import exercises


def grid_triangles(points):
    """The chapter's solution: corner indices per square, shorter diagonal, three-corner squares."""
    valid = np.isfinite(points[..., 0])
    index = np.full(valid.shape, -1)
    index[valid] = np.arange(valid.sum())
    vertices = points[valid]
    faces = []
    rows, cols = valid.shape
    for r in range(rows - 1):
        for c in range(cols - 1):
            a, b = index[r, c], index[r, c + 1]
            d, e = index[r + 1, c], index[r + 1, c + 1]
            corners = [i for i in (a, b, e, d) if i >= 0]   # around the square
            if len(corners) == 3:
                faces.append(corners)
            elif len(corners) == 4:
                if np.linalg.norm(vertices[a] - vertices[e]) <= np.linalg.norm(vertices[b] - vertices[d]):
                    faces += [[a, b, e], [a, e, d]]
                else:
                    faces += [[a, b, d], [b, e, d]]
    return np.array(faces, dtype=int).reshape(-1, 3)


def longer_diagonal(points):
    """A wrong answer: always the other diagonal."""
    valid = np.isfinite(points[..., 0])
    index = np.full(valid.shape, -1)
    index[valid] = np.arange(valid.sum())
    vertices = points[valid]
    faces = []
    for r in range(valid.shape[0] - 1):
        for c in range(valid.shape[1] - 1):
            a, b, d, e = index[r, c], index[r, c + 1], index[r + 1, c], index[r + 1, c + 1]
            corners = [i for i in (a, b, e, d) if i >= 0]
            if len(corners) == 3:
                faces.append(corners)
            elif len(corners) == 4:
                if np.linalg.norm(vertices[a] - vertices[e]) > np.linalg.norm(vertices[b] - vertices[d]):
                    faces += [[a, b, e], [a, e, d]]
                else:
                    faces += [[a, b, d], [b, e, d]]
    return np.array(faces, dtype=int).reshape(-1, 3)


def quiet(func):
    messages = []
    return exercises.check_grid_triangulation(func, out=messages.append), messages


def test_solution_passes():
    ok, messages = quiet(grid_triangles)
    assert ok and "all 4 checks passed" in messages[-1]


def test_stub_fails_without_traceback():
    def stub(points):
        raise NotImplementedError

    ok, messages = quiet(stub)
    assert not ok and "not written yet" in messages[0]


def test_longer_diagonal_is_caught():
    ok, messages = quiet(longer_diagonal)
    assert not ok
    assert any("shorter" in m for m in messages)


def test_ignoring_three_corner_squares_is_caught():
    def only_full_squares(points):
        faces = grid_triangles(points)
        valid = np.isfinite(points[..., 0])
        if valid.all():
            return faces
        return faces[: len(faces) // 2]

    assert not quiet(only_full_squares)[0]


def test_empty_result_must_have_three_columns():
    def flat_empty(points):
        faces = grid_triangles(points)
        return faces if len(faces) else np.array([], dtype=int)

    ok, messages = quiet(flat_empty)
    assert not ok and any("(0, 3)" in m for m in messages)


def test_order_and_orientation_are_free():
    def reversed_and_shuffled(points):
        faces = grid_triangles(points)[:, ::-1]
        return faces[np.random.default_rng(0).permutation(len(faces))]

    assert quiet(reversed_and_shuffled)[0]
