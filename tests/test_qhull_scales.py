"""No input crashes the process: every entry point that triangulates, at
coordinate scales from 1e-300 to 1e300 and random offsets.

Each gives the same combinatorial answer as at scale 1 (simplices, faces or
edges equal as sets; positions equal after undoing the similarity) or
raises a ValueError that names the problem; never a crash or a hang.
Entry points of :mod:`surfrec_edu.foundations.voronoi` run in this process;
the ones that go through other modules run in a subprocess, so that a
segmentation fault inside Qhull is a test failure, not a dead runner.
"""

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from surfrec_edu.foundations import voronoi

SCALES = [1e-300, 1e-150, 1e-20, 1.0, 1e20, 1e150, 1e300]
REPO = Path(__file__).resolve().parents[1]


def similar(points, scale, seed):
    """``points`` moved by a random offset (up to 10 times their size),
    then scaled: the same configuration up to a similarity."""
    rng = np.random.default_rng(seed)
    offset = rng.uniform(-10, 10, points.shape[1]) if seed else 0.0
    return scale * (points + offset), scale, scale * offset


def simplex_set(simplices):
    return set(map(tuple, np.sort(np.asarray(simplices), axis=1).tolist()))


def random_points(n, d, seed):
    return np.random.default_rng(seed).random((n, d))


CASES = [(scale, seed) for scale in SCALES for seed in (0, 1)]
IDS = [f"{scale:.0e}-{'offset' if seed else 'origin'}" for scale, seed in CASES]


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("scale, seed", CASES, ids=IDS)
def test_delaunay_at_every_scale(d, scale, seed):
    base = random_points(60, d, d)
    reference = simplex_set(voronoi.delaunay(base).simplices)
    points, s, offset = similar(base, scale, seed)
    tri = voronoi.delaunay(points)
    assert simplex_set(tri.simplices) == reference
    assert np.array_equal(tri.points, points)
    assert simplex_set(voronoi.delaunay_by_lifting(points)) == reference
    # neighbours consistent with the simplices
    for s_index in range(0, len(tri.simplices), 7):
        for j, other in enumerate(tri.neighbors[s_index]):
            if other >= 0:
                shared = set(tri.simplices[s_index]) - {tri.simplices[s_index, j]}
                assert shared <= set(tri.simplices[other])


@pytest.mark.parametrize("d", [2, 3, 4])
@pytest.mark.parametrize("scale, seed", CASES, ids=IDS)
def test_convex_hull_at_every_scale(d, scale, seed):
    base = random_points(40, d, 10 + d)
    reference = voronoi.convex_hull(base)
    points, s, offset = similar(base, scale, seed)
    hull = voronoi.convex_hull(points)
    assert simplex_set(hull.simplices) == simplex_set(reference.simplices)
    assert np.array_equal(hull.points, points)
    # equations for the caller's coordinates: unit outward normals, and
    # every vertex of a facet on its plane
    normals, offsets = hull.equations[:, :-1], hull.equations[:, -1]
    assert np.allclose(np.linalg.norm(normals, axis=1), 1)
    on_plane = np.einsum("fkd,fd->fk", points[hull.simplices] / s,
                         normals) + offsets[:, None] / s
    assert np.abs(on_plane).max() < 1e-9 * (1 + np.abs(offset / s).max())
    centre = points.mean(axis=0)
    assert np.all(normals @ centre + offsets < 0)       # inside: negative
    with np.errstate(over="ignore"):
        expected = reference.volume * np.float64(s) ** d
    if np.isfinite(expected) and expected > 1e-300:
        assert np.isclose(hull.volume, expected, rtol=1e-9)


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("scale, seed", CASES, ids=IDS)
def test_circumspheres_at_every_scale(d, scale, seed):
    base = random_points(60, d, 20 + d)
    simplices = voronoi.delaunay(base).simplices
    centres, radii = voronoi.circumspheres(base, simplices)
    points, s, offset = similar(base, scale, seed)
    with np.errstate(all="raise"):
        moved_centres, moved_radii = voronoi.circumspheres(points, simplices)
    assert np.all(np.isfinite(moved_radii))
    tolerance = 1e-9 * (1 + np.abs(offset / s).max()) * (1 + radii[:, None])
    assert np.all(np.abs((moved_centres - offset) / s - centres) <= tolerance)
    assert np.allclose(moved_radii / s, radii, rtol=1e-9)


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("scale, seed", CASES, ids=IDS)
def test_voronoi_edges_at_every_scale(d, scale, seed):
    base = random_points(50, d, 30 + d)
    reference = voronoi.voronoi_edges(voronoi.delaunay(base))
    points, s, offset = similar(base, scale, seed)
    with np.errstate(over="raise", divide="raise", invalid="raise"):
        edges = voronoi.voronoi_edges(voronoi.delaunay(points))
    # the same facets (Qhull may list them in another order)
    order = np.lexsort(edges.facets.T[::-1])
    ref = np.lexsort(reference.facets.T[::-1])
    assert np.array_equal(edges.facets[order], reference.facets[ref])
    assert np.array_equal(edges.bounded[order], reference.bounded[ref])
    assert np.allclose(edges.direction[order], reference.direction[ref],
                       equal_nan=True)
    tolerance = 1e-8 * (1 + np.abs(offset / s).max())
    ends = [np.sort(np.stack([e.start, e.end], axis=1), axis=1)
            for e in (edges, reference)]          # the two ends, either way
    back = (ends[0][order] - offset) / s
    assert np.allclose(back, ends[1][ref], rtol=1e-8, atol=tolerance,
                       equal_nan=True)


