"""Figures of surfaces from Voronoi diagrams (chapters 7-9).

The cocone, drawn in the plane where it can be seen whole (chapter 8): what
it draws, :func:`surfrec_edu.voronoi_surfaces.cocone2d.cocone_edges`
computes.
"""

import numpy as np
from matplotlib.patches import Polygon

from ..._validation import as_integer, as_points, as_positive
from ...foundations.voronoi import clipped_voronoi_cells
from ...voronoi_surfaces.cocone2d import cocone_edges
from .common import COLORS, new_axes, plot_edges, plot_points, plot_voronoi_cells

__all__ = ["plot_cocone_2d"]


# --------------------------------------------------------------------------
# Chapter 08: the cocone


def plot_cocone_2d(points, theta, ax=None, *, site=0, box=None, reach=None):
    """Voronoi cells, one sample's pole and cocone, and the kept edges (2D analogue).

    Parameters
    ----------
    points : array_like, shape (n, 2)
        Samples of a closed curve.
    theta : float
        The cocone angle, in ``(0, pi/2)``.
    ax : matplotlib.axes.Axes, optional
    site : int, optional
        The sample whose cell, pole vector and cocone are highlighted.
    box : array_like, shape (2, 2), optional
        The clipping box of the Voronoi cells (default: grown bounding box).
    reach : float, optional
        Length of the drawn cocone wedge (default: the box diagonal).

    Returns
    -------
    ax : matplotlib.axes.Axes

    Examples
    --------
    >>> t = np.linspace(0, 2 * np.pi, 30, endpoint=False)
    >>> ax = plot_cocone_2d(np.c_[2 * np.cos(t), np.sin(t)], np.pi / 8)
    """
    points = as_points(points, dim=2)
    site = as_integer(site, "site", minimum=0, maximum=len(points) - 1)
    if box is None:
        low, high = points.min(axis=0), points.max(axis=0)
        box = np.array([low - 0.25 * (high - low), high + 0.25 * (high - low)])
    box = np.asarray(box, dtype=float)
    ax = new_axes(ax)
    edges, pole_data = cocone_edges(points, theta)
    cells = clipped_voronoi_cells(points, box=box)
    plot_voronoi_cells(points, ax, box=box, linewidth=0.6, label=None)
    p = points[site]
    v = pole_data.normal_plus[site]
    tangent = np.array([-v[1], v[0]])
    reach = as_positive(reach, "reach", allow_none=True)
    reach = float(np.linalg.norm(box[1] - box[0])) if reach is None else reach
    angles = np.linspace(-theta, theta, 30)
    rot = lambda a: np.cos(a)[:, None] * tangent + np.sin(a)[:, None] * v
    wedge = np.vstack([p + reach * rot(angles), p, p - reach * rot(angles), p])
    cell = Polygon(cells[site], closed=True, facecolor="none", edgecolor=COLORS["voronoi"],
                   linewidth=2.0, zorder=3)
    ax.add_patch(cell)
    cocone_patch = Polygon(wedge, closed=True, facecolor=COLORS["circle"], alpha=0.45,
                           edgecolor="none", zorder=2, label=f"cocone of p (θ = {np.degrees(theta):.3g}°)")
    ax.add_patch(cocone_patch)
    cocone_patch.set_clip_path(cell)
    plot_edges(points, edges, ax, color=COLORS["delaunay"], linewidth=2.0,
               label="edges whose dual meets both cocones")
    plot_points(points, ax, size=14, label="samples", zorder=5)
    if not pole_data.unbounded[site]:
        ax.annotate("", xy=pole_data.plus[site], xytext=p, zorder=6,
                    arrowprops=dict(arrowstyle="->", color=COLORS["medial"], linewidth=1.8))
        ax.plot(*pole_data.plus[site], "o", color=COLORS["medial"], markersize=6, zorder=6,
                label="pole p⁺ of p")
    ax.plot(*p, "o", color=COLORS["highlight"], markersize=9, zorder=6, label="the sample p")
    ax.set_xlim(box[0, 0], box[1, 0])
    ax.set_ylim(box[0, 1], box[1, 1])
    return ax
