#!/usr/bin/env bash
# load_bench again and again under a sanitizer build (issue 31: the `pure virtual method
# called` abort seen once), until a run fails (an abort, a sanitizer report, a non-zero exit)
# or RUNS pass. Each run creates worlds, opens and ends their watchers, and deletes them.
#   scripts/load_bench_loop.sh BUILD_DIR RUNS [load_bench arguments]
#   e.g. cmake --preset tsan && cmake --build --preset tsan --target load_bench
#        scripts/load_bench_loop.sh build-tsan 200 --characters 200 --watchers 1,20 --seconds 1
set -uo pipefail
bench=$1/bench/load_bench
runs=$2
shift 2
log=$(mktemp)
trap 'rm -f "$log"' EXIT
for ((i = 1; i <= runs; ++i)); do
  status=0
  "$bench" "$@" >"$log" 2>&1 || status=$?
  if ((status != 0)) || grep -q 'pure virtual\|Sanitizer\|runtime error' "$log"; then
    echo "load_bench_loop: run $i of $runs failed (exit $status):"
    tail -n 80 "$log"
    exit 1
  fi
  ((i % 10 == 0)) && echo "load_bench_loop: $i runs passed"
done
echo "load_bench_loop: all $runs runs passed ($*)"
