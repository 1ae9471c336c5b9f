"""Tests of surfrec_edu.datasets.curves: exact frames, curvature, arc length, sampling, medial axes."""

import subprocess
import sys

import numpy as np
import pytest
from scipy.special import ellipe

from surfrec_edu import datasets as ds


CURVES = {
    "circle": ds.circle(1.5, center=(0.2, -0.1)),
    "ellipse": ds.ellipse(2.0, 1.0),
    "tall-ellipse": ds.ellipse(0.5, 1.2, center=(1.0, 1.0)),
    "fourier": ds.fourier_curve(seed=4),
    "wild-fourier": ds.fourier_curve(seed=11, n_terms=7, amplitude=0.6, decay=0.5),
}


@pytest.fixture(params=list(CURVES), ids=list(CURVES))
def curve(request):
    return CURVES[request.param]


def test_curve_frame_is_unit_orthogonal_and_outward(curve):
    t = np.linspace(0, 2 * np.pi, 997, endpoint=False)
    tangent, normal = curve.tangent(t), curve.normal(t)
    np.testing.assert_allclose(np.linalg.norm(tangent, axis=1), 1, atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(normal, axis=1), 1, atol=1e-14)
    np.testing.assert_allclose(np.einsum("ij,ij->i", tangent, normal), 0, atol=1e-14)
    p, h = curve.point(t), 1e-4
    assert curve.inside(p - h * normal).all() and not curve.inside(p + h * normal).any()
    # the tangent is the derivative of the point
    step = 1e-6
    finite = (curve.point(t + step) - curve.point(t - step)) / (2 * step)
    np.testing.assert_allclose(finite, curve.derivative(t), atol=1e-7)


def test_curve_curvature_is_the_turning_rate(curve):
    """kappa = d(angle of tangent) / ds, by finite differences."""
    t = np.linspace(0, 2 * np.pi, 501, endpoint=False)
    step = 1e-5
    angle = lambda u: np.unwrap(np.arctan2(*curve.tangent(u).T[::-1]))  # noqa: E731
    turning = (angle(t + step) - angle(t - step)) / (2 * step) / curve.speed(t)
    np.testing.assert_allclose(curve.curvature(t), turning, rtol=1e-5, atol=1e-6)
    # a simple closed counterclockwise curve turns once: total curvature 2 pi
    s = np.linspace(0, 2 * np.pi, 4001)[:-1]
    total = np.sum(curve.curvature(s) * curve.speed(s)) * (2 * np.pi / len(s))
    assert abs(total - 2 * np.pi) < 1e-9


def test_curve_samples_are_even_in_arclength(curve):
    points, normals, t = curve.sample(300)
    assert points.shape == normals.shape == (300, 2) and t.shape == (300,)
    s = curve.arclength(t)
    gaps = np.diff(np.append(s, curve.length))
    np.testing.assert_allclose(gaps, curve.length / 300, rtol=1e-9)
    np.testing.assert_allclose(points, curve.point(t))
    np.testing.assert_allclose(normals, curve.normal(t))
    assert np.all(np.diff(t) > 0) and 0 <= t[0] and t[-1] < 2 * np.pi
    # arc length and its inverse
    np.testing.assert_allclose(curve.parameter_at(s), t, atol=1e-12)


def test_curve_sampling_options(curve):
    _, _, t = curve.sample(40, uniform_in="parameter")
    np.testing.assert_allclose(t, 2 * np.pi * np.arange(40) / 40)
    a, b = curve.sample(50, random=True, seed=5), curve.sample(50, random=True, seed=5)
    np.testing.assert_array_equal(a.points, b.points)
    assert np.all(np.diff(a.t) > 0)
    assert not np.allclose(a.points, curve.sample(50, random=True, seed=6).points)
    with pytest.raises(ValueError, match="at least 3"):
        curve.sample(2)
    with pytest.raises(ValueError, match="uniform_in"):
        curve.sample(10, uniform_in="area")


