"""The poles of the 35,947 bunny points, against the Delaunay triangulation they need.

Target (issue #3): ``surfrec_edu.medial_axis.poles`` at most 0.5 x the time
of the Delaunay triangulation of the same points (``voronoi.delaunay``, which
is Qhull through scipy plus its checks), both measured in this run.

``poles(points, tri=tri)`` is timed with the triangulation given, so the
ratio measures the work the poles add (input checks, circumspheres, the
site-to-simplex incidences, two segmented maxima, hull normals);
``poles(points)`` (triangulation included) is timed as well. The two are
interleaved so that both see the same machine load; medians of several
repetitions. Prints one JSON object.

Run: ``.venv/bin/python benchmarks/bench_poles.py [--repeat 5] [--points sphere:20000]``
"""

import argparse
import json
import statistics

from harness import timed

from surfrec_edu import datasets
from surfrec_edu.foundations import voronoi
from surfrec_edu.curves.medial_axis import poles


def load(spec):
    if spec == "bunny":
        return datasets.load_bunny().points
    name, _, n = spec.partition(":")
    shape = {"ellipsoid": datasets.ellipsoid, "torus": datasets.torus}[name]()
    return shape.sample(int(n or 20000), seed=0).points


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="timed repetitions of each")
    parser.add_argument("--points", default="bunny",
                        help="'bunny' (default), or 'ellipsoid:N' / 'torus:N' samples")
    args = parser.parse_args()

    points = load(args.points)
    tri = voronoi.delaunay(points)
    result = poles(points, tri=tri)                       # warm-up
    t_delaunay, t_poles, t_total = [], [], []
    for _ in range(args.repeat):
        t, tri = timed(lambda: voronoi.delaunay(points))
        t_delaunay.append(t)
        t_poles.append(timed(lambda: poles(points, tri=tri))[0])
        t_total.append(timed(lambda: poles(points))[0])
    delaunay_s, poles_s = statistics.median(t_delaunay), statistics.median(t_poles)
    report = {
        "benchmark": "medial_axis.poles",
        "points": args.points,
        "n_points": int(len(points)),
        "n_simplices": int(len(tri.simplices)),
        "n_hull_samples": int(result.unbounded.sum()),
        "n_clipped_plus": int(result.clipped_plus.sum()),
        "repeat": args.repeat,
        "delaunay_s": round(delaunay_s, 4),
        "poles_given_triangulation_s": round(poles_s, 4),
        "poles_including_triangulation_s": round(statistics.median(t_total), 4),
        "ratio_poles_to_delaunay": round(poles_s / delaunay_s, 3),
        "target_ratio": 0.5,
        "meets_target": bool(poles_s / delaunay_s <= 0.5),
        "all_delaunay_s": [round(t, 4) for t in t_delaunay],
        "all_poles_s": [round(t, 4) for t in t_poles],
    }
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
