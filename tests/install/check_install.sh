#!/usr/bin/env bash
# Installs the build into a fresh prefix (cmake --install), then builds the consumer project
# (tests/install/consumer) against the installed CMake package and runs it on the bundled
# example, runs the installed command line, and checks the pkg-config file and the Python
# module there. Usage: check_install.sh BUILD_DIR SOURCE_DIR WORK_DIR [PREFIX]
# (PREFIX given: an installation already in place, e.g. a .deb's files; nothing is installed).
set -euo pipefail
build="$1" source="$2" work="$3" prefix="${4:-}"
rm -rf "$work/consumer-build"
mkdir -p "$work"
if [ -z "$prefix" ]; then
  prefix="$work/prefix"
  rm -rf "$prefix"
  cmake --install "$build" --prefix "$prefix" >/dev/null
fi
example="$source/datasets/examples/d455-single"
expected="$("$build/tools/forsense3d" measure "$example" --quiet | awk '$1 == "1" {print $6}')"
# The command line, from the prefix alone.
LD_LIBRARY_PATH="$prefix/lib" "$prefix/bin/forsense3d" --version
# The consumer, configured and built against the package.
cmake -S "$source/tests/install/consumer" -B "$work/consumer-build" -G Ninja \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/consumer-build" >/dev/null
out="$(LD_LIBRARY_PATH="$prefix/lib" "$work/consumer-build/consumer" "$example")"
echo "$out"
dbh="$(echo "$out" | awk '/^tree 1:/ {print $6}')"
if [ "$(printf '%.1f' "$dbh")" != "$expected" ]; then
  echo "check_install: the consumer's DBH $dbh cm is not the command line's $expected cm" >&2
  exit 1
fi
echo "check_install: the consumer's DBH, $dbh cm, is the command line's ($expected cm)"
# pkg-config, from the prefix.
flags="$(PKG_CONFIG_PATH="$prefix/lib/pkgconfig" pkg-config --cflags --libs forsense3d)"
case "$flags" in
  *"-lforsense3d"*) echo "check_install: pkg-config: $flags" ;;
  *) echo "check_install: pkg-config gives no -lforsense3d: $flags" >&2; exit 1 ;;
esac
# The Python module, from the prefix.
if [ -f "$prefix/lib/python3/dist-packages/forsense3d/__init__.py" ]; then
  LD_LIBRARY_PATH="$prefix/lib" PYTHONPATH="$prefix/lib/python3/dist-packages" /usr/bin/python3 -c \
    "import forsense3d; print('check_install: python:', forsense3d.version)"
fi
