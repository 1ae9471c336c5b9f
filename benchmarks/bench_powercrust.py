"""The power crust on the 35,947 bunny points, against the two Qhull runs it needs.

Target (issue #4), measured against its floor in this same run:

* ``powercrust.power_crust`` at most 1.5 x (Delaunay of the samples + the
  lifted hull of the polar balls), and peak memory at most 1 GB above the
  interpreter's baseline.

The floor is Qhull through scipy: ``voronoi.delaunay(samples)`` (with its
checks) and ``scipy.spatial.ConvexHull`` of the very polar balls the power
crust uses, lifted to ``(c, |c|^2 - r^2)`` (``powercrust.polar_balls``,
same scaling, perturbation and Qhull options as ``power_diagram``). Runs
are interleaved so that all see the same machine load; medians of
``--repeat`` repetitions. Wall-clock times decide the target; the process's
CPU times (``time.process_time``) are reported too, with their own ratio,
which other jobs on a busy machine disturb less. Memory: the growth of the process's peak resident
set size (``resource.getrusage``, which sees Qhull's C allocations too)
during one power crust run made before any timing run. For reference, the
C power crust program of Amenta, Choi and Kolluri took 8.3--9.4 s and 624 MB
on the bunny on this kind of machine (``baselines/peer_timings_2core.json``).

Also reports what the power crust makes of the surface: closed?, edge- and
vertex-manifold?, oriented?, components, Euler characteristic; with
``--points ellipsoid:N`` / ``stretched_torus:N`` / ``double_torus:N`` also
the two-sided Hausdorff distance to the true surface as a fraction of the
bounding-box diagonal. Prints one JSON object.

Run: ``.venv/bin/python benchmarks/bench_powercrust.py [--repeat 3] [--points bunny]``
"""

import argparse
import gc
import json
import os
import platform
import resource
import statistics
import sys
import time

import numpy as np
import scipy
from scipy.spatial import ConvexHull

from harness import timed

from surfrec_edu import datasets
from surfrec_edu.foundations import mesh, voronoi
from surfrec_edu.voronoi_surfaces import powercrust


STRETCH = [[1.25, 0.15, 0.0], [0.0, 0.85, 0.1], [0.0, 0.0, 1.0]]


def surface(name):
    return {"ellipsoid": datasets.ellipsoid(),
            "stretched_torus": datasets.Stretched(datasets.torus(1.0, 0.4), STRETCH),
            "double_torus": datasets.double_torus()}[name]


def load(spec):
    if spec == "bunny":
        return np.asarray(datasets.load_bunny().points, dtype=float), None
    name, _, n = spec.partition(":")
    shape = surface(name)
    return shape.sample(int(n or 15000), seed=0).points, shape


def lifted_hull(balls):
    """The floor: Qhull's hull of the lifted balls, as power_diagram builds it."""
    c, r = balls.centers, balls.radii
    low, high = c.min(axis=0), c.max(axis=0)
    scale = float(np.linalg.norm(high - low))
    c, r = (c - (low + high) / 2) / scale, r / scale
    lifted = np.column_stack([c, np.einsum("ij,ij->i", c, c) - r * r])
    lifted[:, -1] += (2 * powercrust.PERTURBATION * np.random.default_rng(0).random(len(r)) * r * r)
    return ConvexHull(lifted, qhull_options=powercrust._QHULL_OPTIONS)


def peak_rss_mb():
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / 1024 if sys.platform != "darwin" else peak / 2**20


def describe(result, points, shape):
    faces = result.faces
    out = {
        "faces": int(len(faces)), "vertices": int(len(result.vertices)),
        "closed": mesh.is_closed(faces), "edge_manifold": mesh.is_edge_manifold(faces),
        "vertex_manifold": mesh.is_vertex_manifold(faces), "oriented": mesh.is_oriented(faces),
        "components": int(mesh.connected_components(faces).max() + 1),
        "euler_characteristic": int(mesh.euler_characteristic(faces)),
        "outward": bool(mesh.signed_volume(result.vertices, faces) > 0),
    }
    if shape is not None:
        diagonal = float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))
        on_mesh, _ = mesh.sample_surface(result.vertices, faces, 20000, seed=0)
        out["hausdorff_mesh_to_surface"] = round(
            float(shape.distance_estimate(on_mesh).max()) / diagonal, 6)
        sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))
        from surface_checks import true_surface_points
        truth = true_surface_points(shape)
        out["hausdorff_surface_to_mesh"] = round(
            float(mesh.point_mesh_distance(truth, result.vertices, faces).max()) / diagonal, 6)
        out["genus_expected"] = int(shape.genus)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="timed repetitions of each")
    parser.add_argument("--points", default="bunny",
                        help="'bunny' (default), or 'ellipsoid:N', 'stretched_torus:N', "
                             "'double_torus:N'")
    args = parser.parse_args()

    points, shape = load(args.points)
    centred = points - (points.min(axis=0) + points.max(axis=0)) / 2
    baseline_mb = peak_rss_mb()
    t_first, result = timed(lambda: powercrust.power_crust(points))
    memory_mb = peak_rss_mb() - baseline_mb
    balls = powercrust.polar_balls(centred)

    summary = describe(result, points, shape)
    counts = result.counts
    del result
    t_del, t_hull, t_pc = [], [], []
    cpu = {"delaunay": [], "lifted_hull": [], "power_crust": []}
    for _ in range(args.repeat):
        for times, key, func in ((t_del, "delaunay", lambda: voronoi.delaunay(centred)),
                                 (t_hull, "lifted_hull", lambda: lifted_hull(balls)),
                                 (t_pc, "power_crust", lambda: powercrust.power_crust(points))):
            gc.collect()                     # start each run from a clean heap
            times.append(timed(func)[0])
            cpu[key].append(timed.cpu)
    med = statistics.median
    delaunay_s, hull_s, pc_s = med(t_del), med(t_hull), med(t_pc)
    ratio = pc_s / (delaunay_s + hull_s)
    cpu_ratio = med(cpu["power_crust"]) / (med(cpu["delaunay"]) + med(cpu["lifted_hull"]))
    report = {
        "benchmark": "powercrust.power_crust",
        "points": args.points,
        "n_points": int(len(points)),
        "n_polar_balls": int(len(balls.radii)),
        "repeat": args.repeat,
        "environment": {
            "python": platform.python_version(), "numpy": np.__version__,
            "scipy": scipy.__version__, "machine": platform.machine(),
            "cpus": os.cpu_count(),
        },
        "delaunay_samples_s": round(delaunay_s, 3),
        "lifted_hull_of_polar_balls_s": round(hull_s, 3),
        "power_crust_s": round(pc_s, 3),
        "power_crust_first_run_s": round(t_first, 3),
        "ratio_to_floor": round(ratio, 3),
        "ratio_to_floor_cpu": round(cpu_ratio, 3),
        "target_ratio": 1.5,
        "meets_time_target": bool(ratio <= 1.5),
        "peak_memory_above_baseline_mb": round(memory_mb, 1),
        "target_memory_mb": 1024,
        "meets_memory_target": bool(memory_mb <= 1024),
        "c_power_crust_reference": {"seconds": [8.3, 9.4], "memory_mb": 624,
                                    "source": "baselines/peer_timings_2core.json"},
        "counts": counts,
        "result": summary,
        "all_s": {"delaunay": [round(t, 3) for t in t_del],
                  "lifted_hull": [round(t, 3) for t in t_hull],
                  "power_crust": [round(t, 3) for t in t_pc]},
        "all_cpu_s": {k: [round(t, 3) for t in v] for k, v in cpu.items()},
    }
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
