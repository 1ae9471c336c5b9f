"""Small input helpers the dataset modules share (not part of the public API)."""

import numpy as np

__all__ = ["as_rng", "as_coordinates", "as_center", "unit"]


def as_rng(seed):
    """``np.random.default_rng(seed)``; a Generator passes through."""
    if isinstance(seed, np.random.Generator):
        return seed
    return np.random.default_rng(seed)


def as_coordinates(points, dim, name="points"):
    """Real finite coordinates with the last axis of length ``dim`` (any leading shape)."""
    array = np.asarray(points)
    if array.dtype == object or not (
        np.issubdtype(array.dtype, np.floating) or np.issubdtype(array.dtype, np.integer)
    ):
        raise TypeError(f"{name} must hold real numbers, got dtype {array.dtype}")
    array = array.astype(np.float64, copy=False)
    if array.ndim == 0 or array.shape[-1] != dim:
        raise ValueError(f"{name} must have shape (..., {dim}), got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} contains NaN or infinite coordinates")
    return array


def as_center(center, dim):
    """A shape's centre as a tuple of ``dim`` finite floats."""
    center = np.asarray(center, dtype=np.float64)
    if center.shape != (dim,) or not np.all(np.isfinite(center)):
        raise ValueError(f"center must be {dim} finite numbers, got {center!r}")
    return tuple(float(c) for c in center)


def unit(vectors):
    """Rows scaled to unit length; zero rows stay zero."""
    length = np.linalg.norm(vectors, axis=-1, keepdims=True)
    return np.divide(vectors, length, out=np.zeros_like(vectors), where=length > 0)
