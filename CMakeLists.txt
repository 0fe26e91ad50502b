cmake_minimum_required(VERSION 3.25)
project(gazecast VERSION 0.1.0 LANGUAGES CXX)

option(GAZECAST_BUILD_TESTS "Build the GoogleTest suites" ON)
option(GAZECAST_BUILD_BENCH "Build the Google Benchmark programs in bench/" OFF)
option(GAZECAST_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GAZECAST_TSAN "Build with ThreadSanitizer (the tsan preset: load_bench's server)" OFF)
option(GAZECAST_WERROR "Treat warnings in gazecast's own code as errors (the ci presets)" OFF)
option(GAZECAST_BUILD_SERVICE "Build the gRPC service, server and clients" ON)
option(GAZECAST_FUZZ "Build the libFuzzer targets in tests/fuzz (Clang)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

find_package(glm CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

# Warnings, determinism and sanitizer flags for gazecast's own targets only.
add_library(gazecast_options INTERFACE)
target_compile_options(gazecast_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  # Determinism: no fused multiply-add contraction, never -ffast-math.
  -ffp-contract=off
  # Clang checks the locking that thread_annotations.hpp declares (server/service).
  $<$<CXX_COMPILER_ID:Clang>:-Wthread-safety>
  $<$<BOOL:${GAZECAST_WERROR}>:-Werror>)
if(GAZECAST_SANITIZE)
  target_compile_options(gazecast_options INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(gazecast_options INTERFACE -fsanitize=address,undefined)
endif()
if(GAZECAST_TSAN)
  target_compile_options(gazecast_options INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(gazecast_options INTERFACE -fsanitize=thread)
endif()
if(GAZECAST_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GAZECAST_FUZZ needs Clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage for the fuzzers' guidance in all of gazecast's code; the fuzz targets link
  # libFuzzer's main themselves.
  target_compile_options(gazecast_options INTERFACE -fsanitize=fuzzer-no-link)
  target_link_options(gazecast_options INTERFACE -fsanitize=fuzzer-no-link)
endif()

add_subdirectory(server/core)
add_subdirectory(server/parallel)
add_subdirectory(server/sim)
if(GAZECAST_BUILD_SERVICE)
  # Debian ships no protobuf CMake config: the module must come before gRPC's config.
  find_package(Protobuf REQUIRED)
  find_package(gRPC CONFIG REQUIRED)
  find_package(Boost REQUIRED COMPONENTS system)
  find_package(spdlog CONFIG REQUIRED)
  find_package(absl CONFIG REQUIRED)
  include(cmake/GazecastProto.cmake)
  add_subdirectory(proto)
  add_subdirectory(server/service)
  add_subdirectory(server/app)
  add_subdirectory(client_examples/cpp)
endif()

if(GAZECAST_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GAZECAST_BUILD_BENCH)
  add_subdirectory(bench)
endif()
