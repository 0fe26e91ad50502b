#!/bin/sh
# gazecast-router: renders the router template from the environment and runs nginx.
#   GAZECAST_ROUTER_KIND  grpc (default): the gRPC router in front of the replicas;
#     relay: the WebSocket relay in front of bridges (docker/router/relay.conf.template),
#     which are named by GAZECAST_BRIDGES (e.g. "bridge-1:8080 bridge-2:8080")
#   GAZECAST_REPLICAS  the replicas, space-separated HOST:PORT (e.g. "gazecast-1:50051 gazecast-2:50051")
#   GAZECAST_ROUTER_LISTEN  the address to listen on (default 0.0.0.0:8080)
#   GAZECAST_ROUTER_RESOLVE_S  seconds between looks at the replicas' addresses (default 2)
#   GAZECAST_ROUTER_FAILOVER  0 (default): a replica that is down keeps its worlds, whose
#     calls are UNAVAILABLE until it is back (replicas that checkpoint to a volume);
#     1: its worlds' calls go to the other replicas for 30 s, where clients create them again
# nginx resolves the replicas' names once, when it loads its configuration, but a replica
# that restarts comes back at a new address (a container's or a pod's). So this script
# waits until every name resolves, runs nginx, and reloads it whenever an address changes.
set -eu
template=/etc/gazecast/gazecast.conf.template
if [ "${GAZECAST_ROUTER_KIND:-grpc}" = relay ]; then
  : "${GAZECAST_BRIDGES:?name the bridges, e.g. GAZECAST_BRIDGES='bridge-1:8080 bridge-2:8080'}"
  template=/etc/gazecast/relay.conf.template
  # Interchangeable: a bridge that fails is passed over for 5 s.
  export GAZECAST_REPLICAS=$GAZECAST_BRIDGES GAZECAST_ROUTER_FAILOVER=relay
fi
: "${GAZECAST_REPLICAS:?name the replicas, e.g. GAZECAST_REPLICAS='gazecast-1:50051 gazecast-2:50051'}"
replicas=$GAZECAST_REPLICAS
if [ "${GAZECAST_ROUTER_FAILOVER:-0}" = relay ]; then
  peer="max_fails=1 fail_timeout=5s"
  export GAZECAST_ROUTER_UNAVAILABLE=""
elif [ "${GAZECAST_ROUTER_FAILOVER:-0}" = 1 ]; then
  peer="max_fails=1 fail_timeout=30s"
  export GAZECAST_ROUTER_UNAVAILABLE="the gazecast replica serving this world is unavailable; create the world again to place it on a live replica"
else
  peer="max_fails=0"
  export GAZECAST_ROUTER_UNAVAILABLE="the gazecast replica serving this world is unavailable; retry: the world comes back from its checkpoint when the replica restarts"
fi
servers=""
for replica in $replicas; do
  servers="$servers server $replica $peer;"
done
export GAZECAST_REPLICAS="$servers" GAZECAST_BRIDGES="$servers"
export GAZECAST_ROUTER_LISTEN="${GAZECAST_ROUTER_LISTEN:-0.0.0.0:8080}"
export GAZECAST_ROUTER_ACCESS_LOG=/dev/stdout
resolve_every=${GAZECAST_ROUTER_RESOLVE_S:-2}
envsubst '${GAZECAST_REPLICAS} ${GAZECAST_BRIDGES} ${GAZECAST_ROUTER_LISTEN} ${GAZECAST_ROUTER_ACCESS_LOG} ${GAZECAST_ROUTER_UNAVAILABLE}' \
  <"$template" >/tmp/gazecast.conf
cat >/tmp/nginx.conf <<CONF
# A fixed count: "auto" would count the host's cores, not the container's share.
worker_processes ${GAZECAST_ROUTER_WORKERS:-2};
# After a reload, old workers close their streams (Watch stays open for hours) within this.
worker_shutdown_timeout 30s;
pid /tmp/nginx.pid;
error_log /dev/stderr warn;
events {}
http {
  client_body_temp_path /tmp/body;
  proxy_temp_path /tmp/proxy;
  fastcgi_temp_path /tmp/fastcgi;
  uwsgi_temp_path /tmp/uwsgi;
  scgi_temp_path /tmp/scgi;
  include /tmp/gazecast.conf;
}
CONF

# The replicas' addresses, one "name address" line each; false while any name is unknown.
addresses() {
  for replica in $replicas; do
    name=${replica%:*}
    address=$(getent ahostsv4 "$name" | awk 'NR == 1 { print $1 }')
    [ -n "$address" ] || return 1
    echo "$name $address"
  done
}

# PID 1 until nginx takes over: a stop must not wait out the engine's grace period.
trap 'exit 143' TERM INT
until known=$(addresses); do
  echo "gazecast-router: waiting for the replicas' names to resolve ($replicas)" >&2
  sleep "$resolve_every"
done
# The watcher reloads nginx (this process, once exec'd) with SIGHUP, once nginx itself
# accepts the configuration with the new addresses (else it tries again). nginx needs every
# name to resolve: while a replica is down its name does not, the last addresses stay, and
# calls for its worlds fail as UNAVAILABLE until it is back.
(
  trap - TERM INT
  while sleep "$resolve_every" && kill -0 $$ 2>/dev/null; do
    if now=$(addresses) && [ "$now" != "$known" ] &&
      nginx -t -q -c /tmp/nginx.conf 2>/dev/null; then
      echo "gazecast-router: replica addresses changed, reloading:" $now >&2
      known=$now
      kill -HUP $$ || exit 0
    fi
  done
) &
trap - TERM INT
exec nginx -c /tmp/nginx.conf -g 'daemon off;'
