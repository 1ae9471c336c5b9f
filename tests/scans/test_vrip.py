"""Curless-Levoy volumetric merging: distances, weights, carving, merged surfaces."""

import numpy as np
import pytest
from datafiles import data_file
from scipy.spatial.transform import Rotation

from surfrec_edu import datasets
from surfrec_edu.foundations import mesh
from surfrec_edu.scans import scanner, vrip
from surfrec_edu.scans.range_images import RangeImage


def plane_scan(height, *, n=24, tilt=0.0):
    """An orthographic scan of the plane z = height + tilt * x, seen from +z."""
    x, y = np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n))
    return RangeImage(np.dstack([x, y, height + tilt * x]))


def axis_poses(directions):
    poses = []
    for d in directions:
        rotation, _ = Rotation.align_vectors([d], [[0.0, 0.0, 1.0]])
        pose = np.eye(4)
        pose[:3, :3] = rotation.as_matrix()
        poses.append(pose)
    return poses


SIX = axis_poses([(0, 0, 1), (0, 0, -1), (1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0)])


# --------------------------------------------------------------------------- the grid


def test_grid_fit_contains_points_with_cubic_cells():
    points = np.random.default_rng(0).normal(size=(50, 3)) * [3, 1, 0.5]
    grid = vrip.Grid.fit(points, resolution=40, margin=0.1)
    lower = grid.origin
    upper = grid.origin + grid.spacing * (np.array(grid.shape) - 1)
    assert np.all(points.min(0) > lower) and np.all(points.max(0) < upper)
    assert max(grid.shape) == 40
    axes = grid.axes()
    assert all(np.allclose(np.diff(a), grid.spacing) for a in axes)


@pytest.mark.parametrize("shape", [(1, 4, 4), (4, 4), (2, 2, 1)])
def test_grid_refuses_volumes_smaller_than_2x2x2(shape):
    with pytest.raises(ValueError, match="at least 2"):
        vrip.Grid((0, 0, 0), 0.1, shape)


def test_grid_refuses_bad_spacing_and_origin():
    with pytest.raises(ValueError, match="spacing"):
        vrip.Grid((0, 0, 0), 0.0, (3, 3, 3))
    with pytest.raises(ValueError, match="origin"):
        vrip.Grid((0, np.nan, 0), 0.1, (3, 3, 3))
    with pytest.raises(ValueError, match="resolution"):
        vrip.Grid.fit(np.eye(3), resolution=1)


# --------------------------------------------------------------------------- one scan


def test_line_of_sight_distance_of_a_plane_is_height_above_it():
    dm = vrip.depth_map(plane_scan(0.25, tilt=0.3))
    rng = np.random.default_rng(1)
    points = np.column_stack([rng.uniform(-0.8, 0.8, (200, 2)), rng.uniform(-1, 1, 200)])
    d, conf = vrip.line_of_sight_distance(dm, points)
    expected = points[:, 2] - (0.25 + 0.3 * points[:, 0])
    assert np.allclose(d, expected, atol=1e-9)
    assert np.all(conf >= 0)
    # Outside the scan's footprint there is no distance.
    far, _ = vrip.line_of_sight_distance(dm, [[5.0, 0.0, 0.0]])
    assert np.isnan(far).all()


def test_no_interpolation_across_a_depth_discontinuity():
    x, y = np.meshgrid(np.linspace(-1, 1, 30), np.linspace(-1, 1, 30))
    step = np.where(x < 0, 0.0, 1.0)                  # a cliff of height 1
    dm = vrip.depth_map(RangeImage(np.dstack([x, y, step])))
    near_cliff = [[0.0, 0.0, 0.5], [-0.01, 0.3, 0.5]]
    d, _ = vrip.line_of_sight_distance(dm, near_cliff)
    assert np.isnan(d).all()
    d, _ = vrip.line_of_sight_distance(dm, [[-0.5, 0.0, 0.5], [0.5, 0.0, 0.5]])
    assert np.allclose(d, [0.5, -0.5])


