"""Drawing helpers: matplotlib in 2D, PyVista (off-screen) in 3D.

Every 2D helper takes ``ax=None`` (a new figure when omitted) and returns the
axes it drew on; every 3D helper takes ``plotter=None`` and returns the
``pyvista.Plotter``. All of them use one colour-blind-safe palette, the
Okabe–Ito colours [1]_, with one role per colour so that the same object has
the same colour in every chapter.

References
----------
.. [1] M. Okabe and K. Ito, "Color Universal Design (CUD): how to make
   figures and presentations that are friendly to colorblind people", 2008.
"""

import numpy as np

from .._validation import as_edges, as_faces, as_points

__all__ = [
    "PALETTE",
    "COLORS",
    "setup_notebook",
    "new_axes",
    "plot_points",
    "plot_edges",
    "plot_triangles",
    "plot_circles",
    "plot_voronoi_cells",
    "to_polydata",
    "new_plotter",
    "plot_mesh",
    "plot_point_cloud",
    "interactive_view",
]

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
    import matplotlib as mpl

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


def new_axes(ax=None, *, equal=True, figsize=(5, 5)):
    """Return ``ax``, or the axes of a new figure when ``ax`` is None."""
    import matplotlib.pyplot as plt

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
    from matplotlib.collections import LineCollection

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
    from matplotlib.collections import PolyCollection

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
    from matplotlib.collections import EllipseCollection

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
    from matplotlib.collections import PolyCollection

    from ..foundations.voronoi import clipped_voronoi_cells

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


# --------------------------------------------------------------------------- 3D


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
# Chapter 02: Voronoi diagrams and Delaunay triangulations

__all__ += ["plot_voronoi_delaunay", "plot_tetrahedra"]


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
    from ..foundations import voronoi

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
        from matplotlib.lines import Line2D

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

    from .._validation import _as_index_array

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


# --------------------------------------------------------------------------
# Chapter 01: Measuring reconstructions

__all__ += ["plot_triangle_regions", "plot_nearest_links", "plot_polylines"]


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
    from matplotlib.colors import ListedColormap

    from ..foundations.mesh import REGION_NAMES, closest_point_on_triangle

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
    from matplotlib.collections import LineCollection
    from scipy.spatial import cKDTree

    a = as_points(a, dim=2, name="a")
    b = as_points(b, dim=2, name="b")
    _, nearest = cKDTree(b).query(a)
    ax = new_axes(ax)
    lines = LineCollection(np.stack([a, b[nearest]], axis=1), colors=color or COLORS["highlight"],
                           linewidths=linewidth, label=label, zorder=zorder, **kwargs)
    ax.add_collection(lines)
    ax.autoscale_view()
    return ax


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


# --------------------------------------------------------------------------
# Chapter 14: Marching cubes

__all__ += ["plot_cube_case", "cube_case_for_view", "CUBE_VIEW"]

#: A view of the unit cube that shows all eight corners.
#: A view of the unit cube (parallel projection) along (0.29, -0.89, 0.36): at least
#: 27 degrees from every line through two corners, so no two corners or edges overlap.
CUBE_VIEW = [(1.49, -2.51, 1.67), (0.5, 0.5, 0.45), (0.0, 0.0, 1.0)]


def cube_case_for_view(case, *, camera_position=None, method="resolved"):
    """The rotation of a case that shows its triangles best in a view.

    Among the cases a rotation of the cube makes of ``case`` (the same case,
    turned), pick the one whose triangles are seen least edge-on from the
    camera: the largest smallest ``|cos|`` between a triangle's normal and
    the viewing direction, then the largest projected area.

    Parameters
    ----------
    case : int
        0 to 255.
    camera_position : list, optional
        :data:`CUBE_VIEW` by default.
    method : {"resolved", "naive"}, optional
        Which table's triangles to judge.

    Returns
    -------
    int
        A case index in the rotation class of ``case``.
    """
    from ..scans.marching_cubes import EDGE_MIDPOINTS, case_table, cube_symmetries, transform_cases

    position, focus, _ = camera_position or CUBE_VIEW
    view = np.subtract(position, focus)
    view = view / np.linalg.norm(view)
    table = case_table(method=method)
    best, best_score = int(case), None
    for g in cube_symmetries(reflections=False).corners:
        member = int(transform_cases(int(case), g))
        triangles = table[member]
        if not len(triangles):
            return member
        p = EDGE_MIDPOINTS[triangles]
        normals = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        areas = np.linalg.norm(normals, axis=1)
        cosines = np.abs(normals @ view) / areas
        score = (round(float(cosines.min()), 6), float((areas * cosines).sum()))
        if best_score is None or score > best_score:
            best, best_score = member, score
    return best


