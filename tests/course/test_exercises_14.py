"""The self-check of chapter 14's coding exercise accepts right answers only."""

import numpy as np

from surfrec_edu.course import exercises


def cube_index(volume, level):
    """The chapter's solution, restated: one slice of the volume per corner."""
    volume = np.asarray(volume)
    nx, ny, nz = volume.shape
    index = np.zeros((nx - 1, ny - 1, nz - 1), dtype=np.int64)
    for c in range(8):
        i, j, k = c & 1, (c >> 1) & 1, (c >> 2) & 1
        corner = volume[i:nx - 1 + i, j:ny - 1 + j, k:nz - 1 + k]
        index |= (corner > level).astype(np.int64) << c
    return index


def by_loops(volume, level):
    """A different correct method: plain loops over cells and corners."""
    volume = np.asarray(volume)
    out = np.zeros(tuple(s - 1 for s in volume.shape), dtype=int)
    for cell in np.ndindex(*out.shape):
        for c in range(8):
            offset = np.array([c & 1, (c >> 1) & 1, (c >> 2) & 1])
            if volume[tuple(np.array(cell) + offset)] > level:
                out[cell] += 2 ** c
    return out


def quiet(func):
    messages = []
    return exercises.check_cube_index(func, out=messages.append), messages


def test_solution_passes():
    ok, messages = quiet(cube_index)
    assert ok and "all 6 checks passed" in messages[-1]


def test_another_correct_method_passes():
    assert quiet(by_loops)[0]


def test_stub_fails_with_a_reminder():
    def stub(volume, level):
        raise NotImplementedError

    ok, messages = quiet(stub)
    assert not ok and "not written yet" in messages[0]


def test_reversed_bit_order_fails():
    def reversed_bits(volume, level):
        index = cube_index(volume, level)
        return sum(((index >> c) & 1) << (7 - c) for c in range(8))

    ok, messages = quiet(reversed_bits)
    assert not ok and any("Hint" in m for m in messages)


def test_greater_or_equal_fails():
    def with_ties(volume, level):
        return cube_index(np.asarray(volume) + 1e-12 * (np.asarray(volume) == level), level)

    assert not quiet(with_ties)[0]


def test_wrong_shape_fails():
    assert not quiet(lambda volume, level: cube_index(volume, level)[:-1])[0]
