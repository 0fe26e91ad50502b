#!/usr/bin/env bash
# Builds (Release) and runs bench/load_bench: Watch throughput, skipped ticks and
# Immediate-to-frame latency for N characters and W watchers, with the raw gRPC stream
# limit measured in the same run. Extra arguments go to load_bench.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset bench >/dev/null
cmake --build --preset bench
./build-bench/bench/load_bench --characters 1000 --watchers 1,10,100 --seconds 5 "$@"
