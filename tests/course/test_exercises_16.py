"""The self-check of chapter 16's coding exercise accepts right answers only."""

import numpy as np

from surfrec_edu.implicit import rbf
from surfrec_edu.course import exercises


def triharmonic_system(centres):
    """The chapter's solution."""
    n = len(centres)
    A = rbf.triharmonic(np.linalg.norm(centres[:, None] - centres[None], axis=2))
    P = np.c_[np.ones(n), centres]
    return np.block([[A, P], [P.T, np.zeros((4, 4))]])


def quiet(func):
    messages = []
    return exercises.check_triharmonic_system(func, out=messages.append), messages


def test_solution_passes():
    ok, messages = quiet(triharmonic_system)
    assert ok and "all 4 checks passed" in messages[-1]


def test_solution_system_interpolates():
    rng = np.random.default_rng(0)
    centres = rng.normal(size=(30, 3))
    values = rng.normal(size=30)
    solution = np.linalg.solve(triharmonic_system(centres), np.r_[values, np.zeros(4)])
    model = rbf.RBFModel("triharmonic", centres, solution[:30], solution[30:], None)
    assert np.allclose(model(centres), values)


def test_stub_fails_with_a_reminder():
    def stub(centres):
        raise NotImplementedError

    ok, messages = quiet(stub)
    assert not ok and "not written yet" in messages[0]


def test_squared_distances_fail():
    def squared(centres):
        m = triharmonic_system(centres)
        n = len(centres)
        m[:n, :n] = m[:n, :n] ** (2 / 3)
        return m

    ok, messages = quiet(squared)
    assert not ok and any("Hint" in m for m in messages)


def test_missing_polynomial_fails():
    def no_polynomial(centres):
        n = len(centres)
        return triharmonic_system(centres)[:n, :n]

    assert not quiet(no_polynomial)[0]
