#!/usr/bin/env bash
# The fleet recipe (deploy/kubernetes) under `podman kube play`: the manifests parse, name
# only the recipe's images and hang together (kube_play.py, which also writes the
# StatefulSet and Deployment as the Pods podman plays); the pods start; each container's
# liveness probe (grpc.health.v1 for the replicas) passes; from another container on the
# pods' network, grpc.health.v1 answers SERVING at each replica's stable name and through
# the router; and the relay tier (relay.yaml): a bridge is not ready (/readyz 503) before
# its world exists, and once the driver has made the world it is ready, through the relay.
#   kube.sh
# Exits 77 (ctest: skipped) with the reason where podman cannot run.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
cd "$root"
source scripts/container_engine.sh
# podman kube play: podman only.
GAZECAST_ENGINE=podman gazecast_engine_or_skip

bash scripts/build_images.sh server router bridge driver
network=gazecast-kube-test
claims=(checkpoints-gazecast-0 checkpoints-gazecast-1)
work=$(mktemp -d)
finish() {
  local status=$?
  if ((status != 0)); then
    for pod in gazecast-0 gazecast-1 gazecast-router gazecast-bridge gazecast-relay; do
      echo "---- $pod's logs (the test failed) ----" >&2
      podman pod logs --tail 50 "$pod" >&2 2>&1 || true
    done
  fi
  clean
  rm -rf "$work"
  exit "$status"
}
clean() {
  podman pod rm -f gazecast-0 gazecast-1 gazecast-router gazecast-bridge gazecast-relay >/dev/null 2>&1 || true
  podman rm -f gazecast-kube-driver >/dev/null 2>&1 || true
  podman volume rm -f "${claims[@]}" >/dev/null 2>&1 || true
  podman network rm -f "$network" >/dev/null 2>&1 || true
}
trap finish EXIT
clean  # what a run that was stopped left behind
# The manifests, and the example Secret (a real cluster's token is made with kubectl).
/usr/bin/python3 "$here/kube_play.py" "$work/played.yaml" deploy/kubernetes/*.yaml \
  deploy/kubernetes/example/*.yaml
podman network exists "$network" || podman network create "$network" >/dev/null
podman kube play --network "$network" "$work/played.yaml"

# The containers podman made of the pods: POD-CONTAINER.
# The relay waits for its bridges' name to resolve before nginx starts (as the router waits
# for the replicas'): it is given longer, and says why when it fails.
for container in gazecast-0-gazecast-server gazecast-1-gazecast-server gazecast-router-router \
  gazecast-relay-relay; do
  tries=120
  [[ $container == gazecast-relay-relay ]] && tries=360
  for _ in $(seq "$tries"); do
    podman healthcheck run "$container" >/dev/null 2>&1 && break
    sleep 0.5
  done
  if ! podman healthcheck run "$container" >/dev/null 2>&1; then
    echo "FAILED: $container never passed its liveness probe" >&2
    podman inspect --format '{{.State.Status}} (exit {{.State.ExitCode}}, restarts {{.RestartCount}})' \
      "$container" >&2 || true
    podman logs --tail 30 "$container" >&2 || true
    podman exec "$container" sh -c 'getent ahostsv4 gazecast-bridge; cat /tmp/gazecast.conf' >&2 || true
    exit 1
  fi
  echo "ok: $container passes its liveness probe"
done

probe() {  # probe ADDRESS: grpc.health.v1 from a container on the pods' network
  podman run --rm --no-healthcheck --network "$network" --entrypoint gazecast-health-probe \
    gazecast-server:latest --address "$1" --timeout-ms 5000
}
for address in gazecast-0:50051 gazecast-1:50051 gazecast-router:8080; do
  out=$(probe "$address" 2>&1) || { echo "FAILED: grpc.health.v1 at $address: $out" >&2; exit 1; }
  echo "ok: grpc.health.v1 at $address: $out"
done
# The relay tier. GET URL from a container on the pods' network: "STATUS BODY".
fetch() {
  podman run --rm --no-healthcheck --network "$network" --entrypoint node gazecast-bridge:latest \
    -e "fetch('$1').then(async (r) => console.log(r.status, await r.text()), (e) => console.log('error', e.message))"
}
got=$(fetch http://gazecast-bridge:8080/readyz)
[[ $got == 503* ]] || { echo "FAILED: the bridge is ready before its world exists: $got" >&2; exit 1; }
echo "ok: before its world exists the bridge is not ready: $got"
podman run -d --name gazecast-kube-driver --no-healthcheck --network "$network" gazecast-driver:latest \
  --server gazecast-router:8080 --world columns-walk --admin-token change-me --seconds 120 >/dev/null
for _ in $(seq 60); do
  got=$(fetch http://gazecast-relay:8080/readyz)
  [[ $got == 200* ]] && break
  sleep 1
done
[[ $got == 200*'"ready":true'* ]] || { echo "FAILED: the bridge never became ready through the relay: $got" >&2; exit 1; }
echo "ok: once the driver made its world the bridge is ready, through the relay: $got"
echo "kube: all passed"
