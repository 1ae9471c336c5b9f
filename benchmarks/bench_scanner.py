"""The simulated scanner, range-grid triangulation, confidence and normals, against floors and peers.

Targets (issue #5, chapter 10), each measured in this run:

* ``scanner.simulate_range_scan`` of the bunny mesh (``bun_zipper.ply``,
  69,451 triangles) on a 200 x 200 grid: at most 2 s, and reported as a
  ratio to Open3D's ``RaycastingScene`` (BVH build plus casting the same
  40,000 rays) where Open3D is installed (``requirements-bench.txt``).
* ``simulate_range_scan`` of the analytic torus, 200 x 200 (sphere tracing):
  reported in units of the floor ``one evaluation of the implicit function
  and its gradient at every ray origin``, i.e. how many "sweeps" the march
  and the bisection cost; no target, informative.
* ``range_images.triangulate`` of ``bun000`` (400 x 512): at most 10 x the
  floor ``gather the four corners of every grid square and take one cross
  product per square`` (the least any grid triangulation computes).
* ``range_images.confidence`` of ``bun000`` given its faces: at most 10 x the
  floor ``one scipy.ndimage.distance_transform_edt of the valid mask``.
* ``normals.estimate_normals(k=12)`` of ``bun000``'s points: reported as a
  ratio to Open3D's ``estimate_normals(KDTreeSearchParamKNN(12))``.

Repetitions are interleaved (every measurement once per round), so all see
the same machine load; medians are reported. Prints one JSON object.
Run: ``.venv/bin/python benchmarks/bench_scanner.py [--repeat 5]``
"""

import argparse
import json
import statistics

import numpy as np
from scipy.ndimage import distance_transform_edt

from harness import timed

from surfrec_edu import datasets
from surfrec_edu.foundations import normals
from surfrec_edu.scans import range_images, scanner


def grid_floor(image):
    """The least work of a grid triangulation: corners of all squares, one cross product each."""
    p = image.points
    a, b, c = p[:-1, :-1].reshape(-1, 3), p[:-1, 1:].reshape(-1, 3), p[1:, :-1].reshape(-1, 3)
    d = p[1:, 1:].reshape(-1, 3)
    return np.cross(b - a, c - a), d


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()

    bunny = datasets.load_bunny()
    vertices, faces = bunny.mesh
    scan = datasets.load_bunny_scans(aligned=False)[0]
    torus = datasets.torus()
    scan_points = scan.valid_points()
    _, scan_faces = range_images.triangulate(scan)

    try:
        import open3d as o3d
    except ImportError:
        o3d = None

    # the rays of our mesh scan, for the peer
    ours_scan = scanner.simulate_range_scan((vertices, faces), shape=(200, 200))
    x, y = scanner.scan_grid(vertices[np.unique(faces)], shape=(200, 200))
    gx, gy = np.meshgrid(x, y)
    top = vertices[:, 2].max() + 1.0
    rays = np.stack([gx.ravel(), gy.ravel(), np.full(gx.size, top),
                     np.zeros(gx.size), np.zeros(gx.size), -np.ones(gx.size)], axis=1).astype(np.float32)

    def open3d_cast():
        scene = o3d.t.geometry.RaycastingScene()
        scene.add_triangles(o3d.core.Tensor(vertices.astype(np.float32)),
                            o3d.core.Tensor(faces.astype(np.uint32)))
        return scene.cast_rays(o3d.core.Tensor(rays))["t_hit"].numpy()

    ray_origins = np.stack([gx.ravel(), gy.ravel(), np.full(gx.size, 2.0)], axis=1)

    def implicit_floor():
        return torus.implicit(ray_origins), torus.distance_estimate(ray_origins)

    def o3d_normals():
        cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(scan_points))
        cloud.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(12))
        return np.asarray(cloud.normals)

    jobs = {
        "mesh_scan": lambda: scanner.simulate_range_scan((vertices, faces), shape=(200, 200)),
        "torus_scan": lambda: scanner.simulate_range_scan(torus, shape=(200, 200)),
        "implicit_floor": implicit_floor,
        "triangulate": lambda: range_images.triangulate(scan),
        "triangulate_floor": lambda: grid_floor(scan),
        "confidence": lambda: range_images.confidence(scan, faces=scan_faces),
        "confidence_floor": lambda: distance_transform_edt(scan.valid),
        "normals": lambda: normals.estimate_normals(scan_points, k=12),
    }
    if o3d is not None:
        jobs["open3d_raycast"] = open3d_cast
        jobs["open3d_normals"] = o3d_normals
    for job in jobs.values():      # warm-up
        job()
    times = {name: [] for name in jobs}
    for _ in range(args.repeat):
        for name, job in jobs.items():
            times[name].append(timed(job)[0])
    med = {name: statistics.median(t) for name, t in times.items()}

    report = {
        "benchmark": "scanner, triangulate, confidence, normals (chapter 10)",
        "repeat": args.repeat,
        "mesh_scan": {
            "triangles": len(faces),
            "grid": [200, 200],
            "hits": int(ours_scan.valid.sum()),
            "time_s": med["mesh_scan"],
            "target_s": 2.0,
            "pass": med["mesh_scan"] <= 2.0,
        },
        "torus_scan": {
            "grid": [200, 200],
            "time_s": med["torus_scan"],
            "floor_one_sweep_s": med["implicit_floor"],
            "sweeps": med["torus_scan"] / med["implicit_floor"],
        },
        "triangulate_bun000": {
            "faces": len(scan_faces),
            "time_s": med["triangulate"],
            "floor_s": med["triangulate_floor"],
            "ratio_to_floor": med["triangulate"] / med["triangulate_floor"],
            "target_ratio": 10.0,
            "pass": med["triangulate"] <= 10.0 * med["triangulate_floor"],
        },
        "confidence_bun000": {
            "time_s": med["confidence"],
            "floor_s": med["confidence_floor"],
            "ratio_to_floor": med["confidence"] / med["confidence_floor"],
            "target_ratio": 10.0,
            "pass": med["confidence"] <= 10.0 * med["confidence_floor"],
        },
        "normals_bun000_k12": {"points": len(scan_points), "time_s": med["normals"]},
    }
    if o3d is None:
        report["open3d"] = "not installed"
    else:
        hit = np.isfinite(open3d_cast())
        report["mesh_scan"].update({
            "open3d_raycast_s": med["open3d_raycast"],
            "ratio_ours_to_open3d": med["mesh_scan"] / med["open3d_raycast"],
            "open3d_hits": int(hit.sum()),
            "note": "Open3D: BVH build + cast of the same rays, multithreaded, float32",
        })
        report["normals_bun000_k12"].update({
            "open3d_s": med["open3d_normals"],
            "ratio_ours_to_open3d": med["normals"] / med["open3d_normals"],
        })
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
