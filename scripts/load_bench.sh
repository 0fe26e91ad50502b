#!/usr/bin/env bash
# Builds (Release) and runs bench/load_bench, issue 15's measurements in one run:
#   1. the columns crowd (1,000 walkers, 60 Hz), one watcher with full frames and one with
#      compact frames checked against a full watcher: bytes per character-frame;
#   2. the grid of 1,000 characters with 1, 10 and 100 watchers, full and compact frames:
#      delivery, skipped ticks and Immediate-to-frame latency, against the raw gRPC stream
#      limit for messages of the same size measured in the same run.
# Extra arguments go to every load_bench run.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset bench >/dev/null
cmake --build --preset bench
bench=./build-bench/bench/load_bench
$bench --world columns --characters 1000 --watchers 1 --seconds 5 --encoding full "$@"
$bench --world columns --characters 1000 --watchers 1 --seconds 5 --encoding compact --verify "$@"
$bench --world grid --characters 1000 --watchers 1,10,100 --seconds 5 --encoding full "$@"
$bench --world grid --characters 1000 --watchers 100 --seconds 5 --encoding compact "$@"
