#!/usr/bin/env bash
# The README's demo command: install dependencies, build, run the main demo:
# the hydrate and surrogate laws over the paper's backpressure range, then the
# surrogate-vs-DEM speed-vs-error comparison of the FE2 wellbore
# (`mhbs compare examples/compare_demo.prm`: closed form, paper and fitted
# surrogates, adaptive at three thresholds, full DEM; <= 5 minutes on 2 cores)
# and its pictures (front.png, profiles.png, maps.png).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh"
bash "$root/scripts/build.sh"
mhbs="${MHBS_BUILD_DIR:-$root/build}/apps/mhbs"
out="${1:-$root/out/demo}"
value() { awk -v k="\"$1\":" '$1 == k { gsub(",", "", $2); print $2; exit }'; }
echo
echo "Hydrate bond and Mohr-Coulomb surrogate over the paper's backpressure range"
echo "(T = 1 degC, rho = 900 kg/m^3, S_MH = 0.4, sigma3' = 1 MPa; paper Eqs 5, 12, 14, 16)"
printf '%10s %10s %12s %12s %12s %10s %9s %8s\n' "sigma_w" "P_eq" "E_MH" "sigma_cMH" "sigma_tMH" "E50" "c" "phi"
printf '%10s %10s %12s %12s %12s %10s %9s %8s\n' "[MPa]" "[MPa]" "[MPa]" "[MPa]" "[MPa]" "[MPa]" "[MPa]" "[deg]"
for sw in 5 10 15 20; do
  h=$("$mhbs" hydrate --set state/sigma_w=${sw}e6 --json --output "$out/hydrate_$sw")
  s=$("$mhbs" surrogate --set state/sigma_w=${sw}e6 --json --output "$out/surrogate_$sw")
  awk -v sw="$sw" -v peq="$(value P_eq <<<"$h")" -v e="$(value E_MH <<<"$h")" \
      -v sc="$(value sigma_c <<<"$h")" -v st="$(value sigma_t <<<"$h")" \
      -v e50="$(value E50 <<<"$s")" -v c="$(value c <<<"$s")" -v phi="$(value phi <<<"$s")" \
      'BEGIN { printf "%10.1f %10.2f %12.1f %12.2f %12.2f %10.1f %9.3f %8.2f\n",
               sw, peq/1e6, e/1e6, sc/1e6, st/1e6, e50/1e6, c/1e6, phi }'
done
echo
cd "$root" # the example paths below are relative to the checkout
# A second demo: remove the pictures the first one drew (plot_compare.py's, not
# mhbs's files, so the output policy would keep the directory and refuse).
rm -f "$out/compare/front.png" "$out/compare/profiles.png" "$out/compare/maps.png"
"$mhbs" compare examples/compare_demo.prm --output "$out/compare"
py=/usr/bin/python3 # Debian's python3-matplotlib belongs to the system interpreter
[[ -x "$py" ]] || py=python3
"$py" scripts/plot_compare.py "$out/compare"
echo "Each run's summary.json is under $out/; the comparison table is $out/compare/comparison.{csv,md}."
