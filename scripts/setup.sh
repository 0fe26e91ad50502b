#!/usr/bin/env bash
# Installs everything gazecast needs to build and test, from Debian's packages only.
# Unattended and idempotent: safe to run on a fresh Debian 12 machine or again on this one.
set -euo pipefail

packages=(
  build-essential g++ cmake ninja-build pkg-config clang-format
  clang libfuzzer-14-dev  # the sanitizer build and the fuzz targets (tests/fuzz)
  libglm-dev             # core maths (the only dependency of server/core)
  nlohmann-json3-dev     # scene files and JSON-lines output of the simulator
  libcli11-dev           # command-line flags
  libgtest-dev libgmock-dev
  libbenchmark-dev
  # The gRPC service (server/service, server/app) and its clients.
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler grpc-proto
  libboost-dev libboost-system-dev
  libabsl-dev            # flat hash maps of the watch streams (also what gRPC builds on)
  libspdlog-dev          # structured logs of the server
  openssl                # test certificates for the TLS test
  # The Python client examples (stubs generated at build time by grpc_python_plugin).
  python3 python3-grpcio python3-protobuf
  # The viewer's browser test (headless, driven by playwright-core from npm).
  chromium
  nginx-light            # the gRPC router of the rig and of its loopback test
)
# Node.js for the bridge and the viewer: the machine's own if it has one, else Debian's.
command -v node >/dev/null 2>&1 || packages+=(nodejs npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if ((${#missing[@]})); then
  sudo_cmd=()
  [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -q
  "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
# The JavaScript clients' packages, exactly as their lock files say.
for dir in client_examples/node client_examples/viewer; do
  lock="$(dirname "$0")/../$dir/package-lock.json"
  modules="$(dirname "$0")/../$dir/node_modules"
  if [[ ! -d $modules || $lock -nt $modules ]]; then
    (cd "$(dirname "$lock")" && npm ci --no-audit --no-fund --loglevel=error)
  fi
done
echo "setup: all packages present"
