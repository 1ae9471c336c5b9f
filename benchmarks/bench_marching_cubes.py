"""Marching cubes on a 256^3 float32 sphere distance field, against scikit-image.

Target (issue 14): ``surfrec_edu.scans.marching_cubes.marching_cubes``, the
drop-in (its default ``method="lewiner"``, that is the course's
``"trilinear"``, with all four outputs: vertices, faces, normals, values),
at most 0.5 x the time of ``skimage.measure.marching_cubes`` (its default
method, Lewiner et al., which computes normals and values too) on the same
field, both measured in this run. ``isosurface`` (vertices and faces only)
is timed as well.

Prints one JSON object: the median of several repetitions for each (all
interleaved), the ratio (also for ``isosurface`` and ``method="resolved"``, informative),
the mesh sizes, and the peak memory our call allocates beyond the input
volume (tracemalloc, measured in a separate call so it does not slow the
timed ones). Informative too: a busy field (Gaussian-filtered noise, 128^3,
sigma 1.5), where many cells have ambiguous faces and some a tunnel, timed
with the default, with ``method="decider"`` (faces only) and with
scikit-image.

Run: ``.venv/bin/python benchmarks/bench_marching_cubes.py [--n 256] [--repeat 7]``
"""

import argparse
import json
import statistics
import tracemalloc

import numpy as np

from harness import timed

from surfrec_edu.scans.marching_cubes import isosurface, marching_cubes


def sphere_field(n, radius=0.7):
    x = np.linspace(-1.0, 1.0, n, dtype=np.float32)
    return (np.sqrt(x[:, None, None] ** 2 + x[None, :, None] ** 2 + x[None, None, :] ** 2)
            - np.float32(radius)).astype(np.float32)


def busy_field(n, sigma=1.5, seed=0):
    from scipy import ndimage

    rng = np.random.default_rng(seed)
    field = ndimage.gaussian_filter(rng.normal(size=(n, n, n)), sigma, mode="wrap")
    return np.pad(field / field.std(), 1, constant_values=10.0).astype(np.float32)


def median_time(func, repeat):
    """The median of ``repeat`` timed calls, and the times."""
    times = [timed(func)[0] for _ in range(repeat)]
    return statistics.median(times), times


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=256, help="samples per axis")
    parser.add_argument("--repeat", type=int, default=7, help="timed repetitions of each")
    args = parser.parse_args()

    from skimage import measure

    field = sphere_field(args.n)
    ours = lambda: marching_cubes(field, 0.0)                # noqa: E731
    theirs = lambda: measure.marching_cubes(field, 0.0)      # noqa: E731
    vertices, faces, _, _ = ours()                           # warm-up (builds the case table)
    sk_vertices, sk_faces, _, _ = theirs()

    mesh_only = lambda: isosurface(field, 0.0)                        # noqa: E731
    resolved = lambda: isosurface(field, 0.0, method="resolved")      # noqa: E731
    mesh_only()
    resolved()

    # Interleave them so that all see the same machine load.
    ours_times, theirs_times, resolved_times, mesh_times = [], [], [], []
    for _ in range(args.repeat):
        ours_times += median_time(ours, 1)[1]
        theirs_times += median_time(theirs, 1)[1]
        mesh_times += median_time(mesh_only, 1)[1]
        resolved_times += median_time(resolved, 1)[1]
    t_ours, t_theirs = statistics.median(ours_times), statistics.median(theirs_times)
    t_resolved, t_mesh = statistics.median(resolved_times), statistics.median(mesh_times)

    busy = busy_field(128)
    busy_runs = {"trilinear": lambda: marching_cubes(busy, 0.0),
                 "decider": lambda: marching_cubes(busy, 0.0, method="decider"),
                 "skimage": lambda: measure.marching_cubes(busy, 0.0)}
    busy_times = {name: median_time(run, args.repeat)[0] for name, run in busy_runs.items()}

    tracemalloc.start()
    ours()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()

    result = {
        "benchmark": "marching_cubes",
        "field": f"sphere distance, {args.n}^3 float32, radius 0.7 in [-1, 1]^3",
        "repeat": args.repeat,
        "surfrec_edu_s": round(t_ours, 4),
        "skimage_s": round(t_theirs, 4),
        "ratio": round(t_ours / t_theirs, 3),
        "target_ratio": 0.5,
        "meets_target": t_ours <= 0.5 * t_theirs,
        "method": "lewiner (the course's trilinear), with normals and values",
        "isosurface_s": round(t_mesh, 4),
        "isosurface_ratio": round(t_mesh / t_theirs, 3),
        "surfrec_edu_resolved_s": round(t_resolved, 4),
        "resolved_ratio": round(t_resolved / t_theirs, 3),
        "surfrec_edu_all_s": [round(t, 4) for t in ours_times],
        "skimage_all_s": [round(t, 4) for t in theirs_times],
        "vertices": int(len(vertices)),
        "faces": int(len(faces)),
        "skimage_vertices": int(len(sk_vertices)),
        "skimage_faces": int(len(sk_faces)),
        "input_mb": round(field.nbytes / 1e6, 1),
        "peak_extra_mb": round(peak / 1e6, 1),
        "busy_field": "Gaussian-filtered noise, 128^3 float32, sigma 1.5, framed by +10",
        "busy_s": {name: round(t, 4) for name, t in busy_times.items()},
        "busy_ratio": round(busy_times["trilinear"] / busy_times["skimage"], 3),
        "busy_decider_ratio": round(busy_times["decider"] / busy_times["skimage"], 3),
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
