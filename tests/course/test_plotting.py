import matplotlib

matplotlib.use("Agg")

import matplotlib.colors as mcolors
import matplotlib.pyplot as plt
import numpy as np
import pytest

from surfrec_edu.course import plotting


def _luminance(color):
    r, g, b = mcolors.to_rgb(color)
    return 0.2126 * r + 0.7152 * g + 0.0722 * b


def test_roles_use_distinct_palette_colours():
    roles = ["sample", "delaunay", "voronoi", "circle", "highlight", "medial"]
    colours = [plotting.COLORS[r] for r in roles]
    assert len(set(colours)) == len(colours)
    assert set(colours) <= set(plotting.PALETTE.values())


def test_line_colours_are_visible_on_white():
    # the colours drawn as thin lines need contrast against the white page
    for role in ("delaunay", "voronoi", "circle", "sample"):
        assert _luminance(plotting.COLORS[role]) < 0.6


def test_2d_helpers_draw_what_they_are_given():
    rng = np.random.default_rng(0)
    pts = rng.random((6, 2))
    ax = plotting.plot_points(pts)
    assert ax.collections[-1].get_offsets().shape == (6, 2)
    plotting.plot_edges(pts, [[0, 1], [1, 2]], ax=ax)
    assert len(ax.collections[-1].get_segments()) == 2
    plotting.plot_triangles(pts, [[0, 1, 2]], ax=ax)
    assert len(ax.collections[-1].get_paths()) == 1
    plotting.plot_circles(pts[:2], [0.1, 0.2], ax=ax)
    assert len(ax.collections[-1].get_offsets()) == 2
    plt.close("all")


def test_2d_helpers_check_input():
    with pytest.raises(ValueError, match="only 2 vertices"):
        plotting.plot_edges(np.zeros((2, 2)), [[0, 2]])
    with pytest.raises(ValueError, match="2 columns"):
        plotting.plot_points(np.zeros((3, 3)))
    plt.close("all")


def test_to_polydata_keeps_vertices_and_faces():
    pv = pytest.importorskip("pyvista")
    verts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1.0]])
    faces = np.array([[0, 1, 2], [0, 1, 3]])
    poly = plotting.to_polydata(verts, faces)
    assert isinstance(poly, pv.PolyData)
    assert poly.n_points == 4 and poly.n_cells == 2
    assert np.array_equal(poly.regular_faces, faces)


def test_plot_mesh_renders_offscreen():
    pytest.importorskip("pyvista")
    verts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]])
    plotter = plotting.plot_mesh(verts, [[0, 1, 2]])
    image = plotter.screenshot(return_img=True)
    plotter.close()
    # something other than the background was drawn
    assert image.ndim == 3 and (image.reshape(-1, image.shape[-1]) != image[0, 0]).any()


# --------------------------------------------------------------------------
# Chapter 01: Measuring reconstructions


def test_plot_triangle_regions_shades_the_seven_regions():
    from surfrec_edu.foundations.mesh import REGION_NAMES, closest_point_on_triangle

    a, b, c = [0.0, 0.0], [4.0, 0.0], [1.2, 2.6]
    ax = plotting.plot_triangle_regions(a, b, c, resolution=200)
    kinds = ax.images[0].get_array()
    assert set(np.unique(kinds).tolist()) == {0, 1, 2}  # vertex, edge and face tints
    texts = {t.get_text().replace("\n", " ") for t in ax.texts}
    assert set(REGION_NAMES) | {"A", "B", "C"} <= texts
    # each region's label sits in its own region
    for text in ax.texts:
        name = text.get_text().replace("\n", " ")
        if name in REGION_NAMES:
            _, region = closest_point_on_triangle([text.get_position()], a, b, c,
                                                  return_region=True)
            assert REGION_NAMES[region[0]] == name
    plt.close(ax.figure)


def test_plot_nearest_links_joins_each_point_to_its_nearest():
    rng = np.random.default_rng(0)
    a, b = rng.random((15, 2)), rng.random((9, 2))
    ax = plotting.plot_nearest_links(a, b)
    segments = np.array(ax.collections[0].get_segments())
    assert segments.shape == (15, 2, 2)
    assert np.allclose(segments[:, 0], a)
    nearest = np.linalg.norm(a[:, None] - b[None], axis=2).min(axis=1)
    assert np.allclose(np.linalg.norm(segments[:, 1] - segments[:, 0], axis=1), nearest)
    plt.close(ax.figure)


