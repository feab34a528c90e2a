#!/usr/bin/env bash
# Installs the Debian 12 packages forsense3d needs: apt-get as root, sudo otherwise.
# Does nothing (quickly) when everything is already installed.
# Usage: scripts/setup.sh [--fuzz] [--slurm]   --fuzz: also clang 14, its libFuzzer and sanitizer
# runtimes and llvm-symbolizer (scripts/fuzz.sh); --slurm: also Slurm and munge
# (scripts/slurm-check.sh)
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config
  libeigen3-dev libopencv-dev libopencv-contrib-dev libpcl-dev libflann-dev libceres-dev libvtk9-dev
  libgtest-dev nlohmann-json3-dev libcli11-dev
  xvfb xauth libgl1-mesa-dri
  librosbag-storage-dev libsensor-msgs-dev libdiagnostic-msgs-dev libbz2-dev liblz4-dev libzstd-dev
  libsqlite3-dev libgdal-dev gdal-bin zlib1g-dev libtbb-dev libpng-dev libjpeg62-turbo-dev
  universal-ctags
  python3-dev python3-numpy pybind11-dev python3-pytest python3-pandas
  chromium tidy
)
for arg in "$@"; do
  case "$arg" in
    --fuzz) PACKAGES+=(clang-14 libclang-rt-14-dev llvm-14) ;;
    --slurm) PACKAGES+=(slurm-wlm munge) ;;
    *)
      echo "setup: error: unknown option $arg (usage: setup.sh [--fuzz] [--slurm])" >&2
      exit 2
      ;;
  esac
done

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages are installed"
  exit 0
fi

if ! command -v apt-get >/dev/null 2>&1; then
  echo "setup: error: apt-get not found; forsense3d is set up for Debian 12" >&2
  exit 1
fi
SUDO=()
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then
    SUDO=(sudo)
  else
    echo "setup: error: missing packages (${missing[*]}) and neither root nor sudo" >&2
    exit 1
  fi
fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${SUDO[@]}" apt-get update -q
"${SUDO[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "setup: done"
