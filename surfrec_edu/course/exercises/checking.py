"""The machinery every exercise check shares.

A check builds :class:`Case` objects (arguments, the right answer, how to
compare, a hint) and hands them to :func:`run_checks`, which runs the
reader's function on each, prints friendly feedback (what was expected, what
came back, the hint; never the solution) and returns True when every case
passes. A stub that still raises ``NotImplementedError`` gets a reminder,
not a traceback, so a student notebook runs to its end.
"""

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

__all__ = ["Case", "allclose_up_to_order", "cases_from", "run_checks"]


@dataclass
class Case:
    """One test case of a coding exercise.

    Attributes
    ----------
    describe : str
        How the case is named in feedback ("4 random points in the plane").
    args : tuple
        Positional arguments for the reader's function.
    expected : Any
        The right answer.
    compare : callable, optional
        ``compare(got, expected) -> bool``; ``numpy.allclose`` on arrays by
        default.
    hint : str, optional
        Shown when this case fails.
    """

    describe: str
    args: tuple
    expected: Any
    compare: Callable[[Any, Any], bool] | None = None
    hint: str = ""


def _default_compare(got, expected):
    got = np.asarray(got)
    expected = np.asarray(expected)
    return got.shape == expected.shape and np.allclose(got, expected, rtol=1e-7, atol=1e-9)


def allclose_up_to_order(got, expected):
    """True if two arrays hold the same rows, in any order (edges, triangles)."""
    got = np.asarray(got)
    expected = np.asarray(expected)
    if got.shape != expected.shape:
        return False
    return np.allclose(np.sort(np.sort(got, axis=1), axis=0), np.sort(np.sort(expected, axis=1), axis=0))


def cases_from(reference, examples, **tolerance):
    """Cases whose expected answers the reference solution computes.

    Parameters
    ----------
    reference : callable
        The private reference implementation, called as ``reference(*args)``.
    examples : iterable of (str, tuple, str)
        ``(describe, args, hint)`` for each case.
    **tolerance
        ``rtol`` / ``atol`` for :func:`numpy.allclose`; an answer must also
        have the expected shape.

    Returns
    -------
    list of Case
    """
    def same_array(got, want):
        return np.shape(got) == np.shape(want) and np.allclose(got, want, **tolerance)

    return [Case(describe, args, reference(*args), same_array, hint)
            for describe, args, hint in examples]


def _short(value, limit=300):
    text = np.array2string(value, precision=4, threshold=12) if isinstance(value, np.ndarray) else repr(value)
    return text if len(text) <= limit else text[:limit] + " ..."


def run_checks(func, cases, *, name, out=print):
    """Run ``func`` on every case and print feedback.

    Parameters
    ----------
    func : callable
        The reader's function.
    cases : iterable of Case
    name : str
        The exercise's name, used in the feedback.
    out : callable, optional
        Where feedback goes (``print`` by default).

    Returns
    -------
    bool
        True when every case passed.
    """
    cases = list(cases)
    for number, case in enumerate(cases, start=1):
        try:
            got = func(*case.args)
        except NotImplementedError:
            out(f"{name}: not written yet. Replace `raise NotImplementedError` with your code "
                "and run this cell again.")
            return False
        except Exception as error:  # the reader's code failed: say how, gently
            out(f"{name}: case {number} ({case.describe}) raised {type(error).__name__}: {error}")
            if case.hint:
                out(f"  Hint: {case.hint}")
            return False
        compare = case.compare or _default_compare
        try:
            ok = bool(compare(got, case.expected))
        except Exception:
            ok = False
        if not ok:
            out(f"{name}: case {number} ({case.describe}) is not right yet.")
            out(f"  expected: {_short(np.asarray(case.expected) if isinstance(case.expected, (list, tuple)) else case.expected)}")
            out(f"  got:      {_short(got)}")
            if case.hint:
                out(f"  Hint: {case.hint}")
            return False
    out(f"{name}: all {len(cases)} checks passed. Well done!")
    return True
