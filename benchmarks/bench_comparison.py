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

from pathlib import Path

from harness import parser, report, timed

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
        seconds, _ = timed(crust3d.crust, points)
        rows.append({"model": model, "points": n, "seconds_1998": seconds_1998,
                     "seconds": seconds, "input": source})
    return rows


def _max_offset(case):
    """The largest distance of a sample from the truth, relative to its bounding box diagonal."""
    offsets = comparison.distance_to_truth(case.points, case)
    return float(offsets.max()) / comparison._diagonal(case.truth)


def main():
    arguments = parser(__doc__, save=SAVED.relative_to(SAVED.parents[2]))
    arguments.add_argument("--size", default="full", choices=sorted(comparison.SIZES))
    arguments.add_argument("--methods", nargs="*", default=None, help="default: every available method")
    args = arguments.parse_args()

    cases = comparison.standard_cases(size=args.size)
    rows = comparison.compare(cases, args.methods)
    result = {
        "size": args.size,
        "cases": {c.name: {"points": len(c.points), "description": c.description, "genus": c.genus,
                           "max_sample_offset": _max_offset(c)} for c in cases},
        "rows": [dict(row) for row in rows],
        "crust_1998": crust_table(max_points=None if args.size == "full" else 1000),
    }
    report(result, save=args.save and SAVED)


if __name__ == "__main__":
    main()
