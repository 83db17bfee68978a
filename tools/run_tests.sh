#!/usr/bin/env bash
# Builds and runs every test: the release build (all tests), then an AddressSanitizer +
# UndefinedBehaviorSanitizer build (all but the tests of the "slow" suite).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release
cmake --build --preset release
ctest --preset release
if [ "${MPSTOPO_SKIP_SANITIZE:-0}" != 1 ]; then
  cmake --preset sanitize
  cmake --build --preset sanitize
  ctest --preset sanitize
fi
