#!/usr/bin/env python3
"""Merge campaign_stats.csv files of campaigns over different seeds of the same states.

    python3 scripts/merge_campaign_stats.py a/campaign_stats.csv b/campaign_stats.csv > merged.csv

Each row of a campaign_stats.csv is one state (S_MH target, sigma_w, sigma3) with the
number of seeds n and, per quantity, the mean and the sample standard deviation over
them. Two groups combine exactly (no per-seed values needed):
    n = n1 + n2,  mean = (n1 m1 + n2 m2) / n,
    (n - 1) sd^2 = (n1 - 1) sd1^2 + (n2 - 1) sd2^2 + n1 n2 / n (m1 - m2)^2.
A state missing from one file keeps the other's values; the seeds must differ (the
script cannot check that: the files hold no seeds).
"""
import csv
import math
import sys

QUANTITIES = ("E50", "peak_t", "c", "phi")


def read(path):
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    reader = csv.reader(lines)
    header = next(reader)
    names = [h.split("[")[0] for h in header]
    return header, [dict(zip(names, map(float, row))) for row in reader if row]


def combine(a, b):
    n1, n2 = a["n"], b["n"]
    n = n1 + n2
    out = {"S_MH_target": a["S_MH_target"], "sigma_w": a["sigma_w"], "sigma3": a["sigma3"], "n": n,
           "S_MH_mean": (n1 * a["S_MH_mean"] + n2 * b["S_MH_mean"]) / n}
    for q in QUANTITIES:
        m1, m2 = a[q + "_mean"], b[q + "_mean"]
        s1 = a[q + "_sd"] if n1 >= 2 else 0.0
        s2 = b[q + "_sd"] if n2 >= 2 else 0.0
        mean = (n1 * m1 + n2 * m2) / n
        ss = (n1 - 1) * s1 * s1 + (n2 - 1) * s2 * s2 + n1 * n2 / n * (m1 - m2) ** 2
        out[q + "_mean"], out[q + "_sd"] = mean, math.sqrt(ss / (n - 1)) if n >= 2 else float("nan")
    return out


def main(paths):
    if len(paths) < 2:
        sys.exit("usage: merge_campaign_stats.py A/campaign_stats.csv B/campaign_stats.csv [...]")
    header, merged = read(paths[0])
    key = lambda r: (r["S_MH_target"], r["sigma_w"], r["sigma3"])
    order = [key(r) for r in merged]
    states = {key(r): r for r in merged}
    for path in paths[1:]:
        h, rows = read(path)
        if h != header:
            sys.exit(f"{path}: header differs from {paths[0]}'s")
        for r in rows:
            k = key(r)
            if k in states:
                states[k] = combine(states[k], r)
            else:
                states[k] = r
                order.append(k)
    names = [h.split("[")[0] for h in header]
    print("# mhbs campaign: scatter over the seeds per state (sd: sample standard deviation, n: seeds); "
          "merged by scripts/merge_campaign_stats.py from " + ", ".join(paths))
    print(",".join(header))
    for k in order:
        r = states[k]
        print(",".join(str(int(r[c])) if c == "n" else f"{r[c]:.10g}" for c in names))


if __name__ == "__main__":
    main(sys.argv[1:])
