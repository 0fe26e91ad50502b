#!/usr/bin/env bash
# Installs everything gazecast needs to build and test, from Debian's packages only.
# Unattended and idempotent: safe to run on a fresh Debian 12 machine or again on this one.
#   setup.sh               everything: the build, the tests, the example clients' npm packages
#   setup.sh --build-only  only the C++ build's packages (the images' build stage)
set -euo pipefail

# What the C++ build needs, and nothing else: the images' build stage installs only these
# (scripts/setup.sh --build-only).
build_packages=(
  build-essential cmake ninja-build pkg-config
  libglm-dev             # core maths (the only dependency of server/core)
  nlohmann-json3-dev     # scene files and JSON-lines output of the simulator
  libcli11-dev           # command-line flags
  # The gRPC service (server/service, server/app) and its clients.
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler grpc-proto
  libboost-dev libboost-system-dev
  libabsl-dev            # flat hash maps of the watch streams (also what gRPC builds on)
  libspdlog-dev          # structured logs of the server
)
# What the tests, the sanitizer build, the benchmarks and the example clients add.
test_packages=(
  g++ clang-format
  clang libfuzzer-14-dev  # the sanitizer build and the fuzz targets (tests/fuzz)
  libgtest-dev libgmock-dev
  libbenchmark-dev
  openssl                # test certificates for the TLS test
  # The gazecast Python package, pip-installed offline into a venv by its tests (its stubs
  # generated when it is built, by protobuf-compiler-grpc's grpc_python_plugin).
  python3 python3-grpcio python3-protobuf
  python3-pip python3-venv python3-setuptools python3-wheel
  # The viewer's browser test (headless, driven by playwright-core from npm).
  chromium
  nginx-light            # the gRPC router of the rig and of its loopback test
)
build_only=0
[[ ${1:-} == --build-only ]] && build_only=1
packages=("${build_packages[@]}")
((build_only)) || packages+=("${test_packages[@]}")
# Node.js for the bridge and the viewer: the machine's own if it has one, else Debian's.
((build_only)) || command -v node >/dev/null 2>&1 || packages+=(nodejs npm)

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
if ((build_only)); then
  echo "setup: the C++ build's packages present"
  exit 0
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