def plot_cube_case(case, plotter=None, *, method="resolved", title=None, corner_labels=False,
                   edge_labels=False, color=None, font_size=10, camera_position=None,
                   opacity=1.0):
    """Draw one marching-cubes case: the cube, its corner signs and its triangles.

    The triangles are those of :func:`surfrec_edu.marching_cubes.case_table`,
    with their vertices at the edge midpoints. Positive corners (above the
    level) are large orange balls, negative corners small black ones. The
    triangles' front (the side their normals point to: toward the positive
    corners) is light blue, their back purple.

    Parameters
    ----------
    case : int
        0 to 255: bit ``c`` set when corner ``c`` is positive.
    plotter : pyvista.Plotter, optional
        Draw into its active subplot; a new plotter when omitted.
    method : {"resolved", "naive"}, optional
        Which table.
    title : str, optional
        At the upper edge; the cube is drawn smaller and lower so that the
        title covers none of it or its labels.
    corner_labels : bool, optional
        Write the corner numbers next to the corners.
    edge_labels : bool, optional
        Write the edge numbers (blue) at the edge midpoints.
    color : str, optional
        Of the triangles' front (the surface colour by default).
    font_size : int, optional
        Of the title.
    camera_position : list, optional
        A PyVista camera position; :data:`CUBE_VIEW` by default.
    opacity : float, optional
        Of the triangles.

    Returns
    -------
    plotter : pyvista.Plotter
    """
    import pyvista as pv

    from ..scans.marching_cubes import CORNERS, EDGE_MIDPOINTS, case_table

    table = case_table(method=method)
    if not isinstance(case, (int, np.integer)) or not 0 <= int(case) <= 255:
        raise ValueError(f"case must be an integer from 0 to 255, got {case!r}")
    plotter = new_plotter(plotter)
    plotter.add_mesh(pv.Box((0, 1, 0, 1, 0, 1)).extract_all_edges(), color=PALETTE["grey"],
                     line_width=2)
    positive = np.array([(int(case) >> c) & 1 for c in range(8)], dtype=bool)
    if positive.any():
        plotter.add_points(CORNERS[positive].astype(float), color=COLORS["highlight"],
                           point_size=22, render_points_as_spheres=True)
    if (~positive).any():
        plotter.add_points(CORNERS[~positive].astype(float), color=COLORS["sample"],
                           point_size=9, render_points_as_spheres=True)
    triangles = table[int(case)]
    if len(triangles):
        plot_mesh(EDGE_MIDPOINTS, triangles, plotter=plotter, color=color or COLORS["surface"],
                  show_edges=True, line_width=1.5, opacity=opacity, ambient=0.35, diffuse=0.65, specular=0.0,
                  backface_params=dict(color=PALETTE["purple"], ambient=0.35, diffuse=0.65,
                                       specular=0.0))
    if corner_labels:
        offsets = (CORNERS - 0.5) * 0.22
        plotter.add_point_labels(CORNERS + offsets, [str(c) for c in range(8)], font_size=14,
                                 point_size=0, shape=None, text_color="black",
                                 show_points=False, always_visible=True)
    if edge_labels:
        plotter.add_point_labels(EDGE_MIDPOINTS, [str(e) for e in range(12)], font_size=12,
                                 point_size=0, shape=None, text_color=PALETTE["blue"],
                                 show_points=False, always_visible=True)
    if title:
        plotter.add_text(title, font_size=font_size, color="black", position="upper_edge")
    plotter.camera_position = camera_position or CUBE_VIEW
    plotter.enable_parallel_projection()
    plotter.reset_camera()
    if title:
        _leave_room_for_title(plotter)
    return plotter


