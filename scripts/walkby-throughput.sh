#!/usr/bin/env bash
# The walk-by throughput and memory benchmark (docs/walk-by.md): a 3,000-frame D455 walk-by past
# two planted rows 2-2.5 m apart (portrait, 3.5 m from the first row, 30 fps; 3 or more trees
# in view in most frames), written as a RealSense-layout bag with its camera poses, then
# measured end to end into the results database for its first 1,000 and all 3,000 frames,
# each in its own process: with the bag's poses, then with them hidden (estimated from the
# depth frames, as for a D455's own recording).
#
#   scripts/walkby-throughput.sh [OUT_DIR]
#
# Default OUT_DIR: build/walkby-throughput. Rendering the walk-by takes about 25 minutes on 2
# cores the first time (kept and reused); the measurement about 5 minutes.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/build.sh" >/dev/null
build="${FORSENSE3D_BUILD_DIR:-$root/build}"
cli="$build/tools/forsense3d"
out="${1:-$build/walkby-throughput}"
mkdir -p "$out"
if [ ! -f "$out/walk.bag" ]; then
  if [ ! -f "$out/walk/truth.json" ]; then
    "$cli" synth --walkby --rows 2 --trees 45 --min-spacing 2 --max-spacing 2.5 \
      --min-distance 3.5 --max-distance 3.5 --frames 3000 --seed 77 --out "$out/walk" --overwrite
  fi
  "$cli" convert "$out/walk" --out "$out/walk.bag" --quiet
fi
"$build/benchmarks/walkby_throughput" --bag "$out/walk.bag" --truth "$out/walk/truth.json" \
  --frames 1000,3000
"$build/benchmarks/walkby_throughput" --bag "$out/walk.bag" --truth "$out/walk/truth.json" \
  --frames 1000,3000 --hide-poses
