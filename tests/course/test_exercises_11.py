"""The self-check of chapter 11's coding exercise accepts right answers only."""

import numpy as np

from surfrec_edu.course import exercises


def kabsch(a, b):
    """The chapter's solution: centre, SVD of the cross-covariance, reflection guard."""
    ca, cb = a.mean(axis=0), b.mean(axis=0)
    U, _, Vt = np.linalg.svd((a - ca).T @ (b - cb))
    d = np.sign(np.linalg.det(Vt.T @ U.T))
    R = Vt.T @ np.diag([1.0, 1.0, d]) @ U.T
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, cb - R @ ca
    return T


def unguarded(a, b):
    """A wrong answer: no reflection guard."""
    ca, cb = a.mean(axis=0), b.mean(axis=0)
    U, _, Vt = np.linalg.svd((a - ca).T @ (b - cb))
    R = Vt.T @ U.T
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, cb - R @ ca
    return T


def quiet(func):
    messages = []
    return exercises.check_best_rigid_transform(func, out=messages.append), messages


def test_solution_passes():
    ok, messages = quiet(kabsch)
    assert ok and "all 4 checks passed" in messages[-1]


def test_stub_fails_without_traceback():
    def stub(a, b):
        raise NotImplementedError

    ok, messages = quiet(stub)
    assert not ok and messages


def test_reflection_is_caught():
    ok, messages = quiet(unguarded)
    assert not ok
    assert any("mirror" in m for m in messages)


def test_translation_only_is_wrong():
    def no_rotation(a, b):
        T = np.eye(4)
        T[:3, 3] = b.mean(axis=0) - a.mean(axis=0)
        return T

    assert not quiet(no_rotation)[0]
