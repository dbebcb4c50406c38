#!/usr/bin/env python3
"""Write the `dem_campaign` preset of fit/macroscopic_laws.cpp from an `mhbs fit --json` summary.

    t=fit/data/dem_campaign.csv,fit/data/dem_campaign_seeds_4_9.csv,fit/data/dem_sweep_sigma3.csv
    mhbs fit --set fit/table=$t --set fit/free=t6 --json --output out/fit > out/fit.json
    python3 scripts/preset_from_fit.py out/fit.json fit/macroscopic_laws.cpp

Replaces the constants between `MacroLawConstants k;` and `k.E50_law = ...` of the
preset with every fitted constant (17 significant digits: the test
CampaignCli.DemCampaignPresetIsTheFitOfTheShippedCampaign compares them to 1e-6) and
the R² of each law as a comment; the given constants stay the defaults.
"""
import json
import re
import sys


def main(summary_path, source_path):
    with open(summary_path) as f:
        laws = json.load(f)["laws"]
    lines = []
    for key, law in laws.items():
        lines.append("      // %s: R^2 = %.3f over %d points" % (key, law["r2"], law["points"])
                     + ("" if law.get("r2_means") is None else
                        ", of the %d state means %.3f" % (law["states"], law["r2_means"])))
        for name, value in law["constants"].items():
            lines.append("      k.%s = %s;" % (name, repr(float(value))))
    # The surrogate's law per quantity: the best converged fit (highest R²) of the
    # forms that carry T and ρ (as surrogate_prm() in fit/law_fits.cpp chooses).
    best = {}
    for key, law in laws.items():
        q = law["quantity"]
        if law["converged"] and key not in ("eq8", "eq10a", "eq10b") and (q not in best or law["r2"] > laws[best[q]]["r2"]):
            best[q] = key
    choice = '      k.E50_law = "%s", k.c_law = "%s", k.phi_law = "%s"; // the best fits of each quantity\n' % (
        best["E50"], best["c"], best["phi"])
    with open(source_path) as f:
        text = f.read()
    text, found = re.subn(r"      k\.E50_law = [^\n]*\n", choice, text)
    if found != 1:
        sys.exit(source_path + ": the preset's `k.E50_law = ...` line not found once")
    pattern = re.compile(r"(      MacroLawConstants k;\n)(.*?)(      k\.E50_law = )", re.S)
    if len(pattern.findall(text)) != 1:
        sys.exit(source_path + ": the preset block (MacroLawConstants k; ... k.E50_law =) not found once")
    text = pattern.sub(lambda m: m.group(1) + "\n".join(lines) + "\n" + m.group(3), text)
    with open(source_path, "w") as f:
        f.write(text)
    print("preset_from_fit.py: %d laws written into %s (run scripts/format.sh)" % (len(laws), source_path),
          file=sys.stderr)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    main(sys.argv[1], sys.argv[2])
