"""The power crust (Amenta, Choi, Kolluri 2001): properties of the power diagram, the
labelling and the surface, on samples of closed surfaces of genus 0, 1 and 2 and of
curves.

The genus tests use 5,000-point samples to keep this file within its time budget;
``benchmarks/bench_powercrust.py --points NAME:15000`` checks the same properties on
15,000-point samples and the bunny.
"""

import numpy as np
import pytest

from surfrec_edu import _validation, datasets
from surfrec_edu.foundations import mesh, voronoi
from surfrec_edu.voronoi_surfaces import powercrust
from surfrec_edu.curves.medial_axis import points_inside
from surface_checks import assert_close_to_surface, assert_closed_manifold_of_genus


SURFACES = {
    "ellipsoid": (datasets.ellipsoid, 0),
    "stretched_torus": (lambda: datasets.Stretched(datasets.torus(1.0, 0.4),
                                          [[1.25, 0.15, 0.0], [0.0, 0.85, 0.1],
                                           [0.0, 0.0, 1.0]]), 1),
    "double_torus": (datasets.double_torus, 2),
}


@pytest.fixture(scope="module", params=list(SURFACES))
def reconstruction(request):
    make, genus = SURFACES[request.param]
    surface = make()
    points = surface.sample(5000, seed=1).points
    return request.param, surface, genus, points, powercrust.power_crust(points)


def test_power_crust_is_a_closed_oriented_manifold_of_the_right_genus(reconstruction):
    name, _, genus, _, result = reconstruction
    # The vertices are power vertices, not samples: min_used does not apply.
    assert_closed_manifold_of_genus(result.vertices, result.faces, genus, name, min_used=0.0)
    assert mesh.connected_components(result.faces).max() == 0, name


def test_power_crust_lies_close_to_the_true_surface(reconstruction):
    name, surface, _, _, result = reconstruction
    assert_close_to_surface(surface, result.vertices, result.faces, name)


def test_labels_agree_with_the_true_inside(reconstruction):
    name, surface, _, points, result = reconstruction
    truly_inside = surface.implicit(result.poles) < 0
    labelled = result.pole_labels != powercrust.UNLABELLED
    assert labelled.mean() > 0.99, name
    inner = result.pole_labels == powercrust.INSIDE
    assert np.array_equal(truly_inside[labelled], inner[labelled]), name
    assert np.all(result.pole_labels[result.is_corner] == powercrust.OUTSIDE)
    both = (result.sample_poles >= 0).all(axis=1)
    pair = result.pole_labels[result.sample_poles[both]]
    assert np.mean(pair[:, 0] != pair[:, 1]) > 0.99, name        # one pole on each side


def test_polar_balls_are_empty_and_touch_their_samples(reconstruction):
    name, _, _, points, result = reconstruction
    from scipy.spatial import cKDTree

    balls = ~result.is_corner
    nearest, _ = cKDTree(points).query(result.poles[balls])
    radii = result.pole_radii[balls]
    assert np.all(nearest >= radii * (1 - 1e-6)), name           # no sample inside a ball
    owner = np.flatnonzero((result.sample_poles >= 0).any(axis=1))
    for column in (0, 1):
        s = owner[result.sample_poles[owner, column] >= 0]
        k = result.sample_poles[s, column]
        distance = np.linalg.norm(result.poles[k] - points[s], axis=1)
        # Merged near-duplicates move a centre by at most merge_tol diagonals.
        assert np.allclose(distance, result.pole_radii[k], atol=1e-4), name


def test_power_shape_lies_inside(reconstruction):
    name, surface, _, _, result = reconstruction
    shape = result.power_shape
    assert len(shape.faces) > 0, name
    # Inside, or on the surface where the power shape meets the crust.
    v = shape.vertices
    scale = np.linalg.norm(v.max(axis=0) - v.min(axis=0))
    assert np.all((surface.implicit(v) < 0) | (surface.distance_estimate(v) < 0.005 * scale)), name
    assert np.mean(surface.implicit(v) < 0) > 0.5, name


def test_power_diagram_with_zero_radii_is_the_delaunay_triangulation():
    rng = np.random.default_rng(9)
    for d in (2, 3):
        points = rng.normal(size=(60, d))
        diagram = powercrust.power_diagram(points, np.zeros(60))
        expected = voronoi.delaunay(points).simplices
        key = {tuple(sorted(s)) for s in expected.tolist()}
        assert {tuple(sorted(s)) for s in diagram.simplices.tolist()} == key
        centres = voronoi.circumcenters(points, diagram.simplices)
        assert np.allclose(diagram.vertices, centres)


