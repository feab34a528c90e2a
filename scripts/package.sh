#!/usr/bin/env bash
# The Debian package: builds, then `cpack` writes build/package/forsense3d_VERSION_amd64.deb
# (the command line, libforsense3d.so, the headers, the CMake package, the pkg-config file and
# the Python module, under /usr; its library dependencies found by dpkg-shlibdeps).
#
#   scripts/package.sh [--check] [--install]
#
# --check: apt-get resolves its dependencies (`apt-get install --simulate ./forsense3d_*.deb`),
# its files are unpacked into a fresh prefix, and there the command line runs, a consumer
# project is built against its CMake package and measures the bundled example as the command
# line does, pkg-config finds it and Python imports it (tests/install/check_install.sh).
# --install: also installs it for real (`apt-get install ./forsense3d_*.deb`, as root) and
# checks the installation in /usr the same way.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
check=0 install=0
for arg in "$@"; do
  case "$arg" in
    --check) check=1 ;;
    --install) check=1 install=1 ;;
    *)
      echo "package.sh: unknown argument \"$arg\" (expected --check or --install)" >&2
      exit 2
      ;;
  esac
done
"$root/scripts/setup.sh"
"$root/scripts/build.sh" >/dev/null
build="${FORSENSE3D_BUILD_DIR:-$root/build}"
rm -f "$build"/package/forsense3d_*.deb
(cd "$build" && cpack -G DEB >/dev/null)
deb="$(ls "$build"/package/forsense3d_*_amd64.deb)"
echo "package.sh: wrote $deb ($(du -h "$deb" | cut -f1))"
dpkg-deb --field "$deb" Package Version Architecture Depends | sed 's/^/  /'
[ "$check" -eq 1 ] || exit 0

SUDO=()
[ "$(id -u)" -ne 0 ] && SUDO=(sudo)
echo "package.sh: apt-get install --simulate $deb"
"${SUDO[@]}" apt-get install --simulate -q "$deb" | grep -E "^(Inst|Conf) forsense3d|newly installed" ||
  { echo "package.sh: apt-get cannot install it" >&2; exit 1; }
work="$build/package-check"
rm -rf "$work"
mkdir -p "$work/root"
dpkg-deb -x "$deb" "$work/root"
echo "package.sh: unpacked into the fresh prefix $work/root/usr"
"$root/tests/install/check_install.sh" "$build" "$root" "$work" "$work/root/usr"
if [ "$install" -eq 1 ]; then
  "${SUDO[@]}" apt-get install -y -q "$deb" >/dev/null
  echo "package.sh: installed $(dpkg-query -W -f='${Package} ${Version}' forsense3d) into /usr"
  "$root/tests/install/check_install.sh" "$build" "$root" "$work/installed" /usr
fi
echo "package.sh: the package checks out"
