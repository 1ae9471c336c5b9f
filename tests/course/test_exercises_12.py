"""The self-check of chapter 12's coding exercise accepts right answers only."""

import numpy as np

from surfrec_edu.course import exercises


def merge_walk(s, a, points):
    """The chapter's solution: the greedy merge walk along two facing chains."""
    a = list(a)[::-1]
    i = j = 0
    tris = []
    while i < len(s) - 1 or j < len(a) - 1:
        if i == len(s) - 1:
            step_s = False
        elif j == len(a) - 1:
            step_s = True
        else:
            step_s = (np.linalg.norm(points[s[i + 1]] - points[a[j]])
                      <= np.linalg.norm(points[s[i]] - points[a[j + 1]]))
        if step_s:
            tris.append((s[i + 1], s[i], a[j]))
            i += 1
        else:
            tris.append((a[j], a[j + 1], s[i]))
            j += 1
    return tris


def unoriented(s, a, points):
    """A wrong answer: the right triangles, but half of them flipped."""
    return [t if k % 2 else t[::-1] for k, t in enumerate(merge_walk(s, a, points))]


def always_s_first(s, a, points):
    """A wrong answer: walks s to its end, then a (a valid strip, but not the greedy one)."""
    a = list(a)[::-1]
    tris = [(s[i + 1], s[i], a[0]) for i in range(len(s) - 1)]
    tris += [(a[j], a[j + 1], s[-1]) for j in range(len(a) - 1)]
    return tris


def quiet(func):
    messages = []
    return exercises.check_merge_walk(func, out=messages.append), messages


def test_solution_passes():
    ok, messages = quiet(merge_walk)
    assert ok and "all 4 checks passed" in messages[-1]


def test_stub_fails_without_traceback():
    def stub(s, a, points):
        raise NotImplementedError

    ok, messages = quiet(stub)
    assert not ok and "not written yet" in messages[0]


def test_wrong_answers_fail_with_a_hint():
    for wrong in (unoriented, always_s_first):
        ok, messages = quiet(wrong)
        assert not ok
        assert any("Hint" in m for m in messages)
