"""Loaders of the real data: the Stanford bunny, its scans, test meshes, samples.

:func:`load_bunny` gives the bunny's 35,947 points and its zippered mesh,
:func:`load_bunny_scans` its ten original range scans [1]_ (in the world
frame or their own), :func:`load_model` the closed test meshes (fandisk,
rocker arm, armadillo) and :func:`load_powercrust_sample` the sample inputs
of Amenta's power crust program. Each file comes through
:func:`~surfrec_edu.datasets.fetching.fetch` (data folder, cache or a
checked download), is parsed once per process, and every call returns
fresh arrays.

The Stanford Computer Graphics Laboratory asks that the bunny be credited
to it; see the book's data credits page.

References
----------
.. [1] G. Turk and M. Levoy, "Zippered polygon meshes from range images",
   SIGGRAPH 1994. Data: The Stanford 3D Scanning Repository,
   http://graphics.stanford.edu/data/3Dscanrep/
"""

import functools
from typing import NamedTuple

import numpy as np

from ..foundations.io import read_mesh, read_points
from ..scans.range_images import RangeImage, read_stanford_conf, read_stanford_range_grid
from .catalogue import BUNNY_SCANS, MODELS, POWERCRUST_SAMPLES
from .fetching import fetch

__all__ = ["Bunny", "load_bunny", "load_bunny_scans", "load_model", "load_powercrust_sample"]


def _file_key(path):
    stat = path.stat()
    return str(path.resolve()), stat.st_size, stat.st_mtime_ns


def _readonly(*arrays):
    for array in arrays:
        array.flags.writeable = False
    return arrays


@functools.lru_cache(maxsize=32)
def _cached_mesh(key):
    return _readonly(*read_mesh(key[0]))


@functools.lru_cache(maxsize=32)
def _cached_points(key):
    return _readonly(read_points(key[0]))[0]


@functools.lru_cache(maxsize=32)
def _cached_scan(key):
    return _readonly(read_stanford_range_grid(key[0]).points)[0]


@functools.lru_cache(maxsize=4)
def _cached_conf(key):
    poses = read_stanford_conf(key[0])
    for pose in poses.values():
        pose.flags.writeable = False
    return poses


class Bunny(NamedTuple):
    """The Stanford bunny: its points and its zippered mesh.

    Unpacks as ``points, (vertices, faces) = load_bunny()``.

    Attributes
    ----------
    points : ndarray of float64, shape (35947, 3)
        All vertices of ``bun_zipper.ply``, the point cloud of the course.
    mesh : tuple of ndarray
        ``(vertices (35947, 3), faces (69451, 3))`` as stored; faces use
        34,834 of the vertices, and the mesh has holes (it is not closed).
    """

    points: np.ndarray
    mesh: tuple

    @property
    def vertices(self):
        """``mesh[0]``."""
        return self.mesh[0]

    @property
    def faces(self):
        """``mesh[1]``."""
        return self.mesh[1]


def load_bunny():
    """The Stanford bunny's 35,947 points and its zippered mesh ``bun_zipper.ply``.

    Returns
    -------
    Bunny
        ``(points, (vertices, faces))``: ``points`` (35947, 3) float64, the
        mesh's vertices (35947, 3) float64 (the same values, another copy)
        and faces (69451, 3) int64. Units: metres (the bunny is about 15 cm
        wide). Every call returns fresh copies; the file is parsed once per
        process.

    Raises
    ------
    DataUnavailableError, ChecksumError
        See :func:`fetch`.

    Examples
    --------
    >>> points, (vertices, faces) = load_bunny()  # doctest: +SKIP
    >>> points.shape, faces.shape  # doctest: +SKIP
    ((35947, 3), (69451, 3))
    """
    vertices, faces = _cached_mesh(_file_key(fetch("stanford_bunny/reconstruction/bun_zipper.ply")))
    return Bunny(vertices.copy(), (vertices.copy(), faces.copy()))


