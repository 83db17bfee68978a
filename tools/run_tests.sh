#!/usr/bin/env bash
# Builds and runs every test: the release build (native, all tests); the portable build (no
# -march=native, SIMD kernels chosen at run time: all tests, then its install used as a package by
# an outside project, tools/check_install.sh); then an AddressSanitizer + UndefinedBehaviorSanitizer
# build (clang 14; all but the tests of the "slow" and "optimised_only" suites); then the scene reader's fuzz
# target (clang, libFuzzer) for a fixed number of inputs from a fixed seed.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/check_layers.sh
cmake --preset release
cmake --build --preset release
ctest --preset release
if [ "${MPSTOPO_SKIP_PORTABLE:-0}" != 1 ]; then
  cmake --preset portable
  cmake --build --preset portable
  ctest --preset portable
  tools/check_install.sh build/portable
fi
if [ "${MPSTOPO_SKIP_SANITIZE:-0}" != 1 ]; then
  cmake --preset sanitize
  cmake --build --preset sanitize
  ctest --preset sanitize
fi
if [ "${MPSTOPO_SKIP_FUZZ:-0}" != 1 ]; then
  cmake --preset fuzz
  cmake --build --preset fuzz
  ctest --preset fuzz
fi
