#!/usr/bin/env bash
# The fidelity report: builds gazecast-fidelity (the release preset) and prints every lifelike-eyes
# measure (R20-R25) beside its human reference and source, as a Markdown table; exits 1 when
# one falls outside its acceptance band. Extra argument: the number of seeds (20).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release --target gazecast-fidelity
./build/tests/gazecast-fidelity "$@"
