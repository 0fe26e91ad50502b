#!/usr/bin/env bash
# The C++ client library as a user gets it: `cmake --install` of this build into a fresh
# prefix, then a separate project (tests/install/consumer) configured with only
# find_package(gazecast) and built, and the same program built with pkg-config alone; both
# run against a live server.
#   cpp_install.sh BUILD_DIR GAZECAST_SERVER_BIN CXX [CXX_FLAGS]
# CXX and CXX_FLAGS are the build's own compiler and sanitizer flags, which a program linking
# a sanitized library needs too.
set -euo pipefail
build=$1
GAZECAST_SERVER_BIN=$2
cxx=$3
cxx_flags=${4:-}
here=$(cd "$(dirname "$0")" && pwd)
source "$here/../clients/lib.sh"
work=$(mktemp -d)
trap 'rm -rf "$work"; cleanup_servers' EXIT

cmake --install "$build" --prefix "$work/prefix" >"$work/install.log"
for f in lib/cmake/gazecast/gazecast-config.cmake include/gazecast/client/frame_player.hpp \
  include/gazecast/v1/service.grpc.pb.h; do
  [[ -f $work/prefix/$f ]] || { echo "FAILED: the install has no $f" >&2; exit 1; }
done
pc_dir=$(dirname "$(find "$work/prefix" -name gazecast-client.pc)")

cmake -S "$here/consumer" -B "$work/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_CXX_FLAGS="$cxx_flags" >"$work/configure.log" ||
  { cat "$work/configure.log" >&2; exit 1; }
cmake --build "$work/consumer" >"$work/build.log" || { cat "$work/build.log" >&2; exit 1; }
echo "ok: the consumer project built with find_package(gazecast)"
# pkg-config alone, as a Makefile or a non-CMake engine build would use it.
# shellcheck disable=SC2046
# shellcheck disable=SC2086
"$cxx" $cxx_flags -O1 -o "$work/consumer-pc" "$here/consumer/consumer.cpp" \
  $(PKG_CONFIG_PATH=$pc_dir pkg-config --cflags --libs gazecast-client)
echo "ok: the consumer built with pkg-config gazecast-client"

start_server --world-token demo
for program in "$work/consumer/consumer" "$work/consumer-pc"; do
  out=$("$program" "127.0.0.1:$SERVER_PORT" columns demo 2)
  echo "$out"
  expect "$(basename "$program") played the stream" "$out" '^consumer: [0-9]+ ticks, 1 characters, [0-9]+ samples'
done
echo "cpp install: all passed"