def test_ramp_weight_profile():
    d = np.linspace(-2, 2, 401)
    w = vrip.ramp_weight(d, 1.0)
    assert np.all((w >= 0) & (w <= 1))
    assert np.all(w[np.abs(d) > 1] == 0)
    assert np.all(w[(d >= -0.5) & (d <= 1)] == 1)
    behind = (d > -1) & (d < -0.5)
    assert np.all(np.diff(w[behind]) > 0)              # rises behind the surface
    assert vrip.ramp_weight([np.nan], 1.0)[0] == 0
    with pytest.raises(ValueError, match="truncation"):
        vrip.ramp_weight(d, 0.0)


def test_bad_range_images_are_refused():
    grid = vrip.Grid((0, 0, 0), 0.1, (4, 4, 4))
    with pytest.raises(TypeError, match="RangeImage"):
        vrip.integrate([np.zeros((4, 4, 3))], grid)
    with pytest.raises(ValueError, match="no range images"):
        vrip.integrate([], grid)
    perspective = RangeImage(plane_scan(0.0).points, sensor_origin=(0, 0, 5))
    with pytest.raises(ValueError, match="perspective"):
        vrip.depth_map(perspective)
    with pytest.raises(ValueError, match="confidence"):
        vrip.depth_map(plane_scan(0.0), confidence=np.ones((3, 3)))
    lonely = np.full((5, 5, 3), np.nan)
    lonely[2, 2] = (0, 0, 0)
    with pytest.raises(ValueError):
        vrip.depth_map(RangeImage(lonely))
    with pytest.raises(TypeError, match="Grid"):
        vrip.integrate([plane_scan(0.0)], "grid")
    with pytest.raises(ValueError, match="one shape"):
        vrip.extraction_field(np.zeros((3, 3, 3)), np.zeros((3, 3, 3)),
                              np.zeros((3, 3, 2), dtype=np.uint8), 0.1)
    with pytest.raises(ValueError, match="fill_holes needs carve"):
        vrip.merge([plane_scan(0.0)], resolution=8, carve=False, fill_holes=True)


# --------------------------------------------------------------------------- the average


def test_zero_set_is_the_weighted_least_squares_depth():
    """Two noisy-free parallel scans at different depths and weights: D = 0 at
    the weighted mean of their depths, on every voxel column."""
    a, b = plane_scan(0.0), plane_scan(0.1)
    grid = vrip.Grid((-0.5, -0.5, -0.6), 0.02, (51, 51, 61))
    wa, wb = 1.0, 3.0
    maps = [vrip.depth_map(a, confidence=np.full(a.shape, wa)),
            vrip.depth_map(b, confidence=np.full(b.shape, wb))]
    D, W = vrip.integrate(maps, grid, truncation=0.3)
    z = grid.axes()[2]
    column = D[25, 25]
    seen = W[25, 25] > 0
    crossing = np.flatnonzero(np.diff(np.sign(column[seen])))[0]
    zs, ds = z[seen], column[seen]
    z0 = zs[crossing] - ds[crossing] * (zs[crossing + 1] - zs[crossing]) / (ds[crossing + 1] - ds[crossing])
    assert z0 == pytest.approx((wa * 0.0 + wb * 0.1) / (wa + wb), abs=1e-6)
    # Where both scans have full weight, W is the sum of the weights.
    assert W[25, 25][np.abs(z - 0.05) < 0.1].max() == pytest.approx(wa + wb)
    # Only the band is touched.
    assert np.all(W[:, :, np.abs(z - 0.05) > 0.45] == 0)


