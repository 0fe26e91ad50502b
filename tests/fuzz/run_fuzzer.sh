#!/usr/bin/env bash
# Runs one fuzz target: run_fuzzer.sh BINARY SECONDS CORPUS_DIR... [-- libFuzzer flags...]
# New inputs go to a scratch directory, never into the seed corpus in the tree. An input
# that fails (crash, sanitizer report, broken invariant, timeout) is kept in
# $GAZECAST_FUZZ_FINDINGS (default /tmp/gazecast-fuzz-findings) and fails the run; make it
# a regression test. Prints the run's summary: executions, speed, corpus. With
# GAZECAST_FUZZ_KEEP=DIR the new inputs go to DIR and stay there.
set -euo pipefail
binary=$1 seconds=$2
shift 2
corpora=() flags=()
while (($#)) && [[ $1 != -- ]]; do corpora+=("$1"); shift; done
(($#)) && shift && flags=("$@")
findings=${GAZECAST_FUZZ_FINDINGS:-/tmp/gazecast-fuzz-findings}
mkdir -p "$findings"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
new=${GAZECAST_FUZZ_KEEP:-$scratch/new}
mkdir -p "$new"
status=0
"$binary" -max_total_time="$seconds" -print_final_stats=1 -timeout=10 -rss_limit_mb=4096 \
  -artifact_prefix="$findings/$(basename "$binary")-" "${flags[@]}" "$new" "${corpora[@]}" \
  >"$scratch/log" 2>&1 || status=$?
grep -E "INFO: seed corpus|^#[0-9]+[[:space:]]+DONE|^Done|stat::number_of_executed_units|stat::average_exec_per_sec|ERROR|SUMMARY|invariant violated|artifact" \
  "$scratch/log" || true
if ((status != 0)); then
  echo "fuzz: $(basename "$binary") failed (exit $status); its input is in $findings" >&2
  tail -40 "$scratch/log" >&2
fi
exit "$status"
