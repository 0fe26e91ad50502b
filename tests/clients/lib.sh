# Shared by the client-example tests: start a gazecast-server on a free loopback port, check
# a program's output. Source it; it needs GAZECAST_SERVER_BIN.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../../scripts/listening.sh"

server_pids=()
server_logs=()
cleanup_servers() {
  for pid in "${server_pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${server_pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  rm -f "${server_logs[@]}"
}
trap cleanup_servers EXIT

# start_server [gazecast-server flags...]: sets SERVER_PORT and SERVER_PID.
start_server() {
  local log
  log=$(mktemp)
  "$GAZECAST_SERVER_BIN" --listen 127.0.0.1:0 "$@" >"$log" 2>&1 &
  SERVER_PID=$!
  server_pids+=("$SERVER_PID")
  server_logs+=("$log")
  SERVER_PORT=$(wait_for_listening "$log" "$SERVER_PID")
}

# expect NAME TEXT REGEX: fails the test unless TEXT has a line matching REGEX.
expect() {
  if grep -Eq -- "$3" <<<"$2"; then
    echo "ok: $1"
  else
    echo "FAILED: $1: no line matches /$3/ in:" >&2
    echo "$2" >&2
    exit 1
  fi
}
