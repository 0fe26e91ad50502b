#!/usr/bin/env bash
# The main job: install, build, then
#   1. the offline simulator on the paper's columns scene (Figures 5-6), as a summary;
#   2. gazecast-server with its embedded columns world, a client that walks two more
#      characters up and down the columns, and a few seconds of their live gaze;
#   3. the viewer: the Node bridge serving it, at the address printed; open it in a browser.
# Runs until Ctrl-C. GAZECAST_DEMO_SECONDS=N stops it after N seconds of serving the viewer;
# GAZECAST_DEMO_PORT picks the viewer's port (default 8080).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release

echo "== gazecast-sim scenes/columns.json --summary"
./build/server/sim/gazecast-sim scenes/columns.json --summary

source scripts/listening.sh

logs=$(mktemp -d)
pids=()
trap 'for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done; wait; rm -rf "$logs"' EXIT

echo "== gazecast-server (columns world), columns_walk and watch_demo"
./build/server/app/gazecast-server --listen 127.0.0.1:0 --world-token demo >"$logs/server" 2>&1 &
pids+=($!)
port=$(wait_for_listening "$logs/server" "${pids[-1]}")
server=127.0.0.1:$port
./build/client_examples/cpp/columns_walk --server "$server" --world columns --token demo \
  --seconds 86400 >"$logs/walk" 2>&1 &
pids+=($!)
./build/client_examples/cpp/watch_demo --server "$server" --token demo --add-character "" \
  --seconds "${DEMO_SECONDS:-4}"

echo "== viewer"
node client_examples/node/bridge.js --server "$server" --world columns --token demo \
  --listen "127.0.0.1:${GAZECAST_DEMO_PORT:-8080}" >"$logs/bridge" 2>&1 &
pids+=($!)
viewer_port=$(wait_for_listening "$logs/bridge" "${pids[-1]}")
echo "gazecast-server: $server (world 'columns', token 'demo')"
echo "viewer: open http://127.0.0.1:$viewer_port/?character=looks-ahead"
if [[ -n ${GAZECAST_DEMO_SECONDS:-} ]]; then
  sleep "$GAZECAST_DEMO_SECONDS"
else
  echo "(Ctrl-C stops the demo)"
  wait "${pids[0]}"
fi
