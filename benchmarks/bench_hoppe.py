"""Hoppe's signed-distance reconstruction of the bunny, against two floors.

Target (issue #8, "evaluate only near the data so 128^3 grids are fast"):
``surfrec_edu.hoppe.reconstruct`` on the bunny's 35,947 points at
resolution 128 (given normals) at most 1/3 of the time of the same
reconstruction evaluated on the *whole* grid (``band`` larger than the box),
both measured in this run. For scale it also reports the time of Open3D's
``create_from_point_cloud_poisson`` at depth 7 (a 128^3 octree) on the same
points and normals, a production implicit reconstruction, and of our
marching cubes alone on the dense field (the extraction floor).

Normals are estimated and oriented once (PCA + MST), outside the timings;
their cost is reported separately.

Prints one JSON object: medians of interleaved repetitions, the ratios,
mesh sizes and the fraction of the grid evaluated.

Run: ``SURFREC_DATA=... .venv/bin/python benchmarks/bench_hoppe.py [--repeat 5]``
"""

import argparse
import json
import statistics

import numpy as np

from harness import timed

from surfrec_edu import datasets
from surfrec_edu.foundations import mesh, normals
from surfrec_edu.implicit import hoppe
from surfrec_edu.scans.marching_cubes import isosurface


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="timed repetitions of each")
    parser.add_argument("--resolution", type=int, default=128)
    args = parser.parse_args()

    points = datasets.load_bunny().points
    t_normals, oriented = timed(lambda: normals.orient_normals(
        points, normals.estimate_normals(points, k=12), k=12))
    res = args.resolution
    narrow = lambda: hoppe.reconstruct(points, oriented, resolution=res)       # noqa: E731
    dense = lambda: hoppe.reconstruct(points, oriented, resolution=res,        # noqa: E731
                                      band=1e9)
    values, spacing, origin = hoppe.signed_distance_grid(points, oriented, resolution=res,
                                                         band=1e9)
    # the dense field with Hoppe's undefined points filled: extraction alone
    filled = np.where(np.isfinite(values), values, np.nanmax(values))
    extraction = lambda: isosurface(filled, 0.0, spacing=spacing, origin=origin)  # noqa: E731

    try:
        import open3d as o3d

        cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
        cloud.normals = o3d.utility.Vector3dVector(oriented)
        peer = lambda: o3d.geometry.TriangleMesh.create_from_point_cloud_poisson(  # noqa: E731
            cloud, depth=7)
    except ImportError:  # pragma: no cover - Open3D is an optional peer
        peer = None

    v, f = narrow()                        # warm-up (case table, imports)
    dense()
    extraction()
    if peer:
        peer()
    times = {"narrow": [], "dense": [], "extraction": [], "open3d_poisson_d7": []}
    for _ in range(args.repeat):           # interleaved: the same machine load
        times["narrow"].append(timed(narrow)[0])
        times["dense"].append(timed(dense)[0])
        times["extraction"].append(timed(extraction)[0])
        if peer:
            times["open3d_poisson_d7"].append(timed(peer)[0])
    med = {k: statistics.median(t) for k, t in times.items() if t}
    band_values = hoppe.signed_distance_grid(points, oriented, resolution=res).values
    result = {
        "benchmark": "hoppe",
        "input": f"bunny, {len(points)} points, PCA + MST normals, resolution {res}",
        "repeat": args.repeat,
        "narrow_band_s": round(med["narrow"], 4),
        "whole_grid_s": round(med["dense"], 4),
        "ratio_to_whole_grid": round(med["narrow"] / med["dense"], 3),
        "target_ratio": 1 / 3,
        "meets_target": med["narrow"] <= med["dense"] / 3,
        "marching_cubes_alone_s": round(med["extraction"], 4),
        "ratio_to_marching_cubes": round(med["narrow"] / med["extraction"], 3),
        "open3d_poisson_depth7_s": round(med["open3d_poisson_d7"], 4) if peer else None,
        "ratio_to_open3d_poisson": (round(med["narrow"] / med["open3d_poisson_d7"], 3)
                                    if peer else None),
        "normals_s": round(t_normals, 4),
        "grid_shape": list(values.shape),
        "fraction_evaluated": round(float(np.isfinite(band_values).mean()), 4),
        "faces": int(len(f)),
        "edge_manifold": bool(mesh.is_edge_manifold(f)),
        "all_s": {k: [round(x, 4) for x in t] for k, t in times.items() if t},
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
