"""Meshes as other tools write them: collapsed and duplicate triangles,
unreferenced vertices (scikit-image's marching cubes, Open3D, trimesh)."""

import warnings

import numpy as np
import pytest

from surfrec_edu import datasets
from surfrec_edu.foundations import mesh
from surfrec_edu.foundations.mesh import DegenerateFacesWarning


def family():
    """Closed and open meshes of known topology, randomly renumbered."""
    rng = np.random.default_rng(0)
    meshes = [mesh.sphere_mesh(1), mesh.torus_mesh(n=12, m=8),
              mesh.pretzel_mesh(0), mesh.pretzel_mesh(2),
              mesh.mobius_mesh(10), mesh.Mesh(*mesh.torus_mesh(n=10, m=6))]
    meshes[-1] = mesh.Mesh(meshes[-1].vertices, meshes[-1].faces[:-7])  # open
    out = []
    for m in meshes:
        perm = rng.permutation(len(m.vertices))
        inverse = np.argsort(perm)
        out.append(mesh.Mesh(m.vertices[perm], inverse[m.faces]))
    return out


def with_collapsed(faces, seed, count=None):
    """``faces`` with triangles [a, a, b] (on existing edges) and [a, a, a]
    inserted at random rows; returns the faces and the mask of originals."""
    rng = np.random.default_rng(seed)
    count = count or int(rng.integers(1, 12))
    edges = mesh.edges(faces)
    pick = edges[rng.integers(0, len(edges), count)]
    extra = np.stack([pick[:, 0], pick[:, 0], pick[:, 1]], axis=1)
    point = rng.random(count) < 0.3                  # some [a, a, a]
    extra[point] = pick[point, :1]
    rolled = np.array([np.roll(row, int(rng.integers(3))) for row in extra])
    allfaces = np.vstack([faces, rolled])
    order = rng.permutation(len(allfaces))
    original = order < len(faces)
    return allfaces[order], original


def record(function, *args):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = function(*args)
    return result, caught


TOPOLOGY = [mesh.euler_characteristic, mesh.is_closed, mesh.is_oriented,
            mesh.is_orientable, mesh.is_edge_manifold, mesh.is_manifold,
            mesh.is_vertex_manifold]


@pytest.mark.parametrize("index", range(6))
@pytest.mark.parametrize("seed", range(3))
def test_collapsed_triangles_are_ignored_with_one_warning(index, seed):
    m = family()[index]
    faces, original = with_collapsed(m.faces, seed)
    clean_faces = faces[original]
    for function in TOPOLOGY:
        expected = function(clean_faces)
        result, caught = record(function, faces)
        assert result == expected, function.__name__
        assert len(caught) == 1, function.__name__
        assert issubclass(caught[0].category, DegenerateFacesWarning)
        assert issubclass(caught[0].category, UserWarning)
        assert not issubclass(caught[0].category, RuntimeWarning)
        assert f"{(~original).sum()} triangle(s)" in str(caught[0].message)
    for function in (mesh.edges, mesh.boundary_edges, mesh.nonmanifold_edges,
                     mesh.nonmanifold_vertices):
        result, caught = record(function, faces)
        assert np.array_equal(result, function(clean_faces))
        assert len(caught) == 1
    labels, caught = record(mesh.connected_components, faces)
    assert len(caught) == 1
    assert np.all(labels[~original] == -1)
    assert np.array_equal(labels[original],
                          mesh.connected_components(clean_faces))


@pytest.mark.parametrize("index", [0, 1, 3])
def test_genus_summary_and_orient_ignore_collapsed_triangles(index):
    m = family()[index]
    faces, original = with_collapsed(m.faces, index)
    g, caught = record(mesh.genus, faces)
    assert g == mesh.genus(m.faces) and len(caught) == 1
    info, caught = record(mesh.summary, m.vertices, faces)
    assert len(caught) == 1
    reference = mesh.summary(m.vertices, m.faces)
    assert info["n_faces"] == len(faces)
    assert info["n_collapsed_faces"] == int((~original).sum())
    for key in ("n_edges", "closed", "oriented", "genus",
                "euler_characteristic", "n_components"):
        assert info[key] == reference[key], key
    assert np.isclose(info["area"], reference["area"])
    flipped = faces.copy()
    flipped[original & (np.arange(len(faces)) % 2 == 0)] = \
        flipped[original & (np.arange(len(faces)) % 2 == 0)][:, ::-1]
    oriented, caught = record(mesh.orient, mesh.Mesh(m.vertices, flipped))
    assert len(caught) == 1
    assert np.array_equal(oriented[~original], flipped[~original])
    assert mesh.is_oriented(oriented[original])
    assert mesh.signed_volume(m.vertices, oriented[original]) > 0


