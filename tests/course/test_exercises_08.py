"""The self-check of chapter 8's coding exercise (ex-08-flatness)."""

import numpy as np

from surfrec_edu.course import exercises


def solution(points, candidates, radius_plus):
    """The chapter's solution: circumradius |a||b||a - b| / (2 |a x b|)."""
    q = points[candidates]
    a, b = q[:, 1] - q[:, 0], q[:, 2] - q[:, 0]
    radius = (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1)
              * np.linalg.norm(a - b, axis=1) / (2 * np.linalg.norm(np.cross(a, b), axis=1)))
    widest = np.zeros(len(points))
    np.maximum.at(widest, candidates.ravel(), np.repeat(radius, 3))
    ratio = np.full(len(points), np.inf)
    on = widest > 0
    ratio[on] = widest[on] / radius_plus[on]
    return ratio


def smallest(points, candidates, radius_plus):
    """Wrong: the smallest circumradius at each sample, not the largest."""
    q = points[candidates]
    a, b = q[:, 1] - q[:, 0], q[:, 2] - q[:, 0]
    radius = (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1)
              * np.linalg.norm(a - b, axis=1) / (2 * np.linalg.norm(np.cross(a, b), axis=1)))
    least = np.full(len(points), np.inf)
    np.minimum.at(least, candidates.ravel(), np.repeat(radius, 3))
    return least / radius_plus


def zero_for_isolated(points, candidates, radius_plus):
    """Wrong: 0 instead of inf at samples on no candidate."""
    ratio = solution(points, candidates, radius_plus)
    return np.where(np.isinf(ratio), 0.0, ratio)


def stub(points, candidates, radius_plus):
    raise NotImplementedError


def test_solution_passes():
    lines = []
    assert exercises.check_cocone_flatness(solution, out=lines.append)
    assert "passed" in lines[-1]


def test_stub_fails_with_a_reminder():
    lines = []
    assert not exercises.check_cocone_flatness(stub, out=lines.append)
    assert "not written yet" in lines[0]


def test_wrong_answers_fail():
    wrongs = (smallest, zero_for_isolated,
              lambda p, c, r: solution(p, c, r) * r,                 # forgot to divide
              lambda p, c, r: solution(p, c, r)[: len(p) - 1])       # wrong shape
    for wrong in wrongs:
        lines = []
        assert not exercises.check_cocone_flatness(wrong, out=lines.append)
        assert "not right yet" in lines[0]
