#!/usr/bin/env python3
"""Pictures of an `mhbs compare` output directory (matplotlib, no display needed).

  python3 scripts/plot_compare.py OUT [--zoom 6]

writes into OUT:
  front.png     error of the wall closure against wall time, one marker per
                variant, log axes (the speed-error front)
  profiles.png  radial and hoop effective stress along theta = 0 of every variant
  maps.png      per cell: the model in use (adaptive variants, full DEM) and the
                intact-bond fraction of the DEM points, around the well
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        rows = [line for line in f if not line.startswith("#")]
    reader = csv.DictReader(rows)
    return [{k.split("[")[0]: v for k, v in row.items()} for row in reader]


def number(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return math.nan


def directory_of(variant):
    return variant.replace("/", "-").replace(":", "_")


def main():
    if len(sys.argv) < 2:
        sys.exit("usage: plot_compare.py OUT [--zoom R/a]")
    out = sys.argv[1]
    zoom = float(sys.argv[sys.argv.index("--zoom") + 1]) if "--zoom" in sys.argv else 6.0
    table = read_csv(os.path.join(out, "comparison.csv"))
    written = []

    # The speed-error front.
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for row in table:
        if not row.get("status", "ok").startswith("ok"):
            continue  # a variant that found no equilibrium: in the table, not on the front
        t, e = number(row["wall_time"]), number(row["error_wall_displacement"])
        if not (t > 0):
            t = 1e-4  # the closed form: no measurable time
        marker = {"closed_form": "*", "mohr_coulomb": "s", "adaptive": "o", "dem_rve": "D", "elastic": "^"}.get(
            row["model"], "x")
        if e > 0:
            ax.loglog(t, e, marker, markersize=9, label=row["variant"])
        else:
            ax.loglog(t, 1e-6, marker, markersize=9, label=row["variant"] + " (reference)")
    ax.set_xlabel("wall time [s]")
    ax.set_ylabel("relative error of the wall closure [-]")
    ax.set_title("speed against error")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "front.png"), dpi=120)
    written.append("front.png")
    plt.close(fig)

    # Stress profiles along theta = 0.
    profiles = {}
    for row in read_csv(os.path.join(out, "profiles.csv")):
        profiles.setdefault(row["variant"], []).append(
            (number(row["r"]), number(row["sigma_r"]) / 1e6, number(row["sigma_theta"]) / 1e6))
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), sharex=True)
    a = min(p[0] for pts in profiles.values() for p in pts) if profiles else 1.0
    for name, pts in profiles.items():
        pts.sort()
        r = [p[0] for p in pts if p[0] <= zoom * a]
        axes[0].plot(r, [p[1] for p in pts][: len(r)], ".-", label=name, markersize=3)
        axes[1].plot(r, [p[2] for p in pts][: len(r)], ".-", label=name, markersize=3)
    axes[0].set_ylabel("radial effective stress [MPa]")
    axes[1].set_ylabel("hoop effective stress [MPa]")
    for ax in axes:
        ax.set_xlabel("r [m] (theta = 0)")
        ax.grid(True, alpha=0.3)
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "profiles.png"), dpi=120)
    written.append("profiles.png")
    plt.close(fig)

    # Maps: model in use and intact-bond fraction per cell.
    maps = []
    for row in table:
        path = os.path.join(out, directory_of(row["variant"]), "cells.csv")
        if row["model"] in ("adaptive", "dem_rve") and os.path.exists(path):
            maps.append((row["variant"], read_csv(path)))
    if maps:
        fig, axes = plt.subplots(2, len(maps), figsize=(3.6 * len(maps), 6.6), squeeze=False)
        for k, (name, cells) in enumerate(maps):
            x = [number(c["x"]) for c in cells]
            y = [number(c["y"]) for c in cells]
            keep = [i for i in range(len(x)) if math.hypot(x[i], y[i]) <= zoom * a]
            model = [number(cells[i]["material_model"]) for i in keep]
            intact = [number(cells[i]["intact_bond_fraction"]) for i in keep]
            xs, ys = [x[i] for i in keep], [y[i] for i in keep]
            top = axes[0][k].scatter(xs, ys, c=[1.0 if m == 2 or m == 3 else 0.0 for m in model],
                                     cmap="coolwarm", vmin=0, vmax=1, s=40, marker="s")
            dem = sum(1 for m in model if m >= 2)
            axes[0][k].set_title("%s\nDEM cells (red): %d" % (name, dem), fontsize=8)
            cmap = plt.get_cmap("viridis").copy()
            cmap.set_under("lightgrey")  # cells without DEM points
            bottom = axes[1][k].scatter(xs, ys, c=[v if math.isfinite(v) else -1.0 for v in intact], cmap=cmap,
                                        vmin=0, vmax=1, s=40, marker="s")
            axes[1][k].set_title("intact-bond fraction (grey: surrogate)", fontsize=8)
            for ax in (axes[0][k], axes[1][k]):
                ax.set_aspect("equal")
                ax.add_patch(plt.Circle((0, 0), a, color="k", fill=False))
                ax.tick_params(labelsize=6)
        fig.colorbar(bottom, ax=list(axes[1]), shrink=0.8)
        del top
        fig.savefig(os.path.join(out, "maps.png"), dpi=120)
        written.append("maps.png")
        plt.close(fig)
    print("plot_compare: wrote " + ", ".join(os.path.join(out, w) for w in written))


if __name__ == "__main__":
    main()
