#!/usr/bin/env bash
# Builds and runs the benchmarks in bench/ (Release); extra arguments go to the benchmark.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset bench >/dev/null
cmake --build --preset bench
./build-bench/bench/gazecast_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true "$@"
