#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine for twinbench and builds it (Release). Idempotent:
# installs only the Debian packages that are missing, then configures and builds.
#   tools/setup.sh            # install + build into ./build
#   BUILD_DIR=dir tools/setup.sh
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build}"

packages=(
  build-essential cmake pkg-config git python3
  libeigen3-dev libopencv-dev libpcl-dev libnanoflann-dev
  libmujoco-dev libosmesa6-dev
  liburdfdom-dev libtinyxml-dev libyaml-cpp-dev
  libcli11-dev nlohmann-json3-dev libnlopt-cxx-dev libceres-dev liblzf-dev
  googletest libgtest-dev
  libpng-dev libjpeg-dev
  gnuplot-nox
  libopenmpi-dev openmpi-bin
  pybind11-dev python3-dev python3-numpy python3-pytest
  chromium
  clang libclang-rt-dev libomp-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${#missing[@]} missing package(s): ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq "${missing[@]}"
else
  echo "setup: all Debian packages present"
fi

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j"$(nproc)"
echo "setup: built into $build (twinbench: $build/tools/twinbench)"
