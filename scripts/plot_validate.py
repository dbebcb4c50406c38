#!/usr/bin/env python3
"""Pictures of an `mhbs validate` output directory, written beside its files.

- curves.png: t and the volumetric strain (dilation positive) against the axial
  strain, per sample kind and size the mean over the seeds with a band of ± one
  sample standard deviation (the seed scatter), the walled test in black.
- measures.png: each measure of validation.csv against the RVE size, mean ± 2
  standard errors, beside the walled test's mean and its ± 2 standard-error band.

usage: python3 scripts/plot_validate.py out/validate
matplotlib is optional: without it the script says so and exits 0.
"""
import csv
import math
import os
import sys


def rows_of(path):
    """The rows of a CSV file with '#' comments as dicts, keyed by the column names without units."""
    with open(path) as f:
        reader = csv.DictReader(line for line in f if not line.startswith("#"))
        return [{k.split(" [")[0]: v for k, v in row.items()} for row in reader]


def num(x):
    try:
        return float(x)
    except ValueError:
        return float("nan")


def mean_band(curves, column):
    """Per curve-point index: the axial strain, mean and sd of `column` over the seeds."""
    n = min(len(c) for c in curves)
    out = []
    for k in range(n):
        e = sum(num(c[k]["axial_strain"]) for c in curves) / len(curves)
        v = [num(c[k][column]) for c in curves]
        m = sum(v) / len(v)
        sd = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else 0.0
        out.append((e, m, sd))
    return out


def plot_curves(plt, directory):
    groups = {}
    for r in rows_of(os.path.join(directory, "curves.csv")):
        key = (r["sample"], int(r["particles"]))
        groups.setdefault(key, {}).setdefault(r["seed"], []).append(r)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for (kind, n), seeds in sorted(groups.items(), key=lambda g: (g[0][0] == "rve", g[0][1])):
        label = "walled, %d disks" % n if kind == "walled" else "RVE, %d disks" % n
        style = {"color": "k", "lw": 2} if kind == "walled" else {}
        for ax, column, scale in ((axes[0], "t", 1e-6), (axes[1], "volumetric_strain", 100)):
            band = mean_band(list(seeds.values()), column)
            e = [100 * b[0] for b in band]
            m = [scale * b[1] for b in band]
            lo = [scale * (b[1] - b[2]) for b in band]
            hi = [scale * (b[1] + b[2]) for b in band]
            line, = ax.plot(e, m, label=label, **style)
            ax.fill_between(e, lo, hi, color=line.get_color(), alpha=0.2)
    axes[0].set_ylabel("t [MPa]")
    axes[1].set_ylabel("volumetric strain [%] (dilation +)")
    for ax in axes:
        ax.set_xlabel("axial strain [%]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("mhbs validate: mean over the seeds, band ± 1 sd")
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "curves.png"), dpi=120)


MEASURES = [("peak_t", "peak t [MPa]", 1e-6), ("axial_strain_at_peak", "axial strain at peak [%]", 100),
            ("E50", "E50 [GPa]", 1e-9), ("dilatancy_angle", "dilatancy angle [deg]", 1),
            ("residual_t", "residual t [MPa]", 1e-6),
            ("intact_bond_fraction_at_peak", "intact bonds at peak [-]", 1)]


def plot_measures(plt, directory):
    rows = rows_of(os.path.join(directory, "validation.csv"))
    fig, axes = plt.subplots(2, 3, figsize=(12, 6.5))
    for ax, (name, label, scale) in zip(axes.flat, MEASURES):
        mine = [r for r in rows if r["quantity"] == name]
        for r in mine:
            if r["sample"] == "walled":
                m, se = scale * num(r["mean"]), scale * num(r["standard_error"])
                ax.axhline(m, color="k", lw=1.5, label="walled, %s disks" % r["particles"])
                if math.isfinite(se):
                    ax.axhspan(m - 2 * se, m + 2 * se, color="k", alpha=0.12)
        rve = [r for r in mine if r["sample"] == "rve"]
        x = [int(r["particles"]) for r in rve]
        y = [scale * num(r["mean"]) for r in rve]
        err = [2 * scale * num(r["standard_error"]) if math.isfinite(num(r["standard_error"])) else 0 for r in rve]
        ax.errorbar(x, y, yerr=err, fmt="o-", capsize=4, label="periodic RVE (± 2 se)")
        for xi, yi, r in zip(x, y, rve):
            ax.annotate(r["agrees"], (xi, yi), textcoords="offset points", xytext=(4, 6), fontsize=7)
        ax.set_xscale("log")
        ax.set_xlabel("RVE disks")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes.flat[0].legend(fontsize=7)
    fig.suptitle("mhbs validate: each measure against the RVE size (agrees: |d| <= 2 se of d)")
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "measures.png"), dpi=120)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("plot_validate.py: matplotlib not installed, no pictures", file=sys.stderr)
        return
    plot_curves(plt, sys.argv[1])
    plot_measures(plt, sys.argv[1])
    print("plot_validate.py: curves.png, measures.png in " + sys.argv[1], file=sys.stderr)


if __name__ == "__main__":
    main()
