#!/usr/bin/env python3
"""Table of bench/side_by_side.sh: LAMMPS (lammps.csv, parse_log.py rows, in run
order) beside the engine (engine.txt, dem_throughput lines with their series
number). The k-th LAMMPS row of a size ran just before the engine's series k of
that size, on the same core, so engine/LAMMPS is a ratio within one series."""
import statistics as st
import sys

lmp_csv, eng_txt = sys.argv[1], sys.argv[2]
threads = sys.argv[3] if len(sys.argv) > 3 else '1'  # the engine's thread count (LAMMPS: MPI ranks)
lmp = {}  # disks -> [(rate, contacts per step)] in series order
for line in open(lmp_csv):
    f = line.strip().split(',')
    if len(f) > 13:
        lmp.setdefault(int(f[0]), []).append((float(f[13]), float(f[10])))
eng = {}  # (disks, mode) -> {series: (best rate, updates per step)}
for line in open(eng_txt):
    f = line.split()
    if len(f) < 15 or f[0] == 'mode' or f[3] != threads:
        continue
    eng.setdefault((int(f[2]), f[0]), {})[int(f[1])] = (float(f[10]), float(f[8]))


def bm(v):
    return f'{max(v):.2e} / {st.median(v):.2e}'


print('| disks | LAMMPS contacts/step | LAMMPS upd/s best / median | engine workload | upd/step '
      '| engine upd/s best / median | engine / LAMMPS per series (min / median / max) |')
print('|---|---|---|---|---|---|---|')
for n in sorted(lmp):
    L = lmp[n]
    for mode in ('periodic', 'unbonded', 'bonded'):
        E = eng.get((n, mode))
        if not E:
            continue
        ratios = [E[s][0] / L[s][0] for s in sorted(E) if s < len(L)]
        rates = [E[s][0] for s in sorted(E)]
        print(f'| {n} | {st.mean(c for _, c in L):.0f} | {bm([r for r, _ in L])} | {mode} | '
              f'{st.mean(E[s][1] for s in E):.0f} | {bm(rates)} | '
              f'{min(ratios):.2f} / {st.median(ratios):.2f} / {max(ratios):.2f} |')
