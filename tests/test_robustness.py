"""Hostile input for every public entry point (property-based, hypothesis).

Each entry point gets random, degenerate and hostile input. Point sets:
random clouds, duplicates, collinear, coplanar and cospherical sets, huge
and tiny coordinates, far offsets, NaN and inf, 0 to 4 points, wrong dtypes
and shapes. The scanning half gets its own kinds: range grids (1 x 1 to
8 x 8, no valid pixel, one, coincident or collinear points, partly NaN
cells, perspective scanners) under rigid, NaN, scaled and mirrored poses;
simulated scans with bad shapes, pixel sizes, noise and dropout; zippering
of overlapping, far apart, empty and duplicate-face meshes; Curless-Levoy
merges on grids of 0 to 12 voxels a side, grids missing the scans, 1 x 1
scans; PLY files truncated, with a byte flipped, NaN coordinates, no vertex
element, negative counts or counts that would allocate terabytes; files
written and read back; normals for every k; mesh helpers on duplicate,
flipped, degenerate and out-of-range faces; sampling with NaN parameters.

Every call must either return a valid result (checked here: indices in
range, no repeated vertex in a simplex, every input point kept where the
algorithm promises it, values where they must lie) or raise a ValueError or
TypeError with a message. Never a Qhull traceback, a hang (an alarm stops
any call after ``TIME_LIMIT`` seconds), a MemoryError or a crash. Each valid
call is repeated once: the two results must be identical, bit for bit.

Sizes are capped (at most 60 points, 8 x 8 range grids, volumes at most
14 voxels a side) and hypothesis runs 50 derandomized examples per test, so
the file takes under a minute with ``-n 2`` (measure it with
``pytest tests/test_robustness.py -q --durations=15``). For an occasional
deep run, choose the hypothesis settings profile with an environment
variable: ``HYPOTHESIS_PROFILE=deep`` runs twenty times as many examples,
randomized (a new search each run; hypothesis prints the seed of a failure
so that it can be replayed with ``--hypothesis-seed``); expect tens of
minutes.
"""

import os
import signal
from contextlib import contextmanager

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from surfrec_edu.foundations import mesh, normals, voronoi
from surfrec_edu.curves import alpha_shapes, crust2d, medial_axis
from surfrec_edu.voronoi_surfaces import cocone, crust3d, powercrust
from surfrec_edu.scans import icp, marching_cubes
from surfrec_edu.implicit import ball_pivoting, hoppe, mls, poisson, rbf

settings.register_profile("default", max_examples=50, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
settings.register_profile("deep", max_examples=1000, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))

TIME_LIMIT = 30            # seconds for one call; a hang is a failure
MAX_POINTS = 60


class Hang(Exception):
    pass


@contextmanager
def time_limit(seconds=TIME_LIMIT):
    def alarm(signum, frame):
        raise Hang(f"call did not return within {seconds} s")
    previous = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


# ---------------------------------------------------------------- inputs

def _cospherical(rng, n, dim):
    x = rng.normal(size=(n, dim))
    return x / np.linalg.norm(x, axis=1, keepdims=True)


def _grid(n, dim):
    side = max(2, int(round(n ** (1 / dim))))
    axes = np.meshgrid(*[np.arange(side, dtype=float)] * dim, indexing="ij")
    return np.stack(axes, -1).reshape(-1, dim)          # cospherical and cocircular quadruples


KINDS = ["random", "duplicates", "collinear", "coplanar", "cospherical", "grid",
         "huge", "tiny", "offset", "nan", "inf", "few"]


@st.composite
def clouds(draw, dim):
    """A (points, kind) pair: a hostile point set of shape (n, dim), float64."""
    kind = draw(st.sampled_from(KINDS))
    seed = draw(st.integers(0, 2**31 - 1))
    n = draw(st.integers(5, MAX_POINTS))
    rng = np.random.default_rng(seed)
    if kind == "few":
        points = rng.random((draw(st.integers(0, 4)), dim))
    elif kind == "collinear":
        points = np.outer(rng.random(n), rng.normal(size=dim)) + rng.normal(size=dim)
    elif kind == "coplanar":
        basis = rng.normal(size=(dim - 1, dim))
        points = rng.random((n, dim - 1)) @ basis
    elif kind == "cospherical":
        points = _cospherical(rng, n, dim)
    elif kind == "grid":
        points = _grid(n, dim)
    else:
        points = rng.random((n, dim))
    if kind == "duplicates" and len(points):
        points = np.vstack([points, points[rng.integers(0, len(points), size=3)]])
    if kind == "huge":
        points = points * 1e12
    if kind == "tiny":
        points = points * 1e-12
    if kind == "offset":
        points = points + 1e9
    if kind in ("nan", "inf") and len(points):
        points = points.copy()
        points[rng.integers(len(points)), rng.integers(dim)] = np.nan if kind == "nan" else np.inf
    return np.ascontiguousarray(points, dtype=float), kind


WRONG_INPUTS = [
    np.zeros(6),                                 # 1-D
    np.zeros((6, 4)),                            # 4 coordinates
    np.zeros((6, 1)),
    np.zeros((2, 3, 3)),
    np.array([["a", "b", "c"]] * 6),             # strings
    np.ones((6, 3), dtype=complex),
    [[1, 2, 3], [4, 5]],                         # ragged
    None,
    "points.ply",
]


# ---------------------------------------------------------------- checks

def _check_simplices(simplices, n, k):
    simplices = np.asarray(simplices)
    assert simplices.ndim == 2 and simplices.shape[1] == k, simplices.shape
    assert np.issubdtype(simplices.dtype, np.integer), simplices.dtype
    if len(simplices):
        assert simplices.min() >= 0 and simplices.max() < n
        assert (np.sort(simplices, axis=1)[:, 1:] != np.sort(simplices, axis=1)[:, :-1]).all(), \
            "a simplex repeats a vertex"
        assert len(np.unique(np.sort(simplices, axis=1), axis=0)) == len(simplices), \
            "a simplex appears twice"


def _same(a, b):
    if isinstance(a, np.ndarray):
        return isinstance(b, np.ndarray) and a.shape == b.shape and a.dtype == b.dtype and \
            np.array_equal(a, b, equal_nan=True)
    if isinstance(a, (tuple, list)):
        return type(a) is type(b) and len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if hasattr(a, "__dataclass_fields__") or hasattr(a, "_fields"):
        names = getattr(a, "_fields", None) or a.__dataclass_fields__
        return all(_same(getattr(a, f), getattr(b, f)) for f in names)
    if isinstance(a, float):
        return a == b or (np.isnan(a) and np.isnan(b))
    return a == b


def _delaunay(points):
    tri = voronoi.delaunay(points)
    return tri.simplices