@pytest.mark.parametrize("d", [2, 3])
def test_power_vertices_have_equal_and_least_power(d):
    """The power vertex of a simplex: equal power to its balls, no ball with less."""
    rng = np.random.default_rng(d)
    centres = rng.uniform(-1, 1, size=(150, d))
    radii = rng.uniform(0.05, 0.3, size=150)
    diagram = powercrust.power_diagram(centres, radii, perturbation=0.0)
    power = powercrust.power_distance(diagram.vertices, centres, radii)       # (m, k)
    own = np.take_along_axis(power, diagram.simplices, axis=1)
    assert np.allclose(own, own[:, :1], atol=1e-9)
    assert np.all(power.min(axis=1) >= own[:, 0] - 1e-9)
    # Redundant balls: their power cell is empty, so they are nowhere least.
    if diagram.redundant.any():
        grid = rng.uniform(-1, 1, size=(4000, d))
        least = powercrust.power_distance(grid, centres, radii).argmin(axis=1)
        assert not np.isin(least, np.flatnonzero(diagram.redundant)).any()


def test_power_distance_sign():
    power = powercrust.power_distance([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]], [[0.0, 0.0]], [1.0])
    assert power[0, 0] < 0 and power[1, 0] == 0 and power[2, 0] == 8


def test_curve_gives_one_closed_counterclockwise_polygon():
    curve = datasets.ellipse(2.0, 1.0)
    points = curve.sample(300).points
    result = powercrust.power_crust(points)
    edges = result.faces
    assert edges.shape[1] == 2
    # Every vertex starts one edge and ends one: closed polygons, one of them.
    assert np.array_equal(np.sort(edges[:, 0]), np.arange(len(result.vertices)))
    assert np.array_equal(np.sort(edges[:, 1]), np.arange(len(result.vertices)))
    successor = np.empty(len(edges), dtype=int)
    successor[edges[:, 0]] = edges[:, 1]
    walk, seen = 0, 1
    while successor[walk] != 0:
        walk, seen = successor[walk], seen + 1
    assert seen == len(edges)
    loop = [0]
    while len(loop) < len(edges):
        loop.append(successor[loop[-1]])
    polygon = result.vertices[loop]
    area = voronoi.polygon_area(polygon)
    assert abs(area - np.pi * 2.0) < 0.01 * np.pi * 2.0             # inside on the left
    inner = result.pole_labels == powercrust.INSIDE
    assert np.array_equal(curve.inside(result.poles[~result.is_corner]),
                          inner[~result.is_corner])
    assert np.all(points_inside(result.power_shape.vertices, polygon))


def test_result_is_deterministic():
    points = datasets.ellipsoid().sample(1500, seed=5).points
    a, b = powercrust.power_crust(points), powercrust.power_crust(points)
    assert np.array_equal(a.faces, b.faces) and np.array_equal(a.vertices, b.vertices)


def test_noisy_sample_still_bounds_a_solid():
    """The selling point: with noise the output is still closed and manifold."""
    surface = datasets.ellipsoid()
    points = datasets.add_noise(surface.sample(3000, seed=6).points, 0.01, seed=6)
    result = powercrust.power_crust(points)
    assert mesh.is_closed(result.faces) and mesh.is_edge_manifold(result.faces)
    assert mesh.is_vertex_manifold(result.faces) and mesh.is_oriented(result.faces)
    assert mesh.signed_volume(result.vertices, result.faces) > 0


@pytest.mark.parametrize("bad, message", [
    (np.random.default_rng(0).normal(size=(4, 3)), "at least 5"),
    (np.c_[np.random.default_rng(0).normal(size=(50, 2)), np.zeros(50)], "coplanar"),
    (np.repeat(np.random.default_rng(0).normal(size=(25, 3)), 2, axis=0), "duplicate"),
    (np.full((10, 3), np.nan), "NaN|finite"),
])
def test_bad_input_is_refused_clearly(bad, message):
    with pytest.raises(ValueError, match=message):
        powercrust.power_crust(bad)


def test_bad_balls_are_refused():
    with pytest.raises(ValueError, match="radii"):
        powercrust.power_diagram(np.zeros((6, 2)) + np.arange(6)[:, None], -np.ones(6))
    with pytest.raises(ValueError, match="at least"):
        powercrust.power_diagram([[0, 0], [1, 0], [0, 1]], [0.1, 0.1, 0.1])


