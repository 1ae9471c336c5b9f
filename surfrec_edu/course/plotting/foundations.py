"""Figures of the foundations (chapters 1-2).

Closest-point regions of a triangle and nearest-point links (chapter 1);
Voronoi diagrams with their Delaunay triangulations, and tetrahedra
(chapter 2).
"""

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.colors import ListedColormap
from matplotlib.lines import Line2D
from scipy.spatial import cKDTree

from ..._validation import _as_index_array, as_points
from ...foundations import voronoi
from ...foundations.mesh import REGION_NAMES, closest_point_on_triangle
from .common import (
    COLORS, new_axes, new_plotter, plot_circles, plot_points, plot_triangles,
    plot_voronoi_cells,
)

__all__ = ["plot_triangle_regions", "plot_nearest_links", "plot_voronoi_delaunay",
           "plot_tetrahedra"]


# --------------------------------------------------------------------------
# Chapter 01: measuring reconstructions


def plot_triangle_regions(a, b, c, ax=None, *, extent=None, resolution=500, labels=True):
    """Shade the seven closest-point regions of a triangle in the plane.

    Every point of a grid is classified with
    :func:`surfrec_edu.mesh.closest_point_on_triangle`: vertex regions in an
    orange tint, edge regions in sky blue, the face in green; the region
    boundaries (perpendiculars to the edges at the corners) are drawn dashed.

    Parameters
    ----------
    a, b, c : array_like, shape (2,)
        The triangle's corners.
    ax : matplotlib.axes.Axes, optional
    extent : array_like, shape (2, 2), optional
        ``[[xmin, ymin], [xmax, ymax]]``; by default the triangle's bounding
        box grown by its size on every side.
    resolution : int, optional
        Grid points along the longer side.
    labels : bool, optional
        Name each region.

    Returns
    -------
    ax : matplotlib.axes.Axes
    """
    corners = as_points(np.array([a, b, c], dtype=float), dim=2, name="triangle corners")
    if extent is None:
        lo, hi = corners.min(axis=0), corners.max(axis=0)
        size = (hi - lo).max()
        extent = np.array([lo - 0.9 * size, hi + 0.9 * size])
    extent = np.asarray(extent, dtype=float)
    span = extent[1] - extent[0]
    nx, ny = (np.maximum(2, np.round(resolution * span / span.max()))).astype(int)
    x = np.linspace(extent[0, 0], extent[1, 0], nx)
    y = np.linspace(extent[0, 1], extent[1, 1], ny)
    grid = np.stack(np.meshgrid(x, y), axis=-1).reshape(-1, 2)
    _, region = closest_point_on_triangle(grid, *corners, return_region=True)
    kind = np.array([0, 0, 0, 1, 1, 1, 2])[region].reshape(ny, nx)  # vertex, edge, face
    ax = new_axes(ax)
    tints = ListedColormap(["#f7d9a6", "#cfe6f7", "#b9e4d3"])
    ax.imshow(kind, origin="lower", extent=(x[0], x[-1], y[0], y[-1]), cmap=tints,
              vmin=-0.5, vmax=2.5, interpolation="nearest", zorder=0)
    # region boundaries: at each corner, the perpendiculars to its two edges
    reach = 3 * span.max()
    for i in range(3):
        p = corners[i]
        for j in ((i + 1) % 3, (i + 2) % 3):
            edge = corners[j] - p
            normal = np.array([edge[1], -edge[0]]) / np.linalg.norm(edge)
            third = corners[3 - i - j]
            if np.dot(normal, third - p) > 0:
                normal = -normal  # point away from the triangle
            ax.plot(*np.stack([p, p + reach * normal]).T, color=COLORS["truth"], linewidth=0.8,
                    linestyle="--", zorder=1)
    ax.fill(*corners.T, facecolor="none", edgecolor=COLORS["sample"], linewidth=1.6, zorder=2)
    if labels:
        centroid = corners.mean(axis=0)
        for i, name in enumerate("ABC"):
            out = corners[i] - centroid
            spot = corners[i] + 0.05 * span.max() * out / np.linalg.norm(out)
            ax.text(*spot, name, ha="center", va="center", fontsize=12, fontweight="bold",
                    zorder=3)
        for code, name in enumerate(REGION_NAMES):
            # the label at the middle of the region's visible part
            inside = grid[region == code]
            spot = np.median(inside, axis=0) if code < 6 else centroid
            ax.text(*spot, name.replace(" ", "\n") if code < 6 else name, ha="center",
                    va="center", fontsize=10, zorder=3)
    ax.set_xlim(extent[:, 0])
    ax.set_ylim(extent[:, 1])
    return ax


def plot_nearest_links(a, b, ax=None, *, color=None, linewidth=0.8, label=None, zorder=1, **kwargs):
    """Draw a segment from each 2D point of ``a`` to its nearest point of ``b``.

    Parameters
    ----------
    a : array_like, shape (n, 2)
    b : array_like, shape (m, 2)
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    ax : matplotlib.axes.Axes
    """
    a = as_points(a, dim=2, name="a")
    b = as_points(b, dim=2, name="b")
    _, nearest = cKDTree(b).query(a)
    ax = new_axes(ax)
    lines = LineCollection(np.stack([a, b[nearest]], axis=1), colors=color or COLORS["highlight"],
                           linewidths=linewidth, label=label, zorder=zorder, **kwargs)
    ax.add_collection(lines)
    ax.autoscale_view()
    return ax


