"""Every surface method on the five standard inputs, and the 1998 crust timing table.

Runs :func:`surfrec_edu.comparison.compare` on
:func:`surfrec_edu.comparison.standard_cases` (quality against the truth and
time) and times ``crust3d.crust`` on the point counts of the 1998 crust
paper's table (the femur, golf club and foot are not public: evenly spread
samples of an ellipsoid of the same sizes stand in for them; the bunny is the
bunny). The comparison chapter (Chapter 20) reads the saved result.

Prints one JSON object and, with ``--save``, writes it to
``benchmarks/results/comparison.json``.

Run: ``.venv/bin/python benchmarks/bench_comparison.py [--size full|small|tiny] [--save]``
"""

import argparse
import json
import time
from pathlib import Path

import numpy as np

from surfrec_edu import comparison, datasets
from surfrec_edu.voronoi_surfaces import crust3d

SAVED = Path(__file__).resolve().parent / "results" / "comparison.json"


def crust_table(max_points=None):
    rows = []
    for model, n, seconds_1998 in comparison.CRUST_1998:
        if max_points and n > max_points:
            continue
        if model == "bunny":
            points, source = datasets.load_bunny().points, "the Stanford bunny"
        else:
            points, source = datasets.ellipsoid().sample(n, seed=0).points, f"ellipsoid, {n} points"
        start = time.perf_counter()
        crust3d.crust(points)
        rows.append({"model": model, "points": n, "seconds_1998": seconds_1998,
                     "seconds": time.perf_counter() - start, "input": source})
    return rows


def _max_offset(case):
    """The largest distance of a sample from the truth, relative to its bounding box diagonal."""
    offsets = comparison.distance_to_truth(case.points, case)
    return float(offsets.max()) / comparison._diagonal(case.truth)


def _clean(value):
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    return value


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="full", choices=sorted(comparison.SIZES))
    parser.add_argument("--methods", nargs="*", default=None, help="default: every available method")
    parser.add_argument("--save", action="store_true", help=f"write {SAVED.relative_to(SAVED.parents[2])}")
    args = parser.parse_args()

    cases = comparison.standard_cases(size=args.size)
    rows = comparison.compare(cases, args.methods)
    report = {
        "size": args.size,
        "cases": {c.name: {"points": len(c.points), "description": c.description, "genus": c.genus,
                           "max_sample_offset": _max_offset(c)} for c in cases},
        "rows": [{k: _clean(v) for k, v in row.items()} for row in rows],
        "crust_1998": crust_table(max_points=None if args.size == "full" else 1000),
    }
    text = json.dumps(report, indent=2)
    if args.save:
        SAVED.parent.mkdir(exist_ok=True)
        SAVED.write_text(text + "\n")
    print(text)


if __name__ == "__main__":
    main()
