"""The course tooling checks its scalar arguments as the algorithms do.

One validator family (``surfrec_edu._validation``): a float where a count
belongs is a TypeError, a count out of range a ValueError, each naming the
argument.
"""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

from surfrec_edu.course import plotting, teaching


@pytest.mark.parametrize("case, error", [(3.0, TypeError), (True, TypeError), (-1, ValueError),
                                         (256, ValueError)])
def test_a_cube_case_is_an_integer_from_0_to_255(case, error):
    with pytest.raises(error, match="case"):
        plotting.cube_case_for_view(case)


@pytest.mark.parametrize("keywords, error, name", [
    (dict(spacing=0.0), ValueError, "spacing"), (dict(spacing="1"), TypeError, "spacing"),
    (dict(axis=3), ValueError, "axis"), (dict(axis=1.0), TypeError, "axis"),
    (dict(value=np.nan), ValueError, "value"),
])
def test_a_grid_slice_refuses_bad_scalars(keywords, error, name):
    arguments = dict(spacing=0.5, axis=2, value=0.0) | keywords
    with pytest.raises(error, match=name):
        plotting.grid_slice((4, 5, 6), (0, 0, 0), **arguments)


@pytest.mark.parametrize("seed", range(3))
def test_a_grid_slice_is_the_nearest_plane_clamped_to_the_grid(seed):
    rng = np.random.default_rng(seed)
    shape = tuple(rng.integers(2, 9, size=3))
    origin, spacing, axis = rng.normal(size=3), rng.uniform(0.1, 2), int(rng.integers(3))
    for value in rng.uniform(-20, 20, size=5):
        where = plotting.grid_slice(shape, origin, spacing, axis=axis, value=value)
        planes = origin[axis] + spacing * np.arange(shape[axis])
        assert where.index == np.argmin(np.abs(planes - value))
        volume = rng.normal(size=shape)
        assert np.array_equal(where.take(volume), np.take(volume, where.index, axis=axis).T)


def test_the_cocone_figure_refuses_a_sample_that_is_not_there():
    t = np.linspace(0, 2 * np.pi, 20, endpoint=False)
    points = np.c_[2 * np.cos(t), np.sin(t)]
    with pytest.raises(ValueError, match="site"):
        plotting.plot_cocone_2d(points, np.pi / 8, site=20)
    with pytest.raises(ValueError, match="reach"):
        plotting.plot_cocone_2d(points, np.pi / 8, reach=-1.0)
    plt.close("all")


@pytest.mark.parametrize("answer, error", [(True, TypeError), (1.0, TypeError), (-1, ValueError)])
def test_a_quiz_answer_is_the_index_of_an_option(answer, error):
    with pytest.raises(error, match="answer"):
        teaching.quiz("?", ["a", "b"], answer)
