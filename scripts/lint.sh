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
  clang-tidy -p "$build" --quiet "${srcs[@]}"
fi
# No function over 100 lines but the data tables it lists.
"$root/scripts/function-lengths.sh" >/dev/null || "$root/scripts/function-lengths.sh"
