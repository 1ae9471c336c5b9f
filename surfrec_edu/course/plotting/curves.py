"""Figures of curves in the plane (chapters 3-6).

Curves, plain or coloured by a value (chapters 3-4); reconstructions with
their mistakes marked, and alpha complexes (chapters 5-6).
"""

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import EllipseCollection, LineCollection
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from ..._validation import as_edges, as_points
from ...curves.crust2d import edge_difference
from .common import COLORS, new_axes, plot_edges, plot_points, plot_triangles

__all__ = ["plot_closed_curve", "plot_colored_curve", "plot_reconstruction",
           "reconstruction_legend", "plot_alpha_complex"]


# --------------------------------------------------------------------------
# Chapters 03 and 04: the medial axis, local feature size and sampling


def plot_closed_curve(points, ax=None, *, color=None, linewidth=1.2, label=None, zorder=2,
                      **kwargs):
    """Draw a closed polygon through 2D points (the last joined to the first).

    Parameters
    ----------
    points : array_like, shape (n, 2)
        Vertices in order along the curve, e.g. ``curve.polygon(1000)``.

    Returns
    -------
    ax : matplotlib.axes.Axes
    """
    points = as_points(points, dim=2, min_points=2)
    ax = new_axes(ax)
    loop = np.vstack([points, points[:1]])
    ax.plot(loop[:, 0], loop[:, 1], color=color or COLORS["truth"], linewidth=linewidth,
            label=label, zorder=zorder, **kwargs)
    return ax


def plot_colored_curve(points, values, ax=None, *, cmap="viridis", linewidth=3.0, norm=None,
                       colorbar=True, label=None, zorder=2):
    """Draw a closed curve coloured by a value per vertex (for example the local feature size).

    Parameters
    ----------
    points : array_like, shape (n, 2)
        Vertices in order along the curve.
    values : array_like, shape (n,)
        One value per vertex; each segment takes the mean of its two ends.
    cmap : str or Colormap, optional
    norm : matplotlib.colors.Normalize, optional
        For example ``LogNorm()`` for values spanning decades.
    colorbar : bool, optional
        Add a colour bar labelled ``label``.

    Returns
    -------
    ax : matplotlib.axes.Axes
    """
    points = as_points(points, dim=2, min_points=2)
    values = np.asarray(values, dtype=float)
    if values.shape != (len(points),):
        raise ValueError(f"values must have shape ({len(points)},), got {values.shape}")
    ax = new_axes(ax)
    following = np.roll(points, -1, axis=0)
    segments = np.stack([points, following], axis=1)
    lines = LineCollection(segments, cmap=cmap, norm=norm, linewidths=linewidth, zorder=zorder)
    lines.set_array(0.5 * (values + np.roll(values, -1)))
    ax.add_collection(lines)
    ax.autoscale_view()
    if colorbar:
        plt.colorbar(lines, ax=ax, label=label, shrink=0.8)
    return ax


# --------------------------------------------------------------------------
# Chapters 05 and 06: the crust, the NN-crust and alpha shapes


def plot_reconstruction(points, edges, ax=None, *, expected=None, color=None, linewidth=1.6,
                        size=14, label="reconstruction", zorder=3):
    """Draw a curve reconstruction, marking its mistakes when the answer is known.

    Edges that are right are drawn in ``color`` (Delaunay blue by default);
    with ``expected`` given, edges that should not be there are drawn thick
    in the highlight colour and the edges that are missing dashed in it.

    Parameters
    ----------
    points : array_like, shape (n, 2)
        The samples.
    edges : array_like, shape (m, 2)
        The reconstruction, index pairs into ``points``.
    ax : matplotlib.axes.Axes, optional
    expected : array_like, shape (k, 2), optional
        The right answer (for example ``crust2d.polygon_edges(sizes)``).
    color, linewidth, size, label, zorder : optional
        Style of the edges and of the samples.

    Returns
    -------
    ax : matplotlib.axes.Axes
    """
    points = as_points(points, dim=2)
    edges = as_edges(edges, n_vertices=len(points))
    ax = new_axes(ax)
    color = color or COLORS["delaunay"]
    if expected is None:
        plot_edges(points, edges, ax=ax, color=color, linewidth=linewidth, label=label,
                   zorder=zorder)
    else:
        missing, extra = edge_difference(edges, expected)
        right = _rows_not_in(edges, extra) if len(extra) else edges
        plot_edges(points, right, ax=ax, color=color, linewidth=linewidth, label=label,
                   zorder=zorder)
        if len(extra):
            plot_edges(points, extra, ax=ax, color=COLORS["highlight"], linewidth=2.6 * linewidth,
                       label=f"wrong edges ({len(extra)})", zorder=zorder + 1)
        if len(missing):
            plot_edges(points, missing, ax=ax, color=COLORS["highlight"], linewidth=1.4 * linewidth,
                       linestyle=(0, (2, 1.5)), label=f"missing edges ({len(missing)})",
                       zorder=zorder + 1)
    plot_points(points, ax=ax, size=size, zorder=zorder + 2)
    return ax


