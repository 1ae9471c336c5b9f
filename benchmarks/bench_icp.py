"""Point-to-plane ICP of bun045 onto bun000 from its defaults, against its floor and Open3D.

Start: ``bun.conf`` perturbed by 10 degrees about the overlap's centre and
1 cm, as in chapter 11. Ours: ``icp(source, target, init,
method="point_to_plane")`` with every other argument at its default (the
threshold schedule from the target's extent and spacing, boundary and
median rejection; the target is a RangeImage, so its normals come from its
triangulation, ``range_images.pixel_normals``).

Floor (issue #5): the whole call takes at most

    1.5 x (the nearest-neighbour queries this run made, replayed) + one tree build,

all measured in this run: the floor is what any ICP needs (one tree over the
target, one query of the source per iteration), so ``ratio_to_floor`` says
how much the rest costs. The replay uses the points (the coarse
iterations query a fixed random quarter of the source), the transform and
the ``distance_upper_bound`` of each iteration (``history``), ``workers=1``
as in ``icp``. ``time_split`` says where the time goes: tree build, the
replayed queries, the target's normals (``pixel_normals``, timed alone) and
the rest (pair rejection, the sums and the 6x6 solves).

Peer (issue #20, informative): where Open3D is installed, its point-to-plane
``registration_icp`` from the same start, its normals estimated inside its
time (``estimate_normals``, 12 nearest neighbours), with the threshold
schedule 2 cm, 1 cm, 5 mm, 2 mm (30 iterations at most each; the schedule
that ends within 0.1 degrees of bun.conf, TOOLCHAIN.md) and with a fixed 2 cm.
``ratio_ours_to_open3d`` is ours over its scheduled run (target: 2).

Prints one JSON object. Run: ``.venv/bin/python benchmarks/bench_icp.py [--repeat 5]``
"""

import argparse
import json
import statistics

import numpy as np
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

from harness import timed

from surfrec_edu import datasets
from surfrec_edu.scans import _icp_steps as steps
from surfrec_edu.scans.icp import icp, rotation_angle, transform_points
from surfrec_edu.scans.range_images import RangeImage, pixel_normals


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
        return icp(source, target, init, method="point_to_plane")

    def moved_by(T, points):
        # no BLAS: a threaded product would leave threads spinning into the query
        return np.einsum("ij,kj->ik", points, T[:3, :3]) + T[:3, 3]

    result = run()  # warm-up; the queries it made, replayed for the floor
    # the coarse iterations query icp's fixed random quarter of the source
    stop = result.schedule[1]
    subset = steps.coarse_subset(source, steps.COARSE_FRACTION, 6, 0, result.schedule[0] > stop)
    replay = [(moved_by(T, source if bound <= stop or subset is None else subset), bound * 1.0000001)
              for T, bound in zip(result.history["transform"], result.history["max_distance"])]

    def replay_queries():
        for moved, bound in replay:
            tree.query(moved, distance_upper_bound=bound, workers=1)

    results = {"ours": [], "build": [], "queries": [], "normals": []}
    cpu = {"ours": [], "build": [], "queries": []}
    build = lambda: cKDTree(target_points)  # noqa: E731
    normals = lambda: pixel_normals(target)  # noqa: E731
    for _ in range(args.repeat):      # interleaved, so all see the same machine load
        t, again = timed(run)
        results["ours"].append(t)
        cpu["ours"].append(timed.cpu)
        assert again.iterations == result.iterations and np.array_equal(again.transform, result.transform)
        t, tree = timed(build)
        results["build"].append(t)
        cpu["build"].append(timed.cpu)
        results["queries"].append(timed(replay_queries)[0])
        cpu["queries"].append(timed.cpu)
        results["normals"].append(timed(normals)[0])
    med = {key: statistics.median(value) for key, value in results.items()}
    floor = med["queries"] + med["build"]
    angle = float(np.degrees(rotation_angle(np.linalg.inv(truth) @ result.transform)))
    report = {
        "benchmark": "icp point_to_plane bun045 -> bun000, default arguments",
        "source_points": len(source),
        "target_points": len(target_points),
        "iterations": result.iterations,
        "converged": result.converged,
        "reason": result.reason,
        "schedule_m": list(result.schedule),
        "rotation_error_vs_bun_conf_deg": angle,
        "rmse_m": result.rmse,
        "time_ours_s": med["ours"],
        "time_split_s": {
            "tree_build": med["build"],
            "queries": med["queries"],
            "target_normals": med["normals"],
            "rest (rejection, sums, solves)": med["ours"] - floor - med["normals"],
        },
        "floor_s": floor,
        "ratio_to_floor": med["ours"] / floor,
        "target_ratio": 1.5,
        "pass": med["ours"] <= 1.5 * med["queries"] + med["build"],
        "ratio_to_floor_best_times": min(results["ours"]) / (min(results["queries"]) + min(results["build"])),
        # in CPU time (all threads of the process): less sensitive to other load
        "ratio_to_floor_cpu": statistics.median(cpu["ours"])
        / (statistics.median(cpu["queries"]) + statistics.median(cpu["build"])),
        "repeat": args.repeat,
    }
    report["open3d"] = open3d_peer(source, target_points, init, truth, args.repeat, med["ours"])
    if isinstance(report["open3d"], dict):          # the headline of benchmarks/run.py
        report["ratio_to_open3d"] = report["open3d"]["ratio_ours_to_open3d"]
    print(json.dumps(report, indent=2))


def open3d_peer(source, target_points, init, truth, repeat, ours):
    """Open3D's point-to-plane ICP from the same start, normals inside its time."""
    try:
        import open3d as o3d
    except ImportError:
        return "not installed"
    registration = o3d.pipelines.registration
    src = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(source))

    def run_o3d(thresholds):
        tgt = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(target_points))
        tgt.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(12))
        T, iterations = init, 0
        for threshold in thresholds:
            reg = registration.registration_icp(
                src, tgt, threshold, T, registration.TransformationEstimationPointToPlane(),
                registration.ICPConvergenceCriteria(max_iteration=30))
            T = np.asarray(reg.transformation)
        return T

    out = {}
    for name, thresholds in (("schedule_2cm_to_2mm", (0.02, 0.01, 0.005, 0.002)),
                             ("fixed_2cm", (0.02,))):
        runs = [timed(run_o3d, thresholds) for _ in range(repeat)]
        t, T = statistics.median(r[0] for r in runs), runs[-1][1]
        out[name] = {"time_s": t, "rotation_error_vs_bun_conf_deg":
                     float(np.degrees(rotation_angle(np.linalg.inv(truth) @ T)))}
    out["ratio_ours_to_open3d"] = ours / out["schedule_2cm_to_2mm"]["time_s"]
    out["target_ratio"] = 2.0
    out["version"] = o3d.__version__
    return out


if __name__ == "__main__":
    main()