def _check_delaunay(points, simplices):
    _check_simplices(simplices, len(points), points.shape[1] + 1)
    assert set(np.unique(simplices)) == set(range(len(points))), "Qhull dropped a point"


def _poles(points):
    p = medial_axis.poles(points)
    return p.plus, p.minus, p.unbounded


def _check_poles(points, result):
    plus, minus, unbounded = result
    assert plus.shape == points.shape and minus.shape == points.shape
    assert np.isfinite(plus).all()
    missing = ~np.isfinite(minus).all(axis=1)
    # p- may be missing, as documented, only at hull samples, and then the whole row
    assert np.isnan(minus[missing]).all() and unbounded[missing].all()


def _faces_check(k):
    def check(points, faces):
        _check_simplices(faces, len(points), k)
    return check


def _alpha(points):
    f = alpha_shapes.alpha_filtration(points)
    top = f.tetrahedra if f.dim == 3 else f.triangles
    return top, f.edges


def _check_alpha(points, result):
    top, edges = result
    _check_simplices(top, len(points), points.shape[1] + 1)
    _check_simplices(edges, len(points), 2)


def _power_crust(points):
    result = powercrust.power_crust(points)
    return result.vertices, result.faces


def _check_power_crust(points, result):
    vertices, faces = result
    assert np.isfinite(vertices).all()
    _check_simplices(faces, len(vertices), points.shape[1])
    if len(faces):
        assert mesh.is_closed(faces) if points.shape[1] == 3 else True   # the boundary of a solid


def _implicit(module):
    def call(points):
        return module.reconstruct(points, resolution=12)
    return call


def _check_implicit(points, result):
    vertices, faces = result
    assert np.isfinite(vertices).all()
    _check_simplices(faces, len(vertices), 3)


def _normals(points):
    return normals.estimate_normals(points, k=min(8, max(3, len(points) - 1)))


def _check_normals(points, result):
    assert result.shape == points.shape
    assert np.allclose(np.linalg.norm(result, axis=1), 1.0)


def _icp(points):
    c, s = np.cos(0.1), np.sin(0.1)
    rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    with np.errstate(invalid="ignore"):              # the target of NaN or inf input
        target = points @ rotation.T
    return icp.icp(points, target, max_iterations=5).transform


def _check_icp(points, transform):
    assert transform.shape == (4, 4) and np.isfinite(transform).all()
    assert np.allclose(transform[:3, :3] @ transform[:3, :3].T, np.eye(3), atol=1e-8)
    assert np.isclose(np.linalg.det(transform[:3, :3]), 1.0)


def _rigid(points):
    return icp.best_rigid_transform(points, points + 1.0)


def _mesh_facts(points):
    tri = voronoi.delaunay(points)
    faces = np.sort(tri.simplices[:, :3], axis=1)
    return mesh.euler_characteristic(faces), mesh.is_edge_manifold(faces)


def _alpha_shape(points):
    return alpha_shapes.alpha_shape(points, 0.5)


def _check_alpha_shape(points, result):
    simplices = [np.asarray(x) for x in (result if isinstance(result, tuple) else (result,))
                 if isinstance(x, np.ndarray) and x.ndim == 2]
    for x in simplices:
        assert np.issubdtype(x.dtype, np.integer)
        assert len(x) == 0 or (x.min() >= 0 and x.max() < len(points))


def _lfs_estimate(points):
    return sampling.estimate_local_feature_size(points)


def _check_lfs_estimate(points, lfs):
    assert lfs.shape == (len(points),) and np.isfinite(lfs).all() and (lfs > 0).all()


def _oriented(points):
    n = normals.estimate_normals(points, k=min(8, max(3, len(points) - 1)))
    return normals.orient_normals(points, n, k=min(8, max(3, len(points) - 1)))


def _set_distances(points):
    other = points[::-1] * 0.5 + 0.25
    return mesh.hausdorff(points, other), mesh.chamfer(points, other)


def _check_set_distances(points, result):
    hausdorff, chamfer = result
    assert np.isfinite(hausdorff) and np.isfinite(chamfer) and hausdorff >= 0 and chamfer >= 0
    assert chamfer <= 2 * hausdorff * (1 + 1e-12)   # a mean of distances below their maximum


def _signed_distance_grid(module):
    def call(points):
        grid = module.signed_distance_grid if module is hoppe else module.implicit_grid
        return grid(points, resolution=8)
    return call


def _check_any(points, result):
    pass                             # the contract: a result or a clear refusal, deterministic


def _spacing(points):
    return ball_pivoting.sample_spacing(points), ball_pivoting.default_radii(points)


def _check_spacing(points, result):
    spacing, radii = result
    assert np.isfinite(spacing) and spacing >= 0
    radii = np.atleast_1d(radii)
    assert np.isfinite(radii).all() and (radii > 0).all()


ENTRY_POINTS = {
    "voronoi.delaunay 2D": (2, _delaunay, _check_delaunay),
    "voronoi.delaunay 3D": (3, _delaunay, _check_delaunay),
    "medial_axis.poles 2D": (2, _poles, _check_poles),
    "medial_axis.poles 3D": (3, _poles, _check_poles),
    "crust2d.crust": (2, crust2d.crust, _faces_check(2)),
    "crust2d.nn_crust": (2, crust2d.nn_crust, _faces_check(2)),
    "alpha_shapes.alpha_filtration 2D": (2, _alpha, _check_alpha),
    "alpha_shapes.alpha_filtration 3D": (3, _alpha, _check_alpha),
    "crust3d.crust": (3, crust3d.crust, _faces_check(3)),
    "cocone.cocone": (3, cocone.cocone, _faces_check(3)),
    "ball_pivoting.ball_pivoting": (3, ball_pivoting.ball_pivoting, _faces_check(3)),
    "powercrust.power_crust 2D": (2, _power_crust, _check_power_crust),
    "powercrust.power_crust 3D": (3, _power_crust, _check_power_crust),
    "hoppe.reconstruct": (3, _implicit(hoppe), _check_implicit),
    "mls.reconstruct": (3, _implicit(mls), _check_implicit),
    "poisson.reconstruct": (3, _implicit(poisson), _check_implicit),
    "rbf.reconstruct": (3, _implicit(rbf), _check_implicit),
    "normals.estimate_normals": (3, _normals, _check_normals),
    "icp.icp": (3, _icp, _check_icp),
    "icp.best_rigid_transform": (3, _rigid, _check_icp),
    "mesh facts": (3, _mesh_facts, lambda points, result: None),
    "alpha_shapes.alpha_shape 2D": (2, _alpha_shape, _check_alpha_shape),
    "alpha_shapes.alpha_shape 3D": (3, _alpha_shape, _check_alpha_shape),
    "sampling.estimate_local_feature_size": (2, _lfs_estimate, _check_lfs_estimate),
    "normals.orient_normals": (3, _oriented, _check_normals),
    "mesh.hausdorff, mesh.chamfer": (3, _set_distances, _check_set_distances),
    "hoppe.signed_distance_grid": (3, _signed_distance_grid(hoppe), _check_any),
    "mls.implicit_grid": (3, _signed_distance_grid(mls), _check_any),
    "ball_pivoting spacing, radii": (3, _spacing, _check_spacing),
    "alpha_shapes.alpha_complex 2D": (2, lambda p: alpha_shapes.alpha_complex(p, 0.5), _check_alpha_shape),
    "alpha_shapes.alpha_complex 3D": (3, lambda p: alpha_shapes.alpha_complex(p, 0.5), _check_alpha_shape),
    "crust2d.voronoi_filtering": (2, crust2d.voronoi_filtering, _check_any),
    "hoppe.tangent_planes": (3, hoppe.tangent_planes, _check_any),
    "rbf.fit": (3, rbf.fit, _check_any),
    "poisson.indicator_function": (3, lambda p: poisson.indicator_function(p, resolution=8), _check_any),
    "mls.project": (3, lambda p: mls.project(p[:5], p), _check_any),
}


