"""All the surface methods of the course on the same inputs, measured the same way.

Five standard inputs (:func:`standard_cases`): a smooth closed surface, the
Stanford bunny, a noisy sample, an undersampled one and a shape with sharp
edges, each with its truth. :func:`evaluate` measures a reconstruction
against the truth (Hausdorff and Chamfer distances relative to the bounding
box diagonal, closed, manifold, genus, holes, triangle quality, samples
used) and :func:`compare` runs every method of :data:`surfrec_edu.methods.METHODS`
on every case, timing each.

Examples
--------
>>> cases = standard_cases(size="tiny")
>>> rows = compare(cases[:1], ["cocone"])
>>> rows[0]["method"], rows[0]["closed"]
('cocone', True)
"""

import time
from typing import NamedTuple

import numpy as np

from . import datasets
from ._validation import as_integer
from .methods import METHODS, reconstruct
from .foundations import mesh

__all__ = ["Case", "SIZES", "standard_cases", "distance_to_truth", "evaluate", "compare", "CRUST_1998"]

CRUST_1998 = [
    ("femur", 939, 2 * 60),
    ("golf club", 16_864, 12 * 60),
    ("foot", 20_021, 15 * 60),
    ("bunny", 35_947, 23 * 60),
]
"""The timing table of Amenta, Bern and Kamvysselis (1998) on an SGI Onyx:
(model, points, seconds)."""

SIZES = {
    # samples of the smooth torus, the noisy torus, the undersampled torus;
    # bunny points (all of them for "full"), dense truth samples
    "full": {"smooth": 12_000, "noisy": 12_000, "under": 400, "bunny": None, "truth": 200_000},
    "small": {"smooth": 4_000, "noisy": 4_000, "under": 400, "bunny": 6_000, "truth": 60_000},
    "tiny": {"smooth": 1_500, "noisy": 1_500, "under": 300, "bunny": 2_000, "truth": 20_000},
}
"""Point counts of the standard cases at each size."""


class Case(NamedTuple):
    """One input of the comparison and what it should give.

    Attributes
    ----------
    name : str
    points : ndarray, shape (n, 3)
    normals : ndarray, shape (n, 3), or None
        Exact oriented normals where known; None: the methods that need
        normals estimate and orient them.
    truth : ndarray, shape (k, 3), or (vertices, faces)
        Dense samples of the true surface, or its mesh.
    genus : int or None
        The true genus of a closed surface; None for an open one.
    description : str
    surface : object, optional
        The analytic surface (from :mod:`surfrec_edu.datasets`) when there is
        one: distances *to* the truth are then measured exactly, by
        projecting onto it, instead of to the nearest dense sample.
    """

    name: str
    points: np.ndarray
    normals: object
    truth: object
    genus: object
    description: str
    surface: object = None


def standard_cases(*, size="small", seed=0):
    """The five inputs of the comparison chapter.

    Parameters
    ----------
    size : {"full", "small", "tiny"}, optional
        Point counts (:data:`SIZES`): "full" for the benchmark, "small" for a
        live run in the notebook, "tiny" for tests.
    seed : int, optional

    Returns
    -------
    list of Case
        ``smooth`` (an evenly sampled torus, genus 1), ``bunny`` (the
        Stanford points; the truth is ``bun_zipper.ply``), ``noisy`` (the
        torus with Gaussian noise of half the sample spacing), ``undersampled``
        (the torus with spacing about half its local feature size) and
        ``sharp`` (the vertices of ``fandisk``, a closed CAD part with sharp
        edges).
    """
    if size not in SIZES:
        raise ValueError(f"size must be one of {sorted(SIZES)}, not {size!r}")
    seed = as_integer(seed, "seed")
    counts = SIZES[size]
    torus = datasets.torus()
    truth = torus.sample(counts["truth"], seed=seed + 100, even=False).points
    smooth = torus.sample(counts["smooth"], seed=seed)
    spacing = np.sqrt(4 * np.pi**2 * 1.0 * 0.4 / counts["noisy"])     # area / n
    noisy_clean = torus.sample(counts["noisy"], seed=seed + 1)
    noisy = datasets.add_noise(noisy_clean.points, 0.5 * spacing, seed=seed + 2)
    under = torus.sample(counts["under"], seed=seed + 3)

    bunny = datasets.load_bunny()
    bunny_points = bunny.points
    if counts["bunny"] is not None:
        keep = datasets.farthest_point_subset(bunny_points, counts["bunny"], seed=seed)
        bunny_points = bunny_points[keep]
    fandisk = datasets.load_model("fandisk")
    fan_vertices = fandisk[0][np.unique(fandisk[1])]

    return [
        Case("smooth", smooth.points, smooth.normals, truth, 1,
             f"an evenly sampled torus, {len(smooth.points):,} points", torus),
        Case("bunny", bunny_points, None, bunny.mesh, None,
             f"the Stanford bunny, {len(bunny_points):,} points (open: holes in its base)"),
        Case("noisy", noisy, noisy_clean.normals, truth, 1,
             f"the torus with Gaussian noise of half the spacing, {len(noisy):,} points", torus),
        Case("undersampled", under.points, under.normals, truth, 1,
             f"the torus with only {len(under.points):,} points (spacing about lfs / 2)", torus),
        Case("sharp", fan_vertices, None, fandisk, 0,
             f"fandisk, a CAD part with sharp edges, {len(fan_vertices):,} vertices"),
    ]


