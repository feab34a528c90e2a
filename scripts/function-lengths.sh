#!/usr/bin/env bash
# Lists the functions in libforsense3d, tools, viz and datasets longer than N lines (default
# 100), longest first (universal-ctags: lines, file:line, name), and exits 1 when there is any
# besides the data tables listed below, which are tables of values, not stages.
# Usage: scripts/function-lengths.sh [N]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
limit="${1:-100}"
# file:function of the data tables.
data_tables=(
  "datasets/src/presets.cpp:ScenePresets"  # the named scenes, one JSON text each
)
cd "$root"
if ! command -v ctags >/dev/null 2>&1; then
  echo "function-lengths: error: ctags not found (Debian's universal-ctags; scripts/setup.sh)" >&2
  exit 2
fi
long=$(ctags --fields=+ne --c++-kinds=f --language-force=C++ -f - -R libforsense3d tools viz \
  datasets |
  awk -F'\t' -v limit="$limit" '{
    line = ""; end = "";
    for (i = 4; i <= NF; i++) {
      if ($i ~ /^line:/) line = substr($i, 6);
      if ($i ~ /^end:/) end = substr($i, 5);
    }
    if (line != "" && end != "" && end - line + 1 > limit)
      printf "%d %s:%s %s\n", end - line + 1, $2, line, $1;
  }' | sort -rn)
status=0
while read -r lines place name; do
  [ -n "${lines:-}" ] || continue
  file="${place%%:*}"
  table=0
  for t in "${data_tables[@]}"; do [ "$t" = "$file:$name" ] && table=1; done
  if [ "$table" = 1 ]; then
    echo "$lines $place $name (a data table)"
  else
    echo "$lines $place $name"
    status=1
  fi
done <<<"$long"
if [ "$status" = 0 ]; then echo "function-lengths: no function over $limit lines but the data tables"; fi
exit "$status"
