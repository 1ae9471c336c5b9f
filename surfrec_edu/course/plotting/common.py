"""The book's palette and the drawing primitives every part uses.

2D helpers take ``ax=None`` (the axes of a new figure when omitted) and
return the axes they drew on (``ax.figure`` is the figure); 3D helpers take
``plotter=None`` (a new off-screen ``pyvista.Plotter``) and return the
plotter. One colour-blind-safe palette, the Okabe–Ito colours [1]_, with one
role per colour, so that the same object has the same colour in every
chapter. PyVista is imported only by the 3D helpers, so a 2D chapter does not
load VTK.

References
----------
.. [1] M. Okabe and K. Ito, "Color Universal Design (CUD): how to make
   figures and presentations that are friendly to colorblind people", 2008.
"""

from typing import NamedTuple

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import EllipseCollection, LineCollection, PolyCollection

from ..._validation import (
    as_edges, as_faces, as_integer, as_number, as_points, as_positive,
)
from ...foundations.voronoi import clipped_voronoi_cells

__all__ = ["PALETTE", "COLORS", "setup_notebook", "new_axes", "plot_points",
           "plot_edges", "plot_triangles", "plot_circles", "plot_voronoi_cells",
           "to_polydata", "new_plotter", "plot_mesh", "plot_point_cloud",
           "plot_polylines", "interactive_view", "GridSlice", "grid_slice"]


#: The Okabe–Ito palette, by name.
PALETTE = {
    "black": "#000000",
    "orange": "#E69F00",
    "sky": "#56B4E9",
    "green": "#009E73",
    "yellow": "#F0E442",
    "blue": "#0072B2",
    "vermillion": "#D55E00",
    "purple": "#CC79A7",
    "grey": "#999999",
}


#: One colour per role, used by every chapter.
COLORS = {
    "sample": PALETTE["black"],
    "delaunay": PALETTE["blue"],
    "voronoi": PALETTE["vermillion"],
    "circle": PALETTE["green"],
    "highlight": PALETTE["orange"],
    "medial": PALETTE["purple"],
    "truth": PALETTE["grey"],
    "surface": "#9cc3e6",  # a light tint of the palette's sky blue, for shaded meshes
    "inside": PALETTE["sky"],
    "outside": PALETTE["orange"],
    "error": PALETTE["vermillion"],
}


def setup_notebook():
    """Set the book's defaults for matplotlib and PyVista.

    Matplotlib: the palette as the colour cycle, readable font sizes, tight
    figure margins. PyVista: off-screen rendering with the ``static`` Jupyter
    backend (a PNG in the page; the interactive ``html`` backend needs a live
    kernel and a CDN), a white background, anti-aliasing.
    """
    cycle = [PALETTE[k] for k in ("blue", "vermillion", "green", "orange", "purple", "sky", "black")]
    mpl.rcParams.update(
        {
            "axes.prop_cycle": mpl.cycler(color=cycle),
            "figure.dpi": 110,
            "savefig.dpi": 110,
            "font.size": 11,
            "axes.titlesize": 12,
            "axes.labelsize": 11,
            "legend.fontsize": 10,
            "legend.frameon": False,
            "axes.spines.top": False,
            "axes.spines.right": False,
            "figure.constrained_layout.use": True,
            "figure.facecolor": "white",
            "axes.facecolor": "white",
        }
    )
    try:
        import pyvista as pv
    except ImportError:  # pragma: no cover - pyvista is a book dependency
        return
    pv.OFF_SCREEN = True
    pv.set_jupyter_backend("static")
    pv.global_theme.background = "white"
    pv.global_theme.font.color = "black"
    pv.global_theme.window_size = [900, 600]
    pv.global_theme.anti_aliasing = "ssaa"
    pv.global_theme.show_scalar_bar = False


# --------------------------------------------------------------------------
# 2D: axes, points, edges, triangles, circles, Voronoi cells


def new_axes(ax=None, *, equal=True, figsize=(5, 5)):
    """Return ``ax``, or the axes of a new figure when ``ax`` is None."""
    if ax is None:
        _, ax = plt.subplots(figsize=figsize)
    if equal:
        ax.set_aspect("equal")
    return ax


def plot_points(points, ax=None, *, color=None, size=12, label=None, zorder=3, **kwargs):
    """Scatter 2D points.

    Parameters
    ----------
    points : array_like, shape (n, 2)
    ax : matplotlib.axes.Axes, optional
    color, size, label, zorder
        Passed to ``ax.scatter``; ``color`` defaults to the sample colour.

    Returns
    -------
    ax : matplotlib.axes.Axes
    """
    points = as_points(points, dim=2, min_points=0)
    ax = new_axes(ax)
    ax.scatter(points[:, 0], points[:, 1], s=size, color=color or COLORS["sample"],
               label=label, zorder=zorder, linewidths=0, **kwargs)
    return ax


