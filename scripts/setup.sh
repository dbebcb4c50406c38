#!/usr/bin/env bash
# Idempotent setup of everything mhbs needs on Debian 12 (run as root, or with sudo available).
# Installs only missing packages; a second run takes a second.
#   scripts/setup.sh           what the build, the tests and the demo need
#   scripts/setup.sh --bench   also LAMMPS (`lmp`), the peer of bench/side_by_side.sh
set -euo pipefail

PACKAGES=(
  build-essential cmake ccache pkg-config
  libdeal.ii-dev          # deal.II 9.4 with Trilinos, p4est, MPI
  libeigen3-dev
  libopenmpi-dev openmpi-bin
  libhdf5-openmpi-dev
  libgtest-dev libbenchmark-dev
  nlohmann-json3-dev
  clang-format            # the format test (scripts/format.sh --check)
  git
  python3-matplotlib      # the demo's pictures (scripts/plot_compare.py, scripts/plot.py)
)
case "${1:-}" in
  "") ;;
  --bench) PACKAGES+=(lammps) ;; # LAMMPS 20220106 (gran/hooke/history), bench/side_by_side.sh
  *) echo "setup.sh: unknown option '$1' (allowed: --bench)" >&2; exit 2 ;;
esac

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
