"""Checks of the exercises on comparing the methods (chapter 20)."""

import numpy as np

from ...foundations.mesh import sphere_mesh, triangle_quality
from .checking import Case, run_checks

__all__ = ["check_radius_ratio"]


# --------------------------------------------------------------------------
# Chapter 20: comparing the methods


def check_radius_ratio(func, *, out=print):
    """Check a reader's ``radius_ratio(vertices, faces)`` (exercise ``ex-20-radius-ratio``).

    The function returns the radius ratio ``2 r / R`` of each triangle, shape
    ``(m,)``: 1 for an equilateral triangle, 0 for a degenerate one. It is
    compared with :func:`surfrec_edu.mesh.triangle_quality` on single
    triangles of known shape and on random meshes.

    Parameters
    ----------
    func : callable
        ``func(vertices, faces) -> ndarray``.
    out : callable, optional
        Where feedback goes.

    Returns
    -------
    bool
        True when every case passes.
    """
    rng = np.random.default_rng(2020)
    h = np.sqrt(3) / 2
    one = np.array([[0, 1, 2]])
    right = np.array([[0.0, 0, 0], [3, 0, 0], [0, 4, 0]])        # r = 1, R = 2.5: ratio 0.8
    cases = [
        Case("an equilateral triangle of side 2, far from the origin",
             (np.array([[0.0, 0, 0], [2, 0, 0], [1, 2 * h, 0]]) + 1e3, one), np.array([1.0]),
             hint="For a = b = c the ratio is 1: check the half perimeter s = (a + b + c) / 2."),
        Case("the 3-4-5 right triangle (r = 1, R = 2.5)", (right, one), np.array([0.8]),
             hint="Heron: area^2 = s (s - a)(s - b)(s - c); r = area / s and R = abc / (4 area)."),
        Case("three collinear points", (np.array([[0.0, 0, 0], [1, 0, 0], [3, 0, 0]]), one),
             np.array([0.0]), hint="A flat triangle has zero area, so its ratio is 0."),
        Case("a triangle with two corners at the same point",
             (np.array([[1.0, 2, 3], [1.0, 2, 3], [2, 0, 0]]), one), np.array([0.0]),
             hint="Two equal corners give a zero side: avoid dividing by zero, return 0 (np.where)."),
    ]
    vertices, faces = sphere_mesh(2)
    cases.append(Case("an icosphere (320 triangles)", (vertices, faces), triangle_quality(vertices, faces),
                      hint="Return one value per face, in the order of the faces."))
    points = rng.normal(size=(30, 3))
    random_faces = np.array([rng.choice(30, 3, replace=False) for _ in range(60)])
    cases.append(Case("60 random triangles", (points, random_faces), triangle_quality(points, random_faces),
                      hint="Use 8 (s - a)(s - b)(s - c) / (a b c)."))
    return run_checks(func, cases, name="radius_ratio", out=out)