# Entry points documented for points of any dimension (n, d).
ANY_DIMENSION = {"ball_pivoting spacing, radii"}


def _run(call, points):
    """The result, or None for a clear refusal; anything else fails the test."""
    try:
        with time_limit():
            return call(points), True
    except (ValueError, TypeError) as error:
        message = str(error)
        assert message and len(message) > 10, f"an error without a useful message: {error!r}"
        assert "QH" not in message.split(":")[0], f"a bare Qhull error: {message[:200]}"
        return None, False


@pytest.mark.parametrize("name", list(ENTRY_POINTS))
def test_hostile_point_sets(name):
    dim, call, check = ENTRY_POINTS[name]

    @given(clouds(dim))
    def run(cloud):
        points, kind = cloud
        result, ok = _run(call, points)
        event(f"{kind}: {'accepted' if ok else 'refused'}")
        if not ok:
            return
        assert kind not in ("nan", "inf"), f"{kind} input was accepted"
        check(points, result)
        again, _ = _run(call, points.copy())
        assert _same(result, again), "two calls on the same input differ"

    run()


@pytest.mark.parametrize("name", list(ENTRY_POINTS))
@pytest.mark.parametrize("wrong", range(len(WRONG_INPUTS)))
def test_wrong_types_and_shapes(name, wrong):
    dim, call, check = ENTRY_POINTS[name]
    value = WRONG_INPUTS[wrong]
    if isinstance(value, np.ndarray) and value.ndim == 2 and value.dtype.kind in "fiu" \
            and (value.shape[1] == dim or name in ANY_DIMENSION):
        pytest.skip("a valid shape for this entry point")
    with pytest.raises((ValueError, TypeError)) as error:
        with time_limit():
            call(value)
    assert len(str(error.value)) > 10


GRIDS = st.tuples(st.integers(1, 12), st.integers(1, 12), st.integers(1, 12))


@given(GRIDS, st.integers(0, 2**31 - 1), st.sampled_from(["random", "constant", "nan", "level"]))
def test_marching_cubes_hostile_volumes(shape, seed, kind):
    rng = np.random.default_rng(seed)
    volume = rng.normal(size=shape)
    if kind == "constant":
        volume[:] = 0.0                          # every corner exactly on the level
    if kind == "nan":
        volume[tuple(rng.integers(0, s) for s in shape)] = np.nan
    if kind == "level":
        volume = np.round(volume)                # many corners exactly on the level 0
    result, ok = _run(lambda v: marching_cubes.isosurface(v, 0.0), volume)
    if not ok:
        assert min(shape) < 2 or kind == "nan" or kind == "constant"
        return
    assert min(shape) >= 2 and kind != "nan"
    vertices, faces = result
    _check_simplices(faces, len(vertices), 3)
    assert np.isfinite(vertices).all()
    lo, hi = np.zeros(3), np.array(shape, dtype=float) - 1
    assert ((vertices >= lo - 1e-9) & (vertices <= hi + 1e-9)).all()
    assert mesh.is_edge_manifold(faces) if len(faces) else True
    assert len(np.unique(faces)) == len(vertices)     # every vertex in a triangle
    again = marching_cubes.isosurface(volume.copy(), 0.0)
    assert _same(result, again)



@given(GRIDS, st.integers(0, 2**31 - 1), st.sampled_from(["random", "constant", "nan", "level"]))
def test_tunnel_cells_on_hostile_volumes(shape, seed, kind):
    rng = np.random.default_rng(seed)
    volume = rng.normal(size=shape)
    if kind == "constant":
        volume[:] = 0.0
    if kind == "nan":
        volume[tuple(rng.integers(0, s) for s in shape)] = np.nan
    if kind == "level":
        volume = np.round(volume)
    tunnels, ok = _run(lambda v: marching_cubes.tunnel_cells(v, 0.0), volume)
    ambiguous, ok_too = _run(lambda v: marching_cubes.interior_ambiguous_cells(v, 0.0), volume)
    assert ok == ok_too == (min(shape) >= 2 and kind != "nan")
    if not ok:
        return
    for cells in (tunnels, ambiguous):
        assert cells.dtype == np.int64 and cells.ndim == 2 and cells.shape[1] == 3
        assert ((cells >= 0) & (cells < np.array(shape) - 1)).all()
    assert {tuple(c) for c in tunnels} <= {tuple(c) for c in ambiguous}
    # each tube lowers the Euler characteristic by 2 (the level set may reach
    # the volume's boundary here: chi of a surface with boundary)
    faces = marching_cubes.isosurface(volume, 0.0)[1]
    decider = marching_cubes.isosurface(volume, 0.0, method="decider")[1]
    assert mesh.euler_characteristic(decider) - mesh.euler_characteristic(faces) == 2 * len(tunnels)

# ================================================================ the scanning half
#
# Range images, the simulated scanner, zippering, Curless-Levoy merging, file
# reading and writing, normals, mesh helpers and sampling: the same promise
# (a valid result or a clear ValueError/TypeError, never a crash, a hang or
# a silent wrong answer; the same answer twice), with inputs of their own
# kinds. Grids are at most 8 x 8 pixels and volumes at most 12 voxels a side.

from surfrec_edu import datasets
from surfrec_edu.foundations import io
from surfrec_edu.curves import sampling
from surfrec_edu.scans import range_images, scanner, vrip, zipper  # noqa: E402


def _rotation(draw):
    q = np.array(draw(st.lists(st.floats(-1, 1), min_size=4, max_size=4)))
    if np.linalg.norm(q) < 1e-3:
        q = np.array([1.0, 0.0, 0.0, 0.0])
    return range_images.quaternion_to_matrix(q)


