#!/usr/bin/env bash
# Configure and build mhbs in build/ (Release). Extra arguments go to cmake.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${MHBS_BUILD_DIR:-$root/build}"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE="${MHBS_BUILD_TYPE:-Release}" "$@" >/dev/null
cmake --build "$build" -j "${MHBS_JOBS:-2}"