def _greedy_labels_by_scanning(balls, simplices, points):
    """The labelling rule of the paper, written out plainly (a scan per step)."""
    c, r = balls.centers, balls.radii
    p = len(c)
    same, opposite = {}, {}
    for s in simplices.tolist():
        for i in s:
            for j in s:
                if i < j:
                    d2 = float(np.sum((c[i] - c[j]) ** 2))
                    if r[i] > 0 and r[j] > 0:
                        cos = (r[i] ** 2 + r[j] ** 2 - d2) / (2 * r[i] * r[j])
                        if min(cos, 1.0) > 0:
                            same[i, j] = same[j, i] = min(cos, 1.0)
    for s, (a, b) in enumerate(balls.sample_poles.tolist()):
        if a >= 0 and b >= 0 and a != b:
            u, v = c[a] - points[s], c[b] - points[s]
            beta = -float(u @ v) / (np.linalg.norm(u) * np.linalg.norm(v))
            if beta > 0:
                opposite[a, b] = opposite[b, a] = beta
    rules = [[] for _ in range(p)]                   # (j, weight, flip) per pole
    for rule, flip in ((same, 0), (opposite, 1)):
        for (a, j), w in rule.items():
            rules[a].append((j, w, flip))
    score = np.zeros((p, 2))                         # columns: inside, outside
    labels = np.zeros(p, dtype=int)
    labels[balls.is_corner] = powercrust.OUTSIDE
    touched = np.zeros(p, dtype=bool)
    for j in np.unique(simplices[balls.is_corner[simplices].any(axis=1)]):
        if labels[j] == 0:
            score[j, 1], touched[j] = 1.0, True
    while True:
        open_ = np.flatnonzero(touched & (labels == 0))
        if len(open_) == 0:
            return labels
        priority = np.abs(score[open_, 0] - score[open_, 1])
        i = open_[np.argmax(priority)]               # ties: the lowest index
        side = 0 if score[i, 0] > score[i, 1] else 1
        labels[i] = powercrust.INSIDE if side == 0 else powercrust.OUTSIDE
        for j, w, flip in rules[i]:
            if labels[j] == 0 and w > score[j, side ^ flip]:
                score[j, side ^ flip], touched[j] = w, True


@pytest.mark.parametrize("name", ["ellipsoid", "double_torus"])
def test_labelling_follows_the_greedy_rule(name):
    """The fast walk labels exactly as the rule written out plainly."""
    points = SURFACES[name][0]().sample(400, seed=3).points
    points = points - (points.min(axis=0) + points.max(axis=0)) / 2
    balls = powercrust.polar_balls(points)
    diagram = powercrust.power_diagram(balls.centers, balls.radii)
    labels = powercrust.label_poles(balls, diagram.simplices, points)
    expected = _greedy_labels_by_scanning(balls, diagram.simplices, points)
    assert np.array_equal(labels, expected), name


# ------------------------------------------------------------------ memory guard


def test_memory_guard_refuses_a_call_that_does_not_fit_at_once(monkeypatch):
    points = datasets.ellipsoid().sample(2000, seed=0).points
    monkeypatch.setattr(_validation, "available_memory", lambda: 10 * 2**20)
    started = []
    monkeypatch.setattr(powercrust, "polar_balls", lambda *a, **k: started.append(1))
    with pytest.raises(MemoryError) as info:
        powercrust.power_crust(points)
    assert isinstance(info.value, _validation.InsufficientMemoryError)
    message = str(info.value)
    assert "power_crust of 2,000 points" in message
    needed = powercrust.MEMORY_PER_POINT * 2000 / 2**20
    assert f"about {needed:.0f} MiB" in message and "only 10 MiB is available" in message
    fit = int(float(f"{10 * 2**20 / powercrust.MEMORY_PER_POINT:.2g}"))
    assert f"about {fit:,} would fit" in message and "subsample" in message
    assert not started                                   # refused before any work


def test_memory_guard_lets_a_call_that_fits_through(monkeypatch):
    points = datasets.ellipsoid().sample(1000, seed=0).points
    monkeypatch.setattr(_validation, "available_memory",
                        lambda: powercrust.MEMORY_PER_POINT * len(points))
    result = powercrust.power_crust(points)
    assert mesh.is_closed(result.faces)
    monkeypatch.setattr(_validation, "available_memory", lambda: None)   # unknown: no block
    _validation.check_memory(1e30, "anything")


def test_check_memory_message_and_available_memory(monkeypatch):
    monkeypatch.setattr(_validation, "available_memory", lambda: 3 * 2**30)
    _validation.check_memory(3 * 2**30, "a call that just fits")
    with pytest.raises(_validation.InsufficientMemoryError,
                       match=r"^a big call would need about 6\.0 GiB of memory, but only "
                             r"3\.0 GiB is available \(about 50 would fit\): do less$"):
        _validation.check_memory(6 * 2**30, "a big call", advice="do less", items=100)


def test_available_memory_sees_the_address_space_limit():
    """Under ``ulimit -v`` (RLIMIT_AS) the headroom is at most the limit (a child process)."""
    import subprocess
    import sys

    code = ("import resource\n"
            "from surfrec_edu import _validation\n"
            "limit = 3 * 2**30\n"
            "resource.setrlimit(resource.RLIMIT_AS, (limit, resource.getrlimit(resource.RLIMIT_AS)[1]))\n"
            "a = _validation.available_memory()\n"
            "print(a is not None and 0 <= a < limit)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "True"
    available = _validation.available_memory()
    assert available is None or available > 0
