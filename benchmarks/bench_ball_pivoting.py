"""Ball pivoting on the 35,947 bunny points, against Open3D's ball pivoting.

Target (issue #8): ``ball_pivoting.ball_pivoting`` at most 10 x Open3D's
``TriangleMesh.create_from_point_cloud_ball_pivoting`` (open3d 0.20.0, from
``requirements-bench.txt``) with the same radii and the same normals,
measured in this same run. The radii are ``ball_pivoting.default_radii``
(1.25, 2 and 3 times the mean nearest-neighbour spacing) and the normals
are estimated and oriented once with ``surfrec_edu.normals`` (not timed;
both methods get them). Runs are interleaved so that both see the same
machine load; medians of ``--repeat`` repetitions. Also reports what each
makes of the bunny, an *open* surface (holes in its base): faces,
edge-manifold?, oriented?, boundary loops, fraction of samples used.
Prints one JSON object.

Run: ``.venv/bin/python benchmarks/bench_ball_pivoting.py [--repeat 3]
[--points torus:20000]``
"""

import argparse
import json
import os
import platform
import statistics

import numpy as np
import scipy

from harness import timed

from surfrec_edu import datasets
from surfrec_edu.foundations import mesh, normals
from surfrec_edu.implicit import ball_pivoting


def load(spec):
    if spec == "bunny":
        return np.asarray(datasets.load_bunny().points, dtype=float), None
    name, _, n = spec.partition(":")
    shape = {"ellipsoid": datasets.ellipsoid, "torus": datasets.torus,
             "double_torus": datasets.double_torus}[name]()
    return shape.sample(int(n or 20000), seed=0)


def describe(points, faces):
    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    out = {"faces": int(len(faces))}
    if len(faces):
        out.update(
            edge_manifold=bool(mesh.is_edge_manifold(faces)),
            oriented=bool(mesh.is_oriented(faces)) if mesh.is_edge_manifold(faces) else False,
            closed=bool(mesh.is_closed(faces)),
            boundary_loops=int(len(mesh.boundary_loops(faces)))
            if mesh.is_edge_manifold(faces) else None,
        )
    out["fraction_of_samples_used"] = round(float(np.unique(faces).size / len(points)), 4)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="timed repetitions of each")
    parser.add_argument("--points", default="bunny",
                        help="'bunny' (default), or 'ellipsoid:N' / 'torus:N' / 'double_torus:N'")
    args = parser.parse_args()

    points, given = load(args.points)
    if given is None:
        n = normals.orient_normals(points, normals.estimate_normals(points, k=12), k=12)
    else:
        n = given
    radii = ball_pivoting.default_radii(points)

    try:
        import open3d as o3d
    except ImportError:
        o3d = None

    def ours():
        return ball_pivoting.ball_pivoting(points, radii=radii, normals=n)

    def theirs():
        cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
        cloud.normals = o3d.utility.Vector3dVector(n)
        result = o3d.geometry.TriangleMesh.create_from_point_cloud_ball_pivoting(
            cloud, o3d.utility.DoubleVector(radii.tolist()))
        return np.asarray(result.triangles, dtype=np.int64)

    t_ours, t_theirs = [], []
    faces_ours = faces_theirs = None
    for _ in range(args.repeat):
        t, faces_ours = timed(ours)
        t_ours.append(t)
        if o3d is not None:
            t, faces_theirs = timed(theirs)
            t_theirs.append(t)
    med = statistics.median
    report = {
        "benchmark": "ball_pivoting.ball_pivoting against Open3D",
        "points": args.points,
        "n_points": int(len(points)),
        "radii": [float(r) for r in radii],
        "repeat": args.repeat,
        "environment": {
            "python": platform.python_version(), "numpy": np.__version__,
            "scipy": scipy.__version__, "open3d": getattr(o3d, "__version__", None),
            "machine": platform.machine(), "cpus": os.cpu_count(),
        },
        "ours_s": round(med(t_ours), 3),
        "ours_result": describe(points, faces_ours),
        "all_s": {"ours": [round(t, 3) for t in t_ours]},
    }
    if o3d is not None:
        ratio = med(t_ours) / med(t_theirs)
        report.update(
            open3d_s=round(med(t_theirs), 3),
            ratio_to_open3d=round(ratio, 2),
            target=10.0,
            meets_target=bool(ratio <= 10.0),
            open3d_result=describe(points, faces_theirs),
        )
        report["all_s"]["open3d"] = [round(t, 3) for t in t_theirs]
    else:
        report["open3d_s"] = None
        report["note"] = "open3d not installed: pip install -r requirements-bench.txt"
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
