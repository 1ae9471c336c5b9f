"""The cocone on the 35,947 bunny points, against the Delaunay triangulation it needs.

Target (issue #4): ``cocone.cocone`` at most 3 x the Delaunay triangulation
of the samples (``voronoi.delaunay``: Qhull through scipy plus its checks),
both measured in this run. Runs are interleaved so that all see the same
machine load; medians of ``--repeat`` repetitions.

To show where the time goes, the stages are also timed one by one on the
same triangulation: the poles, the cocone test over all Voronoi edges, the
manifold extraction (flood fill, then the walk on an open surface), and the
repair of the walk's output (gap filling, pinch removal). Optionally, as a
peer, Open3D's alpha shape of the bunny (``--peer``, if Open3D is
installed). Also reports what the cocone makes of the bunny, an *open*
surface (holes in its base): faces, manifold?, components, boundary loops,
fraction of samples used. Prints one JSON object.

Run: ``.venv/bin/python benchmarks/bench_cocone.py [--repeat 3] [--points torus:20000] [--peer]``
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
from surfrec_edu.foundations import mesh, voronoi
from surfrec_edu.voronoi_surfaces import cocone, manifold
from surfrec_edu.curves.medial_axis import poles


def load(spec):
    if spec == "bunny":
        return np.asarray(datasets.load_bunny().points, dtype=float)
    name, _, n = spec.partition(":")
    shape = {"ellipsoid": datasets.ellipsoid, "torus": datasets.torus,
             "double_torus": datasets.double_torus}[name]()
    return shape.sample(int(n or 20000), seed=0).points


def stage_times(centred):
    """Each stage of the cocone, timed separately on one triangulation."""
    out = {}
    out["delaunay"], tri = timed(lambda: voronoi.delaunay(centred))
    out["poles"], pole_data = timed(lambda: poles(centred, tri=tri))
    out["candidates"], (mask, edges) = timed(
        lambda: cocone.cocone_candidates(centred, tri=tri, pole_data=pole_data))
    out["extraction"], extraction = timed(lambda: manifold.extract_manifold(
        tri, mask, triangles=(edges.facets, edges.simplices)))
    faces = extraction.faces
    if extraction.method == "walk":
        out["repair"], faces = timed(lambda: manifold.remove_pinched_fans(
            manifold.fill_gaps(centred, extraction.faces, edges.facets[mask])))
    else:
        out["repair"] = 0.0
    return out


def describe(points, faces):
    out = {"faces": int(len(faces))}
    if len(faces):
        out.update(
            closed=mesh.is_closed(faces),
            edge_manifold=mesh.is_edge_manifold(faces),
            vertex_manifold=mesh.is_vertex_manifold(faces),
            oriented=mesh.is_oriented(faces),
            components=int(mesh.connected_components(faces).max() + 1),
            boundary_loops=int(len(mesh.boundary_loops(faces))),
            euler_characteristic=int(mesh.euler_characteristic(faces)),
        )
    out["fraction_of_samples_used"] = round(float(np.unique(faces).size / len(points)), 4)
    return out


def open3d_alpha(points):
    import open3d as o3d

    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    diag = float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))
    return o3d.geometry.TriangleMesh.create_from_point_cloud_alpha_shape(cloud, 0.02 * diag)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="timed repetitions of each")
    parser.add_argument("--points", default="bunny",
                        help="'bunny' (default), or 'ellipsoid:N' / 'torus:N' / 'double_torus:N'")
    parser.add_argument("--peer", action="store_true", help="also time Open3D's alpha shape")
    args = parser.parse_args()

    points = load(args.points)
    centred = points - (points.min(axis=0) + points.max(axis=0)) / 2
    voronoi.delaunay(centred)                                  # warm-up
    t_del, t_cocone, t_peer, stages = [], [], [], []
    for _ in range(args.repeat):
        t_del.append(timed(lambda: voronoi.delaunay(centred))[0])
        t, result = timed(lambda: cocone.cocone(points, return_stages=True))
        t_cocone.append(t)
        stages.append(stage_times(centred))
        if args.peer:
            t_peer.append(timed(lambda: open3d_alpha(points))[0])
    med = statistics.median
    delaunay_s, cocone_s = med(t_del), med(t_cocone)
    stage_s = {k: round(med(s[k] for s in stages), 3) for k in stages[0]}
    report = {
        "benchmark": "cocone.cocone",
        "points": args.points,
        "n_points": int(len(points)),
        "repeat": args.repeat,
        "environment": {
            "python": platform.python_version(), "numpy": np.__version__,
            "scipy": scipy.__version__, "machine": platform.machine(),
            "cpus": os.cpu_count(), "load_average": [round(x, 2) for x in os.getloadavg()],
        },
        "delaunay_samples_s": round(delaunay_s, 3),
        "cocone_s": round(cocone_s, 3),
        "ratio_cocone_to_delaunay": round(cocone_s / delaunay_s, 3),
        "target": 3.0,
        "meets_target": bool(cocone_s / delaunay_s <= 3.0),
        "stages_s": stage_s,
        "stages_share_of_their_sum": {k: round(v / sum(stage_s.values()), 3)
                                      for k, v in stage_s.items()},
        "n_delaunay_triangles": int(result.n_delaunay_triangles),
        "n_candidates": int(len(result.candidates)),
        "extraction_method": result.extraction.method,
        "result": describe(points, result.faces),
        "all_s": {"delaunay": [round(t, 3) for t in t_del],
                  "cocone": [round(t, 3) for t in t_cocone]},
    }
    if args.peer:
        report["open3d_alpha_shape_s"] = round(med(t_peer), 3)
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
