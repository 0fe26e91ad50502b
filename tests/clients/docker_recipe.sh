#!/usr/bin/env bash
# No Docker engine runs here, so this checks what can be checked of docker/ without one:
# the build stage's steps are CI's own (scripts/setup.sh, the CMake presets); here, every
# file the later stages copy out of the build exists after that build, every package they
# install exists in Debian 12, every compose target is a stage, and the router's entrypoint
# renders a configuration that nginx accepts.
#   docker_recipe.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
root=$(cd "$(dirname "$0")/../.." && pwd)
dockerfile=$root/docker/Dockerfile
failed=0
fail() { echo "FAILED: $*" >&2; failed=1; }

grep -q 'RUN bash scripts/setup.sh' "$dockerfile" || fail "the build stage does not run scripts/setup.sh"
grep -q 'cmake --build --preset image' "$dockerfile" || fail "the build stage does not build the image preset"

# COPY --from=build /src/gazecast/PATH: build/... from the build tree, the rest from the sources.
while read -r path; do
  case $path in
    build/*) [[ -e $build/${path#build/} ]] || fail "copied but not built: $path" ;;
    *) [[ -e $root/$path ]] || fail "copied but not in the sources: $path" ;;
  esac
  echo "ok: $path"
done < <(sed -n 's|^COPY --from=build /src/gazecast/\([^ ]*\) .*|\1|p' "$dockerfile")
while read -r path; do
  [[ -e $root/$path ]] || fail "COPY of a missing file: $path"
done < <(sed -n 's|^COPY \(docker/[^ ]*\) .*|\1|p' "$dockerfile")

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
cp "$root/docker/router/gazecast.conf.template" "$work/etc/gazecast/"
cat >"$work/bin/nginx" <<STUB
#!/bin/sh
exec /usr/sbin/nginx -t -p "$work" "\$@"
STUB
chmod +x "$work/bin/nginx"
sed -e "s|/tmp/|$work/|g" -e "s|/etc/gazecast|$work/etc/gazecast|g" \
  "$root/docker/router/entrypoint.sh" >"$work/entrypoint.sh"
if out=$(PATH="$work/bin:$PATH" GAZECAST_REPLICAS="127.0.0.1:50051 127.0.0.1:50052" \
    GAZECAST_ROUTER_LISTEN=127.0.0.1:18080 sh "$work/entrypoint.sh" 2>&1); then
  grep -q "server 127.0.0.1:50052 max_fails=1" "$work/gazecast.conf" || fail "replicas not rendered"
  echo "ok: router configuration accepted by nginx -t"
else
  fail "nginx refused the rendered router configuration: $out"
fi
exit $failed
