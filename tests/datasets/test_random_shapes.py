"""Random test shapes: on their surface, exact normals, the base's genus."""

import numpy as np
import pytest

from surfrec_edu import datasets
from surfrec_edu.foundations import mesh
from surfrec_edu.scans.marching_cubes import isosurface

BASES = {"sphere": datasets.sphere, "torus": datasets.torus, "double torus": datasets.double_torus}


def _numerical_normals(surface, points, h=1e-6):
    grad = np.stack([(surface.implicit(points + h * e) - surface.implicit(points - h * e)) / (2 * h)
                     for e in np.eye(3)], -1)
    return grad / np.linalg.norm(grad, axis=1, keepdims=True)


def _chi(surface, n=90):
    low, high = surface.bounds
    axes = [np.linspace(low[i], high[i], n) for i in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), -1)
    _, faces = isosurface(surface.implicit(grid), 0.0, spacing=(high - low) / (n - 1), origin=low)
    return mesh.euler_characteristic(faces)


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("name", BASES)
def test_a_warped_surface_keeps_its_genus_and_exact_normals(name, seed):
    surface = datasets.warped(BASES[name](), amplitude=0.12, seed=seed)
    points, normals = surface.sample(800, seed=seed)
    assert np.abs(surface.implicit(points)).max() < 1e-9 * surface.scale
    low, high = surface.bounds
    assert np.all((points >= low) & (points <= high))
    cosines = np.sum(normals * _numerical_normals(surface, points), axis=1)
    assert cosines.min() > 1 - 1e-8
    assert _chi(surface) == 2 - 2 * surface.genus


def test_a_warped_surface_is_not_convex():
    """Some sample sees another sample on the outer side of its tangent plane, far away."""
    surface = datasets.warped(datasets.sphere(), amplitude=0.12, seed=0)
    points, normals = surface.sample(1000, seed=0)
    heights = np.einsum("ijk,ik->ij", points[None, :, :] - points[:, None, :], normals)
    assert heights.max() > 0.02 * surface.scale


@pytest.mark.parametrize("seed", range(4))
def test_a_blob_varies_its_radius_as_asked(seed):
    surface = datasets.blob(variation=0.3, seed=seed)
    points, normals = surface.sample(1500, seed=seed)
    radii = np.linalg.norm(points, axis=1)
    assert 0.6 < radii.min() < 0.8 and 1.2 < radii.max() < 1.4
    assert np.abs(surface.implicit(points)).max() < 1e-12
    assert np.sum(normals * _numerical_normals(surface, points), axis=1).min() > 1 - 1e-8
    assert _chi(surface, 60) == 2


@pytest.mark.parametrize("seed", range(5))
def test_a_random_rigid_motion_is_rigid_and_bounded(seed):
    motion = datasets.random_rigid_motion(max_angle=20, max_translation=0.15, scale=2.0, seed=seed)
    rotation, shift = motion[:3, :3], motion[:3, 3]
    assert np.allclose(rotation @ rotation.T, np.eye(3)) and np.isclose(np.linalg.det(rotation), 1)
    angle = np.degrees(np.arccos(np.clip((np.trace(rotation) - 1) / 2, -1, 1)))
    assert 5 - 1e-9 <= angle <= 20 + 1e-9
    assert np.linalg.norm(shift) <= 0.3 + 1e-12
    assert np.array_equal(motion[3], [0, 0, 0, 1])


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="amplitude"):
        datasets.warped(datasets.sphere(), amplitude=0.9)
    with pytest.raises(ValueError, match="variation"):
        datasets.blob(variation=0.7)
    with pytest.raises(TypeError, match="waves"):
        datasets.blob(waves=2.5)
