#!/usr/bin/env bash
# The README's test command: install dependencies, build, run the whole ctest suite.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh"
bash "$root/scripts/build.sh"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
cd "${MHBS_BUILD_DIR:-$root/build}"
ctest --output-on-failure -j "${MHBS_JOBS:-2}" "$@"