def _rows_not_in(edges, remove):
    """The rows of ``edges`` (in either orientation) that are not in ``remove``."""
    keys = {tuple(row) for row in np.sort(remove, axis=1).tolist()}
    keep = np.array([tuple(row) not in keys for row in np.sort(edges, axis=1).tolist()], dtype=bool)
    return edges[keep]


def reconstruction_legend(ax, *, voronoi=False, circles=False, truth=False, loc="upper right",
                          **kwargs):
    """A legend for :func:`plot_reconstruction` pictures, naming what is drawn.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    voronoi, circles, truth : bool, optional
        Also list Voronoi vertices, empty circles, and the true curve.
    loc : str, optional
    **kwargs
        Passed to ``ax.legend``.

    Returns
    -------
    matplotlib.legend.Legend
    """
    handles, labels = ax.get_legend_handles_labels()
    handles = list(handles)
    extra = [Line2D([], [], color=COLORS["sample"], marker="o", linestyle="none", markersize=4,
                    label="samples")]
    if voronoi:
        extra.append(Line2D([], [], color=COLORS["voronoi"], marker="o", linestyle="none",
                            markersize=3, label="Voronoi vertices"))
    if circles:
        extra.append(Line2D([], [], color=COLORS["circle"], marker="o", markerfacecolor="none",
                            linestyle="none", markersize=10, label="empty circles"))
    if truth:
        extra.append(Line2D([], [], color=COLORS["truth"], linewidth=2.5, alpha=0.6,
                            label="the curve"))
    options = dict(loc=loc, fontsize=8, framealpha=0.9, frameon=True)
    options.update(kwargs)
    return ax.legend(handles=handles + extra, **options)


def plot_alpha_complex(points, complex, ax=None, *, disks=True, shape=None, size=10, legend=True,
                       loc="upper right"):
    """Draw a planar alpha complex, optionally over the union of its disks.

    Parameters
    ----------
    points : array_like, shape (n, 2)
    complex : alpha_shapes.AlphaComplex
        From :func:`surfrec_edu.alpha_shapes.alpha_complex` (its ``alpha`` is
        the disks' radius).
    ax : matplotlib.axes.Axes, optional
    disks : bool, optional
        Shade the union of the disks of radius ``alpha`` about the points.
    shape : array_like, shape (m, 2), optional
        Boundary edges to draw thick (for example the alpha shape).
    size : float, optional
        Marker size of the points.
    legend : bool, optional
    loc : str, optional

    Returns
    -------
    ax : matplotlib.axes.Axes
    """
    points = as_points(points, dim=2)
    ax = new_axes(ax)
    alpha = float(complex.alpha)
    handles = [Line2D([], [], color=COLORS["sample"], marker="o", linestyle="none", markersize=4,
                      label="points")]
    if disks and np.isfinite(alpha) and alpha > 0:
        diameters = np.full(len(points), 2 * alpha)
        tint = "#cdece3"                           # the circle green, mixed 1:4 with white
        ax.add_collection(EllipseCollection(diameters, diameters, np.zeros(len(points)), units="xy",
                                            offsets=points, offset_transform=ax.transData,
                                            facecolors=tint, edgecolors="none", zorder=0))
        handles.append(Patch(facecolor=tint, label="union of disks"))
    if len(complex.triangles):
        plot_triangles(points, complex.triangles, ax=ax, color=COLORS["delaunay"],
                       facecolor=COLORS["surface"], linewidth=0.5, zorder=1, alpha=0.9)
        handles.append(Patch(facecolor=COLORS["surface"], edgecolor=COLORS["delaunay"],
                             label="triangles"))
    if len(complex.edges):
        plot_edges(points, complex.edges, ax=ax, color=COLORS["delaunay"], linewidth=0.8, zorder=2)
        handles.append(Line2D([], [], color=COLORS["delaunay"], linewidth=0.8, label="edges"))
    if shape is not None and len(shape):
        plot_edges(points, shape, ax=ax, color=COLORS["sample"], linewidth=2.0, zorder=3)
        handles.append(Line2D([], [], color=COLORS["sample"], linewidth=2.0, label="alpha shape"))
    plot_points(points, ax=ax, size=size, zorder=4)
    if legend:
        ax.legend(handles=handles, loc=loc, fontsize=8, framealpha=0.9, frameon=True)
    return ax
