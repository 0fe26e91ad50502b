#!/usr/bin/env bash
# The fuzz targets, for longer than CI runs them: builds the `fuzz` preset (Clang,
# optimised, ASan + UBSan, libFuzzer) and runs each target over its seed corpus and its
# regressions, for RUNS executions each (default 10,000,000) or SECONDS.
#   bash scripts/fuzz.sh [--runs N | --seconds S] [target...]
# Targets: scene_fuzzer request_fuzzer sequence_fuzzer (all by default). A failing input is
# kept in $GAZECAST_FUZZ_FINDINGS (default /tmp/gazecast-fuzz-findings): fix its cause, add
# it to tests/fuzz/regressions/TARGET/ and a test where the cause lives.
set -euo pipefail
cd "$(dirname "$0")/.."
limit=(-runs=10000000) seconds=86400
case "${1:-}" in
  --runs) limit=(-runs="$2"); shift 2 ;;
  --seconds) limit=(); seconds=$2; shift 2 ;;
esac
targets=("$@")
((${#targets[@]})) || targets=(scene_fuzzer request_fuzzer sequence_fuzzer)
bash scripts/setup.sh >/dev/null
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz --target "${targets[@]}"
# Malloc stacks and a long quarantine cost more than they find here.
export ASAN_OPTIONS=${ASAN_OPTIONS:-malloc_context_size=0:quarantine_size_mb=8}
declare -A flags=([sequence_fuzzer]="-max_len=128")
for target in "${targets[@]}"; do
  echo "== $target"
  # shellcheck disable=SC2086  # the flags are words
  bash tests/fuzz/run_fuzzer.sh "build-fuzz/tests/fuzz/$target" "$seconds" \
    "tests/fuzz/corpus/$target" "tests/fuzz/regressions/$target" -- \
    ${flags[$target]:-} "${limit[@]}"
done
