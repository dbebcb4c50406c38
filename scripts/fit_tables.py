#!/usr/bin/env python3
"""The README's campaign tables (Markdown) from a campaign_stats.csv and an `mhbs fit --json` summary.

    python3 scripts/fit_tables.py fit/data/dem_campaign_stats.csv out/fit.json

Prints three tables: c and φ per (S_MH, σw), E50 and peak t per state (mean ± sample sd
over the seeds), and every law with its constants ± standard error, R² on the points,
R² of the state means (in brackets what a law right in the mean reaches with these
seeds) and the lack-of-fit p. Per quantity (E50, c, φ) the paper's laws first.
"""
import csv
import json
import sys


def read_stats(path):
    with open(path) as f:
        rows = list(csv.reader(line for line in f if not line.startswith("#")))
    names = [h.split("[")[0] for h in rows[0]]
    return [dict(zip(names, map(float, r))) for r in rows[1:] if r]


def pm(mean, sd, scale, digits=2):
    return "%.*f ± %.*f" % (digits, mean / scale, digits, sd / scale)


def number(v):
    a = abs(v)
    if a != 0 and (a >= 1e5 or a < 1e-3):
        return "%.3g" % v
    return "%.4g" % v


def main(stats_path, fit_path):
    stats = read_stats(stats_path)
    saturations = sorted({r["S_MH_target"] for r in stats})
    sigma_ws = sorted({r["sigma_w"] for r in stats})
    sigma3s = sorted({r["sigma3"] for r in stats})
    at = {(r["S_MH_target"], r["sigma_w"], r["sigma3"]): r for r in stats}
    n = sorted({int(r["n"]) for r in stats})
    print("seeds per state: %s\n" % ", ".join(map(str, n)))
    ws = " / ".join("%g" % (w / 1e6) for w in sigma_ws)
    print("| S_MH | c [MPa], σw = %s MPa | φ [°] |" % ws)
    print("|---|---|---|")
    for S in saturations:
        rows = [at[(S, w, sigma3s[0])] for w in sigma_ws]
        print("| %g | %s | %s |" % (S, " / ".join(pm(r["c_mean"], r["c_sd"], 1e6) for r in rows),
                                    " / ".join(pm(r["phi_mean"], r["phi_sd"], 1, 1) for r in rows)))
    print()
    s3 = " / ".join("%g" % (s / 1e6) for s in sigma3s)
    print("| S_MH | σw [MPa] | E50 [GPa], σ3' = %s MPa | peak t [MPa] |" % s3)
    print("|---|---|---|---|")
    for S in saturations:
        for w in sigma_ws:
            rows = [at[(S, w, s)] for s in sigma3s]
            print("| %g | %g | %s | %s |" % (S, w / 1e6, " / ".join(pm(r["E50_mean"], r["E50_sd"], 1e9) for r in rows),
                                             " / ".join(pm(r["peak_t_mean"], r["peak_t_sd"], 1e6) for r in rows)))
    print()
    with open(fit_path) as f:
        laws = json.load(f)["laws"]
    print("| law | form | constants ± standard error | R² (points) | R² of the state means (a right law: ~) "
          "| lack of fit p |")
    print("|---|---|---|---|---|---|")
    quantities = ("E50", "c", "phi")
    digits = lambda k: int("".join(ch for ch in k if ch.isdigit()) or 0)  # eq8 before eq12
    order = sorted(laws, key=lambda k: (quantities.index(laws[k]["quantity"]), not laws[k].get("paper_form", False),
                                        digits(k), k))
    for key in order:
        law = laws[key]
        constants = ", ".join("%s = %s ± %.2g" % (name, number(v), law["standard_errors"][name])
                              for name, v in law["constants"].items())
        means = "–" if law.get("r2_means") is None else "%.3f (%.3f)" % (law["r2_means"], law["r2_means_expected"])
        p = "–" if law.get("lack_of_fit") is None else "%.2g" % law["lack_of_fit"]["p"]
        print("| %s | %s | %s | %.3f | %s | %s |" % (key, "paper" if law.get("paper_form") else "alternative", constants,
                                                     law["r2"], means, p))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: fit_tables.py campaign_stats.csv fit.json")
    main(sys.argv[1], sys.argv[2])
