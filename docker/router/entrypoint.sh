#!/bin/sh
# gazecast-router: renders the router template from the environment and runs nginx.
#   GAZECAST_REPLICAS  the replicas, space-separated HOST:PORT (e.g. "gazecast-1:50051 gazecast-2:50051")
#   GAZECAST_ROUTER_LISTEN  the address to listen on (default 0.0.0.0:8080)
set -eu
: "${GAZECAST_REPLICAS:?name the replicas, e.g. GAZECAST_REPLICAS='gazecast-1:50051 gazecast-2:50051'}"
servers=""
for replica in $GAZECAST_REPLICAS; do
  servers="$servers server $replica max_fails=1 fail_timeout=30s;"
done
export GAZECAST_REPLICAS="$servers"
export GAZECAST_ROUTER_LISTEN="${GAZECAST_ROUTER_LISTEN:-0.0.0.0:8080}"
export GAZECAST_ROUTER_ACCESS_LOG=/dev/stdout
envsubst '${GAZECAST_REPLICAS} ${GAZECAST_ROUTER_LISTEN} ${GAZECAST_ROUTER_ACCESS_LOG}' \
  </etc/gazecast/gazecast.conf.template >/tmp/gazecast.conf
cat >/tmp/nginx.conf <<CONF
worker_processes auto;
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
exec nginx -c /tmp/nginx.conf -g 'daemon off;'
