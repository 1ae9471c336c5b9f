"""The self-check of chapter 13's coding exercise accepts right answers only."""

import numpy as np

from surfrec_edu.course import exercises


def ray_zero_crossing(z, depths, weights):
    """The chapter's solution: average the weighted distances, interpolate the sign change."""
    D = (weights[None, :] * (z[:, None] - depths[None, :])).sum(axis=1) / weights.sum()
    k = np.flatnonzero((D[:-1] < 0) & (D[1:] >= 0))[0]
    return z[k] - D[k] * (z[k + 1] - z[k]) / (D[k + 1] - D[k])


def unweighted(z, depths, weights):
    """A wrong answer: ignores the weights."""
    return ray_zero_crossing(z, depths, np.ones_like(weights))


def nearest_sample(z, depths, weights):
    """A wrong answer: the sample nearest the crossing, no interpolation."""
    D = (weights[None, :] * (z[:, None] - depths[None, :])).sum(axis=1) / weights.sum()
    return z[np.argmin(np.abs(D))]


def quiet(func):
    messages = []
    return exercises.check_ray_zero_crossing(func, out=messages.append), messages


def test_solution_passes():
    ok, messages = quiet(ray_zero_crossing)
    assert ok, messages


def test_solution_equals_weighted_mean_depth():
    rng = np.random.default_rng(0)
    depths, weights = rng.uniform(-0.5, 0.5, 4), rng.uniform(0.1, 1, 4)
    got = ray_zero_crossing(np.linspace(-1, 1, 11), depths, weights)
    assert np.isclose(got, np.average(depths, weights=weights))


def test_stub_fails_gently():
    def stub(z, depths, weights):
        raise NotImplementedError

    ok, messages = quiet(stub)
    assert not ok and "not written yet" in messages[0]


def test_wrong_answers_fail():
    for wrong in (unweighted, nearest_sample):
        ok, messages = quiet(wrong)
        assert not ok and "not right yet" in messages[0]
