#!/usr/bin/env bash
# The README's method comparison: a synthetic suite (60 captures x 4 frames; D455 848x480, iPhone
# LiDAR and D455 1280x720 in turn; 1-5 m; camera tilts 0-25 degrees) measured with both methods.
#
#   scripts/compare-suite.sh [OUT_DIR] [extra compare options, e.g. --2d-max-gap-px 8]
#
# Writes OUT_DIR/suite (the captures) and OUT_DIR/compare (accuracy.csv, matched.csv,
# report.md, measure/). Default OUT_DIR: build/compare-suite. Takes about 2 minutes on 2 cores.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/build.sh" >/dev/null
build="${FORSENSE3D_BUILD_DIR:-$root/build}"
cli="$build/tools/forsense3d"
out="${1:-$build/compare-suite}"
shift || true
"$cli" synth --suite --count 60 --frames 4 --seed 2026 --max-tilt 25 --out "$out/suite" --overwrite
"$cli" compare "$out/suite" --out "$out/compare" "$@"
