#!/usr/bin/env python3
"""E50 against σ3' across the bond-survival transition: each seed's points of one state
(S_MH, σw) from campaign tables, and the E50 transition law of a laws preset through them.

    python3 scripts/plot_sweep.py OUT.png TABLE.csv [TABLE.csv ...] [--S 0.4 --sigma-w 10e6
        --preset dem_campaign --mhbs build/apps/mhbs]

The law comes from `mhbs surrogate` at 61 σ3' values (so the picture shows what the
surrogate computes, not a copy of the formula). matplotlib is optional: without it the
script says so and exits 0.
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("png")
    ap.add_argument("tables", nargs="+")
    ap.add_argument("--S", type=float, default=0.4)
    ap.add_argument("--sigma-w", type=float, default=10e6)
    ap.add_argument("--preset", default="dem_campaign")
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--mhbs", default=os.path.join(here, "..", "build", "apps", "mhbs"))
    a = ap.parse_args()
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("plot_sweep.py: matplotlib not available, no picture", file=sys.stderr)
        return 0
    sel = [r for t in a.tables for r in rows(t)
           if float(r["sigma_w[Pa]"]) == a.sigma_w and abs(float(r["S_MH[-]"]) - a.S) < 0.005]
    if not sel:
        sys.exit("plot_sweep.py: no rows at S_MH %g, sigma_w %g Pa" % (a.S, a.sigma_w))
    S_mean = sum(float(r["S_MH[-]"]) for r in sel) / len(sel)
    s3 = sorted({float(r["sigma3[Pa]"]) for r in sel})
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for seed in sorted({r["seed[-]"] for r in sel}, key=int):
        pts = sorted((float(r["sigma3[Pa]"]), float(r["E50[Pa]"])) for r in sel if r["seed[-]"] == seed)
        ax.plot([p[0] / 1e6 for p in pts], [p[1] / 1e9 for p in pts], "o-", lw=0.6, ms=4, label="seed " + seed)
    grid = [s3[0] + (s3[-1] - s3[0]) * i / 60 for i in range(61)]
    law = []
    with tempfile.TemporaryDirectory() as tmp:
        for i, x in enumerate(grid):
            out = subprocess.run([a.mhbs, "surrogate", "--set", "laws/preset=" + a.preset, "--set",
                                  "state/sigma_w=%r" % a.sigma_w, "--set", "state/S_MH=%r" % S_mean, "--set",
                                  "state/sigma3=%r" % x, "--json", "--output", os.path.join(tmp, str(i))],
                                 capture_output=True, text=True, check=True)
            law.append(json.loads(out.stdout)["E50"])
    ax.plot([x / 1e6 for x in grid], [v / 1e9 for v in law], "k-", lw=1.5,
            label="E50 transition law (%s preset)" % a.preset)
    ax.set_xlabel("σ3' [MPa]")
    ax.set_ylabel("E50 [GPa]")
    ax.set_title("E50 across the bond-survival transition (S_MH %.2f, σw %g MPa)" % (a.S, a.sigma_w / 1e6),
                 fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.png, dpi=120)
    print("plot_sweep.py: " + a.png, file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
