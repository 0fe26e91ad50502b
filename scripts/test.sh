#!/usr/bin/env bash
# Every test: install, check formatting, build with GCC (warnings are errors) and run all
# ctest tiers, the containers tier included (the images built, the rig and the Kubernetes
# manifests run in containers); then build again with Clang, AddressSanitizer and
# UndefinedBehaviorSanitizer (warnings are errors there too) and run every test there but
# the containers tier, with the fuzz tier: each libFuzzer target for a minute
# (GAZECAST_SANITIZE=0 skips this second pass).
# The configurations are CMakePresets.json's `ci` and `ci-clang-sanitize`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# The containers tier's engine: podman, set up by the machine's shared script where there is
# one; without an engine that tier skips, and says why.
bash scripts/container_engine.sh --prepare ||
  echo "test: no container engine could be prepared; the containers tier will say why it skips"
bash scripts/check_format.sh
cmake --preset ci >/dev/null
cmake --build --preset ci
ctest --preset ci
if [[ "${GAZECAST_SANITIZE:-1}" != 0 ]]; then
  cmake --preset ci-clang-sanitize >/dev/null
  cmake --build --preset ci-clang-sanitize
  ctest --preset ci-clang-sanitize
fi
