"""The registry of the course's reconstruction methods, and ``reconstruct``.

Chapter 20's comparison and the ``surfrec`` command both run a method by its
name through :func:`reconstruct`; :data:`METHODS` says where each one lives
and which chapter teaches it.

Examples
--------
>>> sorted(METHODS)[:3]
['ball-pivoting', 'cocone', 'crust']
"""

import importlib

import numpy as np

__all__ = ["METHODS", "Method", "available", "reconstruct"]


class Method:
    """One reconstruction method of the course, as the CLI runs it.

    Parameters
    ----------
    name : str
        The name on the command line.
    module : str
        Its module, relative to ``surfrec_edu`` (``"voronoi_surfaces.cocone"``).
    chapter : str
        Where the course teaches it.
    run : callable
        ``run(module, points, normals, options) -> (vertices, faces)``.
    uses_normals : bool
        Whether the method uses oriented normals (estimated when absent).
    """

    def __init__(self, name, module, chapter, run, uses_normals=False):
        self.name, self.module, self.chapter = name, module, chapter
        self.run, self.uses_normals = run, uses_normals

    def available(self):
        """True when its module is part of this installation."""
        try:
            importlib.import_module(f"{__package__}.{self.module}")
        except ModuleNotFoundError as error:
            if error.name != f"{__package__}.{self.module}":
                raise                             # a broken import inside the module
            return False
        return True


def _faces_into_points(function):
    def run(module, points, normals, options):
        return points, getattr(module, function)(points, **options)
    return run


def _vertices_faces(function):
    def run(module, points, normals, options):
        return getattr(module, function)(points, normals=normals, **options)
    return run


def _power_crust(module, points, normals, options):
    result = module.power_crust(points, **options)
    return result.vertices, result.faces


def _ball_pivoting(module, points, normals, options):
    return points, module.ball_pivoting(points, normals=normals, **options)


METHODS = {method.name: method for method in [
    Method("crust", "voronoi_surfaces.crust3d", "Chapter 7", _faces_into_points("crust")),
    Method("cocone", "voronoi_surfaces.cocone", "Chapter 8", _faces_into_points("cocone")),
    Method("power-crust", "voronoi_surfaces.powercrust", "Chapter 9", _power_crust),
    Method("hoppe", "implicit.hoppe", "Chapter 15", _vertices_faces("reconstruct"), uses_normals=True),
    Method("rbf", "implicit.rbf", "Chapter 16", _vertices_faces("reconstruct"), uses_normals=True),
    Method("poisson", "implicit.poisson", "Chapter 17", _vertices_faces("reconstruct"), uses_normals=True),
    Method("mls", "implicit.mls", "Chapter 18", _vertices_faces("reconstruct"), uses_normals=True),
    Method("ball-pivoting", "implicit.ball_pivoting", "Chapter 19", _ball_pivoting, uses_normals=True),
]}
"""The course's reconstruction methods, by the name the command line and chapter 20 use."""


def reconstruct(points, method="cocone", *, normals=None, **options):
    """Run one of the course's methods on a point set.

    Parameters
    ----------
    points : array_like, shape (n, 3)
        Distinct points (merge duplicates with
        :func:`surfrec_edu.datasets.remove_duplicates` first).
    method : str, optional
        A key of :data:`METHODS`.
    normals : array_like, shape (n, 3), optional
        Oriented normals, for the methods that use them.
    **options
        Passed to the method's function.

    Returns
    -------
    vertices : ndarray, shape (k, 3)
    faces : ndarray of int, shape (m, 3)

    Raises
    ------
    ValueError
        If ``method`` is unknown or not installed, or the input is bad (the
        method's own checks).
    """
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; choose one of {sorted(METHODS)}")
    chosen = METHODS[method]
    if not chosen.available():
        raise ValueError(f"method {method!r} ({chosen.chapter}) is not in this version of "
                         f"surfrec_edu; available: {available()}")
    module = importlib.import_module(f"{__package__}.{chosen.module}")
    points = np.asarray(points, dtype=float)
    vertices, faces = chosen.run(module, points, normals if chosen.uses_normals else None, options)
    return np.asarray(vertices, dtype=float), np.asarray(faces, dtype=np.int64)


def available():
    """The names of the methods this installation has."""
    return [name for name, method in METHODS.items() if method.available()]