@st.composite
def poses(draw):
    """A (4, 4) pose: the identity, a random rigid motion, or a broken one (and its kind)."""
    kind = draw(st.sampled_from(["rigid", "identity", "rigid", "rigid", "nan", "scaled", "reflection"]))
    pose = np.eye(4)
    if kind != "identity":
        pose[:3, :3] = _rotation(draw)
        pose[:3, 3] = draw(st.lists(st.floats(-2, 2), min_size=3, max_size=3))
    if kind == "nan":
        pose[draw(st.integers(0, 2)), draw(st.integers(0, 3))] = np.nan
    if kind == "scaled":
        pose[:3, :3] *= 2.0
    if kind == "reflection":
        pose[:3, 0] *= -1.0
    return pose, kind


GRID_KINDS = ["surface", "holes", "perspective", "one valid", "coincident", "collinear", "huge",
              "tiny", "surface", "holes", "no valid", "partial nan", "inf"]


@st.composite
def range_grids(draw):
    """A (points (H, W, 3), kind, sensor_origin) triple: a hostile range grid, H, W in 1..8."""
    kind = draw(st.sampled_from(GRID_KINDS))
    rows, cols = draw(st.integers(1, 8)), draw(st.integers(1, 8))
    rng = np.random.default_rng(draw(st.integers(0, 2**31 - 1)))
    x, y = np.meshgrid(np.arange(cols, dtype=float), np.arange(rows, dtype=float))
    z = 0.3 * rng.normal(size=x.shape)
    if rng.random() < 0.3:
        z[rng.random(x.shape) < 0.3] -= 5.0                  # depth discontinuities
    points = np.dstack([x, y, z])
    sensor = None
    if kind == "holes":
        points[rng.random(x.shape) < 0.4] = np.nan
    elif kind == "one valid":
        keep = points[rng.integers(rows), rng.integers(cols)].copy()
        points[:] = np.nan
        points[rng.integers(rows), rng.integers(cols)] = keep
    elif kind == "no valid":
        points[:] = np.nan
    elif kind == "coincident":
        points[:] = points[0, 0]
    elif kind == "collinear":
        points[..., 1] = 0.0
        points[..., 2] = points[..., 0]
    elif kind == "huge":
        points = points * 1e12
    elif kind == "tiny":
        points = points * 1e-12
    elif kind == "partial nan":
        points[rng.integers(rows), rng.integers(cols), rng.integers(3)] = np.nan
    elif kind == "inf":
        points[rng.integers(rows), rng.integers(cols), rng.integers(3)] = np.inf
    elif kind == "perspective":
        points[..., 2] -= 10.0
        sensor = np.array([cols / 2, rows / 2, 0.0])
    return points, kind, sensor


def _range_image_results(image):
    """Every range-image entry point on one image: {name: result or None (refused)}."""
    calls = {
        "valid_pixel_index": range_images.valid_pixel_index,
        "pixel_vertex_index": range_images.pixel_vertex_index,
        "grid_spacing": range_images.grid_spacing,
        "triangulate": lambda im: range_images.triangulate(im, return_rejected=True),
        "triangulate inf": lambda im: range_images.triangulate(im, max_edge=np.inf, max_angle=None),
        "pixel_normals": range_images.pixel_normals,
        "confidence": range_images.confidence,
        "world_points": lambda im: im.world_points(),
        "lines_of_sight": lambda im: im.lines_of_sight(),
        "to_world": lambda im: im.to_world().points,
    }
    return {name: _run(call, image)[0] for name, call in calls.items()}


def _check_range_image_results(image, results):
    valid = image.valid
    n = int(valid.sum())
    index = results["valid_pixel_index"]
    assert index is not None and len(index) == n
    assert np.array_equal(image.points[tuple(np.asarray(index).T)] if np.ndim(index) == 2
                          else image.points.reshape(-1, 3)[index], image.valid_points())
    vertex = results["pixel_vertex_index"]
    assert vertex.shape == valid.shape and np.array_equal(vertex >= 0, valid)
    assert np.array_equal(np.sort(vertex[valid]), np.arange(n))
    if results["grid_spacing"] is not None:
        assert np.isfinite(results["grid_spacing"]) and results["grid_spacing"] >= 0
    for name in ("triangulate", "triangulate inf"):
        result = results[name]
        if result is None:
            continue
        vertices, faces = result[0], result[1]
        # every valid pixel is a vertex, none dropped, none invented
        assert np.array_equal(vertices, image.valid_points())
        _check_simplices(faces, n, 3)
        if len(faces):
            p0, p1, p2 = (vertices[faces[:, j]] for j in range(3))
            normals = np.cross(p1 - p0, p2 - p0)
            sight = image.lines_of_sight()[faces[:, 0]]
            assert (np.einsum("ij,ij->i", normals, sight) <= 0).all(), "a face turns from the scanner"
        if name == "triangulate":
            kept, rejected = result[1], result[2]
            _check_simplices(rejected, n, 3)
            every = range_images.triangulate(image, max_edge=np.inf, max_angle=None)[1]
            assert len(kept) + len(rejected) >= len(every)      # zero-area ones always go
    normals = results["pixel_normals"]
    if normals is not None:
        assert normals.shape == image.points.shape
        assert np.isnan(normals[~valid]).all()
        known = np.isfinite(normals).all(axis=2)
        assert np.allclose(np.linalg.norm(normals[known], axis=1), 1.0)
    weights = results["confidence"]
    if weights is not None:
        assert weights.shape == valid.shape
        assert np.isfinite(weights).all() and (weights >= 0).all() and (weights <= 1).all()
        assert (weights[~valid] == 0).all()
    assert results["world_points"].shape == (n, 3) and np.isfinite(results["world_points"]).all()
    sight = results["lines_of_sight"]
    assert sight.shape == (n, 3) and np.allclose(np.linalg.norm(sight, axis=1), 1.0)
    assert np.array_equal(np.isnan(results["to_world"]), np.isnan(image.points))


@given(range_grids(), poses())
def test_hostile_range_images(grid, pose):
    points, kind, sensor = grid
    pose, pose_kind = pose
    image, ok = _run(lambda p: range_images.RangeImage(p, pose=pose, sensor_origin=sensor), points)
    event(f"{kind}, {pose_kind} pose: {'accepted' if ok else 'refused'}")
    finite = np.isfinite(points)
    bad = np.isinf(points).any() or not finite.all(axis=2).any() or \
        (finite.any(axis=2) != finite.all(axis=2)).any() or \
        pose_kind in ("nan", "scaled", "reflection")
    assert ok != bad, f"{kind} grid with {pose_kind} pose {'accepted' if ok else 'refused'}"
    if not ok:
        return
    results = _range_image_results(image)
    _check_range_image_results(image, results)
    again = _range_image_results(range_images.RangeImage(points.copy(), pose=pose.copy(),
                                                         sensor_origin=sensor))
    assert all(_same(results[name], again[name]) for name in results), "two calls differ"


