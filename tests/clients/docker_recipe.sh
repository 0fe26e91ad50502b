#!/usr/bin/env bash
# What can be checked of docker/ without a container engine (the containers tier,
# tests/containers/rig.sh, builds and runs the images where there is one): the build stage
# installs only the C++ build's packages and builds the image preset's targets that the
# run-time stages copy; every source file a stage copies exists; every package a run-time
# stage installs exists in Debian 12; every compose target is a stage; and the router's
# entrypoint renders configurations, pinned and failover, and the relay's, that nginx accepts.
#   docker_recipe.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
root=$(cd "$(dirname "$0")/../.." && pwd)
dockerfile=$root/docker/Dockerfile
failed=0
fail() { echo "FAILED: $*" >&2; failed=1; }

grep -q 'RUN bash scripts/setup.sh --build-only' "$dockerfile" || fail "the build stage does not install the build's packages with scripts/setup.sh --build-only"
built=$(sed -n 's|.*cmake --build --preset image --target \(.*\) \\$|\1|p' "$dockerfile")
[[ -n $built ]] || fail "the build stage does not build targets of the image preset"
# COPY --from=build /out/NAME...: each a target the build stage builds, and built here.
for name in $(sed -n 's|^COPY --from=build \(.*\) /usr/local/bin/$|\1|p' "$dockerfile"); do
  name=${name#/out/}
  grep -qw -- "$name" <<<"$built" || fail "copied out of the build stage but not built there: $name"
  [[ -n $(find "$build" -name "$name" -type f -perm -u+x -print -quit) ]] || fail "not built here: $name"
  echo "ok: /out/$name"
done
# COPY SOURCE... DEST from the build context (continued lines joined): every source in the
# sources.
while read -r -a words; do
  for source in "${words[@]:1:${#words[@]}-2}"; do
    compgen -G "$root/$source" >/dev/null || fail "COPY of a missing file: $source"
  done
done < <(sed -e ':join' -e '/\\$/{N; s/\\\n//; b join' -e '}' "$dockerfile" | grep -E '^COPY [^-]')

# The JavaScript packages' folder dependencies (gazecast-client, file:../js): npm links them
# in, so the stage that installs the packages needs their package.json and the bridge stage
# the folder itself, or the links dangle.
stage() { sed -n "/ AS $1\$/,/^FROM /p" "$dockerfile"; }
for dir in node viewer; do
  for dep in $(sed -n 's|.*"file:\.\./\([a-z0-9_-]*\)".*|\1|p' "$root/client_examples/$dir/package.json"); do
    stage node-packages | grep -q "^COPY client_examples/$dep/package.json " ||
      fail "the node-packages stage does not copy client_examples/$dep/package.json (client_examples/$dir depends on it)"
    stage bridge | grep -q "^COPY client_examples/$dep/src " ||
      fail "the bridge stage does not copy client_examples/$dep/src (client_examples/$dir depends on it)"
    echo "ok: client_examples/$dep in the images, for client_examples/$dir"
  done
done

# apt-get install lines of the runtime stages.
for package in $(sed -n 's|.*apt-get install -y -q --no-install-recommends \(.*\) \\$|\1|p' "$dockerfile"); do
  candidate=$(apt-cache policy "$package" | sed -n 's/ *Candidate: //p')
  [[ -n $candidate && $candidate != "(none)" ]] || fail "no Debian package $package"
  echo "ok: package $package $candidate"
done

for target in $(sed -n 's/.*target: \([a-z]*\).*/\1/p' "$root/docker/compose.yaml" | sort -u); do
  grep -q " AS $target\$" "$dockerfile" || fail "compose builds target '$target', the Dockerfile has no such stage"
  echo "ok: compose target $target"
done

# The router's entrypoint, with nginx -t in place of nginx and its files under a temp dir.
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/bin" "$work/etc/gazecast"
cp "$root/docker/router/gazecast.conf.template" "$root/docker/router/relay.conf.template" \
  "$work/etc/gazecast/"
cat >"$work/bin/nginx" <<STUB
#!/bin/sh
exec /usr/sbin/nginx -t -p "$work" "\$@"
STUB
chmod +x "$work/bin/nginx"
sed -e "s|/tmp/|$work/|g" -e "s|/etc/gazecast|$work/etc/gazecast|g" \
  "$root/docker/router/entrypoint.sh" >"$work/entrypoint.sh"
render() {  # render FAILOVER: the entrypoint's configuration, checked by nginx -t
  PATH="$work/bin:$PATH" GAZECAST_REPLICAS="127.0.0.1:50051 localhost:50052" \
    GAZECAST_ROUTER_LISTEN=127.0.0.1:18080 GAZECAST_ROUTER_FAILOVER=$1 GAZECAST_ROUTER_RESOLVE_S=0.1 \
    sh "$work/entrypoint.sh" 2>&1
}
for mode in 0 1; do
  if out=$(render $mode); then
    expected="server localhost:50052 max_fails=$mode"
    grep -q "$expected" "$work/gazecast.conf" || fail "replicas not rendered as '$expected'"
    grep -q 'grpc-message "the gazecast replica serving' "$work/gazecast.conf" || fail "no UNAVAILABLE message rendered"
    echo "ok: router configuration (failover $mode) accepted by nginx -t"
  else
    fail "nginx refused the rendered router configuration (failover $mode): $out"
  fi
done
# The same image as the relay tier's WebSocket relay in front of bridges.
if out=$(PATH="$work/bin:$PATH" GAZECAST_ROUTER_KIND=relay GAZECAST_BRIDGES="127.0.0.1:8081 localhost:8082" \
  GAZECAST_ROUTER_LISTEN=127.0.0.1:18081 GAZECAST_ROUTER_RESOLVE_S=0.1 sh "$work/entrypoint.sh" 2>&1); then
  grep -q "server localhost:8082 max_fails=1 fail_timeout=5s" "$work/gazecast.conf" ||
    fail "bridges not rendered as interchangeable servers"
  grep -q "least_conn" "$work/gazecast.conf" && grep -q 'proxy_set_header Upgrade' "$work/gazecast.conf" ||
    fail "the relay does not balance WebSockets"
  echo "ok: relay configuration accepted by nginx -t"
else
  fail "nginx refused the rendered relay configuration: $out"
fi
exit $failed
