#!/usr/bin/env bash
# load_bench again and again under a sanitizer build (issue 31: the `pure virtual method
# called` abort seen once), until a run fails (an abort, a sanitizer report of ours, a
# non-zero exit) or RUNS pass. Each run creates worlds, opens and ends their watchers, and
# deletes them.
#   scripts/load_bench_loop.sh BUILD_DIR RUNS [load_bench arguments]
#   e.g. cmake --preset tsan && cmake --build --preset tsan --target load_bench
#        scripts/load_bench_loop.sh build-tsan 200 --characters 100 --watchers 20 --seconds 0.5
#
# Under ThreadSanitizer, Debian's gRPC is not instrumented: every object it hands from one
# of its threads to another (through atomics TSan cannot see) is reported, vptrs included.
# scripts/tsan.supp drops what gRPC's libraries do; of the rest, a report counts as ours
# when both of its accesses are made by our code (server/, bench/ at the top of the stack),
# and the others are counted as gRPC's, each run's in its line.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bench=$1/bench/load_bench
runs=$2
shift 2
export TSAN_OPTIONS="suppressions=$here/tsan.supp exitcode=0 ${TSAN_OPTIONS:-}"
log=$(mktemp)
trap 'rm -f "$log"' EXIT
for ((i = 1; i <= runs; ++i)); do
  status=0
  "$bench" "$@" >"$log" 2>&1 || status=$?
  read -r ours others < <(python3 "$here/tsan_reports.py" "$log")
  if ((status != 0 || ours > 0)) ||
     grep -q 'pure virtual\|AddressSanitizer\|LeakSanitizer\|runtime error' "$log"; then
    echo "load_bench_loop: run $i of $runs failed (exit $status, $ours reports of ours):"
    tail -n 120 "$log"
    exit 1
  fi
  echo "load_bench_loop: run $i passed ($others ThreadSanitizer reports inside gRPC's handoffs)"
done
echo "load_bench_loop: all $runs runs passed ($*)"
