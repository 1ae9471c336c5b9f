"""The self-check of exercise ex-20-radius-ratio: the solution passes, stubs and wrong answers fail."""

import numpy as np

from surfrec_edu.foundations import mesh
from surfrec_edu.course import exercises


def quiet(*args):
    pass


def test_solution_passes():
    assert exercises.check_radius_ratio(mesh.triangle_quality, out=quiet)


def test_stub_fails_with_a_reminder():
    said = []

    def stub(vertices, faces):
        raise NotImplementedError

    assert not exercises.check_radius_ratio(stub, out=said.append)
    assert "not written yet" in said[0]


def test_wrong_answers_fail():
    def r_over_R(vertices, faces):                 # forgot the factor 2
        return mesh.triangle_quality(vertices, faces) / 2

    def no_guard(vertices, faces):                 # divides by zero on degenerate triangles
        p = np.asarray(vertices, float)[np.asarray(faces)]
        a, b, c = (np.linalg.norm(p[:, i] - p[:, j], axis=1) for i, j in [(1, 2), (2, 0), (0, 1)])
        s = (a + b + c) / 2
        return 8 * (s - a) * (s - b) * (s - c) / (a * b * c)

    said = []
    assert not exercises.check_radius_ratio(r_over_R, out=said.append)
    assert "not right yet" in said[0]
    with np.errstate(all="ignore"):
        assert not exercises.check_radius_ratio(no_guard, out=quiet)