SURFACE_KINDS = {
    "sphere": datasets.sphere(),
    "ellipsoid": datasets.ellipsoid(),
    "torus": datasets.torus(),
    "mesh": mesh.sphere_mesh(1),
    "small mesh": tuple(x if i else x * 1e-9 for i, x in enumerate(mesh.tetrahedron_mesh())),
    "huge mesh": tuple(x if i else x * 1e9 for i, x in enumerate(mesh.octahedron_mesh())),
}


SCAN_FAULTS = {
    "shape": [(0, 0), (1, 5), (5, 1), (2.5, 4), (10**6, 10**6)],
    "pixel_size": [0.0, -1.0, np.nan, np.inf],
    "noise": [-0.1, np.nan, np.inf],
    "dropout": [1.0, -0.1, np.nan],
}


@given(st.sampled_from(sorted(SURFACE_KINDS)), poses(),
       st.tuples(st.sampled_from([8, 5, 12, 2]), st.sampled_from([8, 5, 12, 2])),
       st.sampled_from([None, 0.05, None, 1.0, 1e-300]),
       st.sampled_from([0.0, 0.0, 0.01]),
       st.sampled_from([0.0, 0.0, 0.5, 0.99]),
       st.sampled_from(["none", "none", "none"] + sorted(SCAN_FAULTS)), st.integers(0, 4),
       st.integers(0, 2**31 - 1))
def test_hostile_simulated_scans(name, pose, shape, pixel_size, noise, dropout, fault, which, seed):
    surface = SURFACE_KINDS[name]
    pose, pose_kind = pose
    if fault != "none":
        value = SCAN_FAULTS[fault][which % len(SCAN_FAULTS[fault])]
        shape, pixel_size, noise, dropout = [value if fault == f else v for f, v in zip(
            ["shape", "pixel_size", "noise", "dropout"], [shape, pixel_size, noise, dropout])]

    def scan(surface):
        return scanner.simulate_range_scan(surface, pose=pose, shape=shape, pixel_size=pixel_size,
                                           noise=noise, dropout=dropout, seed=seed)

    try:
        with time_limit():
            image, ok = scan(surface), True
    except (ValueError, TypeError) as error:
        image, ok = None, False
        assert len(str(error)) > 10
        event(f"refused: {str(error)[:40]}")
    event(f"{name}: {'accepted' if ok else 'refused'}")
    bad = pose_kind in ("nan", "scaled", "reflection") or fault != "none"
    if not ok:
        return                     # refusals of good input ("sees nothing") are allowed
    assert not bad, f"a {fault} fault or a {pose_kind} pose was accepted"
    assert isinstance(image, range_images.RangeImage) and image.shape == shape
    assert np.array_equal(image.pose, pose)
    world = image.world_points()
    if noise == 0 and len(world):
        if hasattr(surface, "implicit"):
            assert np.abs(surface.implicit(world)).max() < 1e-6 * surface.scale
        else:
            vertices, faces = surface
            scale = np.ptp(vertices, axis=0).max()
            assert mesh.point_mesh_distance(world, vertices, faces).max() < 1e-6 * scale
    again, _ = _run(scan, surface)
    assert _same(image.points, again.points), "two scans with one seed differ"


def _plane_patch(rows, cols, offset, spacing=0.1, bump=0.0, seed=0):
    x, y = np.meshgrid(np.arange(cols) * spacing, np.arange(rows) * spacing)
    z = bump * np.random.default_rng(seed).normal(size=x.shape)
    image = range_images.RangeImage(np.dstack([x + offset[0], y + offset[1], z + offset[2]]))
    return range_images.triangulate(image, max_edge=np.inf)


MESH_KINDS = ["patch", "patch", "far patch", "empty", "duplicate faces", "flipped duplicate",
              "nan vertex", "degenerate face", "unused vertices"]


@st.composite
def zipper_inputs(draw):
    """(meshes, kinds): 1-3 meshes, mostly overlapping patches, some hostile."""
    kinds = draw(st.lists(st.sampled_from(["patch", "far patch", "unused vertices"]),
                          min_size=0, max_size=2))
    kinds.append(draw(st.sampled_from(MESH_KINDS)))
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    meshes = []
    for kind in kinds:
        rows, cols = draw(st.integers(2, 8)), draw(st.integers(2, 8))
        offset = rng.uniform(-0.3, 0.3, 3) * [1, 1, 0.02]
        if kind == "far patch":
            offset = offset + [50.0, 0.0, 0.0]
        vertices, faces = _plane_patch(rows, cols, offset, bump=0.002, seed=seed)
        if kind == "empty":
            vertices, faces = np.zeros((0, 3)), np.zeros((0, 3), dtype=int)
        elif kind == "duplicate faces":
            faces = np.vstack([faces, faces[:2]])
        elif kind == "flipped duplicate":
            faces = np.vstack([faces, faces[:1, ::-1]])
        elif kind == "nan vertex":
            vertices = vertices.copy()
            vertices[0, 0] = np.nan
        elif kind == "degenerate face":
            faces = np.vstack([faces, [[0, 0, 1]]])
        elif kind == "unused vertices":
            vertices = np.vstack([vertices, rng.random((3, 3)) + 10.0])
        meshes.append((vertices, faces))
    return meshes, kinds


def _zip(meshes):
    return zipper.zipper(meshes, tolerance=0.25, min_component=0)


@given(zipper_inputs())
def test_hostile_zipper_inputs(inputs):
    meshes, kinds = inputs
    result, ok = _run(_zip, meshes)
    event(f"{sorted(set(kinds))}: {'accepted' if ok else 'refused'}")
    hostile = {"empty", "nan vertex", "degenerate face", "duplicate faces", "flipped duplicate"} & set(kinds)
    if not ok:
        return
    assert not hostile, f"{hostile} was accepted"
    vertices, faces = result
    assert np.isfinite(vertices).all()
    _check_simplices(faces, len(vertices), 3)
    assert len(faces), "zipper returned nothing"
    # nothing is lost: the zippered surface covers the union of the patches
    area = mesh.surface_area(vertices, faces)
    largest = max(mesh.surface_area(v, np.unique(np.sort(f, axis=1), axis=0)) for v, f in meshes)
    assert area >= 0.5 * largest, f"area {area:.3g} from patches of up to {largest:.3g}"
    if len(kinds) == 2 and kinds.count("far patch") == 1:
        # two patches 50 apart share nothing: both survive whole
        total = sum(mesh.surface_area(v, f) for v, f in meshes)
        assert np.isclose(area, total, rtol=1e-6) if len(meshes) == 2 else True
    again, _ = _run(_zip, [(v.copy(), f.copy()) for v, f in meshes])
    assert _same(result, again), "two calls differ"