def test_carving_states():
    scan = plane_scan(0.0)
    grid = vrip.Grid((-0.5, -0.5, -0.6), 0.02, (51, 51, 61))
    state = vrip.carve([scan], grid, truncation=0.1)
    z = grid.axes()[2]
    assert np.all(state[25, 25, z > 0.2] == vrip.EMPTY)        # in front of the plane
    assert np.all(state[25, 25, z < -0.2] == vrip.UNSEEN)      # behind it
    assert np.all(state[25, 25, np.abs(z) < 0.05] == vrip.NEAR)


def test_enclosed_empty_pixels_carve_only_when_asked():
    """A hole inside a scan may be a dropout: it carves only with enclosed_free."""
    points = plane_scan(0.0, n=40).points
    points[13:27, 13:27] = np.nan                      # a 14 x 14 cell hole
    scan = RangeImage(points)
    grid = vrip.Grid((-0.5, -0.5, -0.3), 0.02, (51, 51, 31))
    z = grid.axes()[2]
    above_hole = (25, 25, np.flatnonzero(z > 0.15))
    default = vrip.carve([scan], grid, truncation=0.06)
    assert np.all(default[above_hole] == vrip.UNSEEN)
    trusting = vrip.carve([scan], grid, truncation=0.06, enclosed_free=True)
    assert np.all(trusting[above_hole] == vrip.EMPTY)
    # Beyond the farthest depth the scanner measured, nothing is carved.
    assert np.all(trusting[25, 25, z < -0.15] == vrip.UNSEEN)


# --------------------------------------------------------------------------- merged surfaces


def test_sphere_from_six_noisy_scans_is_closed_and_close():
    sphere = datasets.sphere()
    scans = [scanner.simulate_range_scan(sphere, pose=p, shape=(60, 60), pixel_size=0.05,
                                         noise=0.005, seed=i) for i, p in enumerate(SIX)]
    vertices, faces = vrip.merge(scans, resolution=48)
    assert mesh.is_closed(faces) and mesh.is_oriented(faces)
    assert mesh.genus(faces) == 0
    assert len(np.unique(mesh.connected_components(faces))) == 1
    spacing = 2.2 / 47
    assert np.abs(sphere.distance_estimate(vertices)).max() < 0.5 * spacing
    assert mesh.signed_volume(vertices, faces) > 0               # outward normals


def test_holes_are_filled_only_with_carving():
    sphere = datasets.sphere()
    scans = [scanner.simulate_range_scan(sphere, pose=p, shape=(50, 50), pixel_size=0.06,
                                         seed=i) for i, p in enumerate(SIX[:4])]  # no poles seen
    open_v, open_f = vrip.merge(scans, resolution=40, fill_holes=False)
    closed_v, closed_f = vrip.merge(scans, resolution=40)
    assert len(mesh.boundary_loops(open_f)) >= 2                # the unseen caps
    assert mesh.is_closed(closed_f) and mesh.genus(closed_f) == 0
    # The fill lies outside the true surface, never inside it: "as far out as
    # the observations allow".
    filled = closed_v[np.abs(closed_v[:, 1]) > 0.9]
    assert len(filled) and np.all(sphere.implicit(filled) > -0.05)


def test_torus_with_its_hole_seen_keeps_genus_one():
    torus = datasets.torus()
    scans = [scanner.simulate_range_scan(torus, pose=p, shape=(60, 60), pixel_size=0.06,
                                         seed=i) for i, p in enumerate(SIX)]
    vertices, faces = vrip.merge(scans, resolution=48, enclosed_free=True)
    assert mesh.is_closed(faces) and mesh.genus(faces) == 1
    assert np.median(np.abs(torus.distance_estimate(vertices))) < 0.02


@pytest.fixture(scope="module")
def bunny_merge():
    data_file("stanford_bunny/data/bun.conf")
    scans = datasets.load_bunny_scans(aligned=True)
    return vrip.merge(scans, resolution=128)       # the default carving rule


