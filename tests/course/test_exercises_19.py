"""The self-check of chapter 19's coding exercise (ex-19-ball-center)."""

import numpy as np

from surfrec_edu.course import exercises


def solution(a, b, c, rho, up):
    ab, ac = b - a, c - a
    n = np.cross(ab, ac)
    offset = (np.cross(n, ab) * (ac @ ac) + np.cross(ac, n) * (ab @ ab)) / (2 * (n @ n))
    h2 = rho**2 - offset @ offset
    if h2 < 0:
        return None
    n = n / np.linalg.norm(n)
    if n @ up < 0:
        n = -n
    return a + offset + np.sqrt(h2) * n


def circumcentre_only(a, b, c, rho, up):
    """Wrong: forgets to lift the centre off the plane."""
    ab, ac = b - a, c - a
    n = np.cross(ab, ac)
    return a + (np.cross(n, ab) * (ac @ ac) + np.cross(ac, n) * (ab @ ab)) / (2 * (n @ n))


def ignores_up(a, b, c, rho, up):
    """Wrong: always the side of cross(b - a, c - a)."""
    return solution(a, b, c, rho, np.cross(b - a, c - a))


def never_none(a, b, c, rho, up):
    """Wrong: returns a NaN-filled centre instead of None when no ball fits."""
    got = solution(a, b, c, rho, up)
    return np.full(3, np.nan) if got is None else got


def stub(a, b, c, rho, up):
    raise NotImplementedError


def test_solution_passes():
    lines = []
    assert exercises.check_ball_center(solution, out=lines.append)
    assert "passed" in lines[-1]


def test_stub_fails_with_a_reminder():
    lines = []
    assert not exercises.check_ball_center(stub, out=lines.append)
    assert "not written yet" in lines[0]


def test_wrong_answers_fail():
    for wrong in (circumcentre_only, ignores_up, never_none):
        lines = []
        assert not exercises.check_ball_center(wrong, out=lines.append)
        assert "not right yet" in lines[0]
