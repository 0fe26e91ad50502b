find_package(benchmark CONFIG REQUIRED)

add_executable(gazecast_bench world_step_bench.cpp)
target_include_directories(gazecast_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)  # counting_new.hpp
target_link_libraries(gazecast_bench PRIVATE gazecast::core gazecast_parallel benchmark::benchmark
                      gazecast_options)

# The service load tool (needs the gRPC service).
if(GAZECAST_BUILD_SERVICE)
  gazecast_proto_library(gazecast_bench_proto ${CMAKE_CURRENT_SOURCE_DIR} gazecast_bench/raw.proto)
  add_executable(load_bench load_bench.cpp)
  target_link_libraries(load_bench PRIVATE gazecast_service gazecast_bench_proto CLI11::CLI11 gazecast_options)
  # GCC 12 at -O3 reports a false -Wrestrict inside std::string (GCC bug 105329); Clang
  # has no such warning (nor the flag).
  set(no_false_restrict $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
  target_compile_options(load_bench PRIVATE ${no_false_restrict})
  # R36: people in headsets streaming their poses, against the model's characters.
  add_executable(tracking_bench tracking_bench.cpp)
  target_link_libraries(tracking_bench PRIVATE gazecast_service CLI11::CLI11 gazecast_options)
  target_compile_options(tracking_bench PRIVATE ${no_false_restrict})  # as load_bench
  # R35: the C++ client library's FramePlayer, 1,000 characters sampled at 120 Hz.
  add_executable(frame_player_bench frame_player_bench.cpp)
  target_link_libraries(frame_player_bench PRIVATE gazecast::client benchmark::benchmark gazecast_options)
  # The fan-out's own CPU per message, without gRPC.
  add_executable(fanout_bench fanout_bench.cpp)
  target_link_libraries(fanout_bench PRIVATE gazecast_service benchmark::benchmark gazecast_options)
  target_compile_options(fanout_bench PRIVATE ${no_false_restrict})  # as load_bench
endif()
