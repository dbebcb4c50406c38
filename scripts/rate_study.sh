#!/bin/bash
# The rate effect on c, phi, peak t and E50, paired per seed (README "c and phi on the
# small sample"): each seed's 200-disk sample at the default loading (pause at breaks,
# 0.05 1/s) and ten times slower (0.005 1/s), one row per run appended to the CSV.
# Seeds already in the CSV are skipped, so the study grows across runs and machines;
# several copies with disjoint seed ranges may append at once (flock).
#   bash scripts/rate_study.sh FIRST LAST [CSV]        e.g. 32 60 (one core each copy)
#   python3 scripts/rate_study_summary.py [CSV]        the paired table
set -euo pipefail
first=${1:?first seed}; last=${2:?last seed}
here=$(cd "$(dirname "$0")/.." && pwd)
csv=${3:-$here/docs/rate_convergence_200_disks.csv}
mhbs=${MHBS:-$here/build/apps/mhbs}
work=${RATE_STUDY_DIR:-$here/out/rate_study}
mkdir -p "$work"
for seed in $(seq "$first" "$last"); do
  if grep -q "^$seed,0.005," "$csv" && grep -q "^$seed,0.05," "$csv"; then continue; fi
  for r in 0.05 0.005; do
    out=$work/rate_${r}_$seed
    rm -rf "$out"
    "$mhbs" biaxial --set sample/particles=200 --set sample/seed=$seed --set test/sigma_w_values=10e6 \
      --set test/sigma3_values=1e6,2e6,3e6 --set test/max_strain=0.025 --set output/snapshot_strains= \
      --set test/strain_rate=$r --json --output "$out" > "$out.json" 2> "$out.log"
  done
  row=$(python3 - "$work" "$seed" <<'PY'
import json, sys
work, seed = sys.argv[1], sys.argv[2]
for r in ("0.05", "0.005"):
    j = json.load(open(f"{work}/rate_{r}_{seed}.json"))
    runs = sorted(j["runs"], key=lambda x: x["sigma3"])
    # steps: of the three runs, as the first 31 seeds were recorded
    vals = [j["c"], j["phi"]] + [x["peak_t_step"] for x in runs] + [x["E50"] for x in runs] + \
        [sum(x["steps"] for x in runs)]
    print(",".join([seed, r] + [repr(float(v)) if i < 8 else str(int(v)) for i, v in enumerate(vals)]))
PY
)
  flock "$csv" -c "printf '%s\n' \"$row\" >> \"$csv\""
  echo "seed $seed done"
done