def test_circle_and_ellipse_exact_quantities():
    c = ds.circle(1.5, center=(0.2, -0.1))
    assert abs(c.length - 3 * np.pi) < 1e-12
    np.testing.assert_allclose(c.curvature(np.linspace(0, 6, 7)), 1 / 1.5)
    np.testing.assert_array_equal(c.medial_axis(), [[0.2, -0.1], [0.2, -0.1]])
    np.testing.assert_allclose(c.local_feature_size(np.linspace(0, 6, 7)), 1.5)

    a, b = 2.0, 1.0
    e = ds.ellipse(a, b)
    assert abs(e.length - 4 * a * ellipe(1 - b**2 / a**2)) < 1e-12
    assert abs(e.curvature(0.0) - a / b**2) < 1e-12 and abs(e.curvature(np.pi / 2) - b / a**2) < 1e-12
    # the medial axis ends at the centres of curvature of the ends of the major axis
    ends = e.point(np.array([np.pi, 0.0])) - e.normal(np.array([np.pi, 0.0])) / e.curvature(0.0)
    np.testing.assert_allclose(e.medial_axis(), ends, atol=1e-15)
    np.testing.assert_allclose(e.medial_axis(), [[-(a * a - b * b) / a, 0], [(a * a - b * b) / a, 0]])
    # the local feature size is smallest at the ends of the major axis: the radius of curvature there
    t = np.linspace(0, 2 * np.pi, 2001)
    lfs = e.local_feature_size(t)
    assert abs(lfs.min() - b**2 / a) < 1e-12 and abs(lfs[0] - b**2 / a) < 1e-12
    # every medial ball (centre on the axis, radius = lfs) is empty: no curve point inside
    centres = e.point(t) - lfs[:, None] * e.normal(t)
    distances = np.linalg.norm(e.point(t)[None] - centres[:, None], axis=2)
    assert np.all(distances >= lfs[:, None] - 1e-9)
    tall = ds.ellipse(0.5, 1.2)
    np.testing.assert_allclose(tall.medial_axis()[:, 0], 0.0)
    np.testing.assert_allclose(tall.medial_axis()[1, 1], (1.2**2 - 0.5**2) / 1.2)


def test_fourier_curve_is_star_shaped_and_seeded():
    curve = ds.fourier_curve(seed=8, amplitude=0.4)
    t = np.linspace(0, 2 * np.pi, 5000)
    r = curve.radius(t)
    assert r.min() >= 0.6 - 1e-12 and r.max() <= 1.4 + 1e-12
    assert np.all(np.diff(np.unwrap(np.arctan2(*curve.point(t).T[::-1]))) > 0)  # a polar graph
    same = ds.fourier_curve(seed=8, amplitude=0.4)
    assert same.cos_coefficients == curve.cos_coefficients
    assert ds.fourier_curve(seed=9).cos_coefficients != curve.cos_coefficients
    for bad in (0.0, 1.0, 1.5):
        with pytest.raises(ValueError, match="amplitude"):
            ds.fourier_curve(amplitude=bad)
    with pytest.raises(ValueError, match="sum to less than 1"):
        ds.FourierCurve((2, 3), (0.6, 0.3), (0.2, 0.0))


def test_bad_curve_parameters():
    with pytest.raises(ValueError, match="radius must be a positive"):
        ds.circle(-1.0)
    with pytest.raises(ValueError, match="b must be a positive"):
        ds.ellipse(1.0, 0.0)
    with pytest.raises(ValueError, match="center must be 2"):
        ds.ellipse(2.0, 1.0, center=(0, 0, 0))
    with pytest.raises(ValueError, match="finite"):
        ds.circle().point(np.nan)

def test_ellipse_medial_axis_is_the_one_of_medial_axis():
    from surfrec_edu.curves.medial_axis import ellipse_medial_axis

    rng = np.random.default_rng(7)
    for _ in range(20):
        a, b = rng.uniform(0.2, 3.0, size=2)
        center = rng.normal(size=2)
        segment = ds.ellipse(a, b, center=center).medial_axis()
        assert segment.shape == (2, 2)
        np.testing.assert_array_equal(segment, ellipse_medial_axis(a, b, center=center)[0])
        # the ends are the centres of curvature at the ends of the major axis
        t = 0.0 if a >= b else np.pi / 2
        curve = ds.ellipse(a, b, center=center)
        tip = curve.point(np.array([t, t + np.pi]))
        centres = tip - curve.normal(np.array([t, t + np.pi])) / curve.curvature(np.array([t, t + np.pi]))[:, None]
        np.testing.assert_allclose(np.sort(segment, axis=0), np.sort(centres, axis=0), atol=1e-12)


@pytest.mark.parametrize("first", ["surfrec_edu.datasets", "surfrec_edu.curves.medial_axis"])
def test_datasets_and_medial_axis_import_in_either_order(first):
    # datasets.curves and curves.medial_axis use each other: each binds the
    # other module (not its names) at import, so either may come first.
    code = (f"import {first}\nfrom surfrec_edu import datasets\n"
            "from surfrec_edu.curves import medial_axis\n"
            "print(medial_axis.distance_to_medial_axis(datasets.ellipse(2.0, 1.0), [[0.0, 0.5]])[0])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert float(out.stdout) == 0.5
