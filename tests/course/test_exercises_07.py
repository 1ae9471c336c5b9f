"""The self-check of chapter 7's coding exercise (ex-07-pole-angles)."""

import numpy as np

from surfrec_edu.course import exercises


def solution(points, faces, normals):
    p = points[faces]
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    cos = np.abs(np.einsum("mj,mkj->mk", n, normals[faces]))
    return np.arccos(np.clip(cos, 0.0, 1.0))


def signed(points, faces, normals):
    """Wrong: compares vectors, not lines, so a flipped pole vector gives pi - angle."""
    p = points[faces]
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return np.arccos(np.clip(np.einsum("mj,mkj->mk", n, normals[faces]), -1.0, 1.0))


def degrees(points, faces, normals):
    return np.degrees(solution(points, faces, normals))


def stub(points, faces, normals):
    raise NotImplementedError


def test_solution_passes():
    lines = []
    assert exercises.check_triangle_pole_angles(solution, out=lines.append)
    assert "passed" in lines[-1]


def test_stub_fails_with_a_reminder():
    lines = []
    assert not exercises.check_triangle_pole_angles(stub, out=lines.append)
    assert "not written yet" in lines[0]


def test_wrong_answers_fail():
    for wrong in (signed, degrees, lambda p, f, n: solution(p, f, n)[:, 0]):
        lines = []
        assert not exercises.check_triangle_pole_angles(wrong, out=lines.append)
        assert "not right yet" in lines[0]
