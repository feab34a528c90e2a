#!/usr/bin/env bash
# Sets everything up on a fresh Debian 12 machine, builds, and runs the whole test suite.
# Usage: scripts/test.sh [--sanitize]
#   --sanitize  the same suite built with AddressSanitizer and UndefinedBehaviorSanitizer in
#               build-sanitize/ (FORSENSE3D_SANITIZE_BUILD_DIR); any report fails its test.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
sanitize=0
for arg in "$@"; do
  case "$arg" in
    --sanitize) sanitize=1 ;;
    *)
      echo "test.sh: unknown argument \"$arg\" (expected --sanitize)" >&2
      exit 2
      ;;
  esac
done
start=$(date +%s)
"$root/scripts/setup.sh"
if [ "$sanitize" -eq 1 ]; then
  build="${FORSENSE3D_SANITIZE_BUILD_DIR:-$root/build-sanitize}"
  # -O1 keeps the build and the run short; NDEBUG as in the release build, so the code checked
  # is the code shipped. The benchmarks are not part of the suite.
  FORSENSE3D_BUILD_DIR="$build" "$root/scripts/build.sh" -DFORSENSE3D_SANITIZE=ON \
    -DFORSENSE3D_BUILD_BENCHMARKS=OFF "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -g1 -DNDEBUG" \
    "-DCMAKE_C_FLAGS_RELEASE=-O1 -g1 -DNDEBUG"
  # Leaks in the system's libraries (OpenGL drivers, fontconfig, OpenMP's thread pool) are
  # theirs: the suppressions name only those libraries.
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=0:check_initialization_order=1"
  export LSAN_OPTIONS="suppressions=$root/scripts/lsan-suppressions.txt:print_suppressions=0"
  export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
else
  build="${FORSENSE3D_BUILD_DIR:-$root/build}"
  "$root/scripts/build.sh"
fi
cd "$build"
ctest --output-on-failure -j "$(nproc)" --timeout 600
echo "test.sh: setup + build + tests took $(( $(date +%s) - start )) s"
