"""The self-check of chapter 18's coding exercise accepts right answers only."""

import numpy as np

from surfrec_edu.course import exercises


def imls(query, points, normals, h):
    """The chapter's solution."""
    query = np.asarray(query, dtype=float)
    diff = query[:, None, :] - points[None, :, :]
    w = np.exp(-(diff**2).sum(-1) / h**2)
    to_plane = np.einsum("mnd,nd->mn", diff, normals)
    return (w * to_plane).sum(axis=1) / w.sum(axis=1)


def quiet(func):
    messages = []
    return exercises.check_imls(func, out=messages.append), messages


def test_solution_passes():
    ok, messages = quiet(imls)
    assert ok and "all 5 checks passed" in messages[-1]


def test_loop_version_passes():
    def by_loops(query, points, normals, h):
        out = []
        for x in np.asarray(query, dtype=float):
            num = den = 0.0
            for p, n in zip(points, normals):
                w = np.exp(-np.dot(x - p, x - p) / h**2)
                num += w * np.dot(x - p, n)
                den += w
            out.append(num / den)
        return np.array(out)

    assert quiet(by_loops)[0]


def test_stub_fails_with_a_reminder():
    def stub(query, points, normals, h):
        raise NotImplementedError

    ok, messages = quiet(stub)
    assert not ok and "not written yet" in messages[0]


def test_unnormalised_sum_fails():
    def no_division(query, points, normals, h):
        diff = np.asarray(query)[:, None, :] - points[None]
        w = np.exp(-(diff**2).sum(-1) / h**2)
        return (w * np.einsum("mnd,nd->mn", diff, normals)).sum(1)

    ok, messages = quiet(no_division)
    assert not ok and any("Hint" in m for m in messages)


def test_wrong_weight_scale_fails():
    assert not quiet(lambda q, p, n, h: imls(q, p, n, 2 * h))[0]

