# Sourced by scripts and tests that start gazecast-server or the bridge in the background.
# Both print {"event":"listening",...,"port":N} on standard output once they serve.

# wait_for_listening LOG PID: prints the port from LOG once it appears (up to 10 s); fails,
# showing LOG, if PID exits first or the time runs out.
wait_for_listening() {
  local port
  for _ in $(seq 200); do
    port=$(sed -n 's/.*"event":"listening".*"port":\([0-9]*\).*/\1/p' "$1")
    if [[ -n $port ]]; then
      echo "$port"
      return 0
    fi
    kill -0 "$2" 2>/dev/null || break
    sleep 0.05
  done
  echo "did not start listening:" >&2
  cat "$1" >&2
  return 1
}