@pytest.mark.parametrize("bad, match", [
    (np.full((5, 2), np.inf), "finite|NaN|infinite"),
    (np.array([[0, 0], [1, 0], [0, 1], [1, 1.1]]) * 1e-15 + 1e10,
     "cannot be normalised|coincide|duplicate|collinear"),
])
def test_unrepresentable_input_is_refused_with_a_message(bad, match):
    for function in (voronoi.delaunay, voronoi.convex_hull,
                     voronoi.delaunay_by_lifting):
        with pytest.raises(ValueError, match=match):
            function(bad)


def test_tiny_spread_far_away_is_refused_not_mistriangulated():
    base = random_points(30, 3, 5)
    near = 1e6 + base * 1e-3                    # spread 1e-9 of the coordinates
    assert simplex_set(voronoi.delaunay(near).simplices) == \
        simplex_set(voronoi.delaunay(base).simplices)
    with pytest.raises(ValueError, match="cannot be normalised"):
        voronoi.delaunay(1e12 + base * 1e-2)    # 1e-14: below 2**-40


# ------------------------------------------------ other modules, in a subprocess

RUNNER = textwrap.dedent(r'''
    import json, sys, warnings
    import numpy as np
    from scipy.spatial import cKDTree
    warnings.simplefilter("ignore")
    from surfrec_edu import datasets
    from surfrec_edu.foundations import mesh

    SCALES = json.loads(sys.argv[2])
    rng = np.random.default_rng(0)
    curve = datasets.ellipse(2.0, 1.0).sample(60).points
    curve = curve + rng.normal(scale=1e-3, size=curve.shape)
    surface = datasets.ellipsoid().sample(150, seed=0).points

    def sets(x):
        return sorted(map(tuple, np.sort(np.asarray(x), axis=1).tolist()))

    def close(a, b, s, o, tol=1e-6):
        a, b = np.asarray(a, float), np.asarray(b, float)
        if a.shape != b.shape:
            return False
        back = (a - o) / s
        both = np.isfinite(back) & np.isfinite(b)
        if not np.array_equal(np.isfinite(back), np.isfinite(b)):
            return False
        return bool(np.all(np.abs(back[both] - b[both])
                           <= tol * (1 + np.abs(b[both]))))

    def entry(name):
        if name == "poles":
            from surfrec_edu.curves import medial_axis
            def run(p, s):
                r = medial_axis.poles(p)
                return r.plus, r.minus, r.radius_plus, r.radius_minus
            def same(a, b, s, o):
                return (close(a[0], b[0], s, o) and close(a[1], b[1], s, o)
                        and close(a[2], b[2], s, 0) and close(a[3], b[3], s, 0))
            return surface, run, same
        if name == "voronoi_medial_axis":
            from surfrec_edu.curves import medial_axis
            def run(p, s):
                r = medial_axis.voronoi_medial_axis(p)
                return sets(r.simplices), r.vertices, r.radii
            def same(a, b, s, o):
                return (a[0] == b[0] and close(a[1], b[1], s, o)
                        and close(a[2], b[2], s, 0))
            return curve, run, same
        if name == "estimate_local_feature_size":
            from surfrec_edu.curves import sampling
            run = lambda p, s: sampling.estimate_local_feature_size(p)
            return curve, run, lambda a, b, s, o: close(a, b, s, 0)
        if name in ("crust", "nn_crust"):
            from surfrec_edu.curves import crust2d
            f = getattr(crust2d, name)
            return curve, lambda p, s: sets(f(p)), lambda a, b, s, o: a == b
        if name == "alpha_shape":
            from surfrec_edu.curves import alpha_shapes
            def run(p, s):
                return sets(alpha_shapes.alpha_shape(p, 0.4 * s))
            return curve, run, lambda a, b, s, o: a == b
        if name == "alpha_shape_3d":
            from surfrec_edu.curves import alpha_shapes
            def run(p, s):
                return sets(alpha_shapes.alpha_shape(p, 0.3 * s))
            return surface, run, lambda a, b, s, o: a == b
        if name == "crust3d":
            from surfrec_edu.voronoi_surfaces import crust3d
            return surface, lambda p, s: sets(crust3d.crust(p)), \
                lambda a, b, s, o: a == b
        if name == "cocone":
            from surfrec_edu.voronoi_surfaces import cocone
            return surface, lambda p, s: sets(cocone.cocone(p)), \
                lambda a, b, s, o: a == b
        if name == "power_crust":
            from surfrec_edu.voronoi_surfaces import powercrust
            def run(p, s):
                r = powercrust.power_crust(p)
                return len(r.faces), mesh.euler_characteristic(r.faces), \
                    r.vertices
            def same(a, b, s, o):
                if a[:2] != b[:2]:
                    return False
                back = (a[2] - o) / s
                gap = max(cKDTree(back).query(b[2])[0].max(),
                          cKDTree(b[2]).query(back)[0].max())
                return bool(gap <= 1e-6)
            return surface, run, same
        raise KeyError(name)

    points, run, same = entry(sys.argv[1])
    reference = run(points, 1.0)
    for scale in SCALES:
        for seed in (0, 1):
            offset = (np.random.default_rng(seed).uniform(-10, 10, points.shape[1])
                      if seed else np.zeros(points.shape[1]))
            moved = scale * (points + offset)
            try:
                result = run(moved, scale)
            except ValueError as error:
                status = "ValueError: " + str(error)
            except Exception as error:
                status = f"{type(error).__name__}: {error}"
            else:
                status = ("same" if same(result, reference, scale, scale * offset)
                          else "different")
            print(json.dumps([scale, seed, status]), flush=True)
''')

