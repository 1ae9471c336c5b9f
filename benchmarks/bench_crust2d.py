"""The 2D crust of 100,000 curve samples, against the two triangulations it needs.

Target (issue #3): ``surfrec_edu.crust2d.crust`` at most 1.5 x its floor,
measured in the same run. The floor is Qhull's share of the algorithm:
``scipy.spatial.Delaunay`` of the samples plus ``scipy.spatial.Delaunay`` of
the samples together with their Voronoi vertices.

Which Voronoi vertices? Taken straight from ``scipy.spatial.Voronoi`` (the
literal recipe), they include circumcentres of nearly flat hull triangles
thousands of diagonals away, and Qhull then silently leaves most of the
samples out of the second triangulation: that floor is fast because it is
wrong (the report gives its time and how many samples it dropped). The floor
used for the ratio triangulates the samples with the Voronoi vertices the
crust itself triangulates (near-duplicates merged, far ones pulled in), so
the ratio measures what the crust adds to Qhull's work: the input checks,
circumcentres, merging, and the edge selection.

The samples: a random smooth closed curve (``datasets.fourier_curve``),
evenly spaced in arc length with each sample moved at random by up to a
quarter of the spacing (so that the sample is an r-sample with r about
``1e-4``, and not cocircular). Timings are interleaved so that all see the
same machine load; medians of several repetitions. Prints one JSON object.

Run: ``.venv/bin/python benchmarks/bench_crust2d.py [--repeat 3] [--n 100000]``
"""

import argparse
import json
import statistics

import numpy as np
from scipy.spatial import Delaunay, Voronoi

from harness import timed

from surfrec_edu import datasets
from surfrec_edu.curves import crust2d


def curve_samples(n, seed=0):
    curve = datasets.fourier_curve(seed)
    rng = np.random.default_rng(seed)
    s = (np.arange(n) + rng.uniform(-0.25, 0.25, n)) * (curve.length / n)
    return curve.point(curve.parameter_at(s))


def dropped(simplices, n_required):
    used = np.zeros(int(simplices.max()) + 1, dtype=bool)
    used[simplices.ravel()] = True
    return int(n_required - used[:n_required].sum())


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="timed repetitions of each")
    parser.add_argument("--n", type=int, default=100_000, help="number of samples")
    parser.add_argument("--profile", action="store_true", help="print a cProfile of one crust run")
    args = parser.parse_args()

    points = curve_samples(args.n)
    n = len(points)
    middle = 0.5 * (points.min(axis=0) + points.max(axis=0))
    local = points - middle
    edges = crust2d.crust(points)                                         # warm-up
    missing, extra = crust2d.edge_difference(edges, crust2d.polygon_edges(n))
    vertices = crust2d.clipped_voronoi_vertices(local, Delaunay(local).simplices)
    together = np.vstack([local, vertices])

    if args.profile:
        import cProfile
        import pstats

        profile = cProfile.Profile()
        profile.runcall(crust2d.crust, points)
        pstats.Stats(profile).sort_stats("cumulative").print_stats(12)

    times = {key: [] for key in ("crust", "nn_crust", "delaunay_samples", "delaunay_together",
                                 "voronoi_raw", "delaunay_with_raw_vertices")}
    for _ in range(args.repeat):
        times["crust"].append(timed(lambda: crust2d.crust(points))[0])
        times["nn_crust"].append(timed(lambda: crust2d.nn_crust(points))[0])
        times["delaunay_samples"].append(timed(lambda: Delaunay(local))[0])
        t, tri = timed(lambda: Delaunay(together))
        times["delaunay_together"].append(t)
        t, raw = timed(lambda: Voronoi(local).vertices)
        times["voronoi_raw"].append(t)
        t, raw_tri = timed(lambda: Delaunay(np.vstack([local, raw])))
        times["delaunay_with_raw_vertices"].append(t)
    median = {key: statistics.median(value) for key, value in times.items()}
    floor = median["delaunay_samples"] + median["delaunay_together"]
    raw_floor = median["voronoi_raw"] + median["delaunay_with_raw_vertices"]
    ratio = median["crust"] / floor
    report = {
        "benchmark": "crust2d.crust",
        "n_samples": n,
        "n_voronoi_vertices": int(len(vertices)),
        "crust_is_the_polygon": bool(len(missing) == 0 and len(extra) == 0),
        "repeat": args.repeat,
        "crust_s": round(median["crust"], 3),
        "floor_s": round(floor, 3),
        "floor_delaunay_samples_s": round(median["delaunay_samples"], 3),
        "floor_delaunay_samples_and_voronoi_vertices_s": round(median["delaunay_together"], 3),
        "floor_samples_dropped_by_qhull": dropped(tri.simplices, n),
        "ratio_crust_to_floor": round(ratio, 3),
        "target_ratio": 1.5,
        "meets_target": bool(ratio <= 1.5),
        "raw_floor_s": round(raw_floor, 3),
        "raw_floor_samples_dropped_by_qhull": dropped(raw_tri.simplices, n),
        "raw_voronoi_vertex_max_distance_in_diagonals": round(float(
            np.abs(raw).max() / np.linalg.norm(np.ptp(points, axis=0))), 1),
        "ratio_crust_to_raw_floor": round(median["crust"] / raw_floor, 3),
        "nn_crust_s": round(median["nn_crust"], 3),
        "ratio_nn_crust_to_delaunay_samples": round(median["nn_crust"] / median["delaunay_samples"], 3),
        "all_s": {key: [round(t, 3) for t in value] for key, value in times.items()},
    }
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
