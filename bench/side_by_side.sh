#!/usr/bin/env bash
# The engine beside LAMMPS on one pinned core, interleaved (not a test).
#
#   bench/side_by_side.sh [--sizes 400,2000,10000,50000] [--series 3] [--core 0]
#                         [--modes periodic,unbonded,bonded] [--out build/side_by_side]
#                         [--threads 1|2]
#
# For each size the engine's workloads are prepared once (bench/dem_throughput);
# then, for every series, LAMMPS runs ../shared/peers/lammps/bench.in on the
# matching packing (gran/hooke/history, the same shear strain per step) and the
# engine times each workload (3 repeats), all on the same core. Packings are
# generated once with the peer's gen.in (untimed) into --out. Writes
# lammps.csv (parse_log.py rows), engine.txt, and prints the table of
# bench/side_by_side.py (best and median over the series, engine/LAMMPS ratio
# per series). --threads 2: both cores (--core is then ignored), LAMMPS on two MPI
# ranks, the engine on two threads. Needs `lmp` (Debian package lammps;
# scripts/setup.sh --bench).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
sizes=400,2000,10000,50000 series=3 core=0 modes=periodic,unbonded,bonded threads=1
out=$root/build/side_by_side peer=$root/../shared/peers/lammps
bin=${MHBS_BUILD_DIR:-$root/build}/bench/dem_throughput
while [ $# -gt 0 ]; do
  case $1 in
    --sizes) sizes=$2 ;; --series) series=$2 ;; --core) core=$2 ;; --modes) modes=$2 ;;
    --out) out=$2 ;; --peer) peer=$2 ;; --threads) threads=$2 ;;
    *) echo "side_by_side.sh: unknown option '$1' (allowed: --sizes --series --core --modes --out --peer --threads)" >&2; exit 2 ;;
  esac
  shift 2
done
command -v lmp >/dev/null || { echo "side_by_side.sh: no 'lmp' on PATH (scripts/setup.sh --bench installs LAMMPS)" >&2; exit 2; }
[ -x "$bin" ] || { echo "side_by_side.sh: $bin not built (bash scripts/build.sh)" >&2; exit 2; }
[ -f "$peer/bench.in" ] || { echo "side_by_side.sh: no $peer/bench.in" >&2; exit 2; }
case $threads in
  1) cpus=$core lmp_run="lmp" ;;
  2) cpus=0,1 lmp_run="mpirun --allow-run-as-root --bind-to none -np 2 lmp" ;;
  *) echo "side_by_side.sh: --threads $threads (allowed: 1, 2)" >&2; exit 2 ;;
esac
mkdir -p "$out"
cp "$peer/bench.in" "$peer/gen.in" "$peer/parse_log.py" "$out/"
cd "$out"

# Grid and relaxation of the peer's packings (its README; 400 disks: 20 x 20).
grid() { case $1 in 400) echo "20 20 4444 6000" ;; 2000) echo "50 40 1111 6000" ;;
  10000) echo "100 100 2222 10000" ;; 50000) echo "250 200 5555 10000" ;;
  *) echo "side_by_side.sh: no peer packing for $1 disks (allowed: 400, 2000, 10000, 50000)" >&2; exit 2 ;; esac; }
# Timed steps: ~5-10 s per run on one core.
lmp_steps() { case $1 in 400) echo 100000 ;; 2000) echo 20000 ;; 10000) echo 4000 ;; *) echo 800 ;; esac; }
eng_steps() { case $1 in 400) echo 20000 ;; 2000) echo 5000 ;; 10000) echo 1000 ;; *) echo 200 ;; esac; }

for n in ${sizes//,/ }; do
  read -r nx ny seed nrelax <<<"$(grid "$n")"
  if [ ! -s "pack_$n.data" ]; then
    echo "generating pack_$n.data (LAMMPS gen.in, untimed)" >&2
    taskset -c "$core" lmp -in gen.in -var NX "$nx" -var NY "$ny" -var seed "$seed" -var nrelax "$nrelax" \
      -var out "pack_$n.data.tmp" -screen none -log "gen_$n.log"
    mv "pack_$n.data.tmp" "pack_$n.data"
  fi
done

tag=""; [ "$threads" = 2 ] && tag=_2
: > "lammps$tag.csv"
: > "engine$tag.txt"
for n in ${sizes//,/ }; do
  # The peer's run as the engine's --between command: same core (inherited affinity).
  between="$lmp_run -in bench.in -var data pack_$n.data -var steps $(lmp_steps "$n") -log lmp${tag}_$n.log -screen none && python3 parse_log.py lmp${tag}_$n.log $n $threads 1 >> lammps$tag.csv"
  taskset -c "$cpus" "$bin" --sizes "$n" --modes "$modes" --threads "$threads" --steps "$(eng_steps "$n")" --repeat 3 \
    --series "$series" --between "$between" | tee -a "engine$tag.txt"
done
python3 "$here/side_by_side.py" "lammps$tag.csv" "engine$tag.txt" "$threads"
