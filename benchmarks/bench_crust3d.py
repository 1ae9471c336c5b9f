"""Crust and cocone on the 35,947 bunny points, against the Delaunay triangulations they need.

Targets (issue #4), each measured against its floor in this same run:

* ``crust3d.crust`` at most 1.5 x (Delaunay of the samples + Delaunay of the
  samples and their poles);
* ``cocone.cocone`` at most 3 x Delaunay of the samples.

The floors are Qhull through scipy: ``voronoi.delaunay(samples)`` (with its
checks) and ``scipy.spatial.Delaunay`` of the samples plus the very pole set
the crust adds (``crust3d.pole_set``: both poles, far ones replaced by
stand-ins, near-duplicates merged). Runs are interleaved so that all see the
same machine load; medians of ``--repeat`` repetitions. Wall-clock times
decide the targets; CPU times (``time.process_time``) and their ratios are
reported too, as other jobs on a busy machine disturb them less. Also reports what the
two algorithms make of the bunny, an *open* surface (holes in its base):
faces, closed?, components, boundary loops, fraction of samples used.
Prints one JSON object.

Run: ``.venv/bin/python benchmarks/bench_crust3d.py [--repeat 3] [--points torus:20000]``
"""

import argparse
import json
import os
import platform
import statistics
import time

import numpy as np
import scipy
from scipy.spatial import Delaunay

from harness import timed

from surfrec_edu import datasets
from surfrec_edu.foundations import mesh, voronoi
from surfrec_edu.voronoi_surfaces import cocone, crust3d
from surfrec_edu.curves.medial_axis import poles


def load(spec):
    if spec == "bunny":
        return np.asarray(datasets.load_bunny().points, dtype=float)
    name, _, n = spec.partition(":")
    shape = {"ellipsoid": datasets.ellipsoid, "torus": datasets.torus,
             "double_torus": datasets.double_torus}[name]()
    return shape.sample(int(n or 20000), seed=0).points


def describe(points, faces, extraction):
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
    if extraction is not None:
        out["pinch_repair_rounds"] = int(extraction.n_pinch_rounds)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="timed repetitions of each")
    parser.add_argument("--points", default="bunny",
                        help="'bunny' (default), or 'ellipsoid:N' / 'torus:N' / 'double_torus:N'")
    args = parser.parse_args()

    points = load(args.points)
    centred = points - (points.min(axis=0) + points.max(axis=0)) / 2
    tri = voronoi.delaunay(centred)
    extra = crust3d.pole_set(centred, poles(centred, tri=tri))
    with_poles = np.vstack([centred, extra])

    t_del, t_del_poles, t_crust, t_cocone = [], [], [], []
    cpu = {"delaunay": [], "delaunay_with_poles": [], "crust": [], "cocone": []}
    for _ in range(args.repeat):
        t_del.append(timed(lambda: voronoi.delaunay(centred))[0])
        cpu["delaunay"].append(timed.cpu)
        t_del_poles.append(timed(lambda: Delaunay(with_poles))[0])
        cpu["delaunay_with_poles"].append(timed.cpu)
        t, crust_result = timed(lambda: crust3d.crust(points, return_stages=True))
        t_crust.append(t)
        cpu["crust"].append(timed.cpu)
        t, cocone_result = timed(lambda: cocone.cocone(points, return_stages=True))
        t_cocone.append(t)
        cpu["cocone"].append(timed.cpu)
    med = statistics.median
    c_del, c_poles = med(cpu["delaunay"]), med(cpu["delaunay_with_poles"])
    delaunay_s, poles_s = med(t_del), med(t_del_poles)
    crust_s, cocone_s = med(t_crust), med(t_cocone)
    report = {
        "benchmark": "crust3d.crust and cocone.cocone",
        "points": args.points,
        "n_points": int(len(points)),
        "n_poles_added": int(len(extra)),
        "repeat": args.repeat,
        "environment": {
            "python": platform.python_version(), "numpy": np.__version__,
            "scipy": scipy.__version__, "machine": platform.machine(),
            "cpus": os.cpu_count(),
        },
        "delaunay_samples_s": round(delaunay_s, 3),
        "delaunay_samples_and_poles_s": round(poles_s, 3),
        "crust_s": round(crust_s, 3),
        "cocone_s": round(cocone_s, 3),
        "ratio_crust_to_both_delaunay": round(crust_s / (delaunay_s + poles_s), 3),
        "ratio_crust_to_both_delaunay_cpu": round(med(cpu["crust"]) / (c_del + c_poles), 3),
        "target_crust": 1.5,
        "crust_meets_target": bool(crust_s / (delaunay_s + poles_s) <= 1.5),
        "ratio_cocone_to_delaunay": round(cocone_s / delaunay_s, 3),
        "ratio_cocone_to_delaunay_cpu": round(med(cpu["cocone"]) / c_del, 3),
        "target_cocone": 3.0,
        "cocone_meets_target": bool(cocone_s / delaunay_s <= 3.0),
        "crust_stage_counts": crust_result.counts,
        "crust_result": describe(points, crust_result.faces, crust_result.extraction),
        "cocone_candidates": int(len(cocone_result.candidates)),
        "cocone_result": describe(points, cocone_result.faces, cocone_result.extraction),
        "all_s": {"delaunay": [round(t, 3) for t in t_del],
                  "delaunay_with_poles": [round(t, 3) for t in t_del_poles],
                  "crust": [round(t, 3) for t in t_crust],
                  "cocone": [round(t, 3) for t in t_cocone]},
        "all_cpu_s": {k: [round(t, 3) for t in v] for k, v in cpu.items()},
    }
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
