"""The self-check of chapter 9's coding exercise (ex-09-power-vertex)."""

import numpy as np

from surfrec_edu.course import exercises


def solution(centers, radii):
    c = np.asarray(centers, dtype=float)
    r = np.asarray(radii, dtype=float)
    w = (c * c).sum(axis=1) - r**2
    return np.linalg.solve(2 * (c[1:] - c[0]), w[1:] - w[0])


def circumcentre(centers, radii):
    """Wrong: ignores the radii (the Voronoi vertex, not the power vertex)."""
    return solution(centers, np.zeros(len(radii)))


def plus_sign(centers, radii):
    """Wrong: |x - c|^2 + r^2 instead of minus."""
    c = np.asarray(centers, dtype=float)
    w = (c * c).sum(axis=1) + np.asarray(radii, dtype=float) ** 2
    return np.linalg.solve(2 * (c[1:] - c[0]), w[1:] - w[0])


def stub(centers, radii):
    raise NotImplementedError


def test_solution_passes():
    lines = []
    assert exercises.check_power_vertex(solution, out=lines.append)
    assert "passed" in lines[-1]


def test_stub_fails_with_a_reminder():
    lines = []
    assert not exercises.check_power_vertex(stub, out=lines.append)
    assert "not written yet" in lines[0]


def test_wrong_answers_fail():
    for wrong in (circumcentre, plus_sign, lambda c, r: solution(c, r)[:1]):
        lines = []
        assert not exercises.check_power_vertex(wrong, out=lines.append)
        assert "not right yet" in lines[0]
