#!/usr/bin/env bash
# The fuzz targets, for longer than CI runs them: builds the `fuzz` preset (Clang,
# optimised, ASan + UBSan, libFuzzer) and runs each target over its seed corpus and its
# regressions, for RUNS executions each (default 10,000,000) or SECONDS.
#   bash scripts/fuzz.sh [--fast] [--jobs N] [--runs N | --seconds S] [target...]
# Targets: scene_fuzzer request_fuzzer sequence_fuzzer (all by default).
#   --fast    runs the `fuzz-fast` preset's build instead (libFuzzer, no sanitizers): the
#             sequence fuzzer steps whole worlds and runs some five times faster without
#             ASan + UBSan (about 1,500 against 300 executions a second here). Every input
#             the run kept is then replayed once under the `fuzz` preset's sanitizers.
#   --jobs N  N runs of each target side by side (one per core), RUNS/N executions each.
# A failing input is kept in $GAZECAST_FUZZ_FINDINGS (default /tmp/gazecast-fuzz-findings):
# fix its cause, add it to tests/fuzz/regressions/TARGET/ and a test where the cause lives.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=10000000 seconds=86400 fast=0 jobs=1
while (($#)); do
  case "$1" in
    --fast) fast=1; shift ;;
    --jobs) jobs=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --seconds) runs=''; seconds=$2; shift 2 ;;
    *) break ;;
  esac
done
targets=("$@")
((${#targets[@]})) || targets=(scene_fuzzer request_fuzzer sequence_fuzzer)
bash scripts/setup.sh >/dev/null
preset=fuzz
((fast)) && preset=fuzz-fast
for p in $preset fuzz; do  # fuzz too under --fast: it replays the kept inputs
  cmake --preset "$p" >/dev/null
  cmake --build --preset "$p" --target "${targets[@]}"
  ((fast)) || break
done
# Malloc stacks and a long quarantine cost more than they find here.
export ASAN_OPTIONS=${ASAN_OPTIONS:-malloc_context_size=0:quarantine_size_mb=8}
declare -A flags=([sequence_fuzzer]="-max_len=256")
kept=$(mktemp -d)
trap 'rm -rf "$kept"' EXIT
status=0
for target in "${targets[@]}"; do
  limit=()
  [[ -n $runs ]] && limit=(-runs=$((runs / jobs)))
  pids=()
  for ((job = 1; job <= jobs; ++job)); do
    echo "== $target (job $job of $jobs)"
    # shellcheck disable=SC2086  # the flags are words
    GAZECAST_FUZZ_KEEP="$kept/$target-$job" bash tests/fuzz/run_fuzzer.sh \
      "build-$preset/tests/fuzz/$target" "$seconds" \
      "tests/fuzz/corpus/$target" "tests/fuzz/regressions/$target" -- \
      ${flags[$target]:-} "${limit[@]}" -seed=$((job * 7919)) &
    pids+=($!)
  done
  for pid in "${pids[@]}"; do wait "$pid" || status=1; done
  if ((fast)); then
    echo "== $target: the kept inputs under ASan + UBSan"
    for ((job = 1; job <= jobs; ++job)); do
      # -runs=0: each input of the corpus once, then stop.
      # shellcheck disable=SC2086  # the flags are words
      bash tests/fuzz/run_fuzzer.sh "build-fuzz/tests/fuzz/$target" "$seconds" \
        "$kept/$target-$job" -- ${flags[$target]:-} -runs=0 || status=1
    done
  fi
done
exit "$status"
