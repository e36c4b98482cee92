#!/usr/bin/env bash
# Installs the Debian 12 packages hinflow needs, only those that are missing (needs root).
set -euo pipefail
pkgs=(cmake g++ make pkg-config git
      libeigen3-dev liblapack-dev liblapacke-dev libopenblas-dev libslicot-dev libdsdp-dev
      libhdf5-dev libmatio-dev zlib1g-dev libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev
      libgtest-dev libgmock-dev libbenchmark-dev
      libfftw3-dev libopenmpi-dev openmpi-bin clang libclang-rt-14-dev libomp-dev llvm ccache
      octave octave-control
      python3 python3-matplotlib python3-h5py python3-numpy
      python3-dev python3-pybind11 pybind11-dev python3-pytest python3-scipy python3-pil
      chromium fonts-dejavu-core)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "hinflow: installing ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then echo "hinflow: run as root (or with sudo) to install packages" >&2; exit 1; fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