# --------------------------------------------------------------------------
# Chapter 02: Voronoi diagrams and Delaunay triangulations


def plot_voronoi_delaunay(points, ax=None, *, cells=True, triangles=True, circles=False,
                          box=None, legend=True, size=18):
    """Draw sites with their Voronoi cells, Delaunay triangles and circumcircles.

    The standard picture of chapter 02, in the book's colours: sites black,
    Delaunay blue, Voronoi vermillion, circles green.

    Parameters
    ----------
    points : array_like, shape (n, 2)
        The sites (at least three, not collinear).
    ax : matplotlib.axes.Axes, optional
    cells, triangles : bool, optional
        Draw the Voronoi cells (clipped to ``box``) and the Delaunay triangles.
    circles : bool or array_like of int, optional
        True for every circumcircle, or the indices of the triangles whose
        circumcircles to draw (in ``voronoi.delaunay(points).simplices``).
    box : array_like, shape (2, 2), optional
        The clipping box and the axes limits; by default the sites' bounding
        box grown by a quarter on every side.
    legend : bool, optional
    size : float, optional
        Marker size of the sites.

    Returns
    -------
    ax : matplotlib.axes.Axes
    """
    points = as_points(points, dim=2)
    ax = new_axes(ax)
    tri = voronoi.delaunay(points)
    if box is None:
        low, high = points.min(axis=0), points.max(axis=0)
        box = np.array([low - 0.25 * (high - low), high + 0.25 * (high - low)])
    box = np.asarray(box, dtype=float)
    if cells:
        plot_voronoi_cells(points, ax=ax, box=box, zorder=1)
    if triangles:
        plot_triangles(points, tri.simplices, ax=ax, linewidth=1.0, zorder=2)
    if circles is not False and circles is not None:
        chosen = np.arange(len(tri.simplices)) if circles is True else np.asarray(circles, dtype=int)
        centers, radii = voronoi.circumspheres(points, tri.simplices[chosen])
        plot_circles(centers, radii, ax=ax, linewidth=0.9, alpha=0.7, zorder=1)
        ax.scatter(centers[:, 0], centers[:, 1], s=10, color=COLORS["voronoi"], zorder=3)
    plot_points(points, ax=ax, size=size, zorder=4)
    ax.set_xlim(box[0, 0], box[1, 0])
    ax.set_ylim(box[0, 1], box[1, 1])
    ax.set_xlabel("$x$")
    ax.set_ylabel("$y$")
    if legend:
        handles = [Line2D([], [], color=COLORS["sample"], marker="o", linestyle="none",
                          markersize=4, label="sites")]
        if cells:
            handles.append(Line2D([], [], color=COLORS["voronoi"], label="Voronoi edges"))
        if triangles:
            handles.append(Line2D([], [], color=COLORS["delaunay"], label="Delaunay edges"))
        if circles is not False and circles is not None:
            handles.append(Line2D([], [], color=COLORS["circle"], marker="o", markersize=9,
                                  markerfacecolor="none", linestyle="none", label="circumcircles"))
            handles.append(Line2D([], [], color=COLORS["voronoi"], marker="o", markersize=3,
                                  linestyle="none", label="circumcentres"))
        ax.legend(handles=handles, loc="upper right", fontsize=8, framealpha=0.9, frameon=True)
    return ax


def plot_tetrahedra(points, tetrahedra, plotter=None, *, shrink=0.8, color=None, scalars=None,
                    cmap="viridis", opacity=1.0, show_edges=True, **kwargs):
    """Add tetrahedra to a PyVista plotter, each shrunk towards its centroid.

    Shrinking separates the cells, so that the inside of a 3D triangulation
    can be seen.

    Parameters
    ----------
    points : array_like, shape (n, 3)
    tetrahedra : array_like of int, shape (m, 4)
    plotter : pyvista.Plotter, optional
    shrink : float, optional
        1 draws the tetrahedra as they are; smaller values shrink them.
    scalars : array_like, shape (m,), optional
        One value per tetrahedron, coloured with ``cmap``.

    Returns
    -------
    plotter : pyvista.Plotter
    """
    import pyvista as pv


    points = as_points(points, dim=3, name="points")
    tetrahedra = _as_index_array(tetrahedra, 4, "tetrahedra", len(points))
    cells = np.hstack([np.full((len(tetrahedra), 1), 4), tetrahedra]).ravel()
    grid = pv.UnstructuredGrid(cells, np.full(len(tetrahedra), pv.CellType.TETRA), points)
    if shrink < 1:
        if scalars is not None:
            grid.cell_data["values"] = np.asarray(scalars)
        grid = grid.shrink(shrink)
    plotter = new_plotter(plotter)
    options = dict(show_edges=show_edges, edge_color="#333333", line_width=0.6, opacity=opacity)
    if scalars is None:
        options["color"] = color or COLORS["surface"]
    else:
        if shrink >= 1:
            grid.cell_data["values"] = np.asarray(scalars)
        options.update(scalars="values", cmap=cmap)
    options.update(kwargs)
    plotter.add_mesh(grid, **options)
    return plotter
