"""Figures of the part from scans to models (chapters 10-14).

Range images (chapter 10), scans in one colour each (chapter 12),
space-carving states (chapter 13) and marching-cubes cases (chapter 14).
"""

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from ...scans.marching_cubes import (
    CORNERS, EDGE_MIDPOINTS, case_table, cube_symmetries, transform_cases,
)
from ..._validation import as_integer
from .common import COLORS, PALETTE, grid_slice, new_axes, new_plotter, plot_mesh

__all__ = ["plot_range_image", "SCAN_COLORS", "plot_scans", "plot_color_key",
           "VOXEL_STATE_COLORS", "plot_voxel_states", "CUBE_VIEW",
           "cube_case_for_view", "plot_cube_case"]


# --------------------------------------------------------------------------
# Chapter 10: range images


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
# Chapter 12: zippering range images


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


# --------------------------------------------------------------------------
# Chapter 13: Curless-Levoy volumetric merging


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
    ax = new_axes(ax)
    where = grid_slice(state.shape, origin, spacing, axis=axis, value=value)
    ax.imshow(where.take(state), origin="lower", extent=where.extent,
              cmap=ListedColormap(VOXEL_STATE_COLORS), vmin=-0.5, vmax=2.5,
              interpolation="nearest")
    handles = [Patch(facecolor=c, edgecolor="#555555", label=n)
               for c, n in zip(VOXEL_STATE_COLORS, ("unseen", "empty", "near surface"))]
    if field is not None:
        zero_set = where.take(field)
        if zero_set.min() < 0 < zero_set.max():
            ax.contour(where.u, where.v, zero_set, levels=[0.0], colors=COLORS["delaunay"],
                       linewidths=1.2)
        handles.append(Line2D([], [], color=COLORS["delaunay"], label="zero set"))
    where.label(ax)
    if legend:                      # outside the slice, to its right
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0),
                  fontsize=9, framealpha=0.9)
    return ax


# --------------------------------------------------------------------------
# Chapter 14: marching cubes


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
    case = as_integer(case, "case", minimum=0, maximum=255)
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


    case = as_integer(case, "case", minimum=0, maximum=255)
    table = case_table(method=method)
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
