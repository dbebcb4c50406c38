#!/usr/bin/env python3
"""Turns mhbs CSV output into PNGs beside it.

- `mhbs biaxial` curve.csv: stress_strain.png (t vs axial strain), volumetric_strain.png
  (dilation positive) and intact_bonds.png (intact-bond percentage), one line per
  (sigma_w, sigma3').
- `mhbs wellbore` profile.csv: profile.png (effective σr, σθ, σz along θ = 0 with the
  plastic zone shaded); wall.csv: wall.png (closure vs mud pressure).

usage: python3 scripts/plot.py out/biaxial/curve.csv | out/wellbore/profile.csv | out/wellbore/wall.csv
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


def read_table(path):
    """Rows of a CSV with '#' comments and a 'name[unit]' header, as dicts of floats."""
    with open(path) as f:
        rows = [line for line in f if not line.startswith("#")]
    reader = csv.reader(rows)
    header = [h.split("[")[0] for h in next(reader)]
    return [dict(zip(header, map(float, r))) for r in reader if r]


def save(fig, plt, out, name):
    fig.tight_layout()
    fig.savefig(os.path.join(out, name), dpi=120)
    plt.close(fig)
    print("plot.py: wrote", os.path.join(out, name), file=sys.stderr)


def plot_wellbore(path, plt):
    rows = read_table(path)
    out = os.path.dirname(os.path.abspath(path))
    fig, ax = plt.subplots(figsize=(6, 4.5))
    if os.path.basename(path).startswith("profile"):
        line = [r for r in rows if r["line"] == 0]
        r = [p["r"] for p in line]
        plastic = [p["r"] for p in line if p["yielding"] > 0]
        if plastic:
            ax.axvspan(min(r), max(plastic), color="0.9", label="plastic zone")
        for key, label in (("sigma_r", "σr'"), ("sigma_theta", "σθ'"), ("sigma_z", "σz'")):
            ax.plot(r, [p[key] / 1e6 for p in line], label=label)
        ax.set_xscale("log")
        ax.set_xlabel("r [m] (θ = 0)")
        ax.set_ylabel("effective stress [MPa] (compression +)")
        name = "profile.png"
    else:
        ax.plot([p["mud_pressure"] / 1e6 for p in rows], [1e3 * p["closure_mean"] for p in rows], "o-")
        ax.invert_xaxis()
        ax.set_xlabel("mud pressure [MPa] (drawdown →)")
        ax.set_ylabel("wall closure [mm]")
        name = "wall.png"
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend()
    save(fig, plt, out, name)
    return 0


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
    if os.path.basename(path).startswith(("profile", "wall")):
        return plot_wellbore(path, plt)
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
        save(fig, plt, out, name)
    return 0


if __name__ == "__main__":
    sys.exit(main())