def distance_to_truth(points, case):
    """The distance of each point to the case's true surface.

    Exact (up to the projection's convergence) for an analytic surface, by
    projecting onto it; for a mesh truth, exact point-to-triangle distances;
    for a point-set truth, the distance to the nearest truth point.

    Parameters
    ----------
    points : array_like, shape (k, 3)
    case : Case

    Returns
    -------
    ndarray, shape (k,)
    """
    points = np.asarray(points, dtype=float)
    if case.surface is not None:
        return np.linalg.norm(points - case.surface.project(points)[0], axis=1)
    return mesh.directed_distances(points, case.truth)


def _diagonal(truth):
    points = truth[0] if isinstance(truth, tuple) else truth
    return float(np.linalg.norm(np.ptp(points, axis=0)))


def evaluate(vertices, faces, case, *, samples=20_000, seed=0):
    """Measure one reconstruction of a case.

    Parameters
    ----------
    vertices : array_like, shape (k, 3)
    faces : array_like, shape (m, 3)
    case : Case
    samples : int, optional
        Surface samples of the reconstruction for the distance to the truth.
    seed : int, optional

    Returns
    -------
    dict
        ``hausdorff`` and ``chamfer`` (both directions, relative to the
        truth's bounding box diagonal), ``closed``, ``edge_manifold``,
        ``vertex_manifold``, ``oriented``, ``components``, ``holes``
        (boundary loops), ``genus`` (None unless closed and orientable),
        ``genus_right`` (None when the truth is open), ``quality_min`` and
        ``quality_median`` (:func:`surfrec_edu.mesh.triangle_quality`),
        ``samples_used`` (the fraction of the input points that are vertices
        of a face; None for methods whose vertices are new points), ``faces``.
    """
    samples = as_integer(samples, "samples", minimum=1)
    seed = as_integer(seed, "seed")
    vertices = np.asarray(vertices, dtype=float)
    faces = np.asarray(faces, dtype=np.int64)
    if len(faces) == 0:
        return {"faces": 0, "closed": False, "edge_manifold": False,
                "hausdorff": None, "chamfer": None, "genus": None,
                "genus_right": None if case.genus is None else False}
    facts = mesh.summary(vertices, faces)
    quality = mesh.triangle_quality(vertices, faces)
    diagonal = _diagonal(case.truth)
    recon = (vertices, faces)
    # Each direction once; Hausdorff and Chamfer both come from them. From the
    # reconstruction: its vertices and area-uniform samples of its triangles.
    used = vertices[np.unique(faces)]
    spread = mesh.sample_surface(vertices, faces, n=samples, seed=seed)[0]
    ab = distance_to_truth(np.vstack([used, spread]), case)
    ba = mesh.directed_distances(case.truth, recon)
    h, c = max(ab.max(), ba.max()), (ab.mean() + ba.mean()) / 2
    interpolating = (len(vertices) == len(case.points)
                     and np.array_equal(vertices, case.points))
    return {
        "faces": int(len(faces)),
        "hausdorff": float(h) / diagonal,
        "chamfer": float(c) / diagonal,
        "closed": bool(facts["closed"]),
        "edge_manifold": bool(facts["edge_manifold"]),
        "vertex_manifold": bool(facts["vertex_manifold"]),
        "oriented": bool(facts["oriented"]),
        "components": int(facts["n_components"]),
        "holes": int(facts["n_boundary_loops"]),
        "genus": facts["genus"],
        "genus_right": (None if case.genus is None
                        else facts["genus"] == case.genus),
        "quality_min": float(quality.min()),
        "quality_median": float(np.median(quality)),
        "samples_used": (float(len(np.unique(faces)) / len(case.points))
                         if interpolating else None),
    }


def compare(cases, methods=None, *, options=None, samples=20_000):
    """Run methods on cases; one row of measurements per pair.

    Parameters
    ----------
    cases : list of Case
    methods : list of str, optional
        Keys of :data:`surfrec_edu.methods.METHODS`; by default every
        method that is available.
    options : dict, optional
        ``{method: {keyword: value}}`` passed to the method.
    samples : int, optional
        See :func:`evaluate`.

    Returns
    -------
    list of dict
        ``case``, ``method``, ``seconds``, ``error`` (the message of a
        ValueError the method raised, else None) and the keys of
        :func:`evaluate`.
    """
    samples = as_integer(samples, "samples", minimum=1)
    if methods is None:
        methods = [name for name, m in METHODS.items() if m.available()]
    options = options or {}
    rows = []
    for case in cases:
        for name in methods:
            row = {"case": case.name, "method": name, "error": None}
            keywords = options.get(name, {})
            start = time.perf_counter()
            try:
                vertices, faces = reconstruct(
                    case.points, name, normals=case.normals, **keywords)
            except ValueError as error:
                row["seconds"] = time.perf_counter() - start
                row["error"] = str(error)
            else:
                row["seconds"] = time.perf_counter() - start
                row.update(evaluate(vertices, faces, case, samples=samples))
            rows.append(row)
    return rows
