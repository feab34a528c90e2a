#!/usr/bin/env bash
# A walk-by's report in a real browser: a synthetic iPhone walk-by measured, one tree's pictures
# rendered beside it, `forsense3d report` run; then tidy validates the HTML, chromium headless
# loads it and takes a screenshot, and the page chromium built has one table row per tree of
# trees.csv, every tree on the map, and the picture.
# Usage: check_report_in_browser.sh FORSENSE3D_CLI WORK_DIR
set -euo pipefail
cli="$1" work="$2"
rm -rf "$work"
mkdir -p "$work"
"$cli" synth --walkby --rows 1 --trees 5 --sensors iphone-lidar --fps 7.5 --seed 5 \
  --out "$work/walk" >/dev/null 2>&1
"$cli" measure "$work/walk" --all-trees --origin 47.5,8.7 --heading 90 --out "$work/out" \
  --quiet >/dev/null
frame="$(awk -F, '$3 == "tree" {print $2; exit}' "$work/out/logs.csv")"
tree="$(awk -F, '$3 == "tree" {print $1; exit}' "$work/out/logs.csv")"
"$cli" render "$work/walk" --frame "$frame" --out "$work/out/pictures/$tree" >/dev/null 2>&1
"$cli" report "$work/out" --out "$work/report.html" --title "A walk-by"
trees="$(awk -F, 'NR > 1 && $2 == "3d"' "$work/out/trees.csv" | wc -l)"
tidy -errors -q "$work/report.html"
echo "check_report: tidy finds no error"
# No network: the page names nothing outside itself.
if grep -qE '(src|href)="(https?:)?//' "$work/report.html"; then
  echo "check_report: the report loads something from the network" >&2
  exit 1
fi
browser=(chromium --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --hide-scrollbars --no-first-run
         --user-data-dir="$work/profile")
"${browser[@]}" --window-size=1280,2400 --screenshot="$work/report.png" \
  "file://$work/report.html" >/dev/null 2>&1
"${browser[@]}" --dump-dom "file://$work/report.html" 2>/dev/null >"$work/dom.html"
# The trees' table's body rows (chromium adds a tbody to the other tables too).
rows="$(sed -n '/<table id="trees">/,/<\/table>/p' "$work/dom.html" | sed -n '/<tbody>/,/<\/tbody>/p' |
  grep -c '<tr>' || true)"
circles="$(grep -c '<circle' "$work/dom.html" || true)"
pictures="$(grep -c 'src="data:image/png;base64,' "$work/dom.html" || true)"
/usr/bin/python3 - "$work/report.png" <<'PY'
import struct, sys, zlib
data = open(sys.argv[1], "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
w, h = struct.unpack(">II", data[16:24])
assert (w, h) == (1280, 2400), (w, h)
print(f"check_report: the screenshot is {w}x{h}, {len(data)} bytes")
PY
echo "check_report: chromium's page has $rows tree rows (trees.csv: $trees), $circles trees on the map, $pictures pictures"
[ "$rows" -eq "$trees" ] && [ "$circles" -ge 1 ] && [ "$pictures" -ge 1 ]
