#!/usr/bin/env bash
# The main job: install, build, then
#   1. the offline simulator on the paper's columns scene (Figures 5-6), as a summary;
#   2. gazecast-server with its embedded columns world, and a small client that adds a
#      second character and prints a few seconds of both characters' live gaze.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh build -DCMAKE_BUILD_TYPE=RelWithDebInfo

echo "== gazecast-sim scenes/columns.json --summary"
./build/server/sim/gazecast-sim scenes/columns.json --summary

echo "== gazecast-server (columns world) and watch_demo"
log=$(mktemp)
./build/server/app/gazecast-server --listen 127.0.0.1:0 --world-token demo >"$log" 2>&1 &
server=$!
trap 'kill -TERM $server 2>/dev/null || true; rm -f "$log"' EXIT
port=""
for _ in $(seq 100); do  # up to 10 s for the server to say where it listens
  port=$(sed -n 's/.*"event":"listening".*"port":\([0-9]*\).*/\1/p' "$log")
  [[ -n $port ]] && break
  kill -0 $server 2>/dev/null || { cat "$log"; exit 1; }
  sleep 0.1
done
[[ -n $port ]] || { echo "gazecast-server did not start"; cat "$log"; exit 1; }
./build/client_examples/cpp/watch_demo --server "127.0.0.1:$port" --token demo --seconds "${DEMO_SECONDS:-4}"
kill -TERM $server
wait $server
