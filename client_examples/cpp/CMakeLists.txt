# The C++ client library (gazecast::client) and the examples that use it, as a user's
# program would.
add_subdirectory(lib)
foreach(example watch_demo columns_walk navigate action_avatar)
  add_executable(${example} ${example}.cpp)
  target_link_libraries(${example} PRIVATE gazecast::client CLI11::CLI11 gazecast_options)
endforeach()
