"""The self-check of chapter 17's coding exercise accepts right answers only."""

import numpy as np

from surfrec_edu.implicit import poisson
from surfrec_edu.course import exercises


def divergence(field, spacing):
    """The chapter's solution: backward differences of the staggered components."""
    return sum(field[a] - np.roll(field[a], 1, axis=a) for a in range(3)) / spacing


def quiet(func):
    messages = []
    return exercises.check_staggered_divergence(func, out=messages.append), messages


def test_solution_passes():
    ok, messages = quiet(divergence)
    assert ok and "all 5 checks passed" in messages[-1]


def test_solution_is_the_poisson_right_hand_side():
    """Lap chi = div V for the solver's chi (no smoothing): the exercise is the real thing."""
    rng = np.random.default_rng(0)
    field = rng.normal(size=(3, 6, 5, 4))
    chi = poisson.solve_poisson(field, 0.5, smoothing=0.0)
    laplacian = sum(np.roll(chi, -1, a) - 2 * chi + np.roll(chi, 1, a) for a in range(3)) / 0.25
    rhs = divergence(field, 0.5)
    assert np.allclose(laplacian, rhs - rhs.mean(), atol=1e-9)


def test_stub_fails_with_a_reminder():
    def stub(field, spacing):
        raise NotImplementedError

    ok, messages = quiet(stub)
    assert not ok and "not written yet" in messages[0]


def test_forward_differences_fail():
    def forward(field, spacing):
        return sum(np.roll(field[a], -1, axis=a) - field[a] for a in range(3)) / spacing

    ok, messages = quiet(forward)
    assert not ok and any("Hint" in m for m in messages)


def test_forgetting_the_spacing_fails():
    assert not quiet(lambda field, spacing: divergence(field, spacing) * spacing)[0]


def test_central_differences_fail():
    def central(field, spacing):
        return sum(np.roll(field[a], -1, a) - np.roll(field[a], 1, a) for a in range(3)) / (2 * spacing)

    assert not quiet(central)[0]
