add_executable(watch_demo watch_demo.cpp)
target_link_libraries(watch_demo PRIVATE gazecast_proto CLI11::CLI11 gazecast_options)
