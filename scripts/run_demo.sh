#!/usr/bin/env bash
# The main job: install, build, and run the simulator on the paper's columns scene
# (Figures 5-6, a character walking between two rows of columns), printing a summary.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh build -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGAZECAST_BUILD_TESTS=OFF
./build/server/sim/gazecast-sim scenes/columns.json --summary "$@"