def plot_edges(points, edges, ax=None, *, color=None, linewidth=1.2, label=None, zorder=2, **kwargs):
    """Draw edges between 2D points.

    Parameters
    ----------
    points : array_like, shape (n, 2)
    edges : array_like, shape (m, 2)
        Index pairs into ``points``.

    Returns
    -------
    ax : matplotlib.axes.Axes
    """
    points = as_points(points, dim=2, min_points=0)
    edges = as_edges(edges, n_vertices=len(points))
    ax = new_axes(ax)
    lines = LineCollection(points[edges], colors=color or COLORS["delaunay"],
                           linewidths=linewidth, label=label, zorder=zorder, **kwargs)
    ax.add_collection(lines)
    ax.autoscale_view()
    return ax


def plot_triangles(points, triangles, ax=None, *, color=None, facecolor="none", linewidth=0.8,
                   label=None, zorder=1, **kwargs):
    """Draw triangles of 2D points (outlines, optionally filled).

    Parameters
    ----------
    points : array_like, shape (n, 2)
    triangles : array_like, shape (m, 3)

    Returns
    -------
    ax : matplotlib.axes.Axes
    """
    points = as_points(points, dim=2, min_points=0)
    triangles = as_faces(triangles, n_vertices=len(points), name="triangles")
    ax = new_axes(ax)
    polys = PolyCollection(points[triangles], edgecolors=color or COLORS["delaunay"],
                           facecolors=facecolor, linewidths=linewidth, label=label,
                           zorder=zorder, **kwargs)
    ax.add_collection(polys)
    ax.autoscale_view()
    return ax


def plot_circles(centers, radii, ax=None, *, color=None, linewidth=0.8, alpha=0.8, label=None,
                 zorder=1, **kwargs):
    """Draw circles (for example Delaunay circumcircles or medial balls).

    Parameters
    ----------
    centers : array_like, shape (m, 2)
    radii : array_like, shape (m,)

    Returns
    -------
    ax : matplotlib.axes.Axes
    """
    centers = as_points(centers, dim=2, min_points=0, name="centers")
    radii = np.broadcast_to(np.asarray(radii, dtype=float), (len(centers),))
    ax = new_axes(ax)
    circles = EllipseCollection(2 * radii, 2 * radii, np.zeros(len(radii)), units="xy",
                                offsets=centers, offset_transform=ax.transData,
                                facecolors="none", edgecolors=color or COLORS["circle"],
                                linewidths=linewidth, alpha=alpha, zorder=zorder,
                                **kwargs)
    ax.add_collection(circles)
    if label is not None:
        # Legends cannot draw an EllipseCollection (matplotlib warns on stderr):
        # an empty marker stands in for it.
        ax.plot([], [], linestyle="none", marker="o", markerfacecolor="none", markersize=8,
                markeredgecolor=color or COLORS["circle"], alpha=alpha, label=label)
    ax.autoscale_view()
    return ax


def plot_voronoi_cells(points, ax=None, *, box=None, color=None, linewidth=1.0, fill=None,
                       alpha=0.25, zorder=1, **kwargs):
    """Draw the Voronoi cells of 2D sites, clipped to a box.

    Parameters
    ----------
    points : array_like, shape (n, 2)
        The sites.
    ax : matplotlib.axes.Axes, optional
    box : array_like, shape (2, 2), optional
        ``[[xmin, ymin], [xmax, ymax]]``; by default the sites' bounding box
        grown by a quarter of its size on every side.
    fill : sequence of colours, optional
        One face colour per cell; outlines only when omitted.

    Returns
    -------
    ax : matplotlib.axes.Axes
    """
    points = as_points(points, dim=2)
    cells = clipped_voronoi_cells(points, box=box)
    ax = new_axes(ax)
    polys = PolyCollection(cells, edgecolors=color or COLORS["voronoi"],
                           facecolors="none" if fill is None else fill,
                           linewidths=linewidth, alpha=None if fill is None else alpha,
                           zorder=zorder, **kwargs)
    ax.add_collection(polys)
    ax.autoscale_view()
    return ax


# --------------------------------------------------------------------------
# 3D: PyVista meshes, point clouds, polylines, and the interactive view


