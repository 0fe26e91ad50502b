#!/usr/bin/env bash
# Every test: install, check formatting, build with GCC (warnings are errors) and run all
# ctest tiers; then build again with Clang, AddressSanitizer and UndefinedBehaviorSanitizer
# (warnings are errors there too) and run every test there, with the fuzz tier: each
# libFuzzer target for a minute (GAZECAST_SANITIZE=0 skips this second pass).
# The configurations are CMakePresets.json's `ci` and `ci-clang-sanitize`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/check_format.sh
cmake --preset ci >/dev/null
cmake --build --preset ci
ctest --preset ci
if [[ "${GAZECAST_SANITIZE:-1}" != 0 ]]; then
  cmake --preset ci-clang-sanitize >/dev/null
  cmake --build --preset ci-clang-sanitize
  ctest --preset ci-clang-sanitize
fi