def test_bunny_merge_is_one_closed_genus_zero_surface_near_bun_zipper(bunny_merge):
    data_file("stanford_bunny/reconstruction/bun_zipper.ply")
    vertices, faces = bunny_merge
    assert mesh.is_closed(faces) and mesh.is_edge_manifold(faces)
    assert len(np.unique(mesh.connected_components(faces))) == 1
    assert mesh.genus(faces) == 0
    bunny = datasets.load_bunny()
    used = np.unique(bunny.faces)
    d = mesh.point_mesh_distance(bunny.vertices[used], vertices, faces)
    # At 128 voxels (1.35 mm) the 256-voxel targets hold as well.
    assert np.median(d) < 1e-4 and np.percentile(d, 99) < 5e-4


def test_plot_voxel_states_draws_every_state_and_the_zero_set():
    import matplotlib.pyplot as plt

    from surfrec_edu.course import plotting

    state = np.zeros((6, 6, 3), dtype=np.uint8)
    state[2:4, 2:4] = vrip.NEAR
    state[0] = vrip.EMPTY
    field = np.where(state == vrip.EMPTY, 1.0, -1.0)
    ax = plotting.plot_voxel_states(state, (0, 0, 0), 1.0, value=1.0, field=field)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["unseen", "empty", "near surface", "zero set"]
    assert len(ax.images) == 1 and ax.images[0].get_array().shape == (6, 6)
    plt.close(ax.figure)


def test_thin_slab_is_thickened_to_the_truncation_distance():
    """Chapter 13's proposition: slabs thicker than delta are exact, thinner
    ones come out T(tau) = (delta + sqrt(delta^2 + 8 delta tau)) / 2 - tau."""
    delta = 0.2
    grid = vrip.Grid((-0.1, -0.1, -0.5), 0.01, (21, 21, 101))
    z = grid.axes()[2]
    for tau in (0.3, 0.08):
        v, f = mesh.cube_mesh()
        slab = ((np.asarray(v) - 0.5) * [2.0, 2.0, tau], np.asarray(f))
        scans = [scanner.simulate_range_scan(slab, pose=p, shape=(40, 40), pixel_size=0.06)
                 for p in (np.eye(4), np.diag([1.0, -1.0, -1.0, 1.0]))]
        D, W = vrip.integrate(scans, grid, truncation=delta)
        column = np.where(W[10, 10] > 0, D[10, 10], np.nan)
        s = np.sign(column)
        k = np.flatnonzero(np.isfinite(column[:-1]) & np.isfinite(column[1:]) & (s[:-1] != s[1:]))
        assert len(k) == 2
        crossings = z[k] - column[k] * (z[k + 1] - z[k]) / (column[k + 1] - column[k])
        thickness = crossings[1] - crossings[0]
        expected = tau if tau >= delta else (delta + np.sqrt(delta**2 + 8 * delta * tau)) / 2 - tau
        assert abs(thickness - expected) < 0.5 * grid.spacing
        assert thickness >= min(tau, delta) - 0.5 * grid.spacing


# ---------------------------------------------------------------- regressions (issue #7)

def test_grids_beyond_max_voxels_are_refused_before_allocating():
    with pytest.raises(ValueError, match="MAX_VOXELS"):
        vrip.Grid(np.zeros(3), 0.1, (10**4, 10**4, 10**4))
    with pytest.raises(ValueError, match="MAX_VOXELS"):
        vrip.merge([plane_scan(0.0, n=6)], resolution=10**5)


def test_a_grid_that_misses_every_scan_is_refused():
    """It used to return an empty surface, as if the scans held nothing."""
    far = vrip.Grid(np.full(3, 50.0), 0.1, (4, 4, 4))
    with pytest.raises(ValueError, match="contains none of the .* scanned points"):
        vrip.merge([plane_scan(0.0, n=6)], grid=far)
    # a grid holding part of the scan is a crop, not an error
    half = vrip.Grid(np.array([0.0, -1.2, -0.5]), 0.1, (13, 25, 11))
    vertices, faces = vrip.merge([plane_scan(0.0, n=12)], grid=half, carve=False, fill_holes=False)
    assert len(faces) and (vertices[:, 0] >= -1e-9).all()