def to_polydata(vertices, faces=None):
    """Convert a mesh (or a point set when ``faces`` is None) to ``pyvista.PolyData``.

    Parameters
    ----------
    vertices : array_like, shape (n, 3)
    faces : array_like, shape (m, 3), optional

    Returns
    -------
    pyvista.PolyData
    """
    import pyvista as pv

    vertices = as_points(vertices, dim=3, min_points=0, name="vertices")
    if faces is None:
        return pv.PolyData(vertices)
    faces = as_faces(faces, n_vertices=len(vertices))
    cells = np.hstack([np.full((len(faces), 1), 3, dtype=np.int64), faces]).ravel()
    return pv.PolyData(vertices, cells)


def new_plotter(plotter=None, *, shape=(1, 1), window_size=None):
    """Return ``plotter``, or a new off-screen ``pyvista.Plotter``."""
    import pyvista as pv

    if plotter is not None:
        return plotter
    return pv.Plotter(off_screen=True, shape=shape, window_size=window_size)


def plot_mesh(vertices, faces, plotter=None, *, color=None, show_edges=False, scalars=None,
              cmap="viridis", opacity=1.0, title=None, **kwargs):
    """Add a shaded triangle mesh to a PyVista plotter.

    Parameters
    ----------
    vertices : array_like, shape (n, 3)
    faces : array_like, shape (m, 3)
    plotter : pyvista.Plotter, optional
        A new off-screen plotter when omitted.
    scalars : array_like, shape (n,) or (m,), optional
        Values to colour by (per vertex or per face), with ``cmap``.
    title : str, optional
        Text in the upper left corner.

    Returns
    -------
    plotter : pyvista.Plotter
        Call ``plotter.show()`` to render it (a static image in the book).
    """
    plotter = new_plotter(plotter)
    mesh = to_polydata(vertices, faces)
    options = dict(smooth_shading=False, show_edges=show_edges, opacity=opacity,
                   edge_color="#333333", line_width=0.5)
    if scalars is None:
        options["color"] = color or COLORS["surface"]
    else:
        options.update(scalars=np.asarray(scalars), cmap=cmap, show_scalar_bar=True)
    options.update(kwargs)
    plotter.add_mesh(mesh, **options)
    if title:
        plotter.add_text(title, font_size=14, color="black")
    return plotter


def plot_point_cloud(points, plotter=None, *, color=None, point_size=4.0, scalars=None,
                     cmap="viridis", title=None, **kwargs):
    """Add a point cloud to a PyVista plotter (rendered as small spheres).

    Parameters
    ----------
    points : array_like, shape (n, 3)
    plotter : pyvista.Plotter, optional

    Returns
    -------
    plotter : pyvista.Plotter
    """
    plotter = new_plotter(plotter)
    options = dict(point_size=point_size, render_points_as_spheres=True)
    if scalars is None:
        options["color"] = color or COLORS["sample"]
    else:
        options.update(scalars=np.asarray(scalars), cmap=cmap)
    options.update(kwargs)
    plotter.add_points(to_polydata(points), **options)
    if title:
        plotter.add_text(title, font_size=14, color="black")
    return plotter


def plot_polylines(vertices, loops, plotter=None, *, closed=True, color=None, line_width=4.0,
                   **kwargs):
    """Add polylines through vertices (for example a mesh's boundary loops) to a plotter.

    Parameters
    ----------
    vertices : array_like, shape (n, 3)
    loops : sequence of array_like of int
        Vertex indices of each polyline, in order.
    plotter : pyvista.Plotter, optional
    closed : bool, optional
        Join each polyline's last vertex to its first.

    Returns
    -------
    plotter : pyvista.Plotter
    """
    import pyvista as pv

    vertices = as_points(vertices, dim=3, min_points=0, name="vertices")
    plotter = new_plotter(plotter)
    cells = []
    for loop in loops:
        loop = np.asarray(loop, dtype=np.int64)
        if closed:
            loop = np.append(loop, loop[0])
        cells.append(np.concatenate([[len(loop)], loop]))
    if not cells:
        return plotter
    lines = pv.PolyData(vertices, lines=np.concatenate(cells))
    plotter.add_mesh(lines, color=color or COLORS["error"], line_width=line_width, **kwargs)
    return plotter


# vtk.js sets the page's favicons from its web site; offline that is three
# failed requests, so the exported page gets empty ones instead.
_VTKJS_FAVICON = "https://kitware.github.io/vtk-js/icon/favicon-${t}x${t}.png"