def test_plot_polylines_adds_one_line_per_loop():
    pytest.importorskip("pyvista")
    vertices = np.random.default_rng(1).random((10, 3))
    plotter = plotting.plot_polylines(vertices, [[0, 1, 2], [3, 4, 5, 6]])
    lines = list(plotter.renderer.actors.values())[0].mapper.dataset
    assert lines.n_lines == 2 and lines.n_points == 10
    empty = plotting.plot_polylines(vertices, [])
    assert len(empty.renderer.actors) == 0
    plotter.close()
    empty.close()


# --------------------------------------------------------------------------
# Chapter 02: Voronoi diagrams and Delaunay triangulations


def test_plot_voronoi_delaunay_draws_cells_triangles_and_circles():
    from matplotlib.collections import EllipseCollection, PolyCollection

    from surfrec_edu.foundations import voronoi

    points = np.random.default_rng(0).random((12, 2))
    ax = plotting.plot_voronoi_delaunay(points, circles=[0, 1, 2])
    polys = [c for c in ax.collections if isinstance(c, PolyCollection)]
    triangles = voronoi.delaunay(points).simplices
    assert sum(len(c.get_paths()) for c in polys) == 12 + len(triangles)
    circles = [c for c in ax.collections if isinstance(c, EllipseCollection)]
    assert len(circles) == 1 and len(circles[0].get_offsets()) == 3
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert {"sites", "Voronoi edges", "Delaunay edges", "circumcircles"} <= set(labels)
    plt.close(ax.figure)
    ax = plotting.plot_voronoi_delaunay(points, cells=False, legend=False)
    assert ax.get_legend() is None
    plt.close(ax.figure)


def test_plot_tetrahedra_adds_one_cell_per_tetrahedron():
    points = np.random.default_rng(1).random((10, 3))
    tetrahedra = [[0, 1, 2, 3], [4, 5, 6, 7]]
    plotter = plotting.plot_tetrahedra(points, tetrahedra, shrink=1.0, scalars=[0, 1])
    cells = [a.mapper.dataset.n_cells for a in plotter.actors.values()
             if getattr(a, "mapper", None) is not None and a.mapper.dataset is not None]
    assert cells == [2]
    plotter.close()
    with pytest.raises(ValueError, match="tetrahedra"):
        plotting.plot_tetrahedra(points, [[0, 1, 2]])


@pytest.mark.filterwarnings("error")
def test_interactive_view_is_self_contained(capfd):
    import pyvista as pv

    from surfrec_edu.foundations import mesh
    from surfrec_edu.course import plotting

    vertices, faces = mesh.torus_mesh()
    plotter = plotting.plot_mesh(vertices, faces)
    view = plotting.interactive_view(plotter, title="A torus, to turn with the mouse", height=300).data
    out, err = capfd.readouterr()
    assert out == "" and err == ""                       # nothing leaks into the page
    assert view.startswith("<div") and "<iframe" in view and "height: 300px" in view
    assert 'title="A torus, to turn with the mouse"' in view
    assert "srcdoc=" in view
    assert "vtk" in view.lower() and "kitware.github.io/vtk-js/icon" not in view
    assert "<script src=&quot;http" not in view
    assert "VTK_WASM_DIR_OVERRIDE" not in __import__("os").environ
    assert isinstance(plotter, pv.Plotter)


def test_interactive_view_needs_a_title():
    from surfrec_edu.foundations import mesh
    from surfrec_edu.course import plotting

    plotter = plotting.plot_mesh(*mesh.torus_mesh())
    with pytest.raises(ValueError, match="title"):
        plotting.interactive_view(plotter, title="  ")


def _display_xy(plotter, points):
    import vtk

    plotter.render()
    coordinate = vtk.vtkCoordinate()
    coordinate.SetCoordinateSystemToWorld()
    out = []
    for point in np.asarray(points, dtype=float):
        coordinate.SetValue(*point)
        out.append(coordinate.GetComputedDoubleDisplayValue(plotter.renderer))
    return np.array(out)


@pytest.mark.parametrize("title", [None, "Corners (black) and edges (blue)"])
def test_cube_case_title_leaves_the_corner_labels_free(title):
    # the title at the upper edge covered corner 6's label (issue #6)
    pytest.importorskip("pyvista")
    from surfrec_edu.scans.marching_cubes import CORNERS

    width, height = 600, 540
    p = plotting.new_plotter(window_size=(width, height))
    plotting.plot_cube_case(0, plotter=p, corner_labels=True, title=title, font_size=12)
    anchors = CORNERS + (CORNERS - 0.5) * 0.22
    xy = _display_xy(p, anchors)
    # every label inside the window; with a title, below its band (12 %)
    top = height * (0.88 if title else 1.0)
    assert np.all((xy[:, 0] > 0) & (xy[:, 0] < width))
    assert np.all((xy[:, 1] > 0) & (xy[:, 1] < top)), xy[:, 1]
    p.close()
