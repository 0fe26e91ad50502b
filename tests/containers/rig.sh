#!/usr/bin/env bash
# The containers tier: builds every image (scripts/build_images.sh), brings up
# docker/compose.yaml under its own project name and free host ports, and checks it:
# each container's health check (the bridges': ready, /readyz); the viewer, through the
# relay and a bridge, in headless Chromium showing the driver's walkers; browsers spread by
# the relay over both bridges (relay_spread.mjs); calls through the router; a killed replica's
# worlds UNAVAILABLE while the other's answer; and its worlds back from its checkpoint
# volume once its container starts again (tests/containers/rig_test.py).
#   rig.sh [SCREENSHOT_DIR]
# Exits 77 (ctest: skipped) with the reason where no container engine can run.
set -euo pipefail
shots=${1:-$(mktemp -d)}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
cd "$root"
source scripts/container_engine.sh
gazecast_engine_or_skip compose
# rig_test.py's Python: the gazecast package in a fresh venv.
source tests/clients/python_env.sh
venv=$(mktemp -d)
trap 'rm -rf "$venv"' EXIT  # until finish (below) takes over
gazecast_python_env "$venv"

bash scripts/build_images.sh

free_port() {
  /usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}
for port in GAZECAST_ROUTER_PORT GAZECAST_VIEWER_PORT GAZECAST_REPLICA_1_PORT GAZECAST_REPLICA_2_PORT; do
  printf -v "$port" %s "$(free_port)"
  export "${port?}"
done
export GAZECAST_ADMIN_TOKEN=rig-test-admin
project=gazecast-rig-test
compose() { "${COMPOSE[@]}" -p "$project" -f docker/compose.yaml "$@"; }
finish() {
  local status=$?
  if ((status != 0)); then
    echo "---- the rig's logs (the test failed) ----" >&2
    # (less the bridge's GetWorld polls in the router's access log)
    compose logs 2>&1 | grep -v " /gazecast.v1.Gazecast/GetWorld$" | tail -n 200 >&2 || true
  fi
  compose down -v >/dev/null 2>&1 || true
  "$ENGINE" network rm "${project}_default" >/dev/null 2>&1 || true  # podman-compose leaves it
  rm -rf "$venv"
  exit "$status"
}
compose down -v >/dev/null 2>&1 || true  # what a run that was stopped left behind
trap finish EXIT
compose up -d

# container SERVICE: the name of the service's container.
container() {
  "$ENGINE" ps -a --filter "label=com.docker.compose.project=$project" \
    --filter "label=com.docker.compose.service=$1" --format '{{.Names}}' | awk 'NR == 1'
}
# healthy CONTAINER: true once its image's (or compose's) health check passes.
healthy() {
  if [[ $ENGINE == podman ]]; then
    podman healthcheck run "$1" >/dev/null 2>&1
  else
    [[ $(docker inspect --format '{{.State.Health.Status}}' "$1") == healthy ]]
  fi
}
for service in gazecast-1 gazecast-2 router bridge-1 bridge-2 relay; do
  name=$(container "$service")
  [[ -n $name ]] || { echo "FAILED: compose started no $service container" >&2; exit 1; }
  for _ in $(seq 120); do
    healthy "$name" && break
    sleep 0.5
  done
  healthy "$name" || { echo "FAILED: $name ($service) never passed its health check" >&2; exit 1; }
  echo "ok: $service ($name) passes its health check"
done

node "$here/viewer_walkers.mjs" "http://127.0.0.1:$GAZECAST_VIEWER_PORT/?character=looks-ahead" \
  "$shots/rig-viewer.png"
node "$here/relay_spread.mjs" "ws://127.0.0.1:$GAZECAST_VIEWER_PORT/ws" 8

replica_args=()
for n in 1 2; do
  port_var=GAZECAST_REPLICA_${n}_PORT
  replica_args+=(--replica "127.0.0.1:${!port_var}=$(container "gazecast-$n")")
done
"$GAZECAST_PYTHON" "$here/rig_test.py" --router "127.0.0.1:$GAZECAST_ROUTER_PORT" \
  --admin-token "$GAZECAST_ADMIN_TOKEN" --engine "$ENGINE" "${replica_args[@]}"
echo "containers: all passed"
