# Threads for the core's tasks (gazecast/task_runner.hpp): the simulator's and the
# server's --threads.
find_package(Threads REQUIRED)
add_library(gazecast_parallel task_pool.cpp)
target_include_directories(gazecast_parallel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gazecast_parallel PUBLIC gazecast::core Threads::Threads
                      PRIVATE gazecast_options)