@pytest.mark.parametrize("field, message", [
    (np.zeros((3, 3)), "3D array"), (np.full((3, 3, 3), np.nan), "NaN")])
def test_clean_solid_checks_its_field(field, message):
    with pytest.raises(ValueError, match=message):
        vrip.clean_solid(field)


def _with_dropout(scan, rng):
    """The scan with a band of cells emptied from the image border to past
    its middle, like surface outside the scanner's working range."""
    points = scan.points.copy()
    h, w = points.shape[:2]
    start = int(rng.integers(w // 3, w // 2))
    points[int(h * rng.uniform(0.3, 0.45)):, start:start + w // 4] = np.nan
    return RangeImage(points, scan.pose, scan.view_direction, name="dropout")


@pytest.mark.parametrize("seed", range(3))
def test_default_carving_ignores_dropouts_that_other_scans_contradict(seed):
    """A band of dropouts reaching the border looks like free space from its
    own scan; the other scans saw surface there, so by default it does not
    carve, and the merge stays one closed genus-0 solid (trusting every
    empty pixel cuts into it)."""
    rng = np.random.default_rng(seed)
    shape = datasets.blob(variation=0.3, seed=seed)
    turn = Rotation.from_rotvec(rng.normal(scale=0.4, size=3)).as_matrix()
    poses = []
    for pose in SIX:
        moved = pose.copy()
        moved[:3, :3] = turn @ pose[:3, :3]
        poses.append(moved)
    scans = [scanner.simulate_range_scan(shape, pose=p, shape=(48, 48),
                                         seed=i) for i, p in enumerate(poses)]
    scans[0] = _with_dropout(scans[0], rng)
    grid_options = dict(resolution=40)
    v, f, _, _, _, _, field, _ = vrip.merge(scans, return_volumes=True,
                                            **grid_options)
    assert mesh.is_closed(f) and mesh.genus(f) == 0
    assert len(np.unique(mesh.connected_components(f))) == 1
    trusting = vrip.merge(scans, carve_free=True, return_volumes=True,
                          **grid_options)
    # Trusting the dropouts carves part of the solid away.
    assert np.count_nonzero(trusting.field < 0) < np.count_nonzero(field < 0)
    assert np.median(np.abs(shape.implicit(v))) < 0.05


def test_carve_free_refuses_an_unknown_rule():
    with pytest.raises(ValueError, match="carve_free"):
        vrip.merge([plane_scan(0.0)], resolution=16, carve_free="turntable")


@pytest.mark.parametrize("seed", range(2))
def test_the_checked_carving_pass_equals_the_slab_wide_test(seed):
    """The second carving pass evaluates only voxels over free cells; it marks
    exactly what the slab-wide test of the first pass would."""
    rng = np.random.default_rng(seed)
    shape = datasets.blob(variation=0.3, seed=seed)
    scans = [scanner.simulate_range_scan(shape, pose=p, shape=(40, 40), seed=i)
             for i, p in enumerate(SIX)]
    scans[0] = _with_dropout(scans[0], rng)
    maps = [vrip.depth_map(s) for s in scans]
    grid = vrip.Grid.fit(np.concatenate([vrip._map_points(m) for m in maps]), 36)
    truncation = 4 * grid.spacing
    D, W, fast = vrip.accumulate(maps, grid, truncation, carve=True)
    free = [dm.free & ~vrip.contradicted_cells(dm, grid, D, W) for dm in maps]
    images = [dm._replace(free=f) for dm, f in zip(maps, free)]
    _, _, slow = vrip.accumulate(images, grid, truncation, carve=True, carve_free=True)
    assert np.array_equal(fast, slow) and fast.any()
