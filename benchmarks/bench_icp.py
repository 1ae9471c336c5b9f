"""Point-to-plane ICP of bun045 onto bun000, against the cost of its neighbour queries.

Target (issue #5): the whole ``icp(...)`` call (tree build, the target's
normals, every iteration) takes at most

    1.5 x (iterations x one single-threaded cKDTree query of the source points) + one tree build,

all measured in this run: the floor is what any ICP needs (one tree over the
target, one nearest-neighbour query of the source per iteration), so the
ratio says how much the rest costs.

The floor replays the queries this ICP run made, exactly: the same source
points moved by the transform of each iteration (``history["transform"]``),
``k=1``, the same ``distance_upper_bound`` (``history["max_distance"]``),
``workers=1`` as in ``icp``. That is ``ratio_to_floor``. The earlier floor,
``iterations`` times one query at the converged pose with no bound, is
reported as ``ratio_to_unbounded_floor``: it comes out about the same here
(the bounded queries near the end are cheaper, the first ones, far from the
answer, dearer), but it is not the work ICP does. ``ratio_to_floor_cpu`` is
``ratio_to_floor`` in process CPU time, which other load on the machine
disturbs much less. The floor's moved points are computed with ``einsum``
before the timing (no multi-threaded BLAS call, whose threads would spin
into the query that follows).

Also timed: the same call with ``coarse_sample=0.1`` (10 % of the source
points while the threshold shrinks, Rusinkiewicz and Levoy 2001), against
the unbounded floor of all the points.

Start: ``bun.conf`` perturbed by 10 degrees about the overlap's centre and
1 cm, as in the chapter; threshold shrinking from 2 cm to 1 mm. The target is
a RangeImage, so its normals come from its triangulation
(``range_images.pixel_normals``, about 50 ms here), PCA only for the few
points in no triangle.
Where Open3D is installed (``requirements-bench.txt``), its point-to-plane
ICP from the same start, with the same final threshold and normals estimated
by it, is timed too (informative).

Prints one JSON object. Run: ``.venv/bin/python benchmarks/bench_icp.py [--repeat 5]``
"""

import argparse
import json
import statistics
import time

import numpy as np
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

from surfrec_edu import datasets
from surfrec_edu.scans.icp import icp, rotation_angle, transform_points
from surfrec_edu.scans.range_images import RangeImage


CPU = {}      # process CPU time (all threads) of the last call of each timed function