def _sphere_scans(count, shape, seed):
    rng = np.random.default_rng(seed)
    scans = []
    for _ in range(count):
        pose = np.eye(4)
        pose[:3, :3] = range_images.quaternion_to_matrix(rng.normal(size=4))
        scans.append(scanner.simulate_range_scan(datasets.ellipsoid(), pose=pose, shape=shape))
    return scans


VRIP_KINDS = ["fit", "grid", "fit", "grid", "grid outside", "one pixel", "coincident",
              "not a list", "no scans", "perspective"]


@given(st.sampled_from(VRIP_KINDS), st.sampled_from([8, 12, 2, 3, 1, 0]), st.integers(1, 3),
       st.booleans(), st.integers(0, 2**31 - 1))
def test_hostile_merges(kind, resolution, count, carve, seed):
    scans = _sphere_scans(count, (8, 8), seed)
    grid = None
    if kind == "grid":
        grid = vrip.Grid(np.full(3, -2.0), 4.0 / max(resolution - 1, 1), (max(resolution, 2),) * 3)
    if kind == "grid outside":
        grid = vrip.Grid(np.full(3, 50.0), 0.1, (4, 4, 4))
    if kind == "one pixel":
        scans = [range_images.RangeImage(np.zeros((1, 1, 3)))]
    if kind == "coincident":
        scans = [range_images.RangeImage(np.zeros((3, 3, 3)))]
    if kind == "no scans":
        scans = []
    if kind == "perspective":
        scans = [range_images.RangeImage(s.points, sensor_origin=[0, 0, 5]) for s in scans]
    if kind == "not a list":
        scans = scans[0].points

    def merge(scans):
        return vrip.merge(scans, resolution=resolution, grid=grid, carve=carve, fill_holes=carve)

    result, ok = _run(merge, scans)
    event(f"{kind}: {'accepted' if ok else 'refused'}")
    if not ok:
        return
    assert kind in ("fit", "grid") and (resolution >= 2 or grid is not None)
    vertices, faces = result
    assert np.isfinite(vertices).all()
    _check_simplices(faces, len(vertices), 3)
    if len(faces):
        assert mesh.is_edge_manifold(faces)
        used = grid or vrip.Grid.fit(np.concatenate([s.world_points() for s in scans]), resolution)
        if grid is not None:
            upper = used.origin + used.spacing * (np.array(used.shape) - 1)
            assert ((vertices >= used.origin - 1e-9) & (vertices <= upper + 1e-9)).all()
    again, _ = _run(merge, scans)
    assert _same(result, again), "two merges differ"


# ---------------------------------------------------------------- files

def _ply_bytes(points, faces, binary):
    header = ["ply", f"format {'binary_little_endian' if binary else 'ascii'} 1.0",
              f"element vertex {len(points)}", "property float x", "property float y",
              "property float z"]
    if faces is not None:
        header += [f"element face {len(faces)}", "property list uchar int vertex_indices"]
    header = ("\n".join(header + ["end_header"]) + "\n").encode()
    if binary:
        body = points.astype("<f4").tobytes()
        if faces is not None:
            row = np.dtype([("n", "u1"), ("v", "<i4", 3)])
            table = np.zeros(len(faces), dtype=row)
            table["n"], table["v"] = 3, faces
            body += table.tobytes()
    else:
        lines = [" ".join(repr(float(c)) for c in p) for p in points.astype(np.float32)]
        if faces is not None:
            lines += ["3 " + " ".join(str(int(i)) for i in f) for f in faces]
        body = ("\n".join(lines) + "\n").encode()
    return header + body


FILE_DAMAGE = ["none", "truncate", "none", "huge count", "negative count", "no vertex element",
               "nan coordinate", "flip a byte", "empty", "not ply", "bad index"]


@given(st.integers(1, 30), st.booleans(), st.booleans(), st.sampled_from(FILE_DAMAGE),
       st.integers(0, 2**31 - 1))
def test_hostile_ply_files(tmp_path_factory, n, binary, with_faces, damage, seed):
    rng = np.random.default_rng(seed)
    points = rng.random((max(n, 3), 3)).astype(np.float32).astype(float)
    faces = rng.permuted(np.tile(np.arange(len(points)), (4, 1)), axis=1)[:, :3] if with_faces else None
    if damage == "nan coordinate":
        points[rng.integers(len(points)), rng.integers(3)] = np.nan
    if damage == "bad index" and faces is not None:
        faces[0, 0] = len(points) + 5
    data = _ply_bytes(points, faces, binary)
    if damage == "truncate":
        data = data[:rng.integers(3, len(data))]
    if damage == "huge count":
        data = data.replace(f"element vertex {len(points)}\n".encode(), b"element vertex 10000000000000\n")
    if damage == "negative count":
        data = data.replace(f"element vertex {len(points)}\n".encode(), b"element vertex -3\n")
    if damage == "no vertex element":
        data = data.replace(b"element vertex", b"element point")
    if damage == "flip a byte":
        data = bytearray(data)
        data[rng.integers(len(data))] ^= 0xFF
        data = bytes(data)
    if damage == "empty":
        data = b""
    if damage == "not ply":
        data = b"solid cube\n" + data
    path = tmp_path_factory.mktemp("ply") / "cloud.ply"
    path.write_bytes(data)

    read = io.read_mesh if with_faces else io.read_points
    result, ok = _run(read, path)
    event(f"{damage}: {'accepted' if ok else 'refused'}")
    if not ok:
        return
    assert damage in ("none", "truncate", "flip a byte", "bad index") or \
        (damage == "bad index" and faces is None)
    if with_faces:
        vertices, read_faces = result          # a file may list a triangle twice: read it so
        assert read_faces.ndim == 2 and read_faces.shape[1] == 3 and read_faces.dtype.kind == "i"
        assert len(read_faces) == 0 or (read_faces.min() >= 0 and read_faces.max() < len(vertices))
    else:
        vertices = result
    assert vertices.ndim == 2 and vertices.shape[1] == 3 and np.isfinite(vertices).all()
    if damage == "none":
        assert np.array_equal(vertices, points), "the points changed on the way"
        if with_faces:
            assert np.array_equal(read_faces, faces)
    again, _ = _run(read, path)
    assert _same(result, again)


@given(st.integers(1, 40), st.sampled_from(["random", "huge", "tiny", "offset", "integer"]),
       st.sampled_from([".ply binary", ".ply ascii", ".obj", ".xyz"]), st.booleans(),
       st.integers(0, 2**31 - 1))
