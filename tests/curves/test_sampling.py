"""Properties of local feature size, r-samples and the sampling ratio."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from surfrec_edu import datasets
from surfrec_edu.curves import sampling

TWO_PI = 2 * np.pi


# Built once, so that the numerical lfs of each curve (cached per curve object) is
# computed once for the whole module.
CURVES = {
    "circle": datasets.circle(1.5, center=(0.3, -0.2)),
    "ellipse": datasets.ellipse(2.0, 1.0),
    "thin ellipse": datasets.ellipse(1.0, 0.25, center=(1.0, 1.0)),
    "fourier 0": datasets.fourier_curve(0),
    "fourier 5": datasets.fourier_curve(5),
    "wiggly": datasets.fourier_curve(2, amplitude=0.8, n_terms=8, decay=0.7),
}


def _curves():
    return CURVES


def _brute_ratio(curve, points, n=100_000):
    """An independent measurement: nearest sample over a very fine grid, over lfs."""
    u = np.linspace(0, TWO_PI, n, endpoint=False)
    distance, _ = cKDTree(points).query(curve.point(u))
    return float(np.max(distance / sampling.local_feature_size(curve, u)))


# ------------------------------------------------------------ local feature size


def test_lfs_of_a_circle_is_its_radius_both_methods():
    c = datasets.circle(2.5, center=(1.0, -3.0))
    t = np.linspace(0, TWO_PI, 97)
    assert np.allclose(sampling.local_feature_size(c, t), 2.5)
    assert np.allclose(sampling.local_feature_size(c, t, method="voronoi"), 2.5, rtol=1e-9)


@pytest.mark.parametrize("a,b", [(2.0, 1.0), (1.0, 0.3), (0.5, 1.5)])
def test_ellipse_lfs_at_the_vertices(a, b):
    e = datasets.ellipse(a, b)
    lfs = sampling.local_feature_size(e, [0.0, np.pi / 2, np.pi, 3 * np.pi / 2])
    major, minor = max(a, b), min(a, b)
    # At the ends of the major axis: the radius of curvature minor^2 / major; at
    # the ends of the minor axis: the distance to the centre, minor.
    expected = [minor**2 / major, minor] * 2 if a >= b else [minor, minor**2 / major] * 2
    assert np.allclose(lfs, expected)
    # lfs at the major vertex equals the radius of curvature there.
    vertex = 0.0 if a >= b else np.pi / 2
    assert np.isclose(lfs[0 if a >= b else 1], 1 / e.curvature(vertex))


def test_voronoi_lfs_matches_the_exact_ellipse_and_converges():
    e = datasets.ellipse(2.0, 1.0)
    t = np.linspace(0, TWO_PI, 5001)
    exact = sampling.local_feature_size(e, t, method="exact")
    errors = []
    for dense_ratio in (0.02, 0.01, 0.005):
        numeric = sampling.local_feature_size(e, t, method="voronoi", dense_ratio=dense_ratio)
        errors.append(np.max(np.abs(numeric - exact) / exact))
    assert errors[0] > errors[1] > errors[2]
    assert errors[0] < 5e-3
    default = sampling.local_feature_size(e, t, method="voronoi")
    assert np.max(np.abs(default - exact) / exact) < 1e-4


@pytest.mark.parametrize("name", ["fourier 0", "fourier 5", "wiggly"])
def test_lfs_is_below_the_radius_of_curvature_and_1_lipschitz(name):
    curve = _curves()[name]
    t = np.linspace(0, TWO_PI, 4000, endpoint=False)
    lfs = sampling.local_feature_size(curve, t)
    assert np.all(lfs > 0)
    # The medial ball on the side of the centre of curvature is no bigger than
    # the osculating circle.
    assert np.all(lfs <= (1 + 1e-4) / np.abs(curve.curvature(t)))
    # lfs is 1-Lipschitz: |lfs(x) - lfs(y)| <= |x - y|.
    x = curve.point(t)
    step = np.linalg.norm(x - np.roll(x, -1, axis=0), axis=1)
    assert np.all(np.abs(lfs - np.roll(lfs, -1)) <= step * (1 + 1e-3) + 1e-9)


def test_lfs_sees_parts_that_come_close():
    # Two lobes of the wiggly curve come close: somewhere lfs is much smaller than
    # the radius of curvature (the nearest medial axis point is between the parts).
    curve = _curves()["wiggly"]
    t = np.linspace(0, TWO_PI, 4000, endpoint=False)
    ratio = sampling.local_feature_size(curve, t) * np.abs(curve.curvature(t))
    assert ratio.min() < 0.2


def test_lfs_bad_input():
    e = datasets.ellipse()
    with pytest.raises(TypeError, match="curve"):
        sampling.local_feature_size(np.zeros((3, 2)), [0.0])
    with pytest.raises(ValueError, match="NaN"):
        sampling.local_feature_size(e, [0.0, np.nan])
    with pytest.raises(TypeError, match="real numbers"):
        sampling.local_feature_size(e, ["a"])
    with pytest.raises(ValueError, match="method"):
        sampling.local_feature_size(e, [0.0], method="magic")
    with pytest.raises(ValueError, match="not known exactly"):
        sampling.local_feature_size(datasets.fourier_curve(0), [0.0], method="exact")
    with pytest.raises(ValueError, match="dense_ratio"):
        sampling.local_feature_size(datasets.fourier_curve(0), [0.0], dense_ratio=0)


def test_lfs_arclength_of_a_circle():
    c = datasets.circle(3.0)
    assert np.isclose(sampling.lfs_arclength(c, TWO_PI), TWO_PI, rtol=1e-6)
    phi = sampling.lfs_arclength(c, np.array([0.0, 1.0, 2.0]))
    assert np.allclose(phi, [0.0, 1.0, 2.0], atol=1e-6)


# --------------------------------------------------------------- sampling ratio


@pytest.mark.parametrize("n", [6, 20, 100])
def test_sampling_ratio_of_even_circle_samples(n):
    # The worst point is halfway between two samples: chord 2 R sin(pi / 2n), over R.
    c = datasets.circle(2.0)
    t = np.arange(n) * TWO_PI / n
    assert np.isclose(sampling.sampling_ratio(c, t), 2 * np.sin(np.pi / (2 * n)), rtol=1e-9)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_sampling_ratio_is_invariant_under_order_and_turns(seed):
    rng = np.random.default_rng(seed)
    curve = _curves()["fourier 5"]
    t = rng.uniform(0, TWO_PI, 40)
    r = sampling.sampling_ratio(curve, t)
    assert r == pytest.approx(sampling.sampling_ratio(curve, rng.permutation(t)), rel=1e-12)
    assert r == pytest.approx(sampling.sampling_ratio(curve, t + TWO_PI * rng.integers(-3, 3, 40)),
                              rel=1e-9)
    assert r == pytest.approx(sampling.sampling_ratio(curve, np.concatenate([t, t[:5]])), rel=1e-12)


def test_sampling_ratio_finds_the_worst_point_and_agrees_with_brute_force():
    rng = np.random.default_rng(7)
    curve = _curves()["ellipse"]
    t = np.sort(rng.uniform(0, TWO_PI, 30))
    r, t_worst = sampling.sampling_ratio(curve, t, return_worst=True)
    brute = _brute_ratio(curve, curve.point(t))
    assert brute <= r * (1 + 1e-9)                # the search never misses a worse point
    assert r <= brute * (1 + 1e-4)                # and is attained (up to the brute grid)
    distance = np.min(np.linalg.norm(curve.point(t) - curve.point(t_worst), axis=1))
    assert np.isclose(distance / sampling.local_feature_size(curve, t_worst), r)


def test_more_samples_never_raise_the_ratio():
    rng = np.random.default_rng(3)
    curve = _curves()["fourier 0"]
    t = rng.uniform(0, TWO_PI, 25)
    more = np.concatenate([t, rng.uniform(0, TWO_PI, 25)])
    assert sampling.sampling_ratio(curve, more) <= sampling.sampling_ratio(curve, t) + 1e-12


def test_sampling_ratio_bad_input():
    e = datasets.ellipse()
    with pytest.raises(ValueError, match="at least one"):
        sampling.sampling_ratio(e, [])
    with pytest.raises(ValueError, match="NaN"):
        sampling.sampling_ratio(e, [0.0, np.inf])
    with pytest.raises(TypeError, match="curve"):
        sampling.sampling_ratio("ellipse", [0.0])


# --------------------------------------------------------------------- r-sample


@pytest.mark.parametrize("name", list(_curves()))
@pytest.mark.parametrize("r", [0.5, 0.25, 0.1])
@pytest.mark.parametrize("seed", [None, 11])
def test_r_sample_is_an_r_sample(name, r, seed):
    curve = _curves()[name]
    points, t = sampling.r_sample(curve, r, seed=seed)
    assert len(points) >= 3 and points.shape == (len(t), 2)
    assert np.all(np.diff(t) > 0) and t[0] >= 0 and t[-1] < TWO_PI        # curve order
    assert np.allclose(points, curve.point(t))
    brute = _brute_ratio(curve, points)
    assert brute <= r * (1 + 1e-6)
    # ... and not wastefully dense: the bound is nearly attained.
    assert brute > 0.6 * r


def test_r_sample_is_deterministic_and_seeded():
    curve = _curves()["fourier 0"]
    a = sampling.r_sample(curve, 0.2, seed=4)[1]
    assert np.array_equal(a, sampling.r_sample(curve, 0.2, seed=4)[1])
    assert not np.array_equal(a, sampling.r_sample(curve, 0.2, seed=5)[1])
    assert np.array_equal(sampling.r_sample(curve, 0.2)[1], sampling.r_sample(curve, 0.2)[1])


@pytest.mark.parametrize("name", ["thin ellipse", "wiggly"])
def test_r_sample_spacing_follows_lfs(name):
    # Dense where lfs is small (high curvature, parts close), sparse where it is large:
    # the gap between consecutive samples over lfs stays within a small range.
    curve = _curves()[name]
    points, t = sampling.r_sample(curve, 0.1)
    gap = np.linalg.norm(np.roll(points, -1, axis=0) - points, axis=1)
    middle = np.mod(t + 0.5 * np.diff(np.append(t, t[0] + TWO_PI)), TWO_PI)
    scaled = gap / sampling.local_feature_size(curve, middle)
    assert scaled.max() < 1.5 * scaled.min()
    lfs = sampling.local_feature_size(curve, t)
    assert gap.max() / gap.min() > 0.5 * lfs.max() / lfs.min()


def test_r_sample_bad_input():
    e = datasets.ellipse()
    for r in (0, -0.1, np.nan, np.inf):
        with pytest.raises(ValueError, match="r must be"):
            sampling.r_sample(e, r)
    with pytest.raises(TypeError, match="r must be a positive number"):
        sampling.r_sample(e, "0.1")
    with pytest.raises(ValueError, match="jitter"):
        sampling.r_sample(e, 0.1, seed=0, jitter=1.0)
    with pytest.raises(ValueError, match="max_points"):
        sampling.r_sample(e, 0.001, max_points=100)
    with pytest.raises(TypeError, match="curve"):
        sampling.r_sample([[0, 0], [1, 0]], 0.1)


# -------------------------------------------------------- from the samples alone


def test_estimate_lfs_from_a_dense_sample():
    e = datasets.ellipse(2.0, 1.0)
    points, _, t = e.sample(2000, random=True, seed=0)
    estimate = sampling.estimate_local_feature_size(points)
    exact = sampling.local_feature_size(e, t)
    assert np.max(np.abs(estimate - exact) / exact) < 1e-2


def test_estimate_lfs_bad_input():
    with pytest.raises(ValueError, match="at least 3"):
        sampling.estimate_local_feature_size([[0, 0], [1, 0]])
    with pytest.raises(ValueError, match="duplicate"):
        sampling.estimate_local_feature_size([[0, 0], [1, 0], [0, 1], [0, 1]])
    with pytest.raises(ValueError, match="collinear"):
        sampling.estimate_local_feature_size([[0, 0], [1, 1], [2, 2], [3, 3]])
    with pytest.raises(ValueError, match="columns"):
        sampling.estimate_local_feature_size(np.zeros((5, 3)))
