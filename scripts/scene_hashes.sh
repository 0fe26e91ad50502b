#!/usr/bin/env bash
# Prints the SHA-256 of gazecast-sim's output for every shipped scene and seeds 1..N, one
# line each, so two builds can be compared byte for byte:
#   scripts/scene_hashes.sh [SIM_BINARY] [N] [SIM FLAGS...]
# (defaults: build/server/sim/gazecast-sim, 5; e.g. --paper for the paper's eyes)
set -euo pipefail
cd "$(dirname "$0")/.."
sim=${1:-build/server/sim/gazecast-sim}
seeds=${2:-5}
shift $(($# < 2 ? $# : 2))
for scene in scenes/*.json; do
  for ((seed = 1; seed <= seeds; seed++)); do
    printf '%s seed %d %s\n' "$(basename "$scene" .json)" "$seed" \
      "$("$sim" "$scene" --seed "$seed" "$@" | sha256sum | cut -c1-16)"
  done
done
