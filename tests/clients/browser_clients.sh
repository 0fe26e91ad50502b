#!/usr/bin/env bash
# gazecast-client's own tests, then the Node bridge and the viewer against a real
# gazecast-server:
#   browser_clients.sh GAZECAST_SERVER_BIN [SCREENSHOT_DIR]
# The bridge test talks WebSocket to the bridge; the viewer test loads the page in headless
# Chromium (Debian's /usr/bin/chromium, driven by playwright-core).
GAZECAST_SERVER_BIN=$1
here=$(cd "$(dirname "$0")" && pwd)
root=$here/../..
source "$here/lib.sh"
node_pids=()
trap 'for p in "${node_pids[@]}"; do kill "$p" 2>/dev/null || true; done; cleanup_servers' EXIT
for dir in node viewer; do
  [[ -d $root/client_examples/$dir/node_modules ]] || { echo "run scripts/setup.sh first (npm packages of client_examples/$dir)" >&2; exit 1; }
done

# gazecast-client (client_examples/js), no server needed: the frame player on the shared
# vectors (tests/vectors), the bridge client and the decoder on made-up messages, and npm
# installs of the package into a scratch folder.
(cd "$root/client_examples/js" && node --test test/)

# start_bridge TOKEN [WORLD] [ENCODING]: a bridge on a free port; sets BRIDGE_PORT.
start_bridge() {
  local log
  log=$(mktemp)
  server_logs+=("$log")
  node "$root/client_examples/node/bridge.js" --server "127.0.0.1:$SERVER_PORT" --token "$1" \
    --world "${2:-columns}" --encoding "${3:-full}" --listen 127.0.0.1:0 >"$log" 2>&1 &
  node_pids+=($!)
  BRIDGE_PORT=$(wait_for_listening "$log" "${node_pids[-1]}")
  for _ in $(seq 200); do
    grep -q '"status":"watching"' "$log" && return 0
    sleep 0.05
  done
  echo "the bridge did not reach its world:" >&2
  cat "$log" >&2
  return 1
}

start_server --world-token demo
start_bridge demo columns compact  # the bridge relays compact frames; the test decodes them
(cd "$root/client_examples/node" && GAZECAST_BRIDGE_URL="ws://127.0.0.1:$BRIDGE_PORT/ws" \
  GAZECAST_SERVER="127.0.0.1:$SERVER_PORT" GAZECAST_TOKEN=demo node --test test/)

# The viewer, on a room where a character stands among objects (nothing moves, so what the
# test aims at stays where it was when the test chose it).
start_server --world-scene "$here/viewer_room.json" --world-id room --world-token demo
start_bridge demo room
(cd "$root/client_examples/viewer" &&
  GAZECAST_VIEWER_URL="http://127.0.0.1:$BRIDGE_PORT/?character=ann" \
  GAZECAST_VIEWER_CHARACTER=ann GAZECAST_SCREENSHOTS="${2:-$(mktemp -d)}" node --test test/*.test.js)
# scenes/vr-meeting.json in the viewer: played into a STEPPED world in real time
# (play_scene.js), its people in headsets watched through a bridge.
start_server --no-world
play_log=$(mktemp)
server_logs+=("$play_log")
"$(dirname "$GAZECAST_SERVER_BIN")/gazecast-scene-calls" "$root/scenes/vr-meeting.json" --world meeting |
  node "$root/client_examples/node/play_scene.js" --server "127.0.0.1:$SERVER_PORT" >"$play_log" 2>&1 &
node_pids+=($!)
for _ in $(seq 200); do grep -q world_created "$play_log" && break; sleep 0.05; done
meeting_token=$(sed -n 's/.*"access_token":"\([^"]*\)".*/\1/p' "$play_log")
[[ -n $meeting_token ]] || { echo "the meeting was not created:" >&2; cat "$play_log" >&2; exit 1; }
start_bridge "$meeting_token" meeting
(cd "$root/client_examples/viewer" &&
  GAZECAST_VR_MEETING_URL="http://127.0.0.1:$BRIDGE_PORT/?character=bob" node --test test/vr_meeting.test.js)
echo "browser clients: all passed"
