#!/usr/bin/env python3
"""The paired rate table of scripts/rate_study.sh (README "c and phi on the small sample").

    python3 scripts/rate_study_summary.py [docs/rate_convergence_200_disks.csv]

Per quantity: the mean +- standard error of the mean at each rate, the paired difference
(default - slow, per seed) relative to the slow run's mean +- its standard error, the
per-seed sd of the difference, and the seeds that a 2 % resolution (standard error 1 %)
would need at that sd. Seeds with only one of the two rates are left out.
"""
import csv
import math
import os
import statistics
import sys

DEFAULT, SLOW = "0.05", "0.005"


def main(path):
    with open(path) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    by_seed = {}
    for r in rows:
        by_seed.setdefault(r["seed"], {})[r["strain_rate[1/s]"]] = r
    pairs = [v for v in by_seed.values() if DEFAULT in v and SLOW in v]
    n = len(pairs)
    if n < 2:
        sys.exit(f"{path}: {n} paired seed(s); at least 2 needed")
    print(f"{n} seeds, both rates ({path})")
    print("| quantity | default (pause 0.05 1/s) | ten times slower (0.005) | paired difference | "
          "per-seed sd of the difference | seeds for a 1 % standard error |")
    print("|---|---|---|---|---|---|")
    quantities = [q for q in rows[0].keys() if q not in ("seed", "strain_rate[1/s]", "steps")]
    for q in quantities:
        a = [float(p[DEFAULT][q]) for p in pairs]
        b = [float(p[SLOW][q]) for p in pairs]
        d = [x - y for x, y in zip(a, b)]
        mb = statistics.mean(b)
        se = lambda v: statistics.stdev(v) / math.sqrt(len(v))
        sd_rel = statistics.stdev(d) / abs(mb)
        print(f"| {q} | {statistics.mean(a):.6g} ± {se(a):.2g} | {mb:.6g} ± {se(b):.2g} | "
              f"{100 * statistics.mean(d) / mb:+.1f} ± {100 * se(d) / abs(mb):.1f} % | {100 * sd_rel:.1f} % | "
              f"{math.ceil((sd_rel / 0.01) ** 2)} |")
    steps = [int(p[SLOW]["steps"]) / int(p[DEFAULT]["steps"]) for p in pairs]
    print(f"slow / default shear steps: {statistics.mean(steps):.2f}")


if __name__ == "__main__":
    here = os.path.dirname(os.path.abspath(__file__))
    main(sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "docs", "rate_convergence_200_disks.csv"))
