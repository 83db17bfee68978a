#!/usr/bin/env bash
# Installs everything mpstopo needs to build, test and validate, from Debian 12 packages only.
# Safe to run again: apt-get skips what is already installed.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libxsimd-dev libtbb-dev
  libsuitesparse-dev libopenblas-dev  # supernodal sparse Cholesky and LU, optimised BLAS
  libbenchmark-dev doctest-dev
  libtomlplusplus-dev nlohmann-json3-dev libpng-dev zlib1g-dev
  libcairo2-dev fonts-dejavu-core  # figures (PNG, SVG, PDF) with real text
  calculix-ccx            # independent finite-element reference in the validation tests
  python3                 # the shell checks of the tests read JSON summaries with it
  python3-vtk9            # VTK's own reader opens the .vtu files in the tests
  python3-ezdxf admesh    # independent readers of the design's DXF outline and STL solid in the tests
  clang-14 libclang-rt-14-dev  # libFuzzer and the sanitizers' runtime for the scene reader's fuzz target
  petsc-dev libopenmpi-dev openmpi-bin  # the distributed path: PETSc 3.18 across MPI ranks
)

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  "${sudo_cmd[@]}" apt-get update
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y --no-install-recommends "${missing[@]}"
else
  echo "setup: all packages present"
fi