def _leave_room_for_title(plotter, band=0.16):
    """Shrink and lower the view so the top ``band`` of it stays free.

    ``reset_camera`` fits the bounds to the whole viewport, so a title at the
    upper edge covers what is drawn there (labels placed just outside the
    bounds most of all). With a parallel projection, widen the visible height
    and move the camera up along its view-up vector: the scene then fills
    the viewport below the band.
    """
    camera = plotter.camera
    camera.OrthogonalizeViewUp()           # move within the image plane
    # the scene's half-height (15 % more for labels just outside it) must fit
    # between -H and H (1 - 2 band) of the new half-height H: raising the
    # camera by H - needed, it does for H = needed / (1 - band).
    needed = 1.15 * camera.parallel_scale
    new_half = needed / (1.0 - band)
    shift = new_half - needed
    up = np.asarray(camera.up, dtype=float)
    up = up / np.linalg.norm(up)
    camera.parallel_scale = new_half
    camera.position = tuple(np.asarray(camera.position) + shift * up)
    camera.focal_point = tuple(np.asarray(camera.focal_point) + shift * up)


# --------------------------------------------------------------------------
# Chapters 03 and 04: the medial axis, local feature size and sampling

__all__ += ["plot_closed_curve", "plot_colored_curve"]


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
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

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

__all__ += ["plot_reconstruction", "reconstruction_legend", "plot_alpha_complex"]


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
    from ..curves.crust2d import edge_difference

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
    from matplotlib.lines import Line2D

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
    from matplotlib.collections import EllipseCollection
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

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


# --------------------------------------------------------------------------
# Chapter 08: the cocone

__all__ += ["cocone_edges_2d", "plot_cocone_2d"]


def cocone_edges_2d(points, theta):
    """The 2D analogue of the cocone candidates, for pictures.

    In the plane the cocone of a sample ``p`` is the part of its Voronoi
    cell within angle ``theta`` of the line through ``p`` perpendicular to
    its pole vector; a Delaunay edge is kept when its dual Voronoi edge meets
    the cocones of both endpoints (the test of
    :func:`surfrec_edu.cocone.segment_meets_cocone`, in the plane z = 0).

    Parameters
    ----------
    points : array_like, shape (n, 2)
    theta : float
        In ``(0, pi/2)``.

    Returns
    -------
    edges : ndarray of int64, shape (k, 2)
        The kept Delaunay edges.
    poles : medial_axis.Poles

    Examples
    --------
    >>> t = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    >>> edges, _ = cocone_edges_2d(np.c_[2 * np.cos(t), np.sin(t)], np.pi / 8)
    >>> len(edges)      # the 40 edges of the polygon through the samples
    40
    """
    from ..foundations import voronoi
    from ..voronoi_surfaces.cocone import segment_meets_cocone
    from ..curves.medial_axis import poles

    points = as_points(points, dim=2)
    tri = voronoi.delaunay(points)
    pole_data = poles(points, tri=tri)
    e = voronoi.voronoi_edges_2d(tri)
    pad = lambda a: np.c_[a, np.zeros(len(a))]
    step = np.where(e.bounded[:, None], e.end - e.start, e.direction)
    keep = np.ones(len(e.facets), dtype=bool)
    for corner in range(2):
        site = e.facets[:, corner]
        keep &= segment_meets_cocone(pad(e.start), pad(step), pad(points[site]),
                                     pad(pole_data.normal_plus[site]), theta, ray=~e.bounded)
    return e.facets[keep].astype(np.int64), pole_data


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
    from matplotlib.patches import Polygon

    from ..foundations.voronoi import clipped_voronoi_cells

    points = as_points(points, dim=2)
    if box is None:
        low, high = points.min(axis=0), points.max(axis=0)
        box = np.array([low - 0.25 * (high - low), high + 0.25 * (high - low)])
    box = np.asarray(box, dtype=float)
    ax = new_axes(ax)
    edges, pole_data = cocone_edges_2d(points, theta)
    cells = clipped_voronoi_cells(points, box=box)
    plot_voronoi_cells(points, ax, box=box, linewidth=0.6, label=None)
    p = points[site]
    v = pole_data.normal_plus[site]
    tangent = np.array([-v[1], v[0]])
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


# --------------------------------------------------------------------------
# Chapters 16 and 17: implicit functions on grids (RBF, Poisson)

