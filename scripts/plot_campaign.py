#!/usr/bin/env python3
"""Pictures of an `mhbs campaign` output directory: each fitted law against the
campaign's points, the points with their seed scatter as error bars.

- c_sigma_w.png:   c (mean ± sd over the seeds) vs σw per S_MH, Eqs 10a and 14 (and
                   the alternative forms the campaign fitted);
- phi_sigma_w.png: φ likewise, Eqs 10b and 16;
- E50_sigma_w.png: E50 vs σw per S_MH, one panel per σ3', Eqs 8 and 12.

usage: python3 scripts/plot_campaign.py out/campaign
Reads campaign_stats.csv, law_curves.csv and summary.json (R² of each law).
matplotlib is optional: without it the script says so and exits 0.
"""
import csv
import json
import math
import os
import sys


def read_table(path):
    with open(path) as f:
        rows = [line for line in f if not line.startswith("#")]
    reader = csv.reader(rows)
    header = [h.split("[")[0] for h in next(reader)]
    out = []
    for row in reader:
        if row:
            out.append({h: (float(v) if h != "law" and h != "quantity" else v) for h, v in zip(header, row)})
    return out


def main(directory):
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("plot_campaign.py: matplotlib not available, no pictures", file=sys.stderr)
        return 0
    stats = read_table(os.path.join(directory, "campaign_stats.csv"))
    curves = read_table(os.path.join(directory, "law_curves.csv"))
    with open(os.path.join(directory, "summary.json")) as f:
        laws = json.load(f).get("laws", {})
    saturations = sorted({r["S_MH_target"] for r in stats})
    sigma3s = sorted({r["sigma3"] for r in stats})
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    styles = ["-", "--", ":", "-."]

    def law_lines(ax, quantity, scale, sigma3):
        keys = [k for k, v in laws.items() if v.get("quantity") == quantity]
        for j, key in enumerate(sorted(keys)):
            for i, S in enumerate(saturations):
                S_mean = next(r["S_MH_mean"] for r in stats if r["S_MH_target"] == S)
                pts = [r for r in curves if r["law"] == key and abs(r["S_MH"] - S_mean) < 1e-9 and r["sigma3"] == sigma3]
                if not pts:
                    continue
                law = laws[key]
                label = None
                if i == 0:
                    label = "%s (R² %.2f" % (key, law["r2"])
                    if law.get("r2_means") is not None:  # against the state means and the seed scatter
                        label += ", of the means %.2f, lack of fit p %.2g" % (law["r2_means"], law["lack_of_fit"]["p"])
                    label += ")"
                ax.plot([p["sigma_w"] / 1e6 for p in pts], [p["value"] / scale for p in pts],
                        styles[j % len(styles)], color=colours[i % len(colours)], lw=1, label=label)

    def points(ax, column, scale, sigma3):
        for i, S in enumerate(saturations):
            rows = [r for r in stats if r["S_MH_target"] == S and r["sigma3"] == sigma3]
            sd = [0 if math.isnan(r[column + "_sd"]) else r[column + "_sd"] / scale for r in rows]
            ax.errorbar([r["sigma_w"] / 1e6 for r in rows], [r[column + "_mean"] / scale for r in rows], yerr=sd,
                        fmt="o", color=colours[i % len(colours)], capsize=3,
                        label="S_MH %.2f (n = %d)" % (S, int(rows[0]["n"])) if rows else None)

    for quantity, column, scale, unit, name in (("c", "c", 1e6, "c [MPa]", "c_sigma_w.png"),
                                                ("phi", "phi", 1.0, "φ [°]", "phi_sigma_w.png")):
        fig, ax = plt.subplots(figsize=(6.4, 4.6))
        points(ax, column, scale, sigma3s[0])  # c, φ: one per peak line, repeated on every σ3' row
        law_lines(ax, quantity, scale, sigma3s[0])
        ax.set_xlabel("σw [MPa]")
        ax.set_ylabel(unit)
        ax.set_title("%s from the peak t–s lines (mean ± sd over the seeds)" % quantity)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(directory, name), dpi=120)
        plt.close(fig)

    fig, axes = plt.subplots(1, len(sigma3s), figsize=(4.2 * len(sigma3s), 4.2), squeeze=False)
    for ax, s3 in zip(axes[0], sigma3s):
        points(ax, "E50", 1e9, s3)
        law_lines(ax, "E50", 1e9, s3)
        ax.set_title("σ3' = %g MPa" % (s3 / 1e6))
        ax.set_xlabel("σw [MPa]")
        ax.set_ylabel("E50 [GPa]")
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "E50_sigma_w.png"), dpi=120)
    plt.close(fig)
    print("plot_campaign.py: c_sigma_w.png, phi_sigma_w.png, E50_sigma_w.png in " + directory, file=sys.stderr)
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1]))
