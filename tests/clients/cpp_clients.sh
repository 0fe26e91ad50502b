#!/usr/bin/env bash
# The C++ client examples against a real gazecast-server:
#   cpp_clients.sh GAZECAST_SERVER_BIN EXAMPLES_DIR
GAZECAST_SERVER_BIN=$1
examples=$2
source "$(dirname "$0")/lib.sh"
start_server --no-world
address=127.0.0.1:$SERVER_PORT

# columns_walk: both presets walk; a line a second naming each, and the looks-around walker
# looks at columns while the looks-ahead one mostly keeps its default direction. 8 s: the
# looks-around walker may spend its first 4 s on random directions (R7, R8), as it does with
# this world's seed since R41 changed which ticks draw from the walkers' random streams.
out=$("$examples/columns_walk" --server "$address" --seconds 8)
echo "$out"
expect "a line a second" "$out" '^t=  3s'
expect "both walkers on each line" "$out" '^t=  1s \| looks-ahead: .* \| looks-around: '
expect "looks-around looks at columns" "$out" 'looks-around:.* col-'
[[ $(grep -c '^t=' <<<"$out") -ge 4 ]] || { echo "FAILED: fewer than 4 seconds printed" >&2; exit 1; }

# Joining the server's start-up world (as the demo does): the walkers are added, then removed.
start_server --world-token demo
out=$("$examples/columns_walk" --server "127.0.0.1:$SERVER_PORT" --world columns --token demo --seconds 2)
expect "joined the columns world" "$out" '^t=  1s \| looks-ahead: .* \| looks-around: .* \| walker: '
# The demo's three characters (the start-up walker and these two) keep lanes a metre apart
# and never come within 0.5 m of each other.
closest=$(sed -n 's/^closest: \([0-9.]*\) m .*lanes \([0-9.]*\) m apart.*/\1 \2/p' <<<"$out")
[[ -n $closest ]] || { echo "FAILED: no closing 'closest:' line in: $out" >&2; exit 1; }
awk -v c="$closest" 'BEGIN { split(c, d, " "); exit !(d[1] >= 0.5 && d[2] >= 0.5) }' ||
  { echo "FAILED: the demo's characters came too close: $closest" >&2; exit 1; }
echo "ok: the demo's characters keep apart ($closest m: closest, lanes)"

# watch_demo: a visitor joins and talks with the walker (R29), speaking: it looks at the
# walker by the conversation's requests (R28's social column).
out=$("$examples/watch_demo" --server "127.0.0.1:$SERVER_PORT" --world columns --token demo \
  --talk-with walker --seconds 3)
echo "$out" | tail -4
expect "watch_demo prints frames" "$out" '^ +[0-9.]+  walker '
expect "the visitor talks to the walker" "$out" '^ +[0-9.]+  visitor +char walker +immediate .* at walker'
expect "full frames measured" "$out" '^[0-9]+ frames, [0-9.]+ bytes per character-frame on the wire \(full\)'
# The same with compact frames, in an area around the walker (itself at its centre).
out=$("$examples/watch_demo" --server "127.0.0.1:$SERVER_PORT" --world columns --token demo \
  --add-character "" --compact --near walker --radius 3 --seconds 2)
echo "$out" | tail -3
expect "compact frames decoded" "$out" '^ +[0-9.]+  walker '
expect "compact frames measured" "$out" '^[0-9]+ frames, [0-9.]+ bytes per character-frame on the wire \(compact\)'

# navigate: Immediate on the collision course, the look happens, the body steps round.
out=$("$examples/navigate" --server "$address")
echo "$out"
expect "Immediate on the collision course" "$out" 'collision course with barrel in [0-9.]+ s: Immediate accepted'
expect "the look starts" "$out" 'event started for look-barrel'
expect "the eyes arrive" "$out" 'event arrived for look-barrel'
expect "looked at it" "$out" '^looked at barrel from'
expect "stepped round it" "$out" '^closest approach: [0-9.]+ m clear'
expect "reached the goal" "$out" 'reached the goal'

# The container health check's probe: SERVING from a live server, 2 when nothing listens.
probe=$(dirname "$GAZECAST_SERVER_BIN")/gazecast-health-probe
expect "health probe: serving" "$("$probe" --address "$address")" ': SERVING$'
if "$probe" --address 127.0.0.1:1 --timeout-ms 500 >/dev/null; then
  echo "FAILED: the probe passed with no server" >&2; exit 1
fi

# action_avatar (R33): an avatar plays its own clips as the drink action's periods start,
# in the shipped drink scene's world.
scenes=$(cd "$(dirname "$0")/../../scenes" && pwd)
start_server --world-scene "$scenes/drink.json" --world-id drink --world-token demo
out=$("$examples/action_avatar" --server "127.0.0.1:$SERVER_PORT" --world drink --token demo \
  --timeout-s 20)
echo "$out" | tail -6
expect "the action starts" "$out" '^play animation drink at tick [0-9]+'
expect "its periods start in order" "$out" '^play animation drink/sip at tick [0-9]+'
expect "its looks are reported" "$out" 'look action:drink:immediate:1: arrived'
expect "it ends" "$out" '^action drink ended at tick [0-9]+'

# --actions-dir: a world whose react controller names an action only the directory defines
# starts; a malformed template stops the server with its file and place.
actions=$(mktemp -d)
echo '{"name": "catch", "targets": ["ball"], "duration_s": 1,
       "periods": [{"name": "reach", "at_s": 0,
                    "requests": [{"immediate": {"target": "ball", "glance": "gaze"}}]}]}' \
  >"$actions/catch.json"
sed 's/"actions": \[/"unused": [/' "$scenes/catch-react.json" | python3 -c '
import json, sys
scene = json.load(sys.stdin); scene.pop("unused"); print(json.dumps(scene))' >"$actions/scene.json.in"
start_server --actions-dir "$actions" --world-scene "$actions/scene.json.in" --world-id catch
expect "a react world on --actions-dir's action" "$("$probe" --address "127.0.0.1:$SERVER_PORT")" ': SERVING$'
echo '{"name": "bad", "periods": [{"name": "p", "requests": [{"immediate": {"target": "x"}}]}]}' \
  >"$actions/bad.json"
if out=$("$GAZECAST_SERVER_BIN" --listen 127.0.0.1:0 --actions-dir "$actions" 2>&1); then
  echo "FAILED: the server started with a bad template" >&2; exit 1
fi
expect "a bad template is named" "$out" 'bad.json: /periods/0/requests/0/immediate/target: unknown target'
rm -rf "$actions"

# Running an example again on the same server works (it deletes its world at the end).
"$examples/navigate" --server "$address" >/dev/null
echo "cpp clients: all passed"