def test_written_files_read_back_bit_for_bit(tmp_path_factory, n, kind, form, with_faces, seed):
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(max(n, 3), 3))
    points = {"random": points, "huge": points * 1e300, "tiny": points * 1e-300,
              "offset": points + 1e9, "integer": np.round(points * 100)}[kind]
    faces = rng.permuted(np.tile(np.arange(len(points)), (3, 1)), axis=1)[:, :3] if with_faces else None
    suffix = form.split()[0]
    path = tmp_path_factory.mktemp("out") / f"data{suffix}"
    binary = form.endswith("binary")
    if faces is not None and suffix != ".xyz":
        io.write_mesh(path, points, faces, binary=binary)
        vertices, read_faces = io.read_mesh(path)
        assert np.array_equal(read_faces, faces)
    else:
        io.write_points(path, points, **({"binary": binary} if suffix == ".ply" else {}))
        vertices = io.read_points(path)
    assert vertices.dtype == np.float64 and np.array_equal(vertices, points)


# ---------------------------------------------------------------- normals, mesh, sampling

@given(clouds(3), st.sampled_from([8, 5, 3, 12, 2, 0, -1, MAX_POINTS, MAX_POINTS + 10]))
def test_normals_with_any_k(cloud, k):
    points, kind = cloud
    result, ok = _run(lambda p: normals.estimate_normals(p, k=k), points)
    event(f"{kind}: {'accepted' if ok else 'refused'}")
    if not ok:
        return
    assert kind not in ("nan", "inf") and 3 <= k <= len(points)
    assert result.shape == points.shape and np.isfinite(result).all()
    assert np.allclose(np.linalg.norm(result, axis=1), 1.0)
    oriented, ok = _run(lambda p: normals.orient_normals(p, result, k=k), points)
    assert ok, "orient_normals refused what estimate_normals accepted"
    assert np.allclose(np.abs(np.einsum("ij,ij->i", oriented, result)), 1.0)
    again, _ = _run(lambda p: normals.orient_normals(p, result.copy(), k=k), points.copy())
    assert _same(oriented, again)


@st.composite
def face_sets(draw):
    """(vertices, faces, kind): random triangles over few vertices, some hostile."""
    kind = draw(st.sampled_from(["random", "closed", "duplicates", "flipped", "empty",
                                 "degenerate", "out of range", "negative", "float", "coincident"]))
    rng = np.random.default_rng(draw(st.integers(0, 2**31 - 1)))
    n = draw(st.integers(3, 12))
    vertices = rng.normal(size=(n, 3))
    faces = np.array([rng.choice(n, 3, replace=False) for _ in range(draw(st.integers(1, 20)))])
    if kind == "closed":
        vertices, faces = [mesh.tetrahedron_mesh, mesh.octahedron_mesh, mesh.cube_mesh][
            draw(st.integers(0, 2))]()
    if kind == "duplicates":
        faces = np.vstack([faces, faces[:1]])
    if kind == "flipped":
        faces = np.vstack([faces, faces[:1, ::-1]])
    if kind == "empty":
        faces = np.zeros((0, 3), dtype=int)
    if kind == "degenerate":
        faces = np.vstack([faces, [[0, 0, 1]]])
    if kind == "out of range":
        faces = np.vstack([faces, [[0, 1, n + 3]]])
    if kind == "negative":
        faces = np.vstack([faces, [[0, 1, -1]]])
    if kind == "float":
        faces = faces + 0.5
    if kind == "coincident":
        vertices = np.zeros_like(vertices)
    return np.asarray(vertices, dtype=float), faces, kind


@given(face_sets())
def test_hostile_mesh_helpers(case):
    vertices, faces, kind = case
    topology = ("edges", "boundary_edges", "boundary_loops", "nonmanifold_edges",
                "nonmanifold_vertices", "is_edge_manifold", "is_vertex_manifold", "is_closed",
                "is_oriented", "is_orientable", "orient", "connected_components",
                "euler_characteristic", "genus")
    if kind == "degenerate":
        # Triangles that repeat a vertex (as common tools write them) are
        # ignored by topology, with one warning; the rest is checked below on
        # the proper triangles alone.
        proper = faces[(faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2])
                       & (faces[:, 0] != faces[:, 2])]
        for name in ("edges", "euler_characteristic", "is_closed", "boundary_edges"):
            with pytest.warns(mesh.DegenerateFacesWarning, match="1 triangle"):
                got, ok = _run(getattr(mesh, name), faces)
            want, ok_proper = _run(getattr(mesh, name), proper)
            assert ok == ok_proper and np.array_equal(np.asarray(got), np.asarray(want)), name
        faces, kind = proper, "proper part of degenerate"
    hostile = kind in ("out of range", "negative", "float")
    results = {}
    for name in topology:
        results[name], ok = _run(getattr(mesh, name), faces)
        if ok:
            assert kind not in ("negative", "float"), f"{name} accepted {kind} faces"
    for name in ("face_areas", "surface_area", "face_normals", "signed_volume", "triangle_quality",
                 "remove_unreferenced", "split_nonmanifold_vertices", "summary"):
        results[name], ok = _run(lambda f: getattr(mesh, name)(vertices, f), faces)
        assert ok != hostile, f"{name}: {kind} faces {'accepted' if ok else 'refused'}"
    samples, ok = _run(lambda f: mesh.sample_surface(vertices, f, 50, seed=1), faces)
    if hostile:
        assert not ok
        return
    if ok:
        assert np.isfinite(np.asarray(samples[0] if isinstance(samples, tuple) else samples)).all()
    if results["genus"] is not None:
        assert results["is_closed"] and results["genus"] >= 0
    if results["orient"] is not None and results["is_orientable"]:
        oriented = results["orient"][0] if isinstance(results["orient"], tuple) else results["orient"]
        assert mesh.is_oriented(oriented)
        assert np.array_equal(np.sort(np.sort(oriented, axis=1), axis=0),
                              np.sort(np.sort(faces, axis=1), axis=0)), "orient changed the triangles"
    kept = results["remove_unreferenced"]
    if kept is not None:
        kept_vertices, kept_faces = kept[0], kept[1]
        assert len(kept_vertices) == len(np.unique(faces))
        assert np.array_equal(kept_vertices[kept_faces], vertices[faces])
    loops = results["boundary_loops"]
    if loops is not None and results["is_edge_manifold"]:
        assert sum(len(loop) for loop in loops) == len(results["boundary_edges"])
    edges = results["edges"]
    _check_simplices(edges, len(vertices), 2)
    used = np.unique(faces)
    assert results["euler_characteristic"] == len(used) - len(edges) + len(faces)
    # closed: edge-manifold without boundary edges (an empty mesh vacuously)
    assert results["is_closed"] == (results["is_edge_manifold"] and len(results["boundary_edges"]) == 0)
    areas = results["face_areas"]
    assert areas.shape == (len(faces),) and (areas >= 0).all()
    assert np.isclose(results["surface_area"], areas.sum())
    probes = np.random.default_rng(0).normal(size=(5, 3))
    if len(faces):
        distance, ok = _run(lambda p: mesh.point_mesh_distance(p, vertices, faces), probes)
        assert ok
        nearest_vertex = np.linalg.norm(probes[:, None] - vertices[used][None], axis=2).min(axis=1)
        assert (distance >= 0).all() and (distance <= nearest_vertex + 1e-12).all()
        again, _ = _run(lambda p: mesh.point_mesh_distance(p, vertices, faces), probes)
        assert _same(distance, again)
    for name in ("boundary_loops", "orient", "connected_components", "remove_unreferenced"):
        call = getattr(mesh, name)
        again, _ = _run(call if name != "remove_unreferenced" else (lambda f: call(vertices, f)),
                        faces.copy())
        assert _same(results[name], again), f"{name}: two calls differ"