ENTRY_POINTS = ["poles", "voronoi_medial_axis", "estimate_local_feature_size",
                "crust", "nn_crust", "alpha_shape", "alpha_shape_3d",
                "crust3d", "cocone", "power_crust"]


def run_entry_point(name, scales=SCALES, timeout=300):
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep
               + os.environ.get("PYTHONPATH", ""))
    try:
        done = subprocess.run(
            [sys.executable, "-c", RUNNER, name, json.dumps(scales)],
            capture_output=True, text=True, timeout=timeout, env=env)
    except subprocess.TimeoutExpired as expired:
        return None, expired.stdout or "", "timeout"
    rows = [json.loads(line) for line in done.stdout.splitlines()
            if line.startswith("[")]
    return done.returncode, rows, done.stderr[-2000:]


@pytest.mark.parametrize("name", ENTRY_POINTS)
def test_entry_points_survive_every_scale(name):
    code, rows, stderr = run_entry_point(name)
    assert code is not None, f"{name} hung (more than the timeout)"
    assert code == 0, f"{name} crashed (exit code {code}) after {rows}: {stderr}"
    assert len(rows) == 2 * len(SCALES)
    bad = [(scale, seed, status) for scale, seed, status in rows
           if status != "same" and not (status.startswith("ValueError: ")
                                        and len(status) > 20)]
    assert not bad, f"{name}: {bad}"
