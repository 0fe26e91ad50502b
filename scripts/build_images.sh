#!/usr/bin/env bash
# Builds every image of docker/Dockerfile, tagged as docker/compose.yaml and
# deploy/kubernetes/ name them, with podman (or docker), and prints their sizes:
#   bash scripts/build_images.sh [TARGET...]     (default: server router bridge driver)
# GAZECAST_IMAGE_TAG (default: latest) is the tag. Where npm needs the machine's extra CA
# bundle, NODE_EXTRA_CA_CERTS names it and it is passed to the build as the secret `ca`.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/container_engine.sh
gazecast_find_engine || { echo "build_images: no container engine: install podman or docker" >&2; exit 1; }
targets=("$@")
((${#targets[@]})) || targets=(server router bridge driver)
tag=${GAZECAST_IMAGE_TAG:-latest}

args=(-f docker/Dockerfile)
if [[ $ENGINE == podman ]]; then
  # host: apt and npm reach Debian's mirrors and the npm registry that way here;
  # docker format: podman's default OCI format drops HEALTHCHECK.
  args+=(--network host --format docker)
fi
if [[ -n ${NODE_EXTRA_CA_CERTS:-} && -s $NODE_EXTRA_CA_CERTS ]]; then
  args+=(--secret "id=ca,src=$NODE_EXTRA_CA_CERTS")
fi
for target in "${targets[@]}"; do
  echo "build_images: $target -> gazecast-$target:$tag"
  "$ENGINE" build "${args[@]}" --target "$target" -t "gazecast-$target:$tag" .
done
for target in "${targets[@]}"; do
  "$ENGINE" image inspect --format "{{.Size}}" "gazecast-$target:$tag" |
    awk -v name="gazecast-$target:$tag" '{ printf "build_images: %-24s %6.1f MB\n", name, $1 / 1e6 }'
done
