"""The self-check of chapter 04's coding exercise accepts right answers only."""

import numpy as np

from surfrec_edu.course import exercises


def ellipse_lfs(a, b, t):
    """The chapter's solution: distance to the segment between the centres of curvature."""
    t = np.asarray(t, dtype=float)
    x, y = a * np.cos(t), b * np.sin(t)
    if a >= b:
        c = (a * a - b * b) / a
        return np.hypot(x - np.clip(x, -c, c), y)
    c = (b * b - a * a) / b
    return np.hypot(x, y - np.clip(y, -c, c))


def quiet(func):
    messages = []
    return exercises.check_ellipse_lfs(func, out=messages.append), messages


def test_solution_passes():
    ok, messages = quiet(ellipse_lfs)
    assert ok and "all 5 checks passed" in messages[-1]


def test_stub_fails_with_a_reminder():
    def stub(a, b, t):
        raise NotImplementedError

    ok, messages = quiet(stub)
    assert not ok and "not written yet" in messages[0]


def test_wrong_answers_fail():
    radius_of_curvature = lambda a, b, t: (                                      # noqa: E731
        (a * a * np.sin(t) ** 2 + b * b * np.cos(t) ** 2) ** 1.5 / (a * b))
    unclipped = lambda a, b, t: np.abs(b * np.sin(np.asarray(t)))               # noqa: E731
    for wrong in (radius_of_curvature, unclipped):
        ok, messages = quiet(wrong)
        assert not ok and "is not right yet" in messages[0]
