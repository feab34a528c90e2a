#!/usr/bin/env bash
# Configures (once) and builds forsense3d in build/ with Ninja (and ccache when present).
# Usage: scripts/build.sh [extra cmake -D options for the first configure]
# FORSENSE3D_TARGETS="a b" builds only those targets (scripts/demo.sh builds the command line).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FORSENSE3D_BUILD_DIR:-$root/build}"
if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@"
fi
jobs="${FORSENSE3D_JOBS:-$(nproc)}"
targets=()
for t in ${FORSENSE3D_TARGETS:-}; do targets+=(--target "$t"); done
cmake --build "$build" "${targets[@]}" -- -j "$jobs"
