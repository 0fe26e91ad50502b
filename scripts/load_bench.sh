#!/usr/bin/env bash
# Builds (Release) and runs bench/load_bench: Watch throughput, skipped ticks and
# Immediate-to-frame latency for N characters and W watchers, with the raw gRPC stream
# limit measured in the same run. Extra arguments go to load_bench.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh build-bench -DCMAKE_BUILD_TYPE=Release -DGAZECAST_BUILD_TESTS=OFF -DGAZECAST_BUILD_BENCH=ON
./build-bench/bench/load_bench --characters 1000 --watchers 1,10,100 --seconds 5 "$@"
