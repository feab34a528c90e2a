#!/usr/bin/env bash
# clang-format check (or --fix) and clang-tidy over the project's sources.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
mapfile -t files < <(git ls-files '*.cpp' '*.hpp')
if [ "${1:-}" = "--fix" ]; then
  clang-format -i "${files[@]}"
else
  clang-format --dry-run --Werror "${files[@]}"
fi
build="${FORSENSE3D_BUILD_DIR:-$root/build}"
if [ -f "$build/compile_commands.json" ] && command -v clang-tidy >/dev/null; then
  mapfile -t srcs < <(git ls-files 'libforsense3d/*.cpp' 'datasets/*.cpp' 'tools/*.cpp' 'viz/*.cpp')
  # The build's precompiled headers are GCC's: clang-tidy reads the same headers from a
  # compile database whose -include names a copy with no .gch beside it.
  tidy_db="$(mktemp -d "${TMPDIR:-/tmp}/forsense3d-tidy.XXXXXX")"
  trap 'rm -rf "$tidy_db"' EXIT
  /usr/bin/python3 - "$build" "$tidy_db" <<'PY'
import json, os, re, shutil, sys
build, out = sys.argv[1], sys.argv[2]
entries = json.load(open(os.path.join(build, "compile_commands.json")))
def copy(m):
    dst = os.path.join(out, m.group(1).strip("/").replace("/", "_"))
    if not os.path.exists(dst):
        shutil.copy(m.group(1), dst)
    return "-include " + dst
for e in entries:
    e["command"] = re.sub(r"-include (\S+cmake_pch\.hxx)", copy, e["command"])
    e["command"] = e["command"].replace("-Winvalid-pch", "")
json.dump(entries, open(os.path.join(out, "compile_commands.json"), "w"))
PY
  clang-tidy -p "$tidy_db" --quiet "${srcs[@]}"
fi
# No function over 100 lines but the data tables it lists.
"$root/scripts/function-lengths.sh" >/dev/null || "$root/scripts/function-lengths.sh"
