# The C++ client examples: each is a plain gRPC client of gazecast.v1, linked only against
# the generated stubs.
foreach(example watch_demo columns_walk navigate action_avatar)
  add_executable(${example} ${example}.cpp)
  target_link_libraries(${example} PRIVATE gazecast_proto CLI11::CLI11 gazecast_options)
endforeach()
