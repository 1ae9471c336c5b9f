"""The self-check of chapter 02's coding exercise accepts right answers only."""

import numpy as np

from surfrec_edu.course import exercises


def circumcenter(a, b, c):
    """The chapter's solution, restated: solve for the centre relative to ``a``."""
    a, b, c = (np.asarray(p, dtype=float) for p in (a, b, c))
    u, v = b - a, c - a
    d = 2 * (u[0] * v[1] - u[1] * v[0])
    x = (v[1] * (u @ u) - u[1] * (v @ v)) / d
    y = (u[0] * (v @ v) - v[0] * (u @ u)) / d
    return a + np.array([x, y])


def by_least_squares(a, b, c):
    """A different correct method: the linear system 2 (p_i - a) . x = |p_i|^2 - |a|^2."""
    a, b, c = (np.asarray(p, dtype=float) for p in (a, b, c))
    matrix = 2 * np.array([b - a, c - a])
    rhs = np.array([b @ b - a @ a, c @ c - a @ a])
    return np.linalg.lstsq(matrix, rhs, rcond=None)[0]


def quiet(func):
    messages = []
    return exercises.check_circumcenter(func, out=messages.append), messages


def test_solution_passes():
    ok, messages = quiet(circumcenter)
    assert ok and "all 7 checks passed" in messages[-1]


def test_another_correct_method_passes():
    assert quiet(by_least_squares)[0]


def test_stub_fails_with_a_reminder():
    def stub(a, b, c):
        raise NotImplementedError

    ok, messages = quiet(stub)
    assert not ok and "not written yet" in messages[0]


def test_centroid_fails():
    ok, messages = quiet(lambda a, b, c: (np.asarray(a) + b + c) / 3)
    assert not ok and any("Hint" in m for m in messages)


def test_forgetting_to_add_the_vertex_back_fails():
    ok, _ = quiet(lambda a, b, c: circumcenter(a, b, c) - np.asarray(a))
    assert not ok


def test_orientation_dependent_answer_fails():
    def absolute_denominator(a, b, c):
        a, b, c = (np.asarray(p, dtype=float) for p in (a, b, c))
        u, v = b - a, c - a
        d = abs(2 * (u[0] * v[1] - u[1] * v[0]))
        return a + np.array([v[1] * (u @ u) - u[1] * (v @ v), u[0] * (v @ v) - v[0] * (u @ u)]) / d

    assert not quiet(absolute_denominator)[0]


def test_wrong_shape_fails():
    assert not quiet(lambda a, b, c: circumcenter(a, b, c)[None, :])[0]


def test_a_crash_is_reported_not_raised():
    ok, messages = quiet(lambda a, b, c: 1 / 0)
    assert not ok and "ZeroDivisionError" in messages[0]
