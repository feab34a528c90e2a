#!/usr/bin/env bash
# Sets everything up, builds, and runs forsense3d on the bundled example capture.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
"$root/scripts/build.sh"
build="${FORSENSE3D_BUILD_DIR:-$root/build}"
cli="$build/tools/forsense3d"
example="$root/datasets/examples/d455-single"
echo
echo "== forsense3d info $example"
"$cli" info "$example" --preview "$build/demo/d455-single-depth.png"
echo
echo "== forsense3d measure $example"
"$cli" measure "$example" --out "$build/demo/d455-single-measured" --quiet
echo "(truth: $(grep -o "\"dbh_cm\": [0-9.]*" "$example/truth.json"))"
echo
echo "Depth preview of the first frame: $build/demo/d455-single-depth.png"
