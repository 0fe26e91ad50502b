#!/usr/bin/env bash
# Every test: install, check formatting, build, run all ctest tiers; then the same tests
# again in an AddressSanitizer + UndefinedBehaviorSanitizer build (skip it with
# GAZECAST_SANITIZE=0).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/check_format.sh
bash scripts/build.sh build -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGAZECAST_BUILD_TESTS=ON
ctest --test-dir build --output-on-failure -j2
if [[ "${GAZECAST_SANITIZE:-1}" != 0 ]]; then
  bash scripts/build.sh build-asan -DCMAKE_BUILD_TYPE=Debug -DGAZECAST_SANITIZE=ON -DGAZECAST_BUILD_TESTS=ON
  ctest --test-dir build-asan --output-on-failure -j2
fi
