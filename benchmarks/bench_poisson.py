"""Poisson reconstruction of the ten merged bunny scans, against Open3D.

Target (issue #8): ``surfrec_edu.poisson.reconstruct`` at resolution 128
(128 cells along the bunny's longest side) at most 3 x the time of Open3D's
``TriangleMesh.create_from_point_cloud_poisson`` at depth 7 (a 128^3
octree), both measured in this run on the same points and normals (the ten
aligned scans, ~362,000 points, PCA normals turned toward each scanner).
Normal estimation is done once, outside the timings.

Prints one JSON object: medians of interleaved repetitions, the ratio, mesh
sizes, and the quality of both meshes: the fraction of ``bun_zipper.ply``'s
vertices within 1 mm, and the 99th percentile of their distances.

Run: ``SURFREC_DATA=... .venv/bin/python benchmarks/bench_poisson.py [--repeat 5]``
"""

import argparse
import json
import statistics

import numpy as np

from harness import timed

from surfrec_edu import datasets
from surfrec_edu.foundations import mesh, normals
from surfrec_edu.implicit import poisson


def merged_scans():
    points, oriented = [], []
    for scan in datasets.load_bunny_scans(aligned=True):
        p = scan.world_points()
        n = normals.estimate_normals(p, k=12)
        points.append(p)
        oriented.append(normals.orient_normals(p, n, toward=-scan.view_direction))
    return np.concatenate(points), np.concatenate(oriented)


def quality(vertices, faces, reference):
    d = mesh.point_mesh_distance(reference, vertices, faces)
    return {"within_1mm": round(float(np.mean(d < 1e-3)), 4),
            "p99_mm": round(float(np.percentile(d, 99)) * 1e3, 3),
            "closed": bool(mesh.is_closed(faces)),
            "edge_manifold": bool(mesh.is_edge_manifold(faces))}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="timed repetitions of each")
    parser.add_argument("--resolution", type=int, default=128)
    parser.add_argument("--depth", type=int, default=7)
    args = parser.parse_args()

    try:
        import open3d as o3d
    except ImportError:                                   # the peer is optional (requirements-bench.txt)
        o3d = None

    points, oriented = merged_scans()
    ours = lambda: poisson.reconstruct(points, oriented, resolution=args.resolution)  # noqa: E731
    theirs = None
    if o3d is not None:
        cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
        cloud.normals = o3d.utility.Vector3dVector(oriented)

        def theirs():
            m, _ = o3d.geometry.TriangleMesh.create_from_point_cloud_poisson(cloud, depth=args.depth)
            return np.asarray(m.vertices), np.asarray(m.triangles)

        theirs()                                          # warm-up
    ours()
    ours_times, theirs_times = [], []
    theirs_mesh = None
    for _ in range(args.repeat):                          # interleaved: same load for both
        t, ours_mesh = timed(ours)
        ours_times.append(t)
        if theirs is not None:
            t, theirs_mesh = timed(theirs)
            theirs_times.append(t)
    t_ours = statistics.median(ours_times)
    t_theirs = statistics.median(theirs_times) if theirs_times else None

    bunny = datasets.load_bunny()
    vertices, faces = bunny.mesh
    reference = vertices[np.unique(faces)]
    result = {
        "benchmark": "poisson",
        "input": f"ten aligned bunny scans, {len(points)} points with PCA normals toward the scanners",
        "repeat": args.repeat,
        "resolution": args.resolution,
        "open3d_depth": args.depth,
        "surfrec_edu_s": round(t_ours, 4),
        "open3d_s": None if t_theirs is None else round(t_theirs, 4),
        "ratio": None if t_theirs is None else round(t_ours / t_theirs, 3),
        "target_ratio": 3.0,
        "meets_target": None if t_theirs is None else t_ours <= 3.0 * t_theirs,
        "surfrec_edu_all_s": [round(t, 4) for t in ours_times],
        "open3d_all_s": [round(t, 4) for t in theirs_times],
        "faces": int(len(ours_mesh[1])),
        "open3d_faces": None if theirs_mesh is None else int(len(theirs_mesh[1])),
        "quality": quality(*ours_mesh, reference),
        "open3d_quality": None if theirs_mesh is None else quality(*theirs_mesh, reference),
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
