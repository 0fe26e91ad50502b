#!/usr/bin/env bash
# The gazecast Python package (R35) pip-installed into a fresh venv over Debian's python3,
# its unit tests (the frame player on the shared vectors, the compact decoder), and the
# Python client examples run with it against a real gazecast-server:
#   python_clients.sh GAZECAST_SERVER_BIN GAZECAST_SIM_BIN SCENE_CALLS_BIN
GAZECAST_SERVER_BIN=$1
sim=$2
scene_calls=$3
here=$(cd "$(dirname "$0")" && pwd)
examples=$here/../../client_examples/python
scenes=$here/../../scenes
source "$here/lib.sh"
source "$here/python_env.sh"
work=$(mktemp -d)
trap 'cleanup_servers; rm -rf "$work"' EXIT
gazecast_python_env "$work/venv"
python=$GAZECAST_PYTHON
"$python" -c 'import gazecast, sys; assert gazecast.__file__.startswith(sys.prefix), gazecast.__file__'
echo "ok: gazecast installed into a fresh venv"
"$python" -m unittest discover -s "$examples/tests"

# record_stepped: every shipped scene recorded through the service equals the simulator's
# run of it, record for record: requests, purges, object changes, set_body and
# set_controllers steps, tag controllers.
start_server --no-world
for path in "$scenes"/*.json; do
  scene=$(basename "$path" .json)
  "$python" "$examples/record_stepped.py" --server "127.0.0.1:$SERVER_PORT" \
    --scene "$path" --world "rec-$scene" --out "$work/$scene.jsonl" --scene-calls "$scene_calls"
  "$sim" "$path" --out "$work/$scene-sim.jsonl"
  "$python" "$here/same_records.py" "$work/$scene.jsonl" "$work/$scene-sim.jsonl"
done
# A scene that is not valid is refused with what and where, and nothing is recorded.
printf '{"characters":[{"id":"a","position":[0,0,0]}],"script":[{"at_s":1,"set_body":{"character":"a","heading":10}}]}' >"$work/bad.json"
if err=$("$python" "$examples/record_stepped.py" --server "127.0.0.1:$SERVER_PORT" --scene "$work/bad.json" \
  --scene-calls "$scene_calls" --out "$work/bad.jsonl" 2>&1); then
  echo "FAILED: an invalid scene was recorded" >&2; exit 1
fi
expect "bad scene refused" "$err" 'bad.json: /script/0/set_body/heading: unknown key'

# click_to_look: the menu on the server's start-up columns world.
start_server --world-token demo
out=$(printf '%s\n' "gaze gold-sphere" "wait 2" "glance 3" "monitor gold-column 1" "wait 2.5" \
  "purge gold-column" "glance nothing-here" "now" "gaze col-right-3" "gaze 3 5" "wait 1" \
  "traits shyness=1 curiosity=0.2" "talk nobody" "quit" |
  timeout 60 "$python" "$examples/click_to_look.py" --server "127.0.0.1:$SERVER_PORT" --token demo)
echo "$out"
expect "objects listed" "$out" '^ +17  gold-sphere +[0-9.]+ m  interest 1.00'
expect "gaze accepted" "$out" '^gaze gold-sphere: accepted \(menu-gaze-1, tick [0-9]+\)'
expect "gaze carried out" "$out" 'menu-gaze-1: arrived'
expect "glance by number" "$out" '^glance col-left-3: accepted'
expect "monitor accepted" "$out" '^monitor gold-column: accepted'
expect "monitor looks" "$out" 'menu-monitor-3: started'
expect "purge removes it" "$out" '^purge gold-column: removed 1'
expect "unknown object named" "$out" "no object 'nothing-here'"
expect "current look" "$out" '^walker looks at '
# R31: a priority 5 gaze takes the look from the priority 0 one before it arrives. The
# first looks far from where the monitor left the eyes (col-right-3 ahead on the right, the
# gold column ahead on the left), so it is still on its way when the second arrives; a
# target next to the gold column (the gold sphere) could arrive in its first tick.
expect "priority accepted" "$out" '^gaze col-left-3: accepted \(menu-gaze-[0-9]+'
expect "holder preempted" "$out" 'menu-gaze-[0-9]+: ended preempted'
# R32: traits set over UpdateProfile (curiosity 0.2: p_look_around 0.32); R29: a
# conversation with a character the world does not have is refused, naming it.
expect "traits set" "$out" '^traits: curiosity 0.20, shyness 1.00; p_look_around 0.32'
expect "conversation refused" "$out" "^talk: NOT_FOUND.*nobody"
# watch_compact: the start-up world's compact stream, decoded, is its full stream within
# the quantum at every tick both delivered, in a fraction of the bytes.
out=$(timeout 60 "$python" "$examples/watch_compact.py" --server "127.0.0.1:$SERVER_PORT" --token demo \
  --seconds 4 --verify)
echo "$out" | tail -3
expect "compact frames decoded" "$out" '^t +[0-9.]+ s  [0-9]+ frames, [0-9.]+ B per character-frame; walker '
expect "compact frames verified" "$out" '^verified [1-9][0-9]+ ticks: 0 differences'
# A wrong token is told plainly.
if err=$(timeout 20 "$python" "$examples/click_to_look.py" --server "127.0.0.1:$SERVER_PORT" --token wrong </dev/null 2>&1); then
  echo "FAILED: a wrong token was accepted" >&2; exit 1
fi
expect "wrong token refused" "$err" 'PERMISSION_DENIED'
# click_to_look's actions (R33) on the drink scene's world: started on the can and the
# friend, its periods reported, stopped.
scenes=$(cd "$(dirname "$0")/../../scenes" && pwd)
start_server --world-scene "$scenes/drink.json" --world-id drink --world-token demo
out=$(printf '%s\n' "act drink cup=can companion=friend" "wait 2.5" "stop drink" "wait 0.5" "quit" |
  timeout 60 "$python" "$examples/click_to_look.py" --server "127.0.0.1:$SERVER_PORT" \
    --world drink --token demo --character drinker)
echo "$out" | tail -12
expect "act starts the action" "$out" '^act drink on drinker: cup=can, companion=char friend'
expect "its start is heard" "$out" '\] drink: action_started'
expect "its periods are heard" "$out" '\] drink/lift: period_started'
expect "its looks are heard" "$out" '\] action:drink:immediate:1: arrived'
expect "stop cancels it" "$out" '\] drink: action_cancelled action_stopped'
echo "python clients: all passed"
