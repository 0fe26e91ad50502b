#!/usr/bin/env bash
# Finds the container engine and its compose, for the scripts that build and run images:
#   source scripts/container_engine.sh; gazecast_find_engine
#     sets ENGINE (podman or docker) and COMPOSE (an array, empty without one); false if
#     there is no engine
#   bash scripts/container_engine.sh --prepare
#     on these Debian machines: runs ../shared/tools/container-engine.sh when it exists
#     (podman, podman-compose, local base images); then, where podman is, installs what
#     that script leaves out: iptables (netavark's bridge networks, compose's default) and
#     catatonit (the pause process of the pods `podman kube play` makes).
# GAZECAST_ENGINE=podman|docker picks one when both are installed.

gazecast_find_engine() {
  ENGINE=${GAZECAST_ENGINE:-}
  if [[ -z $ENGINE ]]; then
    if command -v podman >/dev/null 2>&1; then
      ENGINE=podman
    elif command -v docker >/dev/null 2>&1; then
      ENGINE=docker
    fi
  fi
  [[ -n $ENGINE ]] && command -v "$ENGINE" >/dev/null 2>&1 || { ENGINE=""; COMPOSE=(); return 1; }
  COMPOSE=()
  case $ENGINE in
    podman) command -v podman-compose >/dev/null 2>&1 && COMPOSE=(podman-compose) ;;
    docker) docker compose version >/dev/null 2>&1 && COMPOSE=(docker compose) ;;
  esac
}

# gazecast_engine_or_skip [compose]: for the containers tier's tests. Sets ENGINE and
# COMPOSE, or exits 77 (ctest's skip) saying why there is no engine that runs (or, with
# `compose`, no compose for it).
gazecast_engine_or_skip() {
  local reason=""
  if ! gazecast_find_engine; then
    reason="no container engine (podman or docker) on this machine"
  elif ! "$ENGINE" info >/dev/null 2>&1; then
    reason="$ENGINE is installed but cannot run here: $("$ENGINE" info 2>&1 | tail -n 1)"
  elif [[ ${1:-} == compose ]] && ((${#COMPOSE[@]} == 0)); then
    reason="$ENGINE has no compose (podman-compose, or docker compose)"
  fi
  if [[ -n $reason ]]; then
    echo "SKIPPED: $reason (bash scripts/container_engine.sh --prepare sets podman up on Debian)"
    exit 77
  fi
}

gazecast_prepare_engine() {
  local root shared
  root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
  shared=$root/../shared/tools/container-engine.sh
  if [[ -f $shared ]]; then
    bash "$shared"
  else
    echo "container_engine: no $shared here; using the engine this machine has, if any"
  fi
  command -v podman >/dev/null 2>&1 || return 0
  local missing=() package
  for package in iptables catatonit; do
    dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" ||
      missing+=("$package")
  done
  if ((${#missing[@]})); then
    local sudo_cmd=()
    [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
    "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -q
    "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive \
      apt-get install -y -q --no-install-recommends "${missing[@]}"
  fi
}

if [[ ${BASH_SOURCE[0]} == "$0" ]]; then
  set -euo pipefail
  [[ ${1:-} == --prepare ]] || { echo "usage: container_engine.sh --prepare" >&2; exit 2; }
  gazecast_prepare_engine
  if gazecast_find_engine; then
    echo "container_engine: $ENGINE $("$ENGINE" --version | awk '{ print $3 }'), compose: ${COMPOSE[*]:-none}"
  else
    echo "container_engine: no podman or docker on this machine"
  fi
fi
