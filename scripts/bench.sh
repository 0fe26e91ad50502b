#!/usr/bin/env bash
# Builds and runs the benchmarks in bench/ (Release); extra arguments go to the benchmark.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset bench >/dev/null
cmake --build --preset bench
# Medians of three (the 10,000-character brute force runs once: see the bench), then issue
# 14's table from the same run. The JSON report stays in build-bench/bench.json.
./build-bench/bench/gazecast_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
  --benchmark_out=build-bench/bench.json --benchmark_out_format=json "$@"
echo
python3 scripts/bench_summary.py build-bench/bench.json