def timed(func, repeat):
    times, value = [], None
    for _ in range(repeat):
        start, cpu = time.perf_counter(), time.process_time()
        value = func()
        times.append(time.perf_counter() - start)
        CPU[func] = time.process_time() - cpu
    return statistics.median(times), value


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()

    scans = {scan.name: scan for scan in datasets.load_bunny_scans(aligned=False)}
    bun000, bun045 = scans["bun000"], scans["bun045"]
    truth = np.linalg.inv(bun000.pose) @ bun045.pose
    source = bun045.valid_points()
    target_points = bun000.valid_points()
    target = RangeImage(bun000.points, name="bun000")

    rng = np.random.default_rng(0)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    perturb = np.eye(4)
    perturb[:3, :3] = Rotation.from_rotvec(np.radians(10) * axis).as_matrix()
    centre = transform_points(truth, source).mean(axis=0)
    direction = rng.normal(size=3)
    perturb[:3, 3] = centre - perturb[:3, :3] @ centre + 0.01 * direction / np.linalg.norm(direction)
    init = perturb @ truth

    def run():
        return icp(source, target, init, method="point_to_plane", max_distance=(0.02, 0.001))

    def run_coarse():
        return icp(source, target, init, method="point_to_plane", max_distance=(0.02, 0.001),
                   coarse_sample=0.1)

    def moved_by(T, points):
        # no BLAS: a threaded product would leave threads spinning into the query
        return np.einsum("ij,kj->ik", points, T[:3, :3]) + T[:3, 3]

    result = run()  # warm-up; the queries it made, replayed for the floor
    replay = [(moved_by(T, source), bound * 1.0000001)
              for T, bound in zip(result.history["transform"], result.history["max_distance"])]
    converged_pose = moved_by(result.transform, source)

    def replay_queries():
        for moved, bound in replay:
            tree.query(moved, distance_upper_bound=bound, workers=1)

    results = {"ours": [], "coarse": [], "build": [], "queries": [], "query": [], "query_1mm": []}
    cpu = {"ours": [], "build": [], "queries": []}
    build = lambda: cKDTree(target_points)  # noqa: E731
    coarse = None
    for _ in range(args.repeat):      # interleaved, so all see the same machine load
        t, again = timed(run, 1)
        results["ours"].append(t)
        cpu["ours"].append(CPU[run])
        assert again.iterations == result.iterations and np.array_equal(again.transform, result.transform)
        t, coarse = timed(run_coarse, 1)
        results["coarse"].append(t)
        t, tree = timed(build, 1)
        results["build"].append(t)
        cpu["build"].append(CPU[build])
        results["queries"].append(timed(replay_queries, 1)[0])
        cpu["queries"].append(CPU[replay_queries])
        results["query"].append(timed(lambda: tree.query(converged_pose, workers=1), 1)[0])
        results["query_1mm"].append(
            timed(lambda: tree.query(converged_pose, distance_upper_bound=0.001, workers=1), 1)[0]
        )
    med = {key: statistics.median(value) for key, value in results.items()}
    floor = med["queries"] + med["build"]
    unbounded_floor = result.iterations * med["query"] + med["build"]
    report = {
        "benchmark": "icp point_to_plane bun045 -> bun000",
        "source_points": len(source),
        "target_points": len(target_points),
        "iterations": result.iterations,
        "converged": result.converged,
        "rotation_error_vs_bun_conf_deg": float(np.degrees(rotation_angle(np.linalg.inv(truth) @ result.transform))),
        "rmse_m": result.rmse,
        "time_ours_s": med["ours"],
        "time_tree_build_s": med["build"],
        "time_queries_replayed_s": med["queries"],
        "time_one_query_s": med["query"],
        "time_one_query_1mm_bound_s": med["query_1mm"],
        "floor_s": floor,
        "ratio_to_floor": med["ours"] / floor,
        "target_ratio": 1.5,
        "pass": med["ours"] <= 1.5 * med["queries"] + med["build"],
        # the fastest of the repetitions, less sensitive to other load on the machine
        "ratio_to_floor_best_times": min(results["ours"]) / (min(results["queries"]) + min(results["build"])),
        "ratio_per_repeat": [o / (q + b) for o, q, b
                             in zip(results["ours"], results["queries"], results["build"])],
        # the same ratio in CPU time (all threads of the process): much less
        # sensitive to other processes on the machine, and it still counts
        # BLAS threads that spin
        "ratio_to_floor_cpu": statistics.median(cpu["ours"])
        / (statistics.median(cpu["queries"]) + statistics.median(cpu["build"])),
        "unbounded_floor_s": unbounded_floor,
        "ratio_to_unbounded_floor": med["ours"] / unbounded_floor,
        "repeat": args.repeat,
        "coarse_sample_0.1": {
            "iterations": coarse.iterations,
            "converged": coarse.converged,
            "rotation_error_vs_bun_conf_deg": float(
                np.degrees(rotation_angle(np.linalg.inv(truth) @ coarse.transform))
            ),
            "time_s": med["coarse"],
            "floor_s": coarse.iterations * med["query"] + med["build"],
            "ratio_to_floor": med["coarse"] / (coarse.iterations * med["query"] + med["build"]),
            "pass": med["coarse"] <= 1.5 * coarse.iterations * med["query"] + med["build"],
            "note": "10 % of the source points while the threshold shrinks, all of them at 1 mm; "
                    "floor: unbounded queries of all the points",
        },
    }

    try:
        import open3d as o3d
    except ImportError:
        report["open3d"] = "not installed"
    else:
        src = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(source))
        tgt = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(target_points))

        def run_o3d():
            tgt.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(12))
            return o3d.pipelines.registration.registration_icp(
                src, tgt, 0.001, init,
                o3d.pipelines.registration.TransformationEstimationPointToPlane(),
                o3d.pipelines.registration.ICPConvergenceCriteria(max_iteration=50),
            )

        t_o3d, reg = timed(run_o3d, args.repeat)
        report["open3d"] = {
            "time_s": t_o3d,
            "ratio_ours_to_open3d": med["ours"] / t_o3d,
            "rotation_error_vs_bun_conf_deg": float(
                np.degrees(rotation_angle(np.linalg.inv(truth) @ np.asarray(reg.transformation)))
            ),
            "note": "fixed 1 mm threshold from the start, 12-NN normals; not the same schedule",
        }
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
