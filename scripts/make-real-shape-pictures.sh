#!/usr/bin/env bash
# Renders the pictures of a real scan in docs/pictures: the TreeLS pine seen by a virtual D455
# 2 m away (depth colour map and the masks of the point-cloud method) and its section at
# 1.3 m. Needs ../shared/data/real and a build (scripts/build.sh).
#
#   scripts/make-real-shape-pictures.sh [BUILD_DIR]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build}"
cli="$build/tools/forsense3d"
data="$root/../shared/data/real"
[ -x "$cli" ] || { echo "make-real-shape-pictures: no $cli (run scripts/build.sh first)" >&2; exit 1; }
[ -f "$data/treels/pine.xyz" ] || { echo "make-real-shape-pictures: no $data/treels/pine.xyz" >&2; exit 1; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
# No --stem-base: estimated from the cloud (synth::EstimateStemBase), as real_shapes does.
"$cli" synth --from-cloud "$data/treels/pine.xyz" \
  --sensor d455-848x480 --distance 2 --height 1.3 --azimuths 270 --out "$work/pine"
"$cli" info "$work/pine" --preview "$root/docs/pictures/pine-d455-2m-depth.png" >/dev/null
"$cli" render "$work/pine" --out "$work/pictures" --dbh-height 1.3
cp "$work/pictures/masks.png" "$root/docs/pictures/pine-d455-2m-masks.png"
cp "$work/pictures/arc_1.3m.png" "$root/docs/pictures/pine-d455-2m-arc_1.3m.png"
echo "wrote docs/pictures/pine-d455-2m-{depth,masks,arc_1.3m}.png"
