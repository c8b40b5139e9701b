#!/usr/bin/env bash
# Installs the Debian 12 packages tubewalk needs (see docs/decisions.md and
# ../shared/DEPENDENCIES.md). Idempotent: when everything is present it only runs dpkg-query.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git ca-certificates
  libeigen3-dev
  libompl-dev libboost-filesystem-dev libboost-system-dev libboost-graph-dev
  coinor-libipopt-dev
  libyaml-cpp-dev
  libsdp-dev libopenblas0-serial liblapack-dev
  libglpk-dev libcdd-dev
  libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev libtbb-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  gnuplot-nox valgrind
  ccache
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib python3-scipy
  gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib qemu-system-arm
  slurm-wlm munge
  clang-14 libfuzzer-14-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
