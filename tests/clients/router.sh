#!/usr/bin/env bash
# The containerized rig's topology without containers: nginx as the gRPC router (the same
# docker/router template) in front of three gazecast-server replicas, all on loopback.
#   router.sh GAZECAST_SERVER_BIN
GAZECAST_SERVER_BIN=$1
here=$(cd "$(dirname "$0")" && pwd)
root=$here/../..
source "$here/lib.sh"
source "$here/python_env.sh"
work=$(mktemp -d)
nginx_pid=""
trap '[[ -n $nginx_pid ]] && kill "$nginx_pid" 2>/dev/null; cleanup_servers; rm -rf "$work"' EXIT
gazecast_python_env "$work/venv"

replicas=()
pids=()
dirs=()
for n in 1 2 3; do
  # Each replica checkpoints its worlds, so one can be restarted without losing them.
  mkdir -p "$work/checkpoints-$n"
  start_server --no-world --admin-token admin --checkpoint-dir "$work/checkpoints-$n"
  replicas+=("127.0.0.1:$SERVER_PORT")
  pids+=("$SERVER_PID")
  dirs+=("$work/checkpoints-$n")
done

# A free port for the router: bind to 0 and read it back, then let nginx take it.
router_port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
servers=""
for r in "${replicas[@]}"; do servers+="server $r max_fails=1 fail_timeout=30s; "; done
mkdir -p "$work/temp"
sed -e "s|\${GAZECAST_REPLICAS}|$servers|" -e "s|\${GAZECAST_ROUTER_LISTEN}|127.0.0.1:$router_port|" \
  -e "s|\${GAZECAST_ROUTER_ACCESS_LOG}|$work/access.log|" \
  -e "s|\${GAZECAST_ROUTER_UNAVAILABLE}|the gazecast replica serving this world is unavailable; create the world again to place it on a live replica|" \
  "$root/docker/router/gazecast.conf.template" >"$work/gazecast.conf"
{
  [[ $(id -u) -eq 0 ]] && echo "user root;"
  cat <<CONF
worker_processes 1;
daemon off;
pid $work/nginx.pid;
error_log $work/error.log warn;
events {}
http {
  client_body_temp_path $work/temp/body;
  proxy_temp_path $work/temp/proxy;
  fastcgi_temp_path $work/temp/fastcgi;
  uwsgi_temp_path $work/temp/uwsgi;
  scgi_temp_path $work/temp/scgi;
  include $work/gazecast.conf;
}
CONF
} >"$work/nginx.conf"
/usr/sbin/nginx -p "$work" -c "$work/nginx.conf" &
nginx_pid=$!
for _ in $(seq 100); do
  (exec 3<>"/dev/tcp/127.0.0.1/$router_port") 2>/dev/null && break
  sleep 0.05
done

"$GAZECAST_PYTHON" "$here/router_test.py" --router "127.0.0.1:$router_port" \
  --replicas "$(IFS=,; echo "${replicas[*]}")" --pids "$(IFS=,; echo "${pids[*]}")" \
  --access-log "$work/access.log" --server-bin "$GAZECAST_SERVER_BIN" \
  --checkpoint-dirs "$(IFS=,; echo "${dirs[*]}")"
