#!/bin/bash
# gazecast-router-health: healthy while nginx accepts connections on the router's gRPC port
# (GAZECAST_ROUTER_LISTEN, default 0.0.0.0:8080). The image's HEALTHCHECK and the Kubernetes
# probes run it; one word, as podman plays an exec probe by joining its words into a shell line.
listen=${GAZECAST_ROUTER_LISTEN:-0.0.0.0:8080}
exec 3<>"/dev/tcp/127.0.0.1/${listen##*:}"
