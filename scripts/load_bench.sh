#!/usr/bin/env bash
# Builds (Release) and runs bench/load_bench: issue 15's measurements, in one run, each
# configuration with the raw gRPC stream limit for messages of its mean size beside it:
#   1. the columns crowd (1,000 walkers, 60 Hz), one watcher with full frames, then one with
#      compact frames checked against a full watcher: bytes per character-frame;
#   2. 1,000 watchers, each of its 50 nearest characters at 30 Hz (compact), for 15 s: due
#      frames delivered, resident memory each second of the window, CPU per message;
#   3. one watcher with a 1 Mbit/s budget (125,000 B/s) over the 1,000 characters, nearest
#      first: its most bytes in any second, and whether its nearest 50 came every tick;
#   4. 1, 10 and 100 watchers of every character, full frames, then 100 with compact ones:
#      delivery, skipped ticks, Immediate-to-frame latency;
#   5. bench/fanout_bench: the fan-out's own CPU per message of configuration 2, without gRPC.
# Extra arguments go to every load_bench run.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset bench >/dev/null
cmake --build --preset bench --target load_bench fanout_bench
bench=./build-bench/bench/load_bench
$bench --world columns --watchers 1 --encoding full "$@"
$bench --world columns --watchers 1 --encoding compact --verify "$@"
$bench --world grid --watchers 1000 --encoding compact --nearest 50 --rate-hz 30 --seconds 15 "$@"
$bench --world grid --watchers 1 --encoding compact --nearest 1000 --check-nearest 50 \
  --budget 125000 --omit-awareness "$@"
$bench --world grid --watchers 1,10,100 --encoding full "$@"
$bench --world grid --watchers 100 --encoding compact "$@"
./build-bench/bench/fanout_bench --benchmark_counters_tabular=true