def test_geometry_accepts_collapsed_triangles_silently():
    m = mesh.sphere_mesh(1)
    faces, original = with_collapsed(m.faces, 5)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        areas = mesh.face_areas(m.vertices, faces)
        assert np.all(areas[~original] == 0)
        assert np.isclose(mesh.surface_area(m.vertices, faces),
                          mesh.surface_area(m))
        d = mesh.point_mesh_distance(m.vertices * 1.5, m.vertices, faces)
        assert np.allclose(d, mesh.point_mesh_distance(m.vertices * 1.5, m))


@pytest.mark.parametrize("index", range(6))
def test_clean_removes_collapsed_duplicate_faces_and_unreferenced_vertices(index):
    rng = np.random.default_rng(index)
    m = family()[index]
    faces, original = with_collapsed(m.faces, index + 10)
    duplicate_rows = rng.choice(len(m.faces), 5, replace=False)
    duplicates = m.faces[duplicate_rows]
    duplicates[::2] = duplicates[::2][:, ::-1]          # either orientation
    spare = rng.normal(size=(4, 3))
    vertices = np.vstack([m.vertices, spare])            # unreferenced
    faces = np.vstack([faces, duplicates])
    v, f, report = mesh.clean(vertices, faces)
    assert report.collapsed_faces == int((~original).sum())
    assert report.duplicate_faces == 5
    assert report.unreferenced_vertices == 4
    assert len(f) == len(m.faces) and len(v) == len(m.vertices)
    # the same triangles, at the same positions, in the original order
    assert np.array_equal(v[f], vertices[faces[report.face_index]])
    assert np.array_equal(v, vertices[report.vertex_index])
    assert mesh.euler_characteristic(f) == mesh.euler_characteristic(m.faces)
    assert mesh.is_closed(f) == mesh.is_closed(m.faces)
    # a clean mesh comes back unchanged
    v2, f2, report2 = mesh.clean(v, f)
    assert np.array_equal(v2, v) and np.array_equal(f2, f)
    assert report2[:3] == (0, 0, 0)


def test_clean_warns_only_when_asked():
    v, f = mesh.tetrahedron_mesh()
    faces = np.vstack([f, [[0, 0, 1]]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mesh.clean(v, faces)
    with pytest.warns(DegenerateFacesWarning, match="1 triangle"):
        mesh.clean(v, faces, warn=True)


def test_clean_of_an_empty_mesh():
    v, f, report = mesh.clean(np.zeros((3, 3)), np.zeros((0, 3), dtype=int))
    assert v.shape == (0, 3) and f.shape == (0, 3)
    assert report[:3] == (0, 0, 3)


def _double_torus_volume(n, quantum=None):
    surface = datasets.double_torus()
    low, high = np.asarray(surface.bounds)
    axes = [np.linspace(low[i] - 0.1, high[i] + 0.1, n) for i in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    values = surface.implicit(grid.reshape(-1, 3)).reshape(n, n, n)
    return values if quantum is None else np.round(values / quantum) * quantum


def test_scikit_image_marching_cubes_with_degenerate_triangles():
    measure = pytest.importorskip("skimage.measure")
    # allow_degenerate=True is scikit-image's default
    vertices, faces, _, _ = measure.marching_cubes(_double_torus_volume(40), 0.0)
    assert mesh.genus(faces) == 2 and mesh.is_closed(faces)
    # On data with exact level values its zero-area triangles have
    # coincident vertices; merged by position, as trimesh does on loading,
    # they repeat a vertex.
    values = _double_torus_volume(64, quantum=0.05)
    vertices, faces, _, _ = measure.marching_cubes(values, 0.0)
    unique, inverse = np.unique(vertices, axis=0, return_inverse=True)
    merged = inverse.reshape(-1)[faces]
    repeats = ((merged[:, 0] == merged[:, 1]) | (merged[:, 1] == merged[:, 2])
               | (merged[:, 0] == merged[:, 2]))
    assert repeats.any()
    chi, caught = record(mesh.euler_characteristic, merged)
    assert chi == -2 and len(caught) == 1
    v, f, report = mesh.clean(unique, merged)
    assert report.collapsed_faces > 0
    assert mesh.euler_characteristic(f) == -2
    if mesh.is_manifold(f):
        assert mesh.genus(f) == 2
