#!/usr/bin/env bash
# Installs the Debian 12 packages that tiled_ecm needs to build, test and run,
# skipping those already installed.  Sourced by run.sh and test.sh.
set -euo pipefail

TECM_PACKAGES=(
  cmake ninja-build g++ ccache pkg-config git
  libboost-dev libcgal-dev libgmp-dev libmpfr-dev libtbb-dev libembree-dev
  libhdf5-dev hdf5-tools libegl-dev libgl-dev libegl1-mesa-dev libegl-mesa0 libgl1-mesa-dri
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev libfmt-dev nlohmann-json3-dev libcairo2-dev fonts-dejavu-core
  python3 python3-h5py python3-matplotlib python3-dev pybind11-dev
  libgdal-dev gdal-bin libxxhash-dev
  libopenmpi-dev openmpi-bin
  librecast-dev
)

tecm_install_packages() {
  local missing=() p
  for p in "${TECM_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    return 0
  fi
  echo "tiled_ecm: installing Debian packages: ${missing[*]}"
  local sudo=()
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "tiled_ecm: run as root (or install sudo) to install: ${missing[*]}" >&2; exit 1; }
    sudo=(sudo)
  fi
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq "${missing[@]}"
}

# Configures and builds one CMake preset (release or debug).
tecm_build() {
  local preset=$1
  cmake --preset "$preset"
  cmake --build --preset "$preset" -j "$(nproc)"
}
