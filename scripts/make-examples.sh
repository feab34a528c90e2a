#!/usr/bin/env bash
# Regenerates the bundled example captures in datasets/examples/ from their presets.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/build.sh"
cli="${FORSENSE3D_BUILD_DIR:-$root/build}/tools/forsense3d"
for preset in d455-single iphone-single; do
  "$cli" synth --preset "$preset" --out "$root/datasets/examples/$preset" --overwrite
done
