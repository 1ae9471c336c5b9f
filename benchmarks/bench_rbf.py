"""Wendland RBF fitting time against the number of centres, at a fixed support.

Target (issue #8): ``surfrec_edu.rbf.fit(kernel="wendland")`` should grow
close to linearly in the number of centres (1,000 to 40,000) when the
support is a fixed multiple (3) of the mean sample spacing. Each size is an
evenly sampled ellipsoid with a third as many samples as centres (one on-
and two off-surface constraints per sample).

The floor, measured in the same run on the same centres, is a linear-time
reference: building a k-d tree and querying 2 neighbours of every centre.
For each size the script reports the medians of interleaved repetitions of
both, their ratio, the nonzeros per row of the sparse system and the
conjugate gradient iterations (both should stay constant); the
log-log slope of time against centres over the whole range (1 = linear) is
the summary. Prints one JSON object.

Run: ``.venv/bin/python benchmarks/bench_rbf.py [--repeat 3]``
"""

import argparse
import json
import statistics

import numpy as np
from scipy.spatial import cKDTree

from harness import timed

from surfrec_edu import datasets
from surfrec_edu.implicit import rbf

SIZES = (1000, 2000, 5000, 10000, 20000, 40000)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--max-centres", type=int, default=max(SIZES), help="largest size to time")
    args = parser.parse_args()

    rows = []
    for centres in [c for c in SIZES if c <= args.max_centres]:
        sample = datasets.ellipsoid().sample(centres // 3, seed=0)
        points, normals = sample.points, sample.normals
        h = rbf.mean_spacing(points)
        fit = lambda: rbf.fit(points, normals, kernel="wendland", support=3 * h)  # noqa: E731
        floor = lambda: cKDTree(points).query(points, k=2)                       # noqa: E731
        fit()
        floor()
        fit_times, floor_times = [], []
        for _ in range(args.repeat):
            fit_times.append(timed(fit)[0])
            floor_times.append(timed(floor)[0])
        model = fit()
        A = rbf.wendland_system(model.centres, model.support)
        t_fit, t_floor = statistics.median(fit_times), statistics.median(floor_times)
        rows.append({"centres": int(len(model.centres)), "fit_s": round(t_fit, 4),
                     "floor_s": round(t_floor, 5), "ratio_to_floor": round(t_fit / t_floor, 1),
                     "nonzeros_per_row": round(A.nnz / A.shape[0], 1),
                     "cg_iterations": int(model.iterations),
                     "max_residual": float(f"{model.residual:.2e}")})
    x = np.log([r["centres"] for r in rows])
    y = np.log([r["fit_s"] for r in rows])
    slope = float(np.polyfit(x, y, 1)[0])
    result = {
        "benchmark": "rbf_wendland_scaling",
        "surface": "ellipsoid (1.5, 1, 0.6), even samples, exact normals",
        "support": "3 x mean sample spacing",
        "repeat": args.repeat,
        "sizes": rows,
        "loglog_slope": round(slope, 3),
        "target": "close to linear (slope near 1)",
        "meets_target": slope < 1.3,
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
