"""Zippering the ten aligned bunny scans, against the cost of finding their overlaps.

Target (issue #5): ``zipper.zipper`` on the ten full-resolution scans of
``load_bunny_scans(aligned=True)`` (triangulated by
``range_images.triangulate``, confidence weights from
``range_images.confidence``) stays under a minute, so the chapter builds
quickly. The floor, measured in the same run, is what any overlap-based
merge must do at least once: for every scan, a k-d tree over its vertices
and one nearest-neighbour query of the other nine scans' vertices against
it (single-threaded, bounded by the tolerance, 1.5 mm). The ratio says how much the zipper costs beyond
finding the overlaps.

The quality targets are reported too (informative here, asserted in
``tests/test_zipper.py`` on the scans at half resolution): faces in the
largest component (>= 99 %), area against ``bun_zipper.ply``'s (within
5 %), ``bun_zipper.ply``'s vertices within 1 mm of the result (>= 99 %),
edge-manifold output. The same run at half resolution (every other row and
column, as the chapter runs it) is timed as well.

Prints one JSON object. Run: ``.venv/bin/python benchmarks/bench_zipper.py [--repeat 3]``
"""

import argparse
import json
import statistics

import numpy as np
from scipy.spatial import cKDTree

from harness import timed

from surfrec_edu import datasets
from surfrec_edu.foundations import mesh
from surfrec_edu.scans import range_images, zipper


def prepare(step):
    scans = [range_images.RangeImage(s.points[::step, ::step], s.pose, s.view_direction, name=s.name)
             for s in datasets.load_bunny_scans(aligned=True)]
    meshes = [range_images.triangulate(s) for s in scans]
    weights = [range_images.confidence(s, faces=f)[s.valid] for s, (_, f) in zip(scans, meshes)]
    return meshes, weights


def floor(meshes, tolerance):
    for k, (v, _) in enumerate(meshes):
        tree = cKDTree(v)
        others = np.concatenate([m[0] for j, m in enumerate(meshes) if j != k])
        tree.query(others, distance_upper_bound=tolerance, workers=1)


def quality(zv, zf, bv, bf):
    sizes = np.bincount(mesh.connected_components(zf))
    used = np.unique(bf)
    distance = mesh.point_mesh_distance(bv[used], zv, zf)
    return {
        "faces": int(len(zf)),
        "largest_component_fraction": float(sizes.max() / len(zf)),
        "area_ratio_to_bun_zipper": float(mesh.surface_area(zv, zf) / mesh.surface_area(bv, bf)),
        "bun_zipper_vertices_within_1mm": float(np.mean(distance <= 0.001)),
        "median_distance_mm": float(1000 * np.median(distance)),
        "edge_manifold": bool(mesh.is_edge_manifold(zf)),
        "oriented": bool(mesh.is_oriented(zf)),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--quick", action="store_true",
                        help="every 4th and 8th row and column instead of all and every 2nd (smoke test)")
    args = parser.parse_args()

    _, (bv, bf) = datasets.load_bunny()
    stride = 4 if args.quick else 1
    full, full_weights = prepare(stride)
    half, half_weights = prepare(2 * stride)
    times = {"full": [], "half": [], "floor": []}
    result_full = result_half = None
    for _ in range(args.repeat):      # interleaved, so all see the same machine load
        t, result_full = timed(lambda: zipper.zipper(full, tolerance=0.0015 * stride, weights=full_weights))
        times["full"].append(t)
        t, result_half = timed(lambda: zipper.zipper(half, tolerance=0.002 * stride, weights=half_weights))
        times["half"].append(t)
        times["floor"].append(timed(lambda: floor(full, 0.0015 * stride))[0])
    med = {key: statistics.median(value) for key, value in times.items()}
    report = {
        "benchmark": "zipper ten aligned bunny scans",
        "scans": len(full),
        "input_faces_full": int(sum(len(f) for _, f in full)),
        "time_full_s": med["full"],
        "time_half_resolution_s": med["half"],
        "time_floor_s": med["floor"],
        "ratio_to_floor": med["full"] / med["floor"],
        "target_s": 60.0,
        "pass": med["full"] < 60.0,
        "quality_full": quality(*result_full, bv, bf),
        "quality_half_resolution": quality(*result_half, bv, bf),
        "repeat": args.repeat,
    }
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