def interactive_view(plotter, *, title, height=520):
    """A self-contained interactive 3D view of a PyVista plotter, for the book.

    The scene is exported with vtk.js (``plotter.trame.export_html``) and
    embedded in the page as an ``<iframe srcdoc=...>``: it rotates and zooms
    in any browser, offline, with no kernel and no file beside the page.
    Keep meshes moderate (a few tens of thousands of triangles): the
    view costs about 1 MB plus the geometry.

    Parameters
    ----------
    plotter : pyvista.Plotter
        The scene, before ``show()``.
    title : str
        What the view shows, in a sentence (the iframe's title: what a screen
        reader announces, as an image's alt text is).
    height : int, optional
        Height of the view in pixels.

    Returns
    -------
    IPython.display.HTML
    """
    import contextlib
    import html
    import io
    import os
    import tempfile

    from IPython.display import HTML

    height = as_integer(height, "height", minimum=1)
    if not isinstance(title, str) or not title.strip():
        raise ValueError("interactive_view needs a title saying what the view shows")
    with tempfile.TemporaryDirectory() as folder:
        # trame-vtklocal would download VTK's WebAssembly build (which the
        # vtk.js export does not use): an existing, empty folder stops it.
        empty = os.path.join(folder, "no-wasm")
        os.mkdir(empty)
        previous = os.environ.get("VTK_WASM_DIR_OVERRIDE")
        os.environ["VTK_WASM_DIR_OVERRIDE"] = empty
        path = os.path.join(folder, "view.html")
        try:
            with contextlib.redirect_stdout(io.StringIO()):
                plotter.trame.export_html(path)
        finally:
            if previous is None:
                os.environ.pop("VTK_WASM_DIR_OVERRIDE", None)
            else:
                os.environ["VTK_WASM_DIR_OVERRIDE"] = previous
        with open(path, encoding="utf-8") as handle:
            page = handle.read().replace(_VTKJS_FAVICON, "data:,")
    # (wrapped in a div: IPython warns about a bare <iframe> in HTML output)
    return HTML(f'<div class="surfrec-3d-view"><iframe title="{html.escape(title.strip(), quote=True)}" '
                f'style="width: 100%; height: {int(height)}px; border: 1px solid #ddd;" '
                f'srcdoc="{html.escape(page, quote=True)}"></iframe></div>')


# --------------------------------------------------------------------------
# slices of functions on 3D grids


class GridSlice(NamedTuple):
    """One axis-aligned plane of a 3D grid, placed in space.

    Attributes
    ----------
    index : int
        The plane's index along the slicing axis.
    axes : tuple of int
        The two in-plane axes (for example ``(0, 1)`` for a slice ``z = c``).
    u, v : ndarray, shape (nu,) and (nv,)
        The grid coordinates along them.
    extent : tuple of float
        ``(u[0], u[-1], v[0], v[-1])``, for ``imshow``.
    """

    index: int
    axes: tuple
    u: np.ndarray
    v: np.ndarray
    extent: tuple

    def take(self, values):
        """The plane of ``values`` (nx, ny, nz), transposed for ``imshow``: (nv, nu)."""
        normal = 3 - sum(self.axes)
        return np.take(values, self.index, axis=normal).T

    def label(self, ax):
        """Name the axes of ``ax`` after the in-plane axes; keep aspect 1."""
        ax.set_xlabel("xyz"[self.axes[0]])
        ax.set_ylabel("xyz"[self.axes[1]])
        ax.set_aspect("equal")


def grid_slice(shape, origin, spacing, *, axis=2, value=0.0):
    """The grid plane normal to ``axis`` nearest the coordinate ``value``.

    Parameters
    ----------
    shape : tuple of int
        The grid's shape ``(nx, ny, nz)``.
    origin : array_like, shape (3,)
        The position of sample ``[0, 0, 0]``.
    spacing : float
        The grid step (the same along every axis).
    axis : int, optional
    value : float, optional
        Clamped to the grid.

    Returns
    -------
    GridSlice
    """
    axis = as_integer(axis, "axis", minimum=0, maximum=2)
    spacing = as_positive(spacing, "spacing")
    value = as_number(value, "value")
    origin = np.asarray(origin, dtype=float)
    index = int(np.clip(round((value - origin[axis]) / spacing), 0, shape[axis] - 1))
    axes = tuple(a for a in range(3) if a != axis)
    u, v = (origin[a] + spacing * np.arange(shape[a]) for a in axes)
    return GridSlice(index, axes, u, v, (u[0], u[-1], v[0], v[-1]))
