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
  # Every process of the suite (the tests and the command line they run) with dlclose made a
  # no-op, so that the libraries loaded and unloaded on the way (OpenGL drivers, plugins) keep
  # naming what they hold: LeakSanitizer then needs no suppressions.
  cc -shared -fPIC -O1 -o "$build/keep_libraries_loaded.so" \
    "$root/tests/sanitize/keep_libraries_loaded.c"
  export LD_PRELOAD="$build/keep_libraries_loaded.so"
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:verify_asan_link_order=0:malloc_context_size=10:detect_stack_use_after_return=0:check_initialization_order=1:strict_string_checks=1"
  export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
  if command -v llvm-symbolizer >/dev/null 2>&1; then
    ASAN_SYMBOLIZER_PATH="$(command -v llvm-symbolizer)"
    export ASAN_SYMBOLIZER_PATH
  fi
else
  build="${FORSENSE3D_BUILD_DIR:-$root/build}"
  # CI builds with warnings as errors: a clean build prints none.
  werror=()
  if [ "${CI:-}" = "true" ]; then werror=(-DFORSENSE3D_WERROR=ON); fi
  "$root/scripts/build.sh" "${werror[@]}"
fi
cd "$build"
ctest --output-on-failure -j "$(nproc)" --timeout 600
if [ "$sanitize" -eq 0 ] && [ -f "$build/python/forsense3d/__init__.py" ] && [ -x /usr/bin/python3 ]; then
  # `python3 -c "import forsense3d"` from anywhere, for this user (docs/python.md).
  site="$(/usr/bin/python3 -c 'import site; print(site.getusersitepackages())')"
  mkdir -p "$site" && echo "$build/python" >"$site/forsense3d.pth"
  echo "test.sh: the Python module forsense3d is registered for /usr/bin/python3 ($site/forsense3d.pth)"
fi
echo "test.sh: setup + build + tests took $(( $(date +%s) - start )) s"
