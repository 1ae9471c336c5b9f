"""Correctness checks shared by the tests of the surface reconstruction methods.

Issue #4's targets: closed, edge- and vertex-manifold, consistently and
outwardly oriented, Euler characteristic 2 - 2g, and within a fraction of the
bounding-box diagonal of the true surface in both directions.
"""

import numpy as np
import pytest

from surfrec_edu import datasets
from surfrec_edu.scans import marching_cubes as mc
from surfrec_edu.foundations import mesh


def true_surface_points(surface, resolution=96):
    """Dense points on the true surface: marching-cubes vertices projected onto it."""
    volume, spacing, origin = mc.sample_implicit(surface.implicit, surface.bounds, resolution)
    vertices, _ = mc.isosurface(volume, 0.0, spacing=spacing, origin=origin)
    projected, converged = surface.project(vertices)
    return projected[converged]


def assert_closed_manifold_of_genus(points, faces, genus, name, *, min_used=0.995):
    """The output is a closed oriented 2-manifold of the given genus using the samples."""
    assert len(faces) > 0, name
    assert mesh.is_closed(faces), name
    assert mesh.is_edge_manifold(faces) and mesh.is_vertex_manifold(faces), name
    assert mesh.is_oriented(faces), name
    assert mesh.euler_characteristic(faces) == 2 - 2 * genus, name
    assert mesh.signed_volume(points, faces) > 0, name          # normals point out
    used = np.unique(faces).size / len(points)
    assert used >= min_used, (name, used)


def assert_close_to_surface(surface, points, faces, name, *, fraction=0.005):
    """Hausdorff distance, both ways, below ``fraction`` of the bounding-box diagonal."""
    tolerance = fraction * np.linalg.norm(points.max(axis=0) - points.min(axis=0))
    # mesh -> surface: points spread over the triangles, first-order distance.
    on_mesh, _ = mesh.sample_surface(points, faces, 20000, seed=0)
    assert surface.distance_estimate(on_mesh).max() < tolerance, name
    # surface -> mesh: dense points of the true surface, exact distances.
    truth = true_surface_points(surface)
    assert mesh.point_mesh_distance(truth, points, faces).max() < tolerance, name


# (surface, samples, grid resolution): evenly sampled, dense enough for 1 %
# with the implicit methods (Hoppe, MLS).
IMPLICIT_SURFACES = {
    "ellipsoid": (datasets.ellipsoid, 3000, 64),
    "torus": (datasets.torus, 4000, 64),
    "double_torus": (datasets.double_torus, 6000, 96),
}


def implicit_reconstructions(reconstruct):
    """A module fixture: ``reconstruct(points, normals, resolution=...)`` on each
    of IMPLICIT_SURFACES, with exact normals and with normals left to estimate.

    Yields ``(name, surface, vertices, faces)``.
    """
    cases = [(name, estimated) for name in IMPLICIT_SURFACES for estimated in (False, True)]

    @pytest.fixture(scope="module", params=cases,
                    ids=[f"{name}-{'estimated' if e else 'exact'}" for name, e in cases])
    def reconstruction(request):
        name, estimated = request.param
        make, n, resolution = IMPLICIT_SURFACES[name]
        surface = make()
        points, normals = surface.sample(n, seed=1)
        vertices, faces = reconstruct(points, None if estimated else normals,
                                      resolution=resolution)
        return name, surface, vertices, faces

    return reconstruction
