#!/usr/bin/env bash
# Installs the Debian 12 packages railvib builds and runs with (only what is missing).
#   bash scripts/install-deps.sh [--fuzz]
set -euo pipefail
packages=(build-essential cmake pkg-config git
          libeigen3-dev libfftw3-dev libceres-dev libcli11-dev catch2 libtomlplusplus-dev
          libbenchmark-dev gnuplot-nox
          # the Python module (python/) and its tests; matplotlib for examples/whatif.py,
          # pandas for to_dataframe() (the module works without either)
          python3-dev pybind11-dev python3-numpy python3-pytest python3-matplotlib python3-pandas)
# --fuzz: also clang 14 and its compiler-rt runtimes (libFuzzer, ASan, UBSan) for
# scripts/fuzz.sh. clang-14 only recommends libclang-rt-14-dev, so name it.
if [ "${1:-}" = "--fuzz" ]; then
  packages+=(clang-14 libclang-rt-14-dev)
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update
  $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi
