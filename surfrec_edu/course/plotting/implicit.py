"""Figures of the implicit and other methods (chapters 15-19).

Slices of functions on grids (chapters 16-17) and the circle that ball
pivoting rolls over samples in the plane (chapter 19).
"""

import matplotlib.pyplot as plt
import numpy as np

from ..._validation import as_edges, as_integer, as_points
from .common import COLORS, grid_slice, new_axes, plot_circles, plot_edges, plot_points

__all__ = ["plot_volume_slice", "plot_circle_roll"]


# --------------------------------------------------------------------------
# Chapters 16 and 17: implicit functions on grids (RBF, Poisson)


def plot_volume_slice(volume, origin, spacing, ax=None, *, axis=2, value=0.0, levels=None,
                      cmap="RdBu_r", vmin=None, vmax=None, colorbar=True, label=None,
                      contour_color=None):
    """Draw one axis-aligned slice of a grid function, with level-set contours.

    Parameters
    ----------
    volume : ndarray, shape (nx, ny, nz)
    origin : array_like, shape (3,)
        The position of ``volume[0, 0, 0]``.
    spacing : float
        The grid step (the same along every axis).
    ax : matplotlib.axes.Axes, optional
    axis : int, optional
        The axis normal to the slice (2: a slice ``z = value``).
    value : float, optional
        The slice's coordinate along ``axis``; the nearest grid plane is drawn.
    levels : sequence of float, optional
        Values whose contours are drawn on top (for example the iso-value).
    cmap, vmin, vmax : optional
        Colour map and its range.
    colorbar : bool, optional
        Add a colour bar labelled ``label``.
    contour_color : str, optional
        Colour of the contours (the palette's black by default).

    Returns
    -------
    ax : matplotlib.axes.Axes
    """
    ax = new_axes(ax)
    where = grid_slice(volume.shape, origin, spacing, axis=axis, value=value)
    plane = where.take(volume)
    image = ax.imshow(plane, origin="lower", extent=where.extent, cmap=cmap,
                      vmin=vmin, vmax=vmax, interpolation="bilinear")
    if levels is not None:
        ax.contour(where.u, where.v, plane, levels=list(levels),
                   colors=contour_color or COLORS["sample"], linewidths=1.4)
    where.label(ax)
    if colorbar:
        plt.colorbar(image, ax=ax, shrink=0.8, label=label)
    return ax


# --------------------------------------------------------------------------
# Chapter 19: ball pivoting


def plot_circle_roll(points, roll, ax=None, *, steps=None, circles="last", size=14,
                     legend=True):
    """Draw a circle rolled over planar samples (:func:`surfrec_edu.ball_pivoting.pivot_circle_2d`).

    Samples black, the edges found so far blue, the circle resting on the
    latest edge green (or every circle, lighter), its centre and the path of
    the centre (the circle's pivots) orange.

    Parameters
    ----------
    points : array_like, shape (n, 2)
    roll : CircleRoll
        ``edges`` (m, 2), ``centers`` (m, 2), ``radius``.
    ax : matplotlib.axes.Axes, optional
    steps : int, optional
        Draw only the first ``steps`` edges (all by default): one frame of
        an animation.
    circles : {"last", "all", "none"}, optional
    size : float, optional
        Marker size of the samples.
    legend : bool, optional

    Returns
    -------
    ax : matplotlib.axes.Axes
    """
    points = as_points(points, dim=2, min_points=1)
    edges = as_edges(roll.edges, n_vertices=len(points))
    centers = np.asarray(roll.centers, dtype=float).reshape(-1, 2)
    if circles not in ("last", "all", "none"):
        raise ValueError(f"circles must be 'last', 'all' or 'none', got {circles!r}")
    steps = len(edges) if steps is None else min(max(as_integer(steps, "steps"), 0), len(edges))
    ax = new_axes(ax)
    plot_points(points, ax, size=size, label="samples", zorder=4)
    if steps:
        plot_edges(points, edges[:steps], ax, linewidth=2.0, label="edges found", zorder=3)
        if circles == "all":
            plot_circles(centers[:steps], roll.radius, ax, alpha=0.35, linewidth=0.7,
                         label="circles")
        if circles in ("all", "last"):
            plot_circles(centers[steps - 1:steps], roll.radius, ax, linewidth=1.6, alpha=1.0,
                         label="rolling circle" if circles == "last" else None, zorder=2)
        ax.plot(*centers[:steps].T, color=COLORS["highlight"], linewidth=1.0, zorder=2,
                label="path of the centre")
        ax.plot(*centers[steps - 1], marker="o", color=COLORS["highlight"], markersize=4,
                zorder=5)
    if legend:
        ax.legend(loc="upper right")
    return ax
