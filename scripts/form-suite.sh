#!/usr/bin/env bash
# The stem-form comparison (docs/stem-form.md): a synthetic suite of bowed stems (36 captures x 4
# frames; D455 848x480 and iPhone LiDAR in turn; 1-4 m; camera tilts 0-25 degrees; every stem
# bowed 2-6 cm across the view, along the line of sight or oblique in turn; half the feet flared;
# ground sloped up to 10 degrees with 2 cm bumps) measured with both methods.
#
#   scripts/form-suite.sh [OUT_DIR] [extra compare options]
#
# Writes OUT_DIR/suite (the captures) and OUT_DIR/compare (accuracy.csv, matched.csv,
# report.md, measure/ with every capture's profiles.csv and logs.csv). Default OUT_DIR:
# build/form-suite. Takes about 3 minutes on 2 cores.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/build.sh" >/dev/null
build="${FORSENSE3D_BUILD_DIR:-$root/build}"
cli="$build/tools/forsense3d"
out="${1:-$build/form-suite}"
shift || true
"$cli" synth --suite --form --count 36 --frames 4 --seed 2027 --min-distance 1 --max-distance 4 \
  --sensors d455-848x480,iphone-lidar --max-tilt 25 --out "$out/suite" --overwrite
"$cli" compare "$out/suite" --out "$out/compare" "$@"