__all__ += ["plot_volume_slice"]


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
    import matplotlib.pyplot as plt

    ax = new_axes(ax)
    origin = np.asarray(origin, dtype=float)
    index = int(np.clip(round((value - origin[axis]) / spacing), 0, volume.shape[axis] - 1))
    plane = np.take(volume, index, axis=axis)
    keep = [a for a in range(3) if a != axis]
    lo = origin[keep]
    hi = lo + spacing * (np.array(plane.shape) - 1)
    image = ax.imshow(plane.T, origin="lower", extent=(lo[0], hi[0], lo[1], hi[1]),
                      cmap=cmap, vmin=vmin, vmax=vmax, interpolation="bilinear")
    if levels is not None:
        u = lo[0] + spacing * np.arange(plane.shape[0])
        v = lo[1] + spacing * np.arange(plane.shape[1])
        ax.contour(u, v, plane.T, levels=list(levels), colors=contour_color or COLORS["sample"],
                   linewidths=1.4)
    names = "xyz"
    ax.set_xlabel(names[keep[0]])
    ax.set_ylabel(names[keep[1]])
    ax.set_aspect("equal")
    if colorbar:
        plt.colorbar(image, ax=ax, shrink=0.8, label=label)
    return ax


# --------------------------------------------------------------------------
# Chapter 10: range images

__all__ += ["plot_range_image"]


def plot_range_image(image, values=None, ax=None, *, cmap="viridis", vmin=None, vmax=None,
                     label=None, colorbar=True, title=None, crop=True):
    """Draw a range image's grid as a picture: one pixel per cell, empty cells white.

    Row 0 is drawn at the bottom (for the Stanford scans y grows with the
    row, so the picture is upright), columns run left to right.

    Parameters
    ----------
    image : RangeImage
    values : array_like, shape (H, W), optional
        What to colour each cell by; by default the depth, the scan-frame
        ``z`` of its point. NaN (and cells of an empty grid) stay white.
    ax : matplotlib.axes.Axes, optional
    cmap : str, optional
    vmin, vmax : float, optional
    label : str, optional
        The colour bar's label.
    colorbar : bool, optional
    title : str, optional
    crop : bool, optional
        Show only the valid cells' bounding box (with a margin of 3 % of
        the grid) rather than the whole grid.

    Returns
    -------
    ax : matplotlib.axes.Axes

    Raises
    ------
    ValueError
        If ``values`` does not have the grid's shape.
    """
    import matplotlib.pyplot as plt

    ax = new_axes(ax)
    if values is None:
        values = image.points[..., 2]
        label = "depth z" if label is None else label
    values = np.array(values, dtype=np.float64)
    if values.shape != tuple(image.shape):
        raise ValueError(f"values must have the grid's shape {tuple(image.shape)}, got {values.shape}")
    values[~image.valid] = np.nan
    picture = ax.imshow(np.ma.masked_invalid(values), origin="lower", cmap=cmap, vmin=vmin, vmax=vmax,
                        interpolation="nearest")
    ax.set_xlabel("column")
    ax.set_ylabel("row")
    if crop:
        rows, cols = np.nonzero(image.valid)
        margin = 0.03 * max(image.shape)
        ax.set_xlim(cols.min() - margin, cols.max() + margin)
        ax.set_ylim(rows.min() - margin, rows.max() + margin)
    if title:
        ax.set_title(title)
    if colorbar:
        plt.colorbar(picture, ax=ax, shrink=0.8, label=label)
    return ax


# --------------------------------------------------------------------------
# Chapter 19: ball pivoting

__all__ += ["plot_circle_roll"]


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
    steps = len(edges) if steps is None else int(np.clip(steps, 0, len(edges)))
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


# --------------------------------------------------------------------------
# Chapter 13: Curless-Levoy volumetric merging

__all__ += ["plot_voxel_states"]

#: Colours of the space-carving states (unseen, empty, near the surface).
VOXEL_STATE_COLORS = (PALETTE["grey"], "#ffffff", PALETTE["yellow"])


