#!/usr/bin/env bash
# The field-conditions suite: the standard comparison suite (80 captures x 2 frames, D455 848x480
# and iPhone LiDAR in turn, seed 2028) and the same scenes under each field condition of
# `synth --suite --condition` (no gravity, no ground in view, the camera at the stem's base,
# close range, thin stems, sparse projected depth, a 3.5 m time-of-flight range), each measured
# with both methods.
#
#   scripts/field-suite.sh [OUT_DIR] [CONDITION ...]
#
# Writes OUT_DIR/<condition>/{suite,compare} and prints, per condition, the point-cloud
# method's frames measured and MAE at each height (frame level). Default OUT_DIR:
# build/field-suite; default conditions: all of them and "standard". About 15 minutes on 2 cores.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/build.sh" >/dev/null
build="${FORSENSE3D_BUILD_DIR:-$root/build}"
cli="$build/tools/forsense3d"
out="${1:-$build/field-suite}"
shift || true
conditions=("$@")
if [ ${#conditions[@]} -eq 0 ]; then
  conditions=(standard no-gravity no-ground base close thin sparse tof-3.5m)
fi
for c in "${conditions[@]}"; do
  args=()
  [ "$c" != standard ] && args=(--condition "$c")
  "$cli" synth --suite "${args[@]}" --count 80 --frames 2 --seed 2028 \
    --sensors d455-848x480,iphone-lidar --out "$out/$c/suite" --overwrite >/dev/null
  "$cli" compare "$out/$c/suite" --out "$out/$c/compare" --quiet --no-plots >/dev/null
  echo "field-suite: $c done" >&2
done
echo "| condition | 3d D0.3 (measured, MAE cm) | 3d DBH | 3d D2.7 | 2d DBH |"
echo "|---|---|---|---|---|"
for c in "${conditions[@]}"; do
  report="$out/$c/compare/report.md"
  # The frame-level diameter table is the report's first: | method | height | n / with truth |
  # MAE | ...
  awk -v c="$c" -F'|' '
    /^Diameters, frame level/ { t = 1; next }
    t && /^Diameters, tree level/ { t = 0 }
    t && $2 ~ /3d/ { gsub(/ /, "", $3); v[$3] = $4 "," $5 }
    t && $2 ~ /2d/ && $3 ~ /DBH/ { d2 = $4 "," $5 }
    END { printf "| %s | %s | %s | %s | %s |\n", c, v["D0.3"], v["DBH"], v["D2.7"], d2 }
  ' "$report"
done
