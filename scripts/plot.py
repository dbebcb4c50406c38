#!/usr/bin/env python3
"""Turns a `mhbs biaxial` curve.csv into PNGs beside it:
stress_strain.png (t vs axial strain), volumetric_strain.png (dilation positive)
and intact_bonds.png (intact-bond percentage), one line per (sigma_w, sigma3').

usage: python3 scripts/plot.py out/biaxial/curve.csv
matplotlib is optional: without it the script says so and exits 0.
"""
import csv
import os
import sys


def read_curves(path):
    runs = {}
    with open(path) as f:
        rows = [line for line in f if not line.startswith("#")]
    reader = csv.reader(rows)
    header = next(reader)
    col = {name.split(" [")[0]: k for k, name in enumerate(header)}
    for row in reader:
        if not row:
            continue
        v = [float(x) if x not in ("", "null") else float("nan") for x in row]
        key = (v[col["sigma_w"]], v[col["sigma3"]])
        runs.setdefault(key, []).append(v)
    return col, runs


def main():
    if len(sys.argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    path = sys.argv[1]
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("plot.py: matplotlib not installed (MHBS_WITH_PLOTS=1 bash scripts/setup.sh); no plots",
              file=sys.stderr)
        return 0
    col, runs = read_curves(path)
    out = os.path.dirname(os.path.abspath(path))
    plots = [("stress_strain.png", "t", 1e-6, "deviator stress t = (σy − σx)/2 [MPa]"),
             ("volumetric_strain.png", "volumetric_strain", 100, "volumetric strain [%] (dilation +)"),
             ("intact_bonds.png", "intact_bond_fraction", 100, "intact bonds [%]")]
    for name, key, scale, label in plots:
        fig, ax = plt.subplots(figsize=(6, 4.5))
        for (sw, s3), rows in sorted(runs.items()):
            tag = ("σw = %g MPa, " % (sw / 1e6) if sw == sw else "host sand, ") + "σ3' = %g MPa" % (s3 / 1e6)
            ax.plot([100 * r[col["axial_strain"]] for r in rows], [scale * r[col[key]] for r in rows], label=tag)
        ax.set_xlabel("axial strain [%] (compression +)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(os.path.join(out, name), dpi=120)
        plt.close(fig)
        print("plot.py: wrote", os.path.join(out, name), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
