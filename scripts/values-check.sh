#!/usr/bin/env bash
# Do two builds measure the same values? Measures the bundled examples, the real time-of-flight
# shots and the RealSense SDK recording in ../shared/data/real (where present), a 300-frame
# synthetic walk-by with --all-trees, and the comparison suite's 60 captures with both command
# lines and compares every frames.csv, every trees.csv and the suite's accuracy.csv and
# matched.csv, the time_ms column left out. Prints each file that differs with its first
# differing rows, and exits 1 if any does. With --noise, where values differ it also prints how
# far apart they are against the frame-to-frame spread, and the suite's accuracy figures of both
# builds (scripts/values-noise.py); --keep DIR keeps the outputs in DIR.
#
#   scripts/values-check.sh BASELINE_CLI [CLI] [--no-suite] [--noise] [--keep DIR]
#
# CLI defaults to build/tools/forsense3d. Keep a copy of the old build's executable (and its
# modules folder beside it, as an install has it) as BASELINE_CLI before rebuilding.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
base="${1:?usage: scripts/values-check.sh BASELINE_CLI [CLI] [--no-suite] [--noise] [--keep DIR]}"
shift
new="$root/build/tools/forsense3d"
suite=1
noise=0
keep=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --no-suite) suite=0 ;;
    --noise) noise=1 ;;
    --keep)
      keep="${2:?values-check: --keep needs a folder}"
      shift
      ;;
    *) new="$1" ;;
  esac
  shift
done
real="$(cd "$root/.." && pwd)/shared/data/real"
if [[ -n "$keep" ]]; then
  rm -rf "$keep" && mkdir -p "$keep" && out="$(cd "$keep" && pwd)"
else
  out="$(mktemp -d "${TMPDIR:-/tmp}/forsense3d-values.XXXXXX")"
  trap 'rm -rf "$out"' EXIT
fi

captures=()
for c in "$root"/datasets/examples/*/; do captures+=("${c%/}"); done
if [[ -d "$real/holcomb-tof" ]]; then
  for c in "$real"/holcomb-tof/*/; do captures+=("${c%/}"); done
fi
[[ -f "$real/realsense-sdk/single_depth_color_640x480.bag" ]] &&
  captures+=("$real/realsense-sdk/single_depth_color_640x480.bag")

# Columns named time_ms are timings: the rest must match byte for byte.
strip_timing() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == "time_ms") skip[i] = 1 }
           { line = ""; for (i = 1; i <= NF; ++i) if (!skip[i]) line = line (line == "" ? "" : ",") $i
             print line }' "$1"
}

differ=0
compare_file() {  # compare_file LABEL A B
  if ! cmp -s <(strip_timing "$2") <(strip_timing "$3"); then
    echo "DIFFERS: $1"
    diff <(strip_timing "$2") <(strip_timing "$3") | head -6 | cut -c1-200 || true
    differ=1
  fi
}

n=0
for c in "${captures[@]}"; do
  n=$((n + 1))
  name="$(basename "$c")"
  for side in base new; do
    cli="$base"
    [[ $side == new ]] && cli="$new"
    "$cli" measure "$c" --out "$out/$side/$n" --quiet >"$out/$side-$n.log" 2>&1 ||
      echo "  ($side build: measure $name exited non-zero, see its log)"
  done
  for f in frames.csv trees.csv; do
    if [[ -f "$out/base/$n/$f" || -f "$out/new/$n/$f" ]]; then
      if [[ -f "$out/base/$n/$f" && -f "$out/new/$n/$f" ]]; then
        compare_file "$name/$f" "$out/base/$n/$f" "$out/new/$n/$f"
      else
        echo "DIFFERS: $name/$f written by one build only"
        differ=1
      fi
    fi
  done
done
echo "measured ${#captures[@]} captures with both builds"

# Every stem in view, tracked along a walk-by with its camera poses.
"$new" synth --walkby --rows 2 --trees 5 --frames 300 --seed 11 --out "$out/walk" --overwrite \
  >/dev/null 2>&1
for side in base new; do
  cli="$base"
  [[ $side == new ]] && cli="$new"
  "$cli" measure "$out/walk" --all-trees --out "$out/$side/walk" --quiet >"$out/$side-walk.log" 2>&1 ||
    echo "  ($side build: measure --all-trees of the walk-by exited non-zero)"
done
for f in frames.csv trees.csv; do
  compare_file "walk-by --all-trees/$f" "$out/base/walk/$f" "$out/new/walk/$f"
done
echo "measured a 300-frame walk-by with --all-trees with both builds: $(($(wc -l <"$out/new/walk/trees.csv") - 1)) trees"

if [[ $suite == 1 ]]; then
  "$new" synth --suite --count 60 --frames 4 --seed 2026 --max-tilt 25 --out "$out/suite" \
    --overwrite >/dev/null 2>&1
  for side in base new; do
    cli="$base"
    [[ $side == new ]] && cli="$new"
    "$cli" compare "$out/suite" --out "$out/compare-$side" --no-plots >"$out/compare-$side.log" 2>&1
  done
  for f in accuracy.csv matched.csv; do
    compare_file "suite/$f" "$out/compare-base/$f" "$out/compare-new/$f"
  done
  m=0
  while IFS= read -r f; do
    m=$((m + 1))
    rel="${f#"$out/compare-base/"}"
    compare_file "suite/$rel" "$f" "$out/compare-new/$rel"
  done < <(find "$out/compare-base/measure" -name frames.csv | sort)
  echo "compared the suite: accuracy.csv, matched.csv and $m frames.csv"
fi
if [[ $noise == 1 && $differ == 1 ]]; then
  echo
  echo "== the examples, the real shots and the walk-by: base -> new"
  /usr/bin/python3 "$root/scripts/values-noise.py" "$out/base" "$out/new"
  if [[ $suite == 1 ]]; then
    echo
    echo "== the comparison suite: base -> new"
    /usr/bin/python3 "$root/scripts/values-noise.py" "$out/compare-base" "$out/compare-new"
  fi
fi
if [[ $differ == 0 ]]; then
  echo "values-check: the same values (time_ms aside)"
else
  echo "values-check: values differ"
fi
exit $differ