CURVES = {"circle": datasets.circle(), "ellipse": datasets.ellipse()}


@given(st.sampled_from(sorted(CURVES)),
       st.lists(st.one_of(st.floats(-10, 10), st.sampled_from([np.nan, np.inf, 0.0, 1.0])),
                min_size=0, max_size=30),
       st.sampled_from([0.0, -1.0, np.nan, 1e-12, 0.3, 0.8, 2.0, 1e9]))
def test_hostile_sampling(name, t, r):
    curve = CURVES[name]
    t = np.array(t, dtype=float)
    bad = not np.isfinite(t).all()
    lfs, ok = _run(lambda t: sampling.local_feature_size(curve, t), t)
    assert ok != bad
    if ok:
        assert lfs.shape == t.shape and np.isfinite(lfs).all() and (lfs > 0).all()
    ratio, ok = _run(lambda t: sampling.sampling_ratio(curve, t), t)
    if ok:
        assert len(t) and not bad and ratio > 0
    samples, ok = _run(lambda r: sampling.r_sample(curve, r, seed=1), r)
    if ok:
        assert np.isfinite(r) and r > 0
        points, t_samples = samples
        assert points.shape == (len(t_samples), 2) and len(t_samples) >= 3
        assert sampling.sampling_ratio(curve, t_samples) <= r * (1 + 1e-6)
        assert _same(samples, sampling.r_sample(curve, r, seed=1))


# --------------------------------------------------------------------------
# The manifold steps the Voronoi methods share (surfrec_edu.manifold)

from surfrec_edu.foundations import voronoi
from surfrec_edu.voronoi_surfaces import manifold  # noqa: E402


def _rows(faces):
    """The set of triangles, as sorted vertex triples."""
    return {tuple(row) for row in np.sort(np.asarray(faces, dtype=np.int64), axis=1).tolist()}


@given(face_sets())
def test_hostile_manifold_steps(case):
    """Pruning, pinch removal, walking and gap filling on any triangle soup.

    Each step returns a subset of what it was given (filling: the faces plus
    some of the candidates), the walk's output is edge-manifold and oriented,
    and hostile index arrays are refused.
    """
    vertices, faces, kind = case
    hostile = kind in ("degenerate", "out of range", "negative", "float")
    steps = {
        "edge_dihedral_gaps": lambda f: manifold.edge_dihedral_gaps(vertices, f),
        "prune_sharp_edges": lambda f: manifold.prune_sharp_edges(vertices, f),
        "remove_pinched_fans": manifold.remove_pinched_fans,
        "walk_manifold": lambda f: manifold.walk_manifold(vertices, f, [0]),
        "fill_gaps": lambda f: manifold.fill_gaps(vertices, f[: len(f) // 2], f),
        "triangle_keys": lambda f: manifold.triangle_keys(f, len(vertices)),
    }
    for name, call in steps.items():
        result, ok = _run(call, faces)
        event(f"{name} {kind}: {'accepted' if ok else 'refused'}")
        # (remove_pinched_fans knows no vertices, so no index is out of range for
        # it; triangle_keys encodes any triple, a degenerate one too)
        exempt = {"remove_pinched_fans": "out of range", "triangle_keys": "degenerate"}
        if hostile and exempt.get(name) != kind:
            assert not ok, f"{name} accepted {kind} faces"
        if not ok:
            continue
        again, _ = _run(call, faces.copy())
        assert _same(result, again), f"{name}: two calls differ"
        if name == "prune_sharp_edges":
            assert result.dtype == bool and result.shape == (len(faces),)
        if name == "remove_pinched_fans":
            assert _rows(result) <= _rows(faces)
            assert mesh.is_vertex_manifold(result) or not mesh.is_edge_manifold(result)
        if name == "walk_manifold":
            assert _rows(result) <= _rows(faces)
            assert mesh.is_edge_manifold(result) and mesh.is_oriented(result)
        if name == "fill_gaps":
            half = faces[: len(faces) // 2]
            assert _rows(half) <= _rows(result) <= _rows(faces)
            assert np.array_equal(result[: len(half)], half)


@given(clouds(3))
def test_hostile_manifold_extraction(cloud):
    """extract_manifold on the Delaunay triangles of any point set, a random half as candidates.

    The walk keeps to the candidates; the flood fill returns the boundary of
    the outside tetrahedra (its pinch repair may seal non-candidates).
    """
    points, kind = cloud
    tri, ok = _run(voronoi.delaunay, points)
    if not ok:
        return
    triangles, ok = _run(lambda t: manifold.delaunay_triangles(t)[0], tri)
    assert ok
    _check_simplices(triangles, len(points), 3)
    keep = np.random.default_rng(len(points)).random(len(triangles)) < 0.5
    result, ok = _run(lambda c: manifold.extract_manifold(tri, c), triangles[keep])
    event(f"{kind}: {'accepted' if ok else 'refused'}")
    if not ok:
        return
    assert _rows(result.faces) <= _rows(triangles)
    if result.method == "walk":
        assert _rows(result.faces) <= _rows(triangles[keep])
        assert mesh.is_edge_manifold(result.faces) and mesh.is_oriented(result.faces)
    else:
        # the boundary of a set of tetrahedra: every edge in an even number of faces
        edges = np.sort(result.faces[:, [[0, 1], [1, 2], [2, 0]]].reshape(-1, 2), axis=1)
        _, counts = np.unique(edges, axis=0, return_counts=True)
        assert (counts % 2 == 0).all()
    again, _ = _run(lambda c: manifold.extract_manifold(tri, c), triangles[keep])
    assert _same(result.faces, again.faces)
