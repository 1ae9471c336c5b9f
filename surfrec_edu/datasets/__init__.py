"""Data with known answers, perturbations of it, and the real scans of the course.

One idea per module::

    curves         plane curves with exact normals, curvature, arc length and
                   (ellipse, circle) medial axis: circle, ellipse, fourier_curve
    surfaces       closed surfaces with exact implicit functions and normals:
                   sphere, ellipsoid, torus, double_torus, stretched; even
                   sampling by farthest_point_subset
    random_shapes  shapes nobody tuned to: warped, blob, random_rigid_motion
    perturbations  seeded noise, outliers, uneven density; remove_duplicates
    catalogue      the real data files and where each is downloaded from
    fetching       data folder (SURFREC_DATA), cache, download, SHA-256 checks
    stanford       loaders: load_bunny, load_bunny_scans, load_model,
                   load_powercrust_sample

Every public name of these modules is importable from here
(``datasets.sphere``, ``datasets.load_bunny``, ...), which is how chapters,
tests and benchmarks use them. Real files are found in ``SURFREC_DATA``,
then in the cache, else downloaded once and checked against the SHA-256
sums the package ships (``surfrec_edu/data/SHA256SUMS.txt``); see
:mod:`~surfrec_edu.datasets.fetching`.
"""

from .catalogue import BASE_URLS, BUNNY_SCANS, MODELS, POWERCRUST_SAMPLES, REMOTE_FILES
from .curves import Circle, Curve, CurveSample, Ellipse, FourierCurve, circle, ellipse, fourier_curve
from .fetching import DOWNLOAD_TIMEOUT, ChecksumError, DataUnavailableError, cache_dir, data_dir, fetch
from .perturbations import add_noise, add_outliers, nonuniform_subsample, remove_duplicates
from .random_shapes import Blob, Warped, blob, random_rigid_motion, warped
from .stanford import Bunny, load_bunny, load_bunny_scans, load_model, load_powercrust_sample
from .surfaces import (DoubleTorus, Ellipsoid, Sphere, Stretched, Surface, SurfaceSample, Torus,
                       double_torus, ellipsoid, farthest_point_subset, sphere, stretched, torus)

__all__ = [
    # analytic curves (curves.py)
    "Curve",
    "CurveSample",
    "Ellipse",
    "Circle",
    "FourierCurve",
    "circle",
    "ellipse",
    "fourier_curve",
    # analytic surfaces (surfaces.py)
    "Surface",
    "SurfaceSample",
    "Sphere",
    "Ellipsoid",
    "Torus",
    "DoubleTorus",
    "sphere",
    "ellipsoid",
    "torus",
    "double_torus",
    "Stretched",
    "stretched",
    "farthest_point_subset",
    # random shapes (random_shapes.py)
    "Warped",
    "warped",
    "Blob",
    "blob",
    "random_rigid_motion",
    # perturbations (perturbations.py)
    "add_noise",
    "add_outliers",
    "nonuniform_subsample",
    "remove_duplicates",
    # real data: loaders (stanford.py)
    "Bunny",
    "load_bunny",
    "load_bunny_scans",
    "load_model",
    "load_powercrust_sample",
    # real data: files and sources (catalogue.py)
    "MODELS",
    "POWERCRUST_SAMPLES",
    "BUNNY_SCANS",
    "BASE_URLS",
    "REMOTE_FILES",
    # real data: finding and downloading (fetching.py)
    "fetch",
    "data_dir",
    "cache_dir",
    "DataUnavailableError",
    "ChecksumError",
    "DOWNLOAD_TIMEOUT",
]
