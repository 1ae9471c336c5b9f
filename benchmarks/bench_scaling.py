"""How time and memory grow: the Voronoi methods against n, the grid methods against the grid size.

* crust, cocone and power crust on samples of an ellipsoid, n = 1,000 to
  200,000, beside the Delaunay triangulation of the same samples (the floor);
* marching cubes on a sphere's distance field, 32 to 256 samples per axis,
  and Curless-Levoy merging of the ten bunny scans at 64 to 256 voxels along
  the longest side (where ``surfrec_edu.vrip`` exists).

Every measurement runs in a fresh process, so its peak resident set size is
its own; the baseline (the interpreter with NumPy, SciPy and the package
imported) is measured the same way and subtracted. The fitted exponent is the
least-squares slope of log time against log size over the sizes from 10,000
points (or 64 per axis) up: time ~ size ** exponent.

Prints one JSON object (``--save``: also to ``benchmarks/results/scaling.json``,
which the comparison chapter reads). ``--quick``: the smallest size of each only (a smoke test).

Run: ``.venv/bin/python benchmarks/bench_scaling.py [--quick] [--max-n 200000]``
"""

import argparse
import importlib
import json
import resource
import subprocess
import sys
from pathlib import Path

import numpy as np
from harness import parser, report, timed

SAVED = Path(__file__).resolve().parent / "results" / "scaling.json"
SIZES = [1_000, 3_000, 10_000, 30_000, 100_000, 200_000]
GRIDS = [32, 64, 128, 256]
VRIP_GRIDS = [64, 128, 256]


def _points(n):
    from surfrec_edu import datasets

    return datasets.ellipsoid().sample(n, seed=0).points


def _measure(kind, size):
    """Run in the child process: time one call, report seconds and peak RSS."""
    if kind == "baseline":
        import scipy.spatial  # noqa: F401

        import surfrec_edu  # noqa: F401
        seconds = 0.0
    elif kind in ("delaunay", "crust", "cocone", "power_crust"):
        points = _points(size)
        call = {
            "delaunay": lambda: importlib.import_module("surfrec_edu.voronoi").delaunay(points),
            "crust": lambda: importlib.import_module("surfrec_edu.crust3d").crust(points),
            "cocone": lambda: importlib.import_module("surfrec_edu.cocone").cocone(points),
            "power_crust": lambda: importlib.import_module("surfrec_edu.powercrust").power_crust(points),
        }[kind]
        seconds, _ = timed(call)
    elif kind == "marching_cubes":
        from surfrec_edu.scans import marching_cubes

        axis = np.linspace(-1.2, 1.2, size, dtype=np.float32)
        x, y, z = np.meshgrid(axis, axis, axis, indexing="ij", sparse=True)
        volume = np.sqrt(x * x + y * y + z * z) - 1.0
        seconds, _ = timed(marching_cubes.isosurface, volume, 0.0)
    elif kind == "vrip":
        from surfrec_edu import datasets
        from surfrec_edu.scans import vrip

        scans = datasets.load_bunny_scans(aligned=True)
        seconds, _ = timed(vrip.merge, scans, resolution=size)
    else:
        raise ValueError(f"unknown measurement {kind!r}")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps({"seconds": seconds, "peak_rss_mib": peak}))


def _child(kind, size, timeout=1800):
    out = subprocess.run([sys.executable, __file__, "--single", kind, str(size)],
                         capture_output=True, text=True, timeout=timeout)
    if out.returncode:
        return {"error": out.stderr.strip().splitlines()[-1] if out.stderr.strip() else "failed"}
    return json.loads(out.stdout.strip().splitlines()[-1])


def fitted_exponent(sizes, seconds, smallest):
    """Least-squares slope of log(seconds) against log(size) for sizes >= smallest."""
    pairs = [(s, t) for s, t in zip(sizes, seconds) if s >= smallest and t and t > 0]
    if len(pairs) < 2:
        return None
    x, y = np.log([p[0] for p in pairs]), np.log([p[1] for p in pairs])
    return float(np.polyfit(x, y, 1)[0])


def _available(module):
    try:
        importlib.import_module(f"surfrec_edu.{module}")
    except ModuleNotFoundError:
        return False
    return True


def plot(result, out_dir):
    """scaling.png (log-log times with fitted exponents) and memory.png."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colors = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4))
    for ax, group, xlabel in [(axes[0], "points", "number of samples n"),
                              (axes[1], "grids", "samples (voxels) per axis")]:
        for color, (name, series) in zip(colors, result[group].items()):
            ok = [(s, r["seconds"]) for s, r in zip(series["sizes"], series["runs"]) if "seconds" in r]
            if not ok:
                continue
            label = name if series.get("exponent") is None else f"{name} (exponent {series['exponent']:.2f})"
            ax.loglog(*zip(*ok), "o-", color=color, label=label)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("seconds")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(f"{out_dir}/scaling.png", dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(5.5, 4))
    for color, (name, series) in zip(colors, result["points"].items()):
        ok = [(s, r["memory_mib"]) for s, r in zip(series["sizes"], series["runs"]) if "memory_mib" in r]
        if ok:
            ax.loglog(*zip(*ok), "o-", color=color, label=name)
    ax.set_xlabel("number of samples n")
    ax.set_ylabel("peak memory above the interpreter (MiB)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(f"{out_dir}/memory.png", dpi=120)
    plt.close(fig)


def main():
    arguments = parser(__doc__, quick=True, save=SAVED.relative_to(SAVED.parents[2]))
    arguments.add_argument("--max-n", type=int, default=max(SIZES))
    arguments.add_argument("--single", nargs=2, metavar=("KIND", "SIZE"), help=argparse.SUPPRESS)
    args = arguments.parse_args()
    if args.single:
        _measure(args.single[0], int(args.single[1]))
        return

    sizes = [n for n in SIZES if n <= args.max_n][: 1 if args.quick else None]
    grids = GRIDS[:1] if args.quick else GRIDS
    vrip_grids = VRIP_GRIDS[:1] if args.quick else VRIP_GRIDS
    baseline = _child("baseline", 0)["peak_rss_mib"]
    result = {"baseline_rss_mib": baseline, "points": {}, "grids": {}}
    point_methods = [("delaunay", "voronoi"), ("crust", "crust3d"), ("cocone", "cocone"),
                     ("power_crust", "powercrust")]
    for name, module in point_methods:
        if not _available(module):
            continue
        runs = []
        for n in sizes:
            run = _child(name, n)
            if "peak_rss_mib" in run:
                run["memory_mib"] = round(run["peak_rss_mib"] - baseline, 1)
            runs.append(run)
            print(f"{name} n={n}: {run}", file=sys.stderr, flush=True)
        result["points"][name] = {"sizes": sizes, "runs": runs,
                                  "exponent": fitted_exponent(sizes, [r.get("seconds") for r in runs], 10_000)}
    grid_methods = [("marching_cubes", "marching_cubes", grids)]
    if _available("vrip"):
        grid_methods.append(("vrip", "vrip", vrip_grids))
    for name, module, values in grid_methods:
        runs = [_child(name, g) for g in values]
        result["grids"][name] = {"sizes": values, "runs": runs,
                                 "exponent": fitted_exponent(values, [r.get("seconds") for r in runs], 64)}
    report(result, save=args.save and SAVED)


if __name__ == "__main__":
    main()
