#!/usr/bin/env bash
# Builds and runs the benchmarks in bench/ (Release); extra arguments go to the benchmark.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh build-bench -DCMAKE_BUILD_TYPE=Release -DGAZECAST_BUILD_TESTS=OFF -DGAZECAST_BUILD_BENCH=ON
./build-bench/bench/gazecast_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true "$@"
