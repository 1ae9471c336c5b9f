"""Implicit MLS reconstruction on a grid, against Hoppe's method and a floor.

Target (issue #8, "evaluate only near the data so 128^3 grids are fast"):
``surfrec_edu.mls.reconstruct`` of the bunny's 35,947 points at
resolution 128 (normals given, default bandwidth: twice the sample
spacing) at most 5 x the time of ``surfrec_edu.hoppe.reconstruct`` on the
same input (one nearest neighbour per grid point instead of a Gaussian
average over every sample within 3h), both measured in this run. The
time of Open3D's ``create_from_point_cloud_poisson`` at depth 7 on the
same points and normals is reported for scale, with the neighbours per
evaluation.

Prints one JSON object: medians of interleaved repetitions and the ratios.

Run: ``SURFREC_DATA=... .venv/bin/python benchmarks/bench_mls.py [--repeat 3]``
"""

import argparse
import json
import statistics

import numpy as np
from scipy.spatial import cKDTree

from harness import timed

from surfrec_edu import datasets
from surfrec_edu.foundations import mesh, normals
from surfrec_edu.implicit import hoppe, mls


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="timed repetitions of each")
    parser.add_argument("--resolution", type=int, default=128)
    args = parser.parse_args()

    points = datasets.load_bunny().points
    oriented = normals.orient_normals(points, normals.estimate_normals(points, k=12), k=12)
    res = args.resolution
    ours = lambda: mls.reconstruct(points, oriented, resolution=res)     # noqa: E731
    floor = lambda: hoppe.reconstruct(points, oriented, resolution=res)  # noqa: E731
    try:
        import open3d as o3d

        cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
        cloud.normals = o3d.utility.Vector3dVector(oriented)
        peer = lambda: o3d.geometry.TriangleMesh.create_from_point_cloud_poisson(  # noqa: E731
            cloud, depth=7)
    except ImportError:  # pragma: no cover - Open3D is an optional peer
        peer = None
    v, f = ours()
    floor()
    if peer:
        peer()
    times = {"mls": [], "hoppe": [], "open3d": []}
    for _ in range(args.repeat):
        times["mls"].append(timed(ours)[0])
        times["hoppe"].append(timed(floor)[0])
        if peer:
            times["open3d"].append(timed(peer)[0])
    med = {k: statistics.median(t) for k, t in times.items() if t}
    h = mls.default_bandwidth(points)
    tree = cKDTree(points)
    result = {
        "benchmark": "mls",
        "input": f"bunny, {len(points)} points, PCA + MST normals, resolution {res}",
        "repeat": args.repeat,
        "bandwidth_mm": round(1000 * h, 3),
        "neighbours_per_evaluation": mls.neighbour_count(tree, points, 3.0 * h),
        "mls_s": round(med["mls"], 4),
        "hoppe_s": round(med["hoppe"], 4),
        "ratio_to_hoppe": round(med["mls"] / med["hoppe"], 3),
        "target_ratio": 5.0,
        "meets_target": med["mls"] <= 5.0 * med["hoppe"],
        "open3d_poisson_depth7_s": round(med["open3d"], 4) if peer else None,
        "ratio_to_open3d_poisson": round(med["mls"] / med["open3d"], 3) if peer else None,
        "faces": int(len(f)),
        "edge_manifold": bool(mesh.is_edge_manifold(f)),
        "all_s": {k: [round(x, 4) for x in t] for k, t in times.items() if t},
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