def load_bunny_scans(aligned=True):
    """The ten original range scans of the bunny, in ``bun.conf`` order.

    Parameters
    ----------
    aligned : bool, optional
        True (default): each scan moved into the world frame of
        ``bun_zipper.ply`` by its ``bun.conf`` pose; its ``pose`` is then the
        identity and its ``view_direction`` the scanner's viewing direction
        in the world frame. False: each scan in its own frame (scanner
        looking along -z), with the ``bun.conf`` pose as its ``pose``.

    Returns
    -------
    list of RangeImage
        Named ``bun000``, ``bun045``, ``bun090``, ``bun180``, ``bun270``,
        ``top2``, ``top3``, ``bun315``, ``chin``, ``ear_back``; grids of
        400 rows and 512 columns, 30,000 to 40,000 valid cells each. The
        files are parsed once per process; every call returns fresh arrays.

    Raises
    ------
    DataUnavailableError, ChecksumError
        See :func:`fetch`.

    Examples
    --------
    >>> scans = load_bunny_scans()  # doctest: +SKIP
    >>> [s.name for s in scans][:3], scans[0].shape  # doctest: +SKIP
    (['bun000', 'bun045', 'bun090'], (400, 512))
    """
    poses = _cached_conf(_file_key(fetch("stanford_bunny/data/bun.conf")))
    missing = [s for s in BUNNY_SCANS if s not in poses]
    if missing:
        raise ValueError(f"bun.conf has no pose for {', '.join(missing)}")
    scans = []
    for name in poses:
        grid = _cached_scan(_file_key(fetch(f"stanford_bunny/data/{name}.ply")))
        scan = RangeImage(grid, pose=poses[name], view_direction=(0.0, 0.0, -1.0), name=name)
        scans.append(scan.to_world() if aligned else scan)
    return scans


def load_model(name):
    """A test mesh: ``"fandisk"``, ``"rocker-arm"``, ``"armadillo"`` or ``"stanford-bunny"``.

    ``fandisk`` (6,475 vertices, sharp edges) and ``rocker-arm`` (10,044)
    are closed, from the common 3D test models; ``armadillo`` is a closed
    25,002-vertex decimation of the Stanford armadillo; ``stanford-bunny``
    is ``bun_zipper.ply``'s mesh as an OBJ file (35,947 vertices, 34,834 of
    them used; not closed). See the data credits page for their sources.

    Parameters
    ----------
    name : str

    Returns
    -------
    vertices : ndarray of float64, shape (n, 3)
        All ``v`` lines of the file.
    faces : ndarray of int64, shape (m, 3)

    Raises
    ------
    ValueError
        If the name is unknown.
    DataUnavailableError, ChecksumError
        See :func:`fetch`.

    Examples
    --------
    >>> vertices, faces = load_model("fandisk")  # doctest: +SKIP
    >>> vertices.shape, faces.shape  # doctest: +SKIP
    ((6475, 3), (12946, 3))
    """
    if name not in MODELS:
        raise ValueError(f"unknown model {name!r}; choose one of {', '.join(MODELS)}")
    vertices, faces = _cached_mesh(_file_key(fetch(MODELS[name])))
    return vertices.copy(), faces.copy()


def load_powercrust_sample(name):
    """A sample input of Amenta's power crust program: ``"hotdogs"`` or ``"knot"``.

    Parameters
    ----------
    name : str

    Returns
    -------
    points : ndarray of float64, shape (n, 3)
        1,748 points (hotdogs) or 1,281 (knot).

    Raises
    ------
    ValueError
        If the name is unknown.
    DataUnavailableError, ChecksumError
        See :func:`fetch`.

    Examples
    --------
    >>> load_powercrust_sample("knot").shape  # doctest: +SKIP
    (1281, 3)
    """
    if name not in POWERCRUST_SAMPLES:
        raise ValueError(f"unknown sample {name!r}; choose one of {', '.join(POWERCRUST_SAMPLES)}")
    return _cached_points(_file_key(fetch(POWERCRUST_SAMPLES[name]))).copy()