def plot_voxel_states(state, origin, spacing, ax=None, *, axis=2, value=0.0, field=None,
                      legend=True):
    """Draw one slice of space-carving states, with the zero set of a field on top.

    Parameters
    ----------
    state : ndarray of uint8, shape (nx, ny, nz)
        0 unseen (grey), 1 empty (white), 2 near the surface (yellow), as in
        :mod:`surfrec_edu.vrip`.
    origin : array_like, shape (3,)
        The position of ``state[0, 0, 0]``.
    spacing : float
    ax : matplotlib.axes.Axes, optional
    axis : int, optional
        The axis normal to the slice.
    value : float, optional
        The slice's coordinate along ``axis`` (the nearest grid plane).
    field : ndarray, shape (nx, ny, nz), optional
        Its zero contour is drawn in the palette's blue (the extracted surface).
    legend : bool, optional

    Returns
    -------
    ax : matplotlib.axes.Axes
    """
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    ax = new_axes(ax)
    origin = np.asarray(origin, dtype=float)
    index = int(np.clip(round((value - origin[axis]) / spacing), 0, state.shape[axis] - 1))
    plane = np.take(state, index, axis=axis)
    keep = [a for a in range(3) if a != axis]
    lo = origin[keep]
    hi = lo + spacing * (np.array(plane.shape) - 1)
    ax.imshow(plane.T, origin="lower", extent=(lo[0], hi[0], lo[1], hi[1]),
              cmap=ListedColormap(VOXEL_STATE_COLORS), vmin=-0.5, vmax=2.5,
              interpolation="nearest")
    handles = [Patch(facecolor=c, edgecolor="#555555", label=n)
               for c, n in zip(VOXEL_STATE_COLORS, ("unseen", "empty", "near surface"))]
    if field is not None:
        f = np.take(field, index, axis=axis)
        if f.min() < 0 < f.max():
            u = lo[0] + spacing * np.arange(plane.shape[0])
            v = lo[1] + spacing * np.arange(plane.shape[1])
            ax.contour(u, v, f.T, levels=[0.0], colors=COLORS["delaunay"], linewidths=1.2)
        from matplotlib.lines import Line2D
        handles.append(Line2D([], [], color=COLORS["delaunay"], label="zero set"))
    names = "xyz"
    ax.set_xlabel(names[keep[0]])
    ax.set_ylabel(names[keep[1]])
    ax.set_aspect("equal")
    if legend:                      # outside the slice, to its right
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0),
                  fontsize=9, framealpha=0.9)
    return ax


# --------------------------------------------------------------------------
# Chapter 12: Zippering range images

__all__ += ["SCAN_COLORS", "plot_scans", "plot_color_key"]

#: One colour per scan when several scans are drawn together: the Okabe–Ito
#: colours but black (which reads as a hole on a shaded mesh), then brown and greys.
SCAN_COLORS = [PALETTE[k] for k in ("blue", "vermillion", "green", "orange", "purple",
                                    "sky", "yellow")] + ["#8c564b", "#777777", "#c8c8c8"]


def plot_scans(meshes, plotter=None, *, colors=None, show_edges=False, opacity=1.0,
               title=None, **kwargs):
    """Add several meshes (for example one per scan) to a plotter, one colour each.

    Pair it with :func:`plot_color_key`, which draws the key as a small
    matplotlib figure (PyVista's legends crop long labels in static images).

    Parameters
    ----------
    meshes : sequence of (vertices, faces)
        Meshes with faces; a mesh with no faces is skipped (its colour too).
    plotter : pyvista.Plotter, optional
    colors : sequence of colours, optional
        :data:`SCAN_COLORS` by default (cycled).
    show_edges, opacity : optional
        As in :func:`plot_mesh`.
    title : str, optional

    Returns
    -------
    plotter : pyvista.Plotter
    """
    plotter = new_plotter(plotter)
    colors = list(colors) if colors is not None else SCAN_COLORS
    for k, (vertices, faces) in enumerate(meshes):
        if len(faces) == 0:
            continue
        plot_mesh(vertices, faces, plotter, color=colors[k % len(colors)],
                  show_edges=show_edges, opacity=opacity, **kwargs)
    if title:
        plotter.add_text(title, font_size=14, color="black")
    return plotter


def plot_color_key(labels, colors=None, ax=None, *, title=None, width=9.0):
    """A one-row colour key: a swatch and a label per entry.

    Parameters
    ----------
    labels : sequence of str
    colors : sequence of colours, optional
        :data:`SCAN_COLORS` by default.
    ax : matplotlib.axes.Axes, optional
        A new, flat figure when omitted.
    title : str, optional
    width : float, optional
        Figure width in inches (new figure only).

    Returns
    -------
    ax : matplotlib.axes.Axes
    """
    import matplotlib.pyplot as plt

    colors = list(colors) if colors is not None else SCAN_COLORS
    if ax is None:
        _, ax = plt.subplots(figsize=(width, 0.55))
    for k, label in enumerate(labels):
        ax.add_patch(plt.Rectangle((k, 0.15), 0.28, 0.7, color=colors[k % len(colors)]))
        ax.text(k + 0.36, 0.5, str(label), va="center", fontsize=10)
    ax.set_xlim(0, len(labels))
    ax.set_ylim(0, 1)
    ax.axis("off")
    if title:
        ax.set_title(title, fontsize=10)
    return ax
