find_package(benchmark CONFIG REQUIRED)

add_executable(gazecast_bench world_step_bench.cpp)
target_link_libraries(gazecast_bench PRIVATE gazecast::core benchmark::benchmark gazecast_options)
