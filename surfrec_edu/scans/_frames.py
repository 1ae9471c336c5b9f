"""Checks of the scans' frames: rigid poses and 3-vectors.

Shared by :mod:`range_images` and :mod:`scanner` (a private helper module:
its names may cross modules).
"""

import numpy as np

from .._validation import _as_numeric_array

__all__ = ["check_pose", "check_vector", "real_array"]

# Tolerances for "a rigid motion": the rotation block must be orthonormal to
# this accuracy (a product of a few hundred rotations in float64 stays far
# below it), and the last row exactly (0, 0, 0, 1) to it.
_ORTHONORMAL_TOL = 1e-6


def real_array(values, name):
    """``values`` as a float64 array; TypeError naming ``name`` if not real numbers."""
    return np.array(_as_numeric_array(values, name), dtype=np.float64)


def check_pose(pose, name="pose"):
    pose = real_array(pose, name)
    if pose.shape != (4, 4):
        raise ValueError(f"{name} must be a (4, 4) matrix, got shape {pose.shape}")
    if not np.all(np.isfinite(pose)):
        raise ValueError(f"{name} contains NaN or infinite values")
    if not np.allclose(pose[3], [0, 0, 0, 1], rtol=0, atol=_ORTHONORMAL_TOL):
        raise ValueError(f"{name} must have last row (0, 0, 0, 1), got {pose[3]}")
    rotation = pose[:3, :3]
    error = np.abs(rotation.T @ rotation - np.eye(3)).max()
    if error > _ORTHONORMAL_TOL:
        raise ValueError(
            f"{name} is not a rigid motion: its 3x3 block is not orthonormal "
            f"(|R^T R - I| = {error:.2g}); scaling and shearing are not allowed"
        )
    if np.linalg.det(rotation) < 0:
        raise ValueError(f"{name} is not a rigid motion: its 3x3 block is a reflection (det -1)")
    pose[3] = (0, 0, 0, 1)
    return pose


def check_vector(vector, name):
    vector = real_array(vector, name)
    if vector.shape != (3,):
        raise ValueError(f"{name} must have shape (3,), got {vector.shape}")
    if not np.all(np.isfinite(vector)):
        raise ValueError(f"{name} contains NaN or infinite values")
    return vector
